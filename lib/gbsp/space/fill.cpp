#include "gbsp/space/fill.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "gbsp/geom/box.h"
#include "gbsp/geom/polygon.h"
#include "gbsp/model/contents.h"
#include "gbsp/space/piece_merge.h"

namespace gbsp {

bool leafSeeThrough(const Leaf& leaf) { return !leaf.outside && !contentsOpaque(static_cast<Contents>(leaf.contents)); }

FaceOwner fragmentOwner(const Tree& tree, const Fragment& fragment) {
  FaceOwner owner;
  if (fragment.sourcePolygon >= tree.sourcePolygons.size()) return owner;
  const uint32_t brush = tree.sourcePolygons[fragment.sourcePolygon].brush;
  if (brush >= tree.brushes.size()) return owner;
  owner.contents = static_cast<Contents>(tree.brushes[brush].contents);
  owner.noClipFaces = tree.brushes[brush].noClipFaces;
  return owner;
}

bool seenFrom(const Leaf& leaf, const FaceOwner& owner) {
  if (leaf.outside) return false;
  const Contents there = static_cast<Contents>(leaf.contents);
  if (owner.noClipFaces && there == owner.contents) return true;
  if (contentsOpaque(there)) return false;
  return !(contentsLiquid(owner.contents) && contentsLiquid(there) &&
           contentsStrength(there) >= contentsStrength(owner.contents));
}

namespace {

enum class Facing : uint8_t { Visible, Outside, Opaque };

// Pushes a fragment's outline down the subtree on the side it faces, cutting it by each
// node's plane, until every piece has reached a leaf or one piece reaches a leaf that can be
// seen into. A piece lying in a node's plane (within epsilon) goes to the side the fragment
// faces.
class Walker {
 public:
  explicit Walker(const Tree& tree) : tree_(tree) {}

  Facing facing(const Fragment& fragment, bool opposite) {
    const Node& node = tree_.nodes[fragment.node];
    const Vec3 normal = opposite ? -tree_.planes[node.plane].normal : tree_.planes[node.plane].normal;
    stack_.clear();
    const std::span<const Vec3> positions = tree_.positions(fragment);
    std::vector<Vec3> points(positions.begin(), positions.end());
    stack_.push_back({opposite ? node.back : node.front, std::move(points)});
    const FaceOwner owner = fragmentOwner(tree_, fragment);
    bool sawOutside = false;
    while (!stack_.empty()) {
      Item item = std::move(stack_.back());
      stack_.pop_back();
      if (isLeaf(item.child)) {
        const uint32_t leaf = leafIndex(item.child);
        if (leaf >= tree_.leaves.size() || seenFrom(tree_.leaves[leaf], owner)) return Facing::Visible;
        sawOutside = sawOutside || tree_.leaves[leaf].outside;
        continue;
      }
      const Node& at = tree_.nodes[item.child];
      const Plane& plane = tree_.planes[at.plane];
      back_.clear();
      front_.clear();
      switch (splitConvexPoints(item.points, plane, tree_.epsilon, back_, front_)) {
        case Classification::Coincident:
          stack_.push_back({dot(normal, plane.normal) >= 0.0 ? at.front : at.back, std::move(item.points)});
          break;
        case Classification::Front:
          stack_.push_back({at.front, std::move(item.points)});
          break;
        case Classification::Back:
          stack_.push_back({at.back, std::move(item.points)});
          break;
        case Classification::Spanning:
          if (front_.size() >= 3) stack_.push_back({at.front, front_});
          if (back_.size() >= 3) stack_.push_back({at.back, back_});
          break;
      }
    }
    return sawOutside ? Facing::Outside : Facing::Opaque;
  }

 private:
  struct Item {
    uint32_t child;
    std::vector<Vec3> points;
  };
  const Tree& tree_;
  std::vector<Item> stack_;
  std::vector<Vec3> back_, front_;
};

// The pieces a fragment was cut into, as the table stores vertices: every piece's positions end
// to end, and their attributes beside them only when the tree has any (a level without normals
// or UVs pays 24 bytes a vertex, not 64, for the pieces of every cut fragment alive at once).
struct CutPieces {
  struct Piece {
    uint32_t first = 0;  // into positions (and attributes)
    uint32_t count = 0;
    bool visible = false;
    bool facedOutside = false;
  };
  std::vector<Vec3> positions;
  std::vector<VertexAttributes> attributes;  // empty, or one per position
  std::vector<Piece> pieces;
};

// A fragment's parts as seen from the side it faces. The fragment is pushed down that subtree
// like the Walker does, but every piece is followed to its leaves; where a node's plane cuts
// a piece, the two parts are kept apart only when one can be seen and the other not (or
// either is itself cut), so a fragment is cut only along the planes that separate what is
// seen from what is not, and a fragment seen wholly stays whole.
class Cutter {
 public:
  struct Piece {
    std::vector<Vertex> vertices;
    bool visible = false;
    bool facedOutside = false;
  };
  enum class Kind : uint8_t { Visible, Hidden, Cut };
  struct Outcome {
    Kind kind = Kind::Visible;
    bool facedOutside = false;  // Hidden: an outside leaf was among those faced
    std::vector<Piece> pieces;  // Cut: the parts, tiling the fragment
  };

