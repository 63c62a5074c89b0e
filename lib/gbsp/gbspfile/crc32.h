// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320), the checksum of each .gbsp lump.
#pragma once

#include <cstdint>
#include <span>

namespace gbsp {

uint32_t crc32(std::span<const uint8_t> bytes, uint32_t previous = 0);

}  // namespace gbsp
