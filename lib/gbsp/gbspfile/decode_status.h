// The one status of the .gbsp codec: every decoder of the file and of its lumps (the
// container, the tree lumps, the entity, visibility and models lumps) returns it, never an
// exception. A failure's message says what is wrong and where: the lump, the record or
// section, the field or byte offset ("lump cluster_visibility (type 20): cluster 1's row (at
// data offset 100) starts past the end of the 2 bytes of row data"); readGbspFile puts the
// file's path in front.
#pragma once

#include <string>
#include <utility>

namespace gbsp {

struct DecodeStatus {
  bool ok = true;
  std::string message;  // what is wrong and where (file, lump, record, field or offset)
};

inline DecodeStatus decodeFailure(std::string message) { return DecodeStatus{false, std::move(message)}; }

}  // namespace gbsp