  // Past this many leaves reached for one fragment, the cut is not attempted: the fragment is
  // judged whole (the Walker's answer), which is conservative.
  static constexpr uint32_t kLeafBudget = 512;

  Cutter(const Tree& tree, const Plane& own, const Vec3& facing, const FaceOwner& owner)
      : tree_(tree), own_(own), facing_(facing), owner_(owner) {}

  // nullopt when the budget ran out.
  std::optional<Outcome> run(std::vector<Vertex> vertices, uint32_t child) {
    Outcome outcome = classify(std::move(vertices), child);
    if (budgetExceeded_) return std::nullopt;
    return outcome;
  }

 private:
  Outcome classify(std::vector<Vertex> vertices, uint32_t child) {
    while (!isLeaf(child)) {
      if (budgetExceeded_) return {};
      const Node& at = tree_.nodes[child];
      const Plane& plane = tree_.planes[at.plane];
      switch (classifyPolygon(vertices, plane, tree_.epsilon)) {
        case Classification::Coincident:
          child = dot(facing_, plane.normal) >= 0.0 ? at.front : at.back;
          break;
        case Classification::Front:
          child = at.front;
          break;
        case Classification::Back:
          child = at.back;
          break;
        case Classification::Spanning: {
          SplitResult parts = splitPolygon(vertices, plane, tree_.epsilon, &own_);
          std::vector<std::pair<std::vector<Vertex>, uint32_t>> sides;
          if (!parts.back.empty()) sides.emplace_back(std::move(parts.back), at.back);
          for (std::vector<Vertex>& more : parts.moreBack) sides.emplace_back(std::move(more), at.back);
          if (!parts.front.empty()) sides.emplace_back(std::move(parts.front), at.front);
          for (std::vector<Vertex>& more : parts.moreFront) sides.emplace_back(std::move(more), at.front);
          if (sides.empty()) return {};  // nothing left but slivers: seen, as far as anyone knows
          std::vector<Outcome> outcomes;
          outcomes.reserve(sides.size());
          bool allVisible = true, allHidden = true, anyOutside = false;
          for (auto& [part, next] : sides) {
            outcomes.push_back(classify(part, next));
            allVisible = allVisible && outcomes.back().kind == Kind::Visible;
            allHidden = allHidden && outcomes.back().kind == Kind::Hidden;
            anyOutside = anyOutside || outcomes.back().facedOutside;
          }
          if (allVisible) return {};
          if (allHidden) return {Kind::Hidden, anyOutside, {}};
          Outcome cut{Kind::Cut, false, {}};
          for (size_t k = 0; k < sides.size(); ++k) {
            Outcome& o = outcomes[k];
            if (o.kind == Kind::Cut) {
              for (Piece& piece : o.pieces) cut.pieces.push_back(std::move(piece));
            } else {
              cut.pieces.push_back({std::move(sides[k].first), o.kind == Kind::Visible, o.facedOutside});
            }
          }
          return cut;
        }
      }
    }
    if (++leaves_ > kLeafBudget) {
      budgetExceeded_ = true;
      return {};
    }
    const uint32_t leaf = leafIndex(child);
    if (leaf >= tree_.leaves.size() || seenFrom(tree_.leaves[leaf], owner_)) return {};
    // The cutter runs only on fragments seen somewhere: a detail_wall leaf hides none of them.
    if (contentsHidesOnlyWhole(static_cast<Contents>(tree_.leaves[leaf].contents))) return {};
    return {Kind::Hidden, tree_.leaves[leaf].outside, {}};
  }

