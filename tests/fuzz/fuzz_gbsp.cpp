// libFuzzer target: the .gbsp decoder on arbitrary bytes. The decoder must return a status
// (never throw, never read out of bounds); a file it accepts must pass its validation again, be safe for every
// consumer of a decoded tree, the submodels' too (statistics, drawing order, the point, line and box queries with
// the box trace's hulls) and must encode and decode again
// to the same tree bytes. The entity and visibility lumps of an accepted file go through their
// own codecs too: a status with a message when rejected; when accepted, their encoding decodes
// again and encodes to the same bytes, and the PVS answers its look-ups.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "gbsp/bsp/stats.h"
#include "gbsp/bsp/traverse.h"
#include "gbsp/entity/entity_lump.h"
#include "gbsp/gbspfile/gbsp_format.h"
#include "gbsp/query/query.h"
#include "gbsp/vis/visibility.h"

namespace {

void checkEntityLump(std::span<const uint8_t> bytes) {
  gbsp::entity::EntityLump lump;
  const gbsp::entity::EntityDecodeStatus status = gbsp::entity::decodeEntityLump(bytes, lump);
  if (!status.ok) {
    if (status.message.empty()) __builtin_trap();
    return;
  }
  const std::vector<uint8_t> again = gbsp::entity::encodeEntityLump(lump);
  gbsp::entity::EntityLump reread;
  if (!gbsp::entity::decodeEntityLump(again, reread).ok) __builtin_trap();
  if (gbsp::entity::encodeEntityLump(reread) != again) __builtin_trap();
}

void checkVisibilityLump(uint32_t type, std::span<const uint8_t> bytes, uint32_t leafCount) {
  gbsp::Visibility visibility;
  std::string error;
  if (!gbsp::decodeVisibilityLump(type, bytes, leafCount, visibility, error)) {
    if (error.empty()) __builtin_trap();
    return;
  }
  (void)gbsp::visibilityStats(visibility);
  if (leafCount > 0) (void)visibility.visibleLeaves(0);
  const std::vector<uint8_t> again = gbsp::encodeVisibilityLump(visibility);
  gbsp::Visibility reread;
  if (!gbsp::decodeVisibilityLump(gbsp::kClusterVisibilityLump, again, leafCount, reread, error)) __builtin_trap();
  if (gbsp::encodeVisibilityLump(reread) != again) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  gbsp::GbspFile file;
  const gbsp::DecodeStatus status = gbsp::decodeGbsp(std::span<const uint8_t>(data, size), file);
  if (!status.ok) {
    if (status.message.empty()) __builtin_trap();  // a rejection must say why
    return 0;
  }
  // The decoded tree (its leaves numbered, their children leaf values) passes the decoder's
  // validation again.
  if (!gbsp::validateGbsp(file).ok) __builtin_trap();
  auto queries = [](const gbsp::Tree& tree) {
    const gbsp::BoxHulls hulls = gbsp::buildBoxHulls(tree);
    const gbsp::Vec3 a{0.25, -0.5, 0.75}, b{40.5, 17.25, -9.0};
    (void)gbsp::pointContents(tree, a);
    (void)gbsp::traceLine(tree, a, b);
    (void)gbsp::traceBox(tree, hulls, {-16, -16, -24}, {16, 16, 32}, a, b);
  };
  (void)gbsp::computeStats(file.tree, 4);
  if (!file.tree.empty()) {
    (void)gbsp::drawOrder(file.tree, gbsp::Vec3{0.25, -0.5, 0.75});
  }
  if (file.version >= 3) queries(file.tree);
  for (const gbsp::Submodel& model : file.models) {  // every submodel's tree is as safe
    (void)gbsp::computeStats(model.tree, 4);
    if (!model.tree.empty()) (void)gbsp::drawOrder(model.tree, gbsp::Vec3{0.25, -0.5, 0.75});
    if (file.version >= 3) queries(model.tree);
  }
  for (const gbsp::ExtraLump& lump : file.extra) {
    if (lump.type == static_cast<uint32_t>(gbsp::LumpType::Entities)) checkEntityLump(lump.bytes);
    if (lump.type == gbsp::kClusterVisibilityLump || lump.type == gbsp::kLeafVisibilityLump) {
      checkVisibilityLump(lump.type, lump.bytes, static_cast<uint32_t>(file.tree.leaves.size()));
    }
  }
  const std::vector<uint8_t> again = gbsp::encodeGbsp(file.tree, file.extra);
  gbsp::GbspFile reread;
  if (!gbsp::decodeGbsp(again, reread).ok) __builtin_trap();
  if (gbsp::encodeGbsp(reread.tree, reread.extra) != again) __builtin_trap();
  return 0;
}
