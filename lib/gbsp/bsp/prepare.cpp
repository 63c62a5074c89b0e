// Input preparation for the BSP build: validation, repair, the tolerance, the plane table.
// The policy (what is repaired with a warning, what is an error) is docs/exit-codes.md,
// section "Bad input".
#include "gbsp/bsp/prepare.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <optional>
#include <string>

#include "gbsp/bsp/brush_topology.h"
#include "gbsp/bsp/convex_partition.h"
#include "gbsp/model/contents.h"

namespace gbsp {

// Coordinates from which a face's normal (a cross product of differences) can overflow.
constexpr double kOverflowingCoordinate = 1e154;

namespace {

std::string faceLabel(const Brush& brush, size_t faceIndex) {
  return "brush \"" + brush.name + "\" face " + std::to_string(faceIndex + 1);
}

std::string point(const Vec3& p) {
  std::string out = "(";
  out += formatNumber(p.x);
  out += ", ";
  out += formatNumber(p.y);
  out += ", ";
  out += formatNumber(p.z);
  out += ")";
  return out;
}

std::string plural(size_t count, const char* singular, const char* pluralForm) {
  return std::to_string(count) + " " + (count == 1 ? singular : pluralForm);
}

// Merges vertices closer than epsilon to their predecessor (cyclically); counts the merged.
std::vector<Vertex> weldNearDuplicates(const std::vector<Vertex>& vertices, double epsilon, uint32_t& merged) {
  std::vector<Vertex> out;
  out.reserve(vertices.size());
  for (const Vertex& v : vertices) {
    if (out.empty() || length(out.back().position - v.position) > epsilon)
      out.push_back(v);
    else
      ++merged;
  }
  while (out.size() > 1 && length(out.front().position - out.back().position) <= epsilon) {
    out.pop_back();
    ++merged;
  }
  return out;
}

// Distance of b from the line through a and c (the whole line: a spike that turns back
// lies on it too); the distance from a when a and c coincide.
double distanceFromLine(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ac = c - a;
  const double len = length(ac);
  if (len == 0.0) return length(b - a);
  return length(cross(ac, b - a)) / len;
}

// Removes corners that lie on the line through their neighbours (within epsilon): straight
// corners and zero-width spikes, which bound no area. Repeats with duplicate welding until
// nothing changes.
std::vector<Vertex> removeStraightCorners(std::vector<Vertex> vertices, double epsilon, uint32_t& removed,
                                          uint32_t& merged) {
  // Nearly every face has no such corner: then the first pass below would remove nothing and
  // the welding give the same list back, so it is returned as it is.
  const size_t count = vertices.size();
  bool any = false;
  for (size_t i = 0; i < count && !any && count >= 3; ++i) {
    any = distanceFromLine(vertices[(i + count - 1) % count].position, vertices[i].position,
                           vertices[(i + 1) % count].position) <= epsilon;
  }
  if (!any) return vertices;
  bool changed = true;
  while (changed && vertices.size() >= 3) {
    changed = false;
    std::vector<Vertex> kept;
    kept.reserve(vertices.size());
    const size_t n = vertices.size();
    for (size_t i = 0; i < n; ++i) {
      const Vec3& a = kept.empty() ? vertices[(i + n - 1) % n].position : kept.back().position;
      const Vec3& c = vertices[(i + 1) % n].position;
      if (distanceFromLine(a, vertices[i].position, c) <= epsilon) {
        ++removed;
        changed = true;
        continue;
      }
      kept.push_back(vertices[i]);
    }
    vertices = weldNearDuplicates(kept, epsilon, merged);
  }
  return vertices;
}

// The lexicographic order of vertices: position, then normal, then texture coordinate (x
// before y before z; -0 equal to 0, as in ==).
int compareVertices(const Vertex& a, const Vertex& b) {
  const double left[8] = {a.position.x, a.position.y, a.position.z, a.normal.x, a.normal.y, a.normal.z, a.uv.u, a.uv.v};
  const double right[8] = {b.position.x, b.position.y, b.position.z, b.normal.x,
                           b.normal.y,   b.normal.z,   b.uv.u,       b.uv.v};
  for (int k = 0; k < 8; ++k) {
    if (left[k] < right[k]) return -1;
    if (left[k] > right[k]) return 1;
  }
  return 0;
}

// The face's vertex ring started at its least vertex (of equal ones, the start whose ring
// is least): the same ring whichever corner the input started from.
std::vector<Vertex> canonicalRing(const std::vector<Vertex>& vertices) {
  const size_t n = vertices.size();
  size_t best = 0;
  for (size_t start = 1; start < n; ++start) {
    int order = compareVertices(vertices[start], vertices[best]);
    for (size_t k = 1; order == 0 && k < n; ++k)
      order = compareVertices(vertices[(start + k) % n], vertices[(best + k) % n]);
    if (order < 0) best = start;
  }
  std::vector<Vertex> ring;
  ring.reserve(n);
  for (size_t k = 0; k < n; ++k) ring.push_back(vertices[(best + k) % n]);
  return ring;
}

// The canonical order of a brush's faces: their canonical rings lexicographically, then
// material name and attributes (faces that are the same polygon twice keep their order).
bool canonicalFaceLess(const std::vector<Vertex>& a, const std::string& materialA, uint32_t attributesA,
                       const std::vector<Vertex>& b, const std::string& materialB, uint32_t attributesB) {
  for (size_t k = 0; k < a.size() && k < b.size(); ++k) {
    const int order = compareVertices(a[k], b[k]);
    if (order != 0) return order < 0;
  }
  if (a.size() != b.size()) return a.size() < b.size();
  if (materialA != materialB) return materialA < materialB;
  return attributesA < attributesB;
}

// Errors first: a non-finite coordinate anywhere, or nothing to compile.
void rejectUnusableMap(const Map& map) {
  for (const Brush& brush : map.brushes) {
    for (size_t f = 0; f < brush.faces.size(); ++f) {
      for (size_t k = 0; k < brush.faces[f].vertices.size(); ++k) {
        const Vec3& p = brush.faces[f].vertices[k].position;
        if (!isFinite(p)) {
          throwInputError(map.sourceFile, brush.faces[f].line, faceLabel(brush, f),
                          "vertex " + std::to_string(k + 1) + " has a coordinate that is not a finite number " +
                              point(p) + "; coordinates must be finite");
        }
        const Vec2& uv = brush.faces[f].vertices[k].uv;
        const double largest = std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z), std::abs(uv.u), std::abs(uv.v)});
        if (!(largest <= kMaxCoordinateMagnitude)) {
          throwInputError(map.sourceFile, brush.faces[f].line, faceLabel(brush, f),
                          "vertex " + std::to_string(k + 1) + " has a coordinate or texture coordinate of magnitude " +
                              formatNumber(largest) + ", beyond " + formatNumber(kMaxCoordinateMagnitude) +
                              " (the coordinate limit)");
        }
      }
    }
  }
  if (map.faceCount() == 0) {
    throwInputError(map.sourceFile, 0, "",
                    "the map has no faces (expected at least one brush with faces; an OBJ file needs 'f' statements)");
  }
}