  const Tree& tree_;
  const Plane& own_;
  const Vec3 facing_;
  const FaceOwner owner_;
  uint32_t leaves_ = 0;
  bool budgetExceeded_ = false;
};
inline constexpr uint32_t kNotInTable = 0xFFFFFFFFu;

// A fragment of the new tables: its record and its vertices, a new piece's, or the old table's
// from tableVertex on (fragment.vertexCount of them). While its node's steps run, such a
// fragment's vertices are also copied out as whole records (`vertices`) for them to read.
struct Out {
  Fragment fragment;
  std::span<const Vertex> vertices;
  uint32_t tableVertex = kNotInTable;
  // A piece of a cut fragment kept as cut: its vertices are in the cut's compact storage
  // (ParkedPiece, by this index) once its node's steps are done.
  uint32_t piece = kNotInTable;
};

// Where a piece's compact vertices are, and how many.
struct ParkedPiece {
  const Vec3* positions = nullptr;
  const VertexAttributes* attributes = nullptr;  // null when the tree has no attributes
  uint32_t count = 0;
};

// Drawn fragments of different polygons overlapping in one node part lie in one plane and
// face the same way: they would z-fight. They are resolved once: in order of strength (the
// stronger contents, then the higher chop order, then the later brush) each fragment keeps what no earlier one
// covers; the part an earlier drawn fragment covers is cut away along that fragment's edge
// lines and hidden. `part` is the node part's slice of drawn fragments; the result replaces
// it, and `covered` receives the hidden parts. `arena` holds the new pieces' vertices.
class CoplanarResolver {
 public:
  CoplanarResolver(const Tree& tree, std::deque<std::vector<Vertex>>& arena) : tree_(tree), arena_(arena) {}

  // Returns the number of pieces added (beyond one per fragment cut).
  uint32_t resolve(std::vector<Out>& part, const Vec3& facing, std::vector<Out>& covered) {
    if (part.size() < 2) return 0;
    std::vector<uint32_t> order(part.size());
    for (uint32_t k = 0; k < order.size(); ++k) order[k] = k;
    auto strength = [&](const Out& o) {
      const SourcePolygon& s = tree_.sourcePolygons[o.fragment.sourcePolygon];
      return s.brush < tree_.brushes.size() ? contentsStrength(static_cast<Contents>(tree_.brushes[s.brush].contents))
                                            : 0;
    };
    // The brush order: a higher chop order first, then the later brush (a later polygon).
    auto chopOrder = [&](const Out& o) {
      const SourcePolygon& s = tree_.sourcePolygons[o.fragment.sourcePolygon];
      return s.brush < tree_.brushes.size() ? tree_.brushes[s.brush].chopOrder : 0;
    };
    std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
      const int sa = strength(part[a]), sb = strength(part[b]);
      if (sa != sb) return sa > sb;
      const int32_t ca = chopOrder(part[a]), cb = chopOrder(part[b]);
      if (ca != cb) return ca > cb;
      return part[a].fragment.sourcePolygon > part[b].fragment.sourcePolygon;
    });
    struct Winner {
      std::span<const Vertex> vertices;
      uint32_t source;
      Box box;
    };
    std::vector<Winner> winners;
    std::vector<std::vector<std::span<const Vertex>>> drawn(part.size());
    uint32_t added = 0;
    for (uint32_t index : order) {
      const Out& out = part[index];
      std::vector<std::span<const Vertex>> pieces{out.vertices};
      const Box box = boxOf(out.vertices);
      const size_t coveredBefore = covered.size();
      bool cut = false;
      for (const Winner& w : winners) {
        if (w.source == out.fragment.sourcePolygon || !w.box.overlaps(box, tree_.epsilon)) continue;
        std::vector<std::span<const Vertex>> next;
        for (std::span<const Vertex> piece : pieces) {
          std::vector<std::span<const Vertex>> outside;
          std::optional<std::span<const Vertex>> inside = clip(piece, w.vertices, facing, outside);
          if (!inside) {
            next.push_back(piece);
            continue;
          }
          cut = true;
          covered.push_back({out.fragment, *inside});
          for (std::span<const Vertex> o : outside) next.push_back(o);
        }
        pieces = std::move(next);
      }
      if (cut) added += static_cast<uint32_t>(pieces.size() + (covered.size() - coveredBefore) - 1);
      for (std::span<const Vertex> piece : pieces) winners.push_back({piece, out.fragment.sourcePolygon, boxOf(piece)});
      drawn[index] = std::move(pieces);
    }
    std::vector<Out> result;
    result.reserve(part.size());
    for (size_t k = 0; k < part.size(); ++k) {
      for (std::span<const Vertex> piece : drawn[k]) {
        const bool whole = piece.data() == part[k].vertices.data() && piece.size() == part[k].vertices.size();
        result.push_back(whole ? part[k] : Out{part[k].fragment, piece});
      }
    }
    part = std::move(result);
    return added;
  }

 private:
  static Box boxOf(std::span<const Vertex> vertices) {
    Box b;
    for (const Vertex& v : vertices) b.extend(v.position);
    return b;
  }
  std::span<const Vertex> keep(std::vector<Vertex> vertices) {
    arena_.push_back(std::move(vertices));
    return arena_.back();
  }

