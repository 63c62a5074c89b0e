// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320), the checksum of each .gbsp lump.
#pragma once

#include <cstdint>
#include <span>

namespace gbsp {

uint32_t crc32(std::span<const uint8_t> bytes, uint32_t previous = 0);
// The CRC-32 of A followed by B from crc32(A), crc32(B) and B's length.
uint32_t crc32Combine(uint32_t first, uint32_t second, uint64_t secondLength);

}  // namespace gbsp