bool isHintFace(const Map& map, const Face& face) {
  FaceContentsSource source;
  if (face.material < map.materials.size()) source.texture = map.materials[face.material];
  source.hasQuake2Flags = face.texinfo.hasQuake2Flags;
  source.contentFlags = face.texinfo.contentFlags;
  source.surfaceFlags = face.texinfo.surfaceFlags;
  return decideContents({&source, 1}, "") == Contents::Hint;
}

// What the repairs count, per brush (summed in brush order into the PreparedInput).
struct FaceCounts {
  uint32_t inputFaces = 0;
  uint32_t droppedFaces = 0;
  uint32_t repairedFaces = 0;
};

// A brush's polygons wait here, per face, until its faces are done; they then enter the
// plane table and the source list in the faces' canonical order (canonicalFaceLess), so
// that the tree does not depend on the order of a brush's faces or on the corner each
// starts from (a Draco encoder reorders both).
struct Pending {
  std::vector<Vertex> vertices;
  Plane plane;
};

// What the steps of prepareInput share about the brush in hand. Its tables are kept from
// one brush to the next (their storage is reused; a face skipped as a hint brush's non-hint
// face keeps the ring last written at its index).
struct BrushWork {
  std::vector<std::vector<Pending>> pending;  // per face: its polygons
  std::vector<std::vector<Vertex>> rings;     // per face: its canonical ring
  std::vector<std::vector<Vec3>> outlines;    // the kept faces, for the closedness check
  std::vector<uint32_t> outlineFace;          // which face each outline is
};