  // The part of `piece` inside the convex `cover` (its edge lines, perpendicular to the
  // plane), when it has an area; `outside` then receives the rest, cut
  // along the edge lines. nullopt (and `outside` untouched) when they meet in no more.
  std::optional<std::span<const Vertex>> clip(std::span<const Vertex> piece, std::span<const Vertex> cover,
                                              const Vec3& facing, std::vector<std::span<const Vertex>>& outside) {
    Vec3 centre{0.0, 0.0, 0.0};
    for (const Vertex& v : cover) centre = centre + v.position;
    centre = centre * (1.0 / static_cast<double>(cover.size()));
    std::vector<Vertex> rest(piece.begin(), piece.end());
    std::vector<std::vector<Vertex>> parts;
    for (size_t e = 0; e < cover.size() && !rest.empty(); ++e) {
      const Vec3 p = cover[e].position, q = cover[(e + 1) % cover.size()].position;
      Vec3 m = cross(q - p, facing);
      const double length = std::sqrt(dot(m, m));
      if (!(length > 1e-12)) continue;
      m = m * (1.0 / length);
      if (dot(m, centre - p) > 0.0) m = -m;  // front is outside the cover
      const Plane edge{m, dot(m, p)};
      switch (classifyPolygon(rest, edge, tree_.epsilon)) {
        case Classification::Front:
          return std::nullopt;  // wholly outside this edge: no overlap
        case Classification::Back:
        case Classification::Coincident:
          break;
        case Classification::Spanning: {
          SplitResult split = splitPolygon(rest, edge, tree_.epsilon);
          if (!split.moreBack.empty() || !split.moreFront.empty()) return std::nullopt;  // keep it whole
          if (!split.front.empty()) parts.push_back(std::move(split.front));
          rest = std::move(split.back);
          break;
        }
      }
    }
    if (rest.size() < 3) return std::nullopt;
    // Any overlap with an area is cut away (only a piece ON an edge line within epsilon
    // stays whole): the pieces may be cut further, and the oracle's tolerance follows the
    // smallest of them.
    if (!(polygonArea(rest) > tree_.epsilon * tree_.epsilon)) return std::nullopt;
    for (std::vector<Vertex>& part : parts) outside.push_back(keep(std::move(part)));
    return keep(std::move(rest));
  }

  const Tree& tree_;
  std::deque<std::vector<Vertex>>& arena_;
};

// How each fragment faces (whole), and the parts of those seen that are cut (else empty).
struct Judged {
  std::vector<uint8_t> opposite;  // which part of its node each fragment is in
  std::vector<Facing> facing;
  std::vector<std::unique_ptr<CutPieces>> cuts;  // per fragment: its pieces, when it was cut
};

// A cut's pieces in the compact form.
std::unique_ptr<CutPieces> compactPieces(std::vector<Cutter::Piece>& pieces, bool attributes) {
  auto cut = std::make_unique<CutPieces>();
  size_t total = 0;
  for (const Cutter::Piece& piece : pieces) total += piece.vertices.size();
  cut->positions.reserve(total);
  if (attributes) cut->attributes.reserve(total);
  cut->pieces.reserve(pieces.size());
  for (const Cutter::Piece& piece : pieces) {
    cut->pieces.push_back({static_cast<uint32_t>(cut->positions.size()), static_cast<uint32_t>(piece.vertices.size()),
                           piece.visible, piece.facedOutside});
    for (const Vertex& v : piece.vertices) {
      cut->positions.push_back(v.position);
      if (attributes) cut->attributes.push_back({v.normal, v.uv});
    }
  }
  return cut;
}

// Each fragment whole first (the Walker stops at the first leaf that can be seen into);
// then a fragment seen somewhere is cut, when parts of it are seen and parts are not.
Judged judgeFragments(const Tree& view, bool cut) {
  Judged judged;
  // Which part of its node each fragment is in (same-facing or opposite).
  std::vector<uint8_t>& opposite = judged.opposite;
  opposite.assign(view.fragments.size(), 0);
  for (const Node& node : view.nodes) {
    for (uint32_t k = node.sameCount; k < node.fragmentCount(); ++k) opposite[node.firstFragment + k] = 1;
  }
  std::vector<Facing>& facing = judged.facing;
  std::vector<std::unique_ptr<CutPieces>>& cuts = judged.cuts;
  const bool attributes = view.hasVertexAttributes();
  facing.assign(view.fragments.size(), Facing::Visible);
  cuts.resize(view.fragments.size());
  tbb::parallel_for(
      tbb::blocked_range<size_t>(0, view.fragments.size(), 256), [&](const tbb::blocked_range<size_t>& r) {
        Walker walker(view);
        for (size_t f = r.begin(); f != r.end(); ++f) {
          const Fragment& fragment = view.fragments[f];
          facing[f] = walker.facing(fragment, opposite[f]);
          if (!cut || facing[f] != Facing::Visible) continue;
          const Node& node = view.nodes[fragment.node];
          const Plane& nodePlane = view.planes[node.plane];
          const Plane& own = fragment.sourcePolygon < view.sourcePolygons.size() &&
                                     view.sourcePolygons[fragment.sourcePolygon].plane < view.planes.size()
                                 ? view.planes[view.sourcePolygons[fragment.sourcePolygon].plane]
                                 : nodePlane;
          Cutter cutter(view, own, opposite[f] ? -nodePlane.normal : nodePlane.normal, fragmentOwner(view, fragment));
          std::optional<Cutter::Outcome> outcome =
              cutter.run(view.fragmentVertices(fragment), opposite[f] ? node.back : node.front);
          // A whole fragment the cutter finds hidden where the walker saw a leaf to see into
          // stays drawn: the two disagree only within epsilon, and drawing is the safe side.
          if (outcome && outcome->kind == Cutter::Kind::Cut) cuts[f] = compactPieces(outcome->pieces, attributes);
        }
      });
  return judged;
}

