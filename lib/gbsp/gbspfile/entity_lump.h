// The binary entity lump's codec (LumpType::Entities, docs/gbsp-format.md "The entity lump"): a
// header of counts, a string table, then fixed-size little-endian records — messages, plugins,
// classes, state machines, states, transition rows, message handlers, condition code, bound
// names, entities and key/values. Records refer to each other and to strings by 32-bit index.
//
// encodeEntityLump is deterministic (strings are numbered in first-use order of a fixed walk).
// decodeEntityLump treats its input as untrusted: every count, range and index is checked, and
// a bad lump yields a status with a message, never an exception or an out-of-bounds read.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "gbsp/entity/entity_model.h"
#include "gbsp/gbspfile/decode_status.h"

namespace gbsp::entity {

inline constexpr uint32_t kEntityLumpMagic = 0x544E4547u;  // "GENT" in file order
inline constexpr uint32_t kEntityLumpVersion = 1;
inline constexpr uint32_t kEntityLumpHeaderSize = 64;

// Record sizes in bytes (the layout is in docs/gbsp-format.md).
inline constexpr uint32_t kMessageRecordSize = 8;
inline constexpr uint32_t kPluginRecordSize = 32;
inline constexpr uint32_t kClassRecordSize = 20;
inline constexpr uint32_t kStateMachineRecordSize = 36;
inline constexpr uint32_t kStateRecordSize = 36;
inline constexpr uint32_t kTransitionRecordSize = 12;
inline constexpr uint32_t kHandlerRecordSize = 12;
inline constexpr uint32_t kEntityRecordSize = 72;
inline constexpr uint32_t kKeyValueRecordSize = 8;

// `lump` must be valid (as compileEntities or decodeEntityLump return it).
std::vector<uint8_t> encodeEntityLump(const EntityLump& lump);

// A failure's message starts "entity lump: " and names the section, record and field.
DecodeStatus decodeEntityLump(std::span<const uint8_t> bytes, EntityLump& out);

}  // namespace gbsp::entity
