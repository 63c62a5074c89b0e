// The oracle's visibility check (lib/gbsp/verify/vis_check.h).
//
// Each pair is drawn from its own generator state (the seed and the pair's number mixed by
// SplitMix64), so the pairs are the same for any thread count. A point is drawn uniformly in
// the bounds of the tree's vertices until it falls in a leaf with a row; a pair is tested when
// the trace from one point to the other neither starts in nor runs into anything of the trace
// mask (solid, detail, sky, clip): such a segment crosses only open leaves, and a sight line
// along it joins the two leaves.
#include "gbsp/verify/vis_check.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "gbsp/model/contents.h"
#include "gbsp/model/diagnostics.h"
#include "gbsp/query/query.h"
#include "gbsp/verify/splitmix.h"

namespace gbsp::verify_vis {

namespace {

using verify_random::splitMix;
using verify_random::unit;

std::string point(const Vec3& p) {
  return "(" + formatNumber(p.x) + " " + formatNumber(p.y) + " " + formatNumber(p.z) + ")";
}

struct Chunk {
  uint64_t tested = 0, blocked = 0, drawn = 0, violations = 0;
  std::vector<Violation> stored;
};

}  // namespace

void checkVisibility(const Tree& tree, const Visibility& visibility, uint32_t pairs, uint64_t seed, Output& out,
                     uint32_t sightMask) {
  if (visibility.empty() || visibility.leafCount != tree.leaves.size() || tree.vertices.empty() || pairs == 0) return;
  out.ran = true;
  Vec3 lo = tree.vertices[0], hi = lo;
  for (const Vec3& p : tree.vertices) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  const Vec3 size = hi - lo;
  // Where a viewer can stand: a leaf that is not solid or sky and, when the fill has flagged the
  // outside (a sealed, filled level), not outside either. Such a leaf must have a cluster when
  // it sees a leaf that has one (a pocket no entity reaches may be kept, unfilled and without
  // clusters: --no-fill-unreached); without the flags only the leaves with a row are drawn from.
  const bool filled = std::any_of(tree.leaves.begin(), tree.leaves.end(), [](const Leaf& l) { return l.outside; });
  auto standable = [&](uint32_t leaf) {
    if (leaf >= tree.leaves.size()) return false;
    if (!filled) return visibility.hasRow(leaf);
    const Contents contents = static_cast<Contents>(tree.leaves[leaf].contents);
    return !tree.leaves[leaf].outside && contents != Contents::Solid && contents != Contents::Sky;
  };
  if (filled && visibility.clusterCount == 0) {
    for (uint32_t leaf = 0; leaf < tree.leaves.size(); ++leaf) {
      if (!standable(leaf)) continue;
      Violation v;
      v.kind = ViolationKind::PvsMissing;
      v.detail = "leaf " + std::to_string(leaf) +
                 " is inside the sealed level and has no PVS cluster: the PVS has none at all";
      out.violations.push_back(std::move(v));
      ++out.pairs.violations;
      return;
    }
  }
  // Points in open leaves: a bounded number of draws each, so a level with (almost) no open
  // space ends the check rather than the program.
  constexpr int kDrawsPerPoint = 256;
  constexpr uint32_t kPairsPerChunk = 1024;
  const uint32_t chunks = (pairs + kPairsPerChunk - 1) / kPairsPerChunk;
  std::vector<Chunk> results(chunks);
  tbb::parallel_for(tbb::blocked_range<uint32_t>(0, chunks, 1), [&](const tbb::blocked_range<uint32_t>& range) {
    for (uint32_t c = range.begin(); c != range.end(); ++c) {
      Chunk& chunk = results[c];
      const uint32_t first = c * kPairsPerChunk, last = std::min(pairs, first + kPairsPerChunk);
      for (uint32_t pair = first; pair < last; ++pair) {
        uint64_t state = seed ^ (uint64_t(pair) * 0xD1B54A32D192ED03ull);
        splitMix(state);
        Vec3 ends[2];
        uint32_t leaves[2];
        bool found = true;
        for (int e = 0; e < 2 && found; ++e) {
          found = false;
          for (int draw = 0; draw < kDrawsPerPoint; ++draw) {
            ++chunk.drawn;
            const Vec3 p{lo.x + size.x * unit(state), lo.y + size.y * unit(state), lo.z + size.z * unit(state)};
            const uint32_t leaf = pointContents(tree, p).leaf;
            if (!standable(leaf)) continue;
            ends[e] = p;
            leaves[e] = leaf;
            found = true;
            break;
          }
        }
        if (!found) continue;
        // Sight stops where a trace does and in the leaves that block vis though nothing collides
        // with them (illusionary_visblocker, contentsBlocksVis).
        const TraceResult trace = traceLine(tree, ends[0], ends[1], sightMask);
        if (trace.hit || trace.startSolid) {
          ++chunk.blocked;
          continue;
        }
        ++chunk.tested;
        const bool rows[2] = {visibility.hasRow(leaves[0]), visibility.hasRow(leaves[1])};
        if (!rows[0] && !rows[1]) continue;  // a pocket no entity reaches, kept unfilled
        if (rows[0] != rows[1]) {
          // A leaf without a cluster that sees one with a cluster is part of the level's inside.
          const int e = rows[0] ? 1 : 0;
          ++chunk.violations;
          if (chunk.stored.size() < 100) {
            Violation v;
            v.kind = ViolationKind::PvsMissing;
            v.detail = "leaf " + std::to_string(leaves[e]) + " (holding " + point(ends[e]) +
                       ") is inside the sealed level but has no PVS cluster: the segment from it to leaf " +
                       std::to_string(leaves[1 - e]) + " (holding " + point(ends[1 - e]) + ") is unblocked";
            chunk.stored.push_back(std::move(v));
          }
          continue;
        }
        for (int e = 0; e < 2; ++e) {
          const uint32_t from = leaves[e], to = leaves[1 - e];
          if (visibility.visible(from, to)) continue;
          ++chunk.violations;
          if (chunk.stored.size() >= 100) continue;
          Violation v;
          v.kind = ViolationKind::PvsMissing;
          v.detail = "leaf " + std::to_string(to) + " (holding " + point(ends[1 - e]) + ") is not in the PVS of leaf " +
                     std::to_string(from) + " (holding " + point(ends[e]) +
                     "), yet the segment between the points is " + "unblocked";
          chunk.stored.push_back(std::move(v));
        }
      }
    }
  });
  for (Chunk& chunk : results) {
    out.pairs.tested += chunk.tested;
    out.pairs.violations += chunk.violations;
    out.pairsBlocked += chunk.blocked;
    out.pointsDrawn += chunk.drawn;
    for (Violation& v : chunk.stored) out.violations.push_back(std::move(v));
  }
}

}  // namespace gbsp::verify_vis