// The face in hand and where its warnings go.
struct FaceSite {
  const Map& map;
  const Brush& brush;
  size_t face;
  double epsilon;
  Diagnostics& diagnostics;
  void warn(const std::string& message) const {
    diagnostics.warn(map.sourceFile, brush.faces[face].line, faceLabel(brush, face), message);
  }
};

// A face with its repeated and straight corners gone, and its plane.
struct CleanFace {
  std::vector<Vertex> vertices;
  Plane plane;
};

// Step 1. Repeated and straight corners: merged or removed (the covered area is the same).
// nullopt (with a warning) when what is left bounds no area: the face is dropped.
std::optional<CleanFace> cleanCorners(const FaceSite& site, const std::vector<Vertex>& ring, FaceCounts& input) {
  const double epsilon = site.epsilon;
  uint32_t merged = 0, straight = 0;
  std::vector<Vertex> welded = weldNearDuplicates(ring, epsilon, merged);
  const size_t weldedCount = welded.size();
  std::vector<Vertex> vertices = removeStraightCorners(std::move(welded), epsilon, straight, merged);
  const std::optional<Plane> plane = polygonPlane(vertices);
  if (vertices.size() < 3 || !plane) {
    ++input.droppedFaces;
    // Beyond about 1e154 the products in a cross product overflow: say so, not "no area".
    double largest = 0.0;
    for (const Vertex& v : vertices) {
      largest = std::max({largest, std::abs(v.position.x), std::abs(v.position.y), std::abs(v.position.z)});
    }
    if (vertices.size() >= 3 && largest >= kOverflowingCoordinate) {
      site.warn("face has a coordinate of magnitude " + formatNumber(largest) +
                ", too large for its plane to be computed (products of coordinates beyond 1e154 overflow a double; "
                "scale the map down); dropped");
      return std::nullopt;
    }
    site.warn(weldedCount < 3
                  ? "face has " + plural(weldedCount, "distinct vertex", "distinct vertices") + " (needs 3); dropped"
                  : "face has no area (its vertices lie on one line, within " + formatNumber(epsilon) + "); dropped");
    return std::nullopt;
  }
  if (merged > 0) {
    site.warn("face repeats " + plural(merged, "vertex", "vertices") + " (closer than " + formatNumber(epsilon) +
              " to the one before); merged");
  }
  if (straight > 0) {
    site.warn("face has " + plural(straight, "vertex", "vertices") +
              " on the straight line through its neighbours (within " + formatNumber(epsilon) + "); removed");
  }
  return CleanFace{std::move(vertices), *plane};
}

// Keeps the face's outline for the closedness check.
void keepOutline(BrushWork& work, const std::vector<Vertex>& vertices, size_t face) {
  work.outlines.emplace_back();
  for (const Vertex& v : vertices) work.outlines.back().push_back(v.position);
  work.outlineFace.push_back(static_cast<uint32_t>(face));
}