// A fragment of the new hidden table, with its flags.
struct OutHidden {
  Out out;
  bool opposite;
  bool facedOutside;
  bool merges = false;  // a piece this call's cuts hid, which may join another of its kind
};

// The new tables: drawn fragments node by node, then the hidden ones, each fragment's
// vertices in that order. The steps run node by node (gather, resolve, merge), then write.
class TableRebuild {
 public:
  TableRebuild(Tree& tree, FillReport& report) : tree_(tree), report_(report), resolver_(tree, arena_) {
    kept_.reserve(tree.fragments.size());
    for (const HiddenFragment& h : tree.hiddenFragments) {
      hidden_.push_back({{h.fragment, {}, h.fragment.firstVertex}, h.opposite, h.facedOutside, false});
    }
  }

  // Node n's fragments (or the pieces of those cut) into the drawn or the hidden list.
  void gather(size_t n, const Judged& judged) {
    Node& node = tree_.nodes[n];
    const uint32_t first = node.firstFragment, same = node.sameCount, count = node.fragmentCount();
    node.firstFragment = static_cast<uint32_t>(kept_.size());
    // The node's fragments as whole records, for the steps of this node (finishNode drops them).
    size_t recordCount = 0;
    for (uint32_t k = 0; k < count; ++k) {
      const CutPieces* cut = judged.cuts[first + k].get();
      recordCount += cut ? cut->positions.size() : tree_.fragments[first + k].vertexCount;
    }
    records_.clear();
    records_.reserve(recordCount);
    node.sameCount = node.oppositeCount = 0;
    for (uint32_t k = 0; k < count; ++k) {
      const uint32_t f = first + k;
      const Fragment& fragment = tree_.fragments[f];
      const bool isOpposite = k >= same;
      if (const CutPieces* cut = judged.cuts[f].get()) {
        ++report_.fragmentsCut;
        report_.piecesAdded += static_cast<uint32_t>(cut->pieces.size() - 1);
        for (const CutPieces::Piece& piece : cut->pieces) {
          // Its vertices as whole records for the node's steps; parked in the cut afterwards.
          const size_t at = records_.size();
          for (uint32_t v = piece.first; v < piece.first + piece.count; ++v) {
            records_.push_back(vertexOf(cut->positions[v], cut->attributes.empty() ? nullptr : &cut->attributes[v]));
          }
          const uint32_t parked = static_cast<uint32_t>(parked_.size());
          parked_.push_back({cut->positions.data() + piece.first,
                             cut->attributes.empty() ? nullptr : cut->attributes.data() + piece.first, piece.count});
          const Out out{fragment, std::span<const Vertex>(records_).subspan(at, piece.count), kNotInTable, parked};
          if (piece.visible) {
            kept_.push_back(out);
            ++(isOpposite ? node.oppositeCount : node.sameCount);
          } else {
            ++(piece.facedOutside ? report_.hiddenFacingOutside : report_.hiddenFacingOpaque);
            hidden_.push_back({out, isOpposite, piece.facedOutside, true});
          }
        }
        continue;
      }
      const size_t at = records_.size();
      for (uint32_t v = 0; v < fragment.vertexCount; ++v) records_.push_back(tree_.vertex(fragment.firstVertex + v));
      const Out out{fragment, std::span<const Vertex>(records_).subspan(at, fragment.vertexCount),
                    fragment.firstVertex};
      if (judged.facing[f] == Facing::Visible) {
        kept_.push_back(out);
        ++(isOpposite ? node.oppositeCount : node.sameCount);
        continue;
      }
      const bool faceOutside = judged.facing[f] == Facing::Outside;
      ++(faceOutside ? report_.hiddenFacingOutside : report_.hiddenFacingOpaque);
      hidden_.push_back({out, isOpposite, faceOutside});
    }
  }

