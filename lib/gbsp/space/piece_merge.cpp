// Merging pieces back (lib/gbsp/space/piece_merge.h).
#include "gbsp/space/piece_merge.h"

#include <algorithm>
#include <cmath>

namespace gbsp {

namespace {

// How far corner v stands out of the chord u → w, seen along `n`: positive for a convex
// corner of a polygon winding counter-clockwise about n, negative for a dent. NaN when u and w
// coincide (no chord).
double bulge(const Vec3& u, const Vec3& v, const Vec3& w, const Vec3& n) {
  const Vec3 chord = w - u;
  const double chordLength = std::sqrt(dot(chord, chord));
  if (!(chordLength > 0.0)) return std::nan("");
  return dot(cross(v - u, chord), n) / chordLength;
}

}  // namespace

std::optional<std::vector<Vertex>> joinConvexPolygons(std::span<const Vertex> a, std::span<const Vertex> b,
                                                      double epsilon) {
  const size_t na = a.size(), nb = b.size();
  if (na < 3 || nb < 3) return std::nullopt;
  // The shared edge: a[i] → a[i + 1] is b[j + 1] → b[j].
  size_t i = na, j = nb;
  for (size_t ia = 0; ia < na && i == na; ++ia) {
    const Vec3& p = a[ia].position;
    const Vec3& q = a[(ia + 1) % na].position;
    for (size_t jb = 0; jb < nb; ++jb) {
      if (b[jb].position == q && b[(jb + 1) % nb].position == p) {
        i = ia;
        j = jb;
        break;
      }
    }
  }
  if (i == na) return std::nullopt;
  const Vec3 area = newellVector(a);
  const double areaLength = std::sqrt(dot(area, area));
  if (!(areaLength > 0.0)) return std::nullopt;
  const Vec3 n = area * (1.0 / areaLength);
  // q, the rest of a round to p, then b after p up to before q.
  std::vector<Vertex> joined;
  joined.reserve(na + nb - 2);
  for (size_t k = 0; k < na; ++k) joined.push_back(a[(i + 1 + k) % na]);
  for (size_t k = 2; k < nb; ++k) joined.push_back(b[(j + k) % nb]);
  // Corners: a dent beyond epsilon refuses the join; a corner within epsilon of its chord
  // (a straight run, the shared edge's ends most often) is removed, until none is left.
  for (size_t k = 0; k < joined.size() && joined.size() >= 3;) {
    const size_t m = joined.size();
    const Vec3& u = joined[(k + m - 1) % m].position;
    const Vec3& v = joined[k].position;
    const Vec3& w = joined[(k + 1) % m].position;
    const double out = v == u ? 0.0 : bulge(u, v, w, n);
    if (std::isnan(out)) return std::nullopt;
    if (out < -epsilon) return std::nullopt;
    if (out <= epsilon) {
      joined.erase(joined.begin() + static_cast<std::ptrdiff_t>(k));
      k = 0;  // the neighbours' corners changed: look again from the start
      continue;
    }
    ++k;
  }
  if (joined.size() < 3) return std::nullopt;
  // The union has the area of the two parts (the same orientation, no overlap).
  const Vec3 joinedArea = newellVector(joined);
  if (!(dot(joinedArea, n) > 0.0)) return std::nullopt;
  return joined;
}

std::vector<MergedPiece> mergeConvexPieces(std::span<const std::span<const Vertex>> pieces,
                                           std::span<const uint64_t> groups, double epsilon) {
  std::vector<MergedPiece> list;
  list.reserve(pieces.size());
  for (uint32_t k = 0; k < pieces.size(); ++k) {
    list.push_back({k, {k}, std::vector<Vertex>(pieces[k].begin(), pieces[k].end())});
  }
  if (groups.size() != pieces.size()) return list;
  for (bool changed = true; changed;) {
    changed = false;
    for (size_t i = 0; i < list.size(); ++i) {
      for (size_t j = i + 1; j < list.size();) {
        if (groups[list[j].first] != groups[list[i].first]) {
          ++j;
          continue;
        }
        std::optional<std::vector<Vertex>> joined = joinConvexPolygons(list[i].vertices, list[j].vertices, epsilon);
        if (!joined) {
          ++j;
          continue;
        }
        list[i].vertices = std::move(*joined);
        list[i].joined.insert(list[i].joined.end(), list[j].joined.begin(), list[j].joined.end());
        list.erase(list.begin() + static_cast<std::ptrdiff_t>(j));
        changed = true;
        j = i + 1;  // the grown piece may now join one it did not before
      }
    }
  }
  for (MergedPiece& piece : list) std::sort(piece.joined.begin(), piece.joined.end());
  return list;
}

}  // namespace gbsp