// Step 3. Non-convex or non-planar: split into convex (and planar) pieces that cover it; the
// face is dropped (with a warning) when it cannot be.
void splitIntoConvex(const FaceSite& site, CleanFace clean, bool planar, double deviation, BrushWork& work,
                     FaceCounts& input) {
  const double epsilon = site.epsilon;
  std::vector<Vertex>& vertices = clean.vertices;
  const Plane& plane = clean.plane;
  ConvexPartition partition = partitionConvex(vertices, plane.normal, epsilon, !planar);
  if (partition.status == PartitionStatus::SelfIntersecting && !planar && vertices.size() == 4) {
    // A twisted quad folds over itself seen along its best-fit normal: its two triangles
    // on the diagonal from its first vertex are its planar pieces (as a fan triangulation).
    partition.status = PartitionStatus::Ok;
    partition.pieces = {{0, 1, 2}, {0, 2, 3}};
  }
  if (partition.status != PartitionStatus::Ok) {
    ++input.droppedFaces;
    if (partition.status == PartitionStatus::TooManyVertices) {
      site.warn("face of " + std::to_string(vertices.size()) + " vertices is not " + (planar ? "convex" : "planar") +
                "; faces of more than " + std::to_string(kMaxPartitionVertices) +
                " vertices are split only when convex and planar (the limit); dropped");
    } else if (partition.status == PartitionStatus::SelfIntersecting && !planar) {
      // A twisted (non-planar) outline folds over itself when seen along its best-fit normal.
      site.warn("face is not planar (a vertex is " + formatNumber(deviation) + " from its plane, more than " +
                formatNumber(0.5 * epsilon) +
                ") and, seen along its best-fit normal, its outline crosses itself; dropped");
    } else {
      site.warn(partition.status == PartitionStatus::SelfIntersecting
                    ? "face outline crosses or touches itself (seen along its normal); dropped"
                    : "face outline is too degenerate to split into convex pieces; dropped");
    }
    return;
  }
  ++input.repairedFaces;
  keepOutline(work, vertices, site.face);
  uint32_t kept = 0;
  for (const std::vector<uint32_t>& piece : partition.pieces) {
    std::vector<Vertex> pieceVertices;
    pieceVertices.reserve(piece.size());
    for (uint32_t i : piece) pieceVertices.push_back(vertices[i]);
    const std::optional<Plane> piecePlane = planar ? std::optional<Plane>(plane) : polygonPlane(pieceVertices);
    if (!piecePlane) continue;  // a piece without area adds nothing to the cover
    work.pending[site.face].push_back(Pending{std::move(pieceVertices), *piecePlane});
    ++kept;
  }
  site.warn(planar ? "face is not convex; split into " + plural(kept, "convex piece", "convex pieces")
                   : "face is not planar (a vertex is " + formatNumber(deviation) + " from its plane, more than " +
                         formatNumber(0.5 * epsilon) + "); split into " +
                         plural(kept, "planar convex piece", "planar convex pieces"));
}

// One face: its canonical ring, then the repairs in order; its polygons wait in `work`.
void prepareFace(const FaceSite& site, BrushWork& work, FaceCounts& input) {
  ++input.inputFaces;
  work.rings[site.face] = canonicalRing(site.brush.faces[site.face].vertices);
  std::optional<CleanFace> clean = cleanCorners(site, work.rings[site.face], input);
  if (!clean) return;

  // 2. Planar and convex: kept as it is.
  const double deviation = maxPlaneDeviation(clean->vertices, clean->plane);
  const bool planar = deviation <= 0.5 * site.epsilon;
  if (planar && outlineIsConvex(clean->vertices, clean->plane.normal, site.epsilon)) {
    keepOutline(work, clean->vertices, site.face);
    work.pending[site.face].push_back(Pending{std::move(clean->vertices), clean->plane});
    return;
  }
  splitIntoConvex(site, std::move(*clean), planar, deviation, work, input);
}

// A brush as prepared on its own (any thread): its polygons in canonical order, each with the
// face it came from, its warnings in the order they were found, and its counts. They enter
// the plane table, the source list and the diagnostics in brush order (addBrush).
struct PreparedBrush {
  std::vector<Pending> polygons;
  std::vector<uint32_t> polygonFace;
  Diagnostics diagnostics;
  FaceCounts counts;
};

// The brush's polygons in the canonical order of its faces.
void takeInCanonicalOrder(const Map& map, const Brush& brush, BrushWork& work, PreparedBrush& out) {
  std::vector<uint32_t> order(brush.faces.size());
  for (uint32_t f = 0; f < order.size(); ++f) order[f] = f;
  auto materialName = [&](const Face& face) {
    return face.material < map.materials.size() ? map.materials[face.material] : std::string();
  };
  std::stable_sort(order.begin(), order.end(), [&](uint32_t x, uint32_t y) {
    const Face& a = brush.faces[x];
    const Face& c = brush.faces[y];
    return canonicalFaceLess(work.rings[x], materialName(a), a.attributes, work.rings[y], materialName(c),
                             c.attributes);
  });
  for (uint32_t f : order) {
    for (Pending& polygon : work.pending[f]) {
      out.polygons.push_back(std::move(polygon));
      out.polygonFace.push_back(f);
    }
  }
}