  // Coplanar overlaps, in each part of the node.
  void resolveCoplanar(Node& node) {
    const Vec3 normal = tree_.planes[node.plane].normal;
    for (int side = 0; side < 2; ++side) {
      const size_t begin = node.firstFragment + (side ? node.sameCount : 0);
      const size_t end = begin + (side ? node.oppositeCount : node.sameCount);
      if (end - begin < 2) continue;
      std::vector<Out> part(kept_.begin() + begin, kept_.begin() + end);
      std::vector<Out> covered;
      const uint32_t added = resolver_.resolve(part, side ? -normal : normal, covered);
      if (covered.empty()) continue;
      report_.piecesAdded += added;
      report_.hiddenCovered += static_cast<uint32_t>(covered.size());
      ++report_.coplanarResolved;
      std::vector<Out> tail(kept_.begin() + end, kept_.end());
      kept_.resize(begin);
      kept_.insert(kept_.end(), part.begin(), part.end());
      kept_.insert(kept_.end(), tail.begin(), tail.end());
      (side ? node.oppositeCount : node.sameCount) = static_cast<uint32_t>(part.size());
      for (const Out& c : covered) hidden_.push_back({c, side == 1, false, false});
    }
  }

  // After the cuts and the coplanar resolution, a node's pieces of one source polygon in one
  // part that share a full edge and whose union is convex are joined again (piece_merge.h):
  // the drawn ones, and the hidden ones this call cut with the same facing (never a covered
  // piece, which must stay inside its one cover). Joined pieces cover what their parts did, so
  // the draw order and what is hidden do not change.
  void mergeNodePieces(Node& node, size_t firstHidden) {
    std::vector<Out> joined;
    const size_t sameEnd = node.firstFragment + node.sameCount;
    for (int side = 0; side < 2; ++side) {
      const size_t begin = side ? sameEnd : node.firstFragment;
      const size_t end = side ? sameEnd + node.oppositeCount : sameEnd;
      std::vector<uint64_t> groups;
      for (size_t k = begin; k < end; ++k) groups.push_back(kept_[k].fragment.sourcePolygon);
      const auto part = joinPieces(std::span<const Out>(kept_).subspan(begin, end - begin), groups);
      report_.piecesMerged += static_cast<uint32_t>((end - begin) - part.size());
      (side ? node.oppositeCount : node.sameCount) = static_cast<uint32_t>(part.size());
      for (const auto& [first, out] : part) joined.push_back(out);
    }
    kept_.resize(node.firstFragment);
    kept_.insert(kept_.end(), joined.begin(), joined.end());
    mergeHiddenPieces(firstHidden);
  }

  // After the node's steps: its fragments still whole read their vertices from the old table.
  void finishNode(const Node& node, size_t firstHidden) {
    for (size_t k = node.firstFragment; k < kept_.size(); ++k) {
      if (kept_[k].tableVertex != kNotInTable || kept_[k].piece != kNotInTable) kept_[k].vertices = {};
    }
    for (size_t k = firstHidden; k < hidden_.size(); ++k) {
      if (hidden_[k].out.tableVertex != kNotInTable || hidden_[k].out.piece != kNotInTable)
        hidden_[k].out.vertices = {};
    }
    records_.clear();
  }

  size_t hiddenCount() const { return hidden_.size(); }

  // A fragment's vertex count: the old table's, its parked piece's, or its own vertices'.
  size_t count(const Out& out) const {
    if (out.tableVertex != kNotInTable) return out.fragment.vertexCount;
    if (out.piece != kNotInTable) return parked_[out.piece].count;
    return out.vertices.size();
  }

