// libFuzzer target: the .gbsp decoder on arbitrary bytes, every lump through it (decodeGbsp
// decodes the tree lumps, the models, the entity lump, both visibility lumps, the provenance).
// The decoder must return a status with a message (never throw, never read out of bounds); a
// file it accepts must pass its validation again, be safe for every consumer of a decoded
// tree, the submodels' too (statistics, drawing order, the point, line and box queries with
// the box trace's hulls), its PVS must answer its look-ups, and it must encode and decode
// again to the same lumps (the same entity lump and PVS) and the same bytes.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "gbsp/bsp/stats.h"
#include "gbsp/bsp/traverse.h"
#include "gbsp/gbspfile/gbsp_format.h"
#include "gbsp/query/query.h"
#include "gbsp/vis/visibility.h"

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
  const gbsp::Visibility& visibility = file.visibility;
  if (!visibility.empty()) {
    (void)gbsp::visibilityStats(visibility);
    if (visibility.leafCount > 0) (void)visibility.visibleLeaves(0);
    for (uint32_t c = 0; c < visibility.clusterCount && c < 64; ++c) (void)visibility.visibleClusters(c);
  }
  const std::vector<uint8_t> again = gbsp::encodeGbsp(file);
  gbsp::GbspFile reread;
  if (!gbsp::decodeGbsp(again, reread).ok) __builtin_trap();
  if (reread.entities != file.entities || reread.provenance != file.provenance) __builtin_trap();
  if (reread.models.size() != file.models.size() || reread.unknown.size() != file.unknown.size()) __builtin_trap();
  if (reread.visibility.mode != visibility.mode || reread.visibility.leafCluster != visibility.leafCluster ||
      reread.visibility.compressed != visibility.compressed) {
    __builtin_trap();
  }
  if (gbsp::encodeGbsp(reread) != again) __builtin_trap();
  return 0;
}
