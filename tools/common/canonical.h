// The SHA-256 of a .gbsp file's canonical bytes (gbsp::canonicalBytes, gbsp/gbspfile/gbsp_format.h),
// for bspinfo --canonical and --canonical-dump.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "gbsp/gbspfile/gbsp_format.h"

namespace gbsp::tools {

// SHA-256 (FIPS 180-4) of `bytes`, 64 lowercase hex digits (OpenSSL's libcrypto).
std::string sha256Hex(std::span<const uint8_t> bytes);

}  // namespace gbsp::tools