  // The table holds the fragments end to end with room behind them for the T-junction repair
  // (lib/gbsp/space/tjunctions.h), which then grows it in place instead of writing a second
  // table beside it: half the drawn vertices again. Room never written is never made resident.
  // When the old table has that room (the build reserves it), the new one is written over it
  // (writeInPlace); otherwise beside it.
  void write() {
    std::stable_sort(hidden_.begin(), hidden_.end(),
                     [](const OutHidden& a, const OutHidden& b) { return a.out.fragment.node < b.out.fragment.node; });
    size_t drawnVertices = 0, hiddenVertices = 0;
    for (const Out& out : kept_) drawnVertices += count(out);
    for (const OutHidden& h : hidden_) hiddenVertices += count(h.out);
    const size_t total = drawnVertices + hiddenVertices;
    const size_t room = total + drawnVertices / 2;
    const bool attributes = tree_.hasVertexAttributes();
    if (tree_.vertices.capacity() >= room && (!attributes || tree_.vertexAttributes.capacity() >= room)) {
      writeInPlace(total);
    } else {
      std::vector<Vec3> positions;
      positions.reserve(room);
      std::vector<VertexAttributes> attributeTable;
      if (attributes) attributeTable.reserve(room);
      auto append = [&](const Out& out) {
        if (out.tableVertex != kNotInTable) {
          const size_t from = out.tableVertex, to = from + count(out);
          positions.insert(positions.end(), tree_.vertices.begin() + from, tree_.vertices.begin() + to);
          if (attributes) {
            attributeTable.insert(attributeTable.end(), tree_.vertexAttributes.begin() + from,
                                  tree_.vertexAttributes.begin() + to);
          }
          return;
        }
        if (out.piece != kNotInTable) {
          const ParkedPiece& piece = parked_[out.piece];
          positions.insert(positions.end(), piece.positions, piece.positions + piece.count);
          if (attributes) attributeTable.insert(attributeTable.end(), piece.attributes, piece.attributes + piece.count);
          return;
        }
        for (const Vertex& v : out.vertices) positions.push_back(v.position);
        if (attributes) {
          for (const Vertex& v : out.vertices) attributeTable.push_back({v.normal, v.uv});
        }
      };
      for (const Out& out : kept_) append(out);
      for (const OutHidden& h : hidden_) append(h.out);
      tree_.vertices = std::move(positions);
      tree_.vertexAttributes = std::move(attributeTable);
    }
    // The records after the vertices: not alive beside the copies aside.
    std::vector<Fragment> fragments;
    fragments.reserve(kept_.size());
    std::vector<HiddenFragment> hiddenFragments;
    hiddenFragments.reserve(hidden_.size());
    uint32_t next = 0;
    auto place = [this, &next](const Out& out) {
      Fragment fragment = out.fragment;
      fragment.firstVertex = next;
      fragment.vertexCount = static_cast<uint32_t>(count(out));
      next += fragment.vertexCount;
      return fragment;
    };
    for (const Out& out : kept_) fragments.push_back(place(out));
    for (const OutHidden& h : hidden_) hiddenFragments.push_back({place(h.out), h.opposite, h.facedOutside});
    tree_.fragments = std::move(fragments);
    tree_.hiddenFragments = std::move(hiddenFragments);
  }

 private:
  // The new table over the old one. Each fragment's vertices go to the end of those written
  // so far, in the table's order; one read from the old table at or after where it goes is
  // still there when its turn comes (everything written lies before it), and a forward copy
  // may overlap it. The others (read from before where they go: mostly the hidden ones, which
  // move to the end) are first copied aside. Only those, not the whole table, are alive twice.
  void writeInPlace(size_t total) {
    std::vector<Vec3>& positions = tree_.vertices;
    std::vector<VertexAttributes>& attributes = tree_.vertexAttributes;
    const bool withAttributes = !attributes.empty();
    // Drawn fragments, then hidden ones: the order of the new table.
    auto forEachOut = [this](auto&& visit) {
      for (const Out& out : kept_) visit(out);
      for (const OutHidden& h : hidden_) visit(h.out);
    };
    // First the reads from before where they go are copied aside, in the table's order.
    size_t aside = 0, at = 0;
    forEachOut([&](const Out& out) {
      if (out.tableVertex != kNotInTable && out.tableVertex < at) aside += count(out);
      at += count(out);
    });
    std::vector<Vec3> asidePositions;
    std::vector<VertexAttributes> asideAttributes;
    asidePositions.reserve(aside);
    if (withAttributes) asideAttributes.reserve(aside);
    at = 0;
    forEachOut([&](const Out& out) {
      const size_t n = count(out);
      if (out.tableVertex != kNotInTable && out.tableVertex < at) {
        const size_t from = out.tableVertex;
        asidePositions.insert(asidePositions.end(), positions.begin() + from, positions.begin() + from + n);
        if (withAttributes)
          asideAttributes.insert(asideAttributes.end(), attributes.begin() + from, attributes.begin() + from + n);
      }
      at += n;
    });
    // Within the capacities: the data stay where they are.
    if (total > positions.size()) positions.resize(total);
    if (withAttributes && total > attributes.size()) attributes.resize(total);
    // Then each fragment's vertices in turn: from the copies aside, from the old table (at or
    // after where they go: still there), from a parked piece, or from its own vertices.
    size_t out = 0, asideAt = 0;
    forEachOut([&](const Out& o) {
      const size_t n = count(o);
      const Vec3* fromPositions = nullptr;
      const VertexAttributes* fromAttributes = nullptr;
      if (o.tableVertex != kNotInTable && o.tableVertex < out) {
        fromPositions = asidePositions.data() + asideAt;
        if (withAttributes) fromAttributes = asideAttributes.data() + asideAt;
        asideAt += n;
      } else if (o.tableVertex != kNotInTable) {
        fromPositions = positions.data() + o.tableVertex;
        if (withAttributes) fromAttributes = attributes.data() + o.tableVertex;
      } else if (o.piece != kNotInTable) {
        fromPositions = parked_[o.piece].positions;
        fromAttributes = parked_[o.piece].attributes;
      }
      if (fromPositions) {
        // A forward copy: where a read overlaps its destination, it lies after it.
        if (fromPositions != positions.data() + out) std::copy(fromPositions, fromPositions + n, &positions[out]);
        if (withAttributes && fromAttributes != attributes.data() + out)
          std::copy(fromAttributes, fromAttributes + n, &attributes[out]);
      } else {
        for (size_t k = 0; k < n; ++k) {
          positions[out + k] = o.vertices[k].position;
          if (withAttributes) attributes[out + k] = {o.vertices[k].normal, o.vertices[k].uv};
        }
      }
      out += n;
    });
    positions.resize(total);
    if (withAttributes) attributes.resize(total);
  }