// 4. The brush should be a closed solid; an open one still compiles (with a warning).
void checkClosedSolid(const Map& map, const Brush& brush, double epsilon, const BrushWork& work,
                      Diagnostics& diagnostics) {
  const std::vector<std::vector<Vec3>>& outlines = work.outlines;
  const BrushTopology topology = checkBrushTopology(outlines);
  const std::string place = "brush \"" + brush.name + "\"";
  if (topology.openEdges > 0) {
    const uint32_t f = work.outlineFace[topology.openEdgeFace];
    diagnostics.warn(map.sourceFile, brush.faces[f].line, place,
                     "brush is not closed: " + plural(topology.openEdges, "open edge", "open edges") +
                         ", the first from " + point(topology.openEdgeFrom) + " to " + point(topology.openEdgeTo) +
                         " of face " + std::to_string(f + 1) + " has no face on its other side");
  }
  if (topology.rejectedFaces > 0) {
    const uint32_t f = work.outlineFace[topology.firstRejectedFace];
    diagnostics.warn(map.sourceFile, brush.faces[f].line, place,
                     "brush surface is not a manifold: face " + std::to_string(f + 1) +
                         (topology.rejectedFaces > 1 ? " (and " + std::to_string(topology.rejectedFaces - 1) + " more)"
                                                     : std::string()) +
                         " would share an edge with two other faces, run an edge the same way as its "
                         "neighbour (inconsistent winding) or meet the surface at a lone vertex");
  }
  if (topology.closed() && brush.contents != uint32_t(Contents::Empty)) {
    // A closed surface whose faces all face inward is not a solid (docs/queries.md): its
    // volume, by fan triangles about one corner, is below minus a skin of 4·epsilon.
    const Vec3 origin = outlines[0][0];
    double volume = 0.0, area = 0.0;
    for (const std::vector<Vec3>& outline : outlines) {
      const Vec3 a = outline[0] - origin;
      for (size_t i = 1; i + 1 < outline.size(); ++i) {
        const Vec3 b = outline[i] - origin, c = outline[i + 1] - origin;
        volume += dot(a, cross(b, c)) / 6.0;
        area += 0.5 * length(cross(b - a, c - a));
      }
    }
    if (volume < -2.0 * epsilon * area) {
      diagnostics.warn(map.sourceFile, brush.faces[work.outlineFace[0]].line, place,
                       "brush faces inward (its closed surface encloses a negative volume): a surface only, it "
                       "fills no leaf; reverse its faces' winding to make it a solid");
    }
  }
}

// One brush: its faces repaired, its polygons put in canonical order, its closedness checked.
// Reads only the map and writes only `out` and the thread's `work`: brushes run in parallel.
void prepareBrush(const Map& map, uint32_t b, double epsilon, BrushWork& work, PreparedBrush& out) {
  const Brush& brush = map.brushes[b];
  work.outlines.clear();
  work.outlineFace.clear();
  // A hint brush's hint faces split space; its other faces (skip) split nothing. (A brush
  // made hint by its OBJ group alone, with no hint texture, splits by all its faces.)
  const bool hint = brush.contents == uint32_t(Contents::Hint);
  const bool hintFacesOnly =
      hint && std::any_of(brush.faces.begin(), brush.faces.end(), [&](const Face& f) { return isHintFace(map, f); });
  work.pending.assign(brush.faces.size(), {});
  work.rings.resize(brush.faces.size());
  for (size_t f = 0; f < brush.faces.size(); ++f) {
    if (hintFacesOnly && !isHintFace(map, brush.faces[f])) {
      work.rings[f].clear();  // no polygons: its place in the order changes nothing
      continue;
    }
    prepareFace(FaceSite{map, brush, f, epsilon, out.diagnostics}, work, out.counts);
  }
  takeInCanonicalOrder(map, brush, work, out);
  // A hint brush fills nothing: its faces need not close.
  if (!work.outlines.empty() && !hint) checkClosedSolid(map, brush, epsilon, work, out.diagnostics);
}

