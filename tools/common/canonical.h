// The canonical bytes of a .gbsp file (without its provenance lump) and their SHA-256, for
// bspinfo --canonical and --canonical-dump.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "gbsp/gbspfile/gbsp_format.h"

namespace gbsp::tools {

// The canonical bytes of a decoded file: the tree and every extra lump except Provenance,
// encoded again (encodeGbsp is deterministic). Two files compiled from the same input with
// the same geometry options have the same canonical bytes whatever their provenance says.
std::vector<uint8_t> canonicalBytes(const GbspFile& file);

// SHA-256 (FIPS 180-4) of `bytes`, 64 lowercase hex digits (OpenSSL's libcrypto).
std::string sha256Hex(std::span<const uint8_t> bytes);

}  // namespace gbsp::tools