  // Joins the pieces of each group (mergeConvexPieces). Each joined piece comes with the index
  // of its first part, whose record and flags it keeps.
  std::vector<std::pair<uint32_t, Out>> joinPieces(std::span<const Out> pieces, std::span<const uint64_t> groups) {
    std::vector<std::span<const Vertex>> spans;
    spans.reserve(pieces.size());
    for (const Out& o : pieces) spans.push_back(o.vertices);
    std::vector<std::pair<uint32_t, Out>> result;
    for (MergedPiece& m : mergeConvexPieces(spans, groups, tree_.epsilon)) {
      if (m.joined.size() == 1) {
        result.emplace_back(m.first, pieces[m.first]);
        continue;
      }
      arena_.push_back(std::move(m.vertices));
      result.emplace_back(m.first, Out{pieces[m.first].fragment, arena_.back()});
    }
    return result;
  }

  // Hidden pieces: one group per source polygon, part and facing; the others stay alone.
  void mergeHiddenPieces(size_t firstHidden) {
    const size_t count = hidden_.size() - firstHidden;
    if (count < 2) return;
    std::vector<Out> pieces;
    std::vector<uint64_t> groups;
    for (size_t k = firstHidden; k < hidden_.size(); ++k) {
      const OutHidden& h = hidden_[k];
      pieces.push_back(h.out);
      groups.push_back(h.merges ? uint64_t(h.out.fragment.sourcePolygon) * 4 + 2 * h.opposite + h.facedOutside
                                : (uint64_t(1) << 40) + k);
    }
    const auto merged = joinPieces(pieces, groups);
    if (merged.size() == count) return;
    std::vector<OutHidden> next;
    next.reserve(merged.size());
    for (const auto& [first, out] : merged) {
      OutHidden h = hidden_[firstHidden + first];
      h.out = out;
      next.push_back(h);
    }
    // Each join leaves one hidden piece fewer of its facing.
    for (size_t k = firstHidden; k < hidden_.size(); ++k) {
      if (hidden_[k].merges) --(hidden_[k].facedOutside ? report_.hiddenFacingOutside : report_.hiddenFacingOpaque);
    }
    for (const OutHidden& h : next) {
      if (h.merges) ++(h.facedOutside ? report_.hiddenFacingOutside : report_.hiddenFacingOpaque);
    }
    report_.piecesMerged += static_cast<uint32_t>(count - merged.size());
    hidden_.resize(firstHidden);
    hidden_.insert(hidden_.end(), next.begin(), next.end());
  }

  Tree& tree_;
  FillReport& report_;
  std::vector<Out> kept_;
  std::vector<OutHidden> hidden_;
  std::deque<std::vector<Vertex>> arena_;  // the new pieces' vertices
  std::vector<Vertex> records_;            // the whole fragments and pieces of the node being rebuilt
  std::vector<ParkedPiece> parked_;        // the pieces kept as cut, in their cuts' storage
  CoplanarResolver resolver_;
};

}  // namespace

FillReport fillAndHide(Tree& tree, std::span<const uint8_t> outside, bool cut, bool merge) {
  FillReport report;
  report.fragmentsBefore = static_cast<uint32_t>(tree.fragments.size());
  if (outside.size() == tree.leaves.size()) {
    for (size_t leaf = 0; leaf < outside.size(); ++leaf) {
      tree.leaves[leaf].outside = outside[leaf] != 0;
      report.outsideLeaves += outside[leaf] != 0;
    }
  }
  if (tree.leaves.empty() || tree.nodes.empty()) {
    report.fragmentsAfter = report.fragmentsBefore;
    return report;
  }

  const Judged judged = judgeFragments(tree, cut);
  TableRebuild rebuild(tree, report);
  for (size_t n = 0; n < tree.nodes.size(); ++n) {
    const size_t firstHidden = rebuild.hiddenCount();
    rebuild.gather(n, judged);
    rebuild.resolveCoplanar(tree.nodes[n]);
    if (merge) rebuild.mergeNodePieces(tree.nodes[n], firstHidden);
    rebuild.finishNode(tree.nodes[n], firstHidden);
  }
  rebuild.write();
  report.fragmentsAfter = static_cast<uint32_t>(tree.fragments.size());
  return report;
}

}  // namespace gbsp