// The prepared brush enters the input: its record, its polygons on the plane table (in order:
// the plane table's numbering is the insertion order), its counts and its warnings.
void addBrush(const Map& map, uint32_t b, PreparedBrush& prepared, Diagnostics& diagnostics, PreparedInput& input) {
  const Brush& brush = map.brushes[b];
  BrushRecord record;
  record.name = brush.name;
  record.contents = brush.contents;
  record.chopOrder = brush.chopOrder;
  record.noClipFaces = brush.noClipFaces;
  record.quake2Contents = brush.quake2Contents;
  record.firstSourcePolygon = static_cast<uint32_t>(input.sources.size());
  // A liquid's faces are drawn from both sides (seen from inside the liquid too).
  const uint32_t bothSides = contentsLiquid(static_cast<Contents>(brush.contents)) ? kDrawnBothSides : 0u;
  for (size_t k = 0; k < prepared.polygons.size(); ++k) {
    Pending& polygon = prepared.polygons[k];
    const Face& face = brush.faces[prepared.polygonFace[k]];
    const uint32_t planeId = input.planes.insert(polygon.plane, polygon.vertices);
    const uint32_t source = static_cast<uint32_t>(input.sources.size());
    input.sources.push_back(SourcePolygon{b, face.material, planeId, face.attributes | bothSides});
    input.polygons.push_back(BuildPolygon{std::move(polygon.vertices), planeId, source});
  }
  record.sourcePolygonCount = static_cast<uint32_t>(input.sources.size()) - record.firstSourcePolygon;
  input.brushes.push_back(std::move(record));
  input.inputFaces += prepared.counts.inputFaces;
  input.droppedFaces += prepared.counts.droppedFaces;
  input.repairedFaces += prepared.counts.repairedFaces;
  for (const Diagnostic& diagnostic : prepared.diagnostics.list()) diagnostics.add(diagnostic);
  prepared = PreparedBrush{};
}

// Brushes prepared together before they enter the input (bounds the prepared-but-not-added
// polygons alive at once to a batch's).
constexpr uint32_t kBrushBatch = 4096;

}  // namespace

PreparedInput prepareInput(const Map& map, Diagnostics& diagnostics, uint32_t threads) {
  PreparedInput input;
  input.materials = map.materials;

  // Non-finite coordinates are rejected first so that they cannot poison the tolerance,
  // which follows the map's extent (docs/epsilon-policy.md).
  rejectUnusableMap(map);
  input.tolerance = mapTolerance(map);
  const double epsilon = input.tolerance.distance;
  input.planes = PlaneTable(epsilon);
  input.brushes.reserve(map.brushes.size());
  input.polygons.reserve(map.faceCount());
  input.sources.reserve(map.faceCount());

  // Each brush is prepared on its own, in parallel; the brushes then enter the input one by
  // one in their order, so the plane table, the sources and the warnings are the same for
  // every thread count and schedule.
  const unsigned wanted = threads ? threads : unsigned(tbb::info::default_concurrency());
  const unsigned allowed =
      static_cast<unsigned>(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
  tbb::task_arena arena(static_cast<int>(std::clamp(wanted, 1u, std::max(1u, allowed))));
  // While one batch enters the input (in order, on this thread), the next is prepared by the
  // others: the ordered tail overlaps the parallel work.
  tbb::enumerable_thread_specific<BrushWork> works;
  const uint32_t brushCount = static_cast<uint32_t>(map.brushes.size());
  std::array<std::vector<PreparedBrush>, 2> batches;
  for (auto& batch : batches) batch.resize(std::min(brushCount, kBrushBatch));
  auto prepareBatch = [&](uint32_t first, std::vector<PreparedBrush>& batch) {
    const uint32_t count = std::min(kBrushBatch, brushCount - first);
    tbb::parallel_for(tbb::blocked_range<uint32_t>(0, count, 64), [&](const tbb::blocked_range<uint32_t>& range) {
      BrushWork& work = works.local();
      for (uint32_t k = range.begin(); k != range.end(); ++k) prepareBrush(map, first + k, epsilon, work, batch[k]);
    });
  };
  arena.execute([&] {
    if (brushCount > 0) prepareBatch(0, batches[0]);
    tbb::task_group next;
    for (uint32_t first = 0, which = 0; first < brushCount; first += kBrushBatch, which ^= 1) {
      if (first + kBrushBatch < brushCount)
        next.run([&, first, which] { prepareBatch(first + kBrushBatch, batches[which ^ 1]); });
      const uint32_t count = std::min(kBrushBatch, brushCount - first);
      for (uint32_t k = 0; k < count; ++k) addBrush(map, first + k, batches[which][k], diagnostics, input);
      next.wait();
    }
  });

  if (input.polygons.empty()) {
    throwInputError(map.sourceFile, 0, "",
                    "no usable faces: all " + plural(input.inputFaces, "face was", "faces were") +
                        " dropped as degenerate (see the warnings); nothing to compile");
  }
  return input;
}

}  // namespace gbsp
