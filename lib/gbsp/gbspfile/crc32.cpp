#include "gbsp/gbspfile/crc32.h"

#include <zlib.h>

#include <algorithm>

namespace gbsp {

uint32_t crc32(std::span<const uint8_t> bytes, uint32_t previous) {
  // zlib's crc32 is this same CRC (reflected 0xEDB88320, pre- and post-inverted); its length
  // is a uInt, so very large spans go in pieces.
  uLong c = previous;
  constexpr size_t kPiece = size_t(1) << 30;
  for (size_t at = 0; at < bytes.size(); at += kPiece) {
    const size_t n = std::min(kPiece, bytes.size() - at);
    c = ::crc32(c, bytes.data() + at, static_cast<uInt>(n));
  }
  return static_cast<uint32_t>(c);
}

uint32_t crc32Combine(uint32_t first, uint32_t second, uint64_t secondLength) {
  return static_cast<uint32_t>(::crc32_combine64(first, second, static_cast<z_off64_t>(secondLength)));
}

}  // namespace gbsp
