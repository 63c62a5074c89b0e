// The compiled tree: flat tables referenced by 32-bit index, the same shape as the .gbsp
// lumps (lib/gbsp/gbspfile converts between this and the on-disk structs at one point).
//
// Nodes are stored in pre-order: node 0 is the root, a node's back subtree follows it, then
// its front subtree. Each node keeps the fragments that lie on its plane, those facing the
// same way as the plane first, then those facing the opposite way.
//
// Leaves: every child slot that holds no node is a leaf, a convex cell of space with one
// contents value. A child is a node index, or kLeafBit | leaf index (isLeaf, leafIndex,
// leafChild). Leaves are numbered in the order a pre-order walk (node, back subtree, front
// subtree) meets them, so the leaves of every subtree are one contiguous range. An empty map
// has no node and one leaf (all of space, contents empty); rootChild() is then leafChild(0).
// kNoNode (0xFFFFFFFF) has the leaf bit set: a tree built by hand with kNoNode children and
// no leaf table walks like one whose leaves are unnumbered (attachLeaves numbers them).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "gbsp/geom/plane.h"
#include "gbsp/geom/polygon.h"

namespace gbsp {

inline constexpr uint32_t kNoNode = 0xFFFFFFFFu;
inline constexpr uint32_t kLeafBit = 0x80000000u;
// At most this many nodes and leaves (indices below kLeafBit).
inline constexpr uint32_t kMaxTreeIndex = kLeafBit - 1;

constexpr bool isLeaf(uint32_t child) { return (child & kLeafBit) != 0; }
constexpr uint32_t leafIndex(uint32_t child) { return child & ~kLeafBit; }
constexpr uint32_t leafChild(uint32_t leaf) { return leaf | kLeafBit; }

struct Node {
  uint32_t plane = 0;          // index into Tree::planes; front is where the plane's normal points
  uint32_t back = kNoNode;     // child holding what lies behind the plane: a node, or leafChild(leaf)
  uint32_t front = kNoNode;    // child holding what lies in front of it
  uint32_t firstFragment = 0;  // the node's fragments are [firstFragment, + sameCount + oppositeCount)
  uint32_t sameCount = 0;      // fragments facing the same way as the plane
  uint32_t oppositeCount = 0;  // fragments facing the other way
  uint32_t fragmentCount() const { return sameCount + oppositeCount; }
};

// A piece of an input polygon, as stored at a node.
struct Fragment {
  uint32_t firstVertex = 0;  // into Tree::vertices
  uint32_t vertexCount = 0;
  uint32_t sourcePolygon = 0;  // into Tree::sourcePolygons
  uint32_t node = 0;           // the node that stores it
};

// An input polygon (after reading and repair), in input order.
struct SourcePolygon {
  uint32_t brush = 0;
  uint32_t material = 0xFFFFFFFFu;
  uint32_t plane = 0;       // its own supporting plane, into Tree::planes
  uint32_t attributes = 0;  // AttributeFlags
};

struct BrushRecord {
  std::string name;
  uint32_t firstSourcePolygon = 0;
  uint32_t sourcePolygonCount = 0;
  uint32_t contents = 0;  // a gbsp::Contents value (model/contents.h), from Brush::contents
  // The face rules of the compile (from Brush; not stored in the .gbsp, a decoded tree has the
  // defaults): where coplanar faces of overlapping brushes compete, the higher chop order wins
  // (lib/gbsp/space/fill.h); noClipFaces keeps the faces that lie in brushes of its contents.
  int32_t chopOrder = 0;
  bool noClipFaces = false;
  // Quake 2: the content bits its faces were written with (Brush::quake2Contents), unknown bits
  // too; stored in the world's brush content bits lump (docs/gbsp-format.md), 0 elsewhere.
  uint32_t quake2Contents = 0;
};

// A convex cell of space (the intersection of the half-spaces on its root path) and what
// fills it. `node` and `front` say which child slot it is (kNoNode for the root of an empty
// tree), so a leaf can be found from the tree's shape alone.
struct Leaf {
  uint32_t contents = 0;  // a gbsp::Contents value (model/contents.h)
  uint32_t node = kNoNode;
  bool front = false;
  // Of a sealed level, a leaf the outside flood reaches, or a sealed pocket no entity reaches
  // filled like it: nothing in the level sees into it (lib/gbsp/space/fill.h). Its contents
  // stay what the brushes give.
  bool outside = false;
};

// A fragment removed from its node's draw range because nothing visible lies on the side it
// faces (lib/gbsp/space/fill.h). It keeps its vertices and node, so it still tiles its source
// polygon with the drawn fragments.
struct HiddenFragment {
  Fragment fragment;
  bool opposite = false;      // it faces against its node's plane (it was in the opposite part)
  bool facedOutside = false;  // an outside leaf was among those it faces (else only opaque ones)
};

// A source polygon's outline as the build received it (after input repair): the positions
// its fragments must tile, which the oracle's area check compares them with.
struct Outline {
  uint32_t firstVertex = 0;  // into Tree::outlineVertices
  uint32_t vertexCount = 0;
};

struct Tree {
  double epsilon = 0.0;  // the ON tolerance the tree was built with (docs/epsilon-policy.md)
  std::vector<Plane> planes;
  std::vector<Node> nodes;  // pre-order; empty for an empty map
  std::vector<Fragment> fragments;
  // The vertices' positions, and their normals and UVs beside them: vertexAttributes is empty
  // when every vertex's are zero (an OBJ without normals or UVs pays 24 bytes a vertex), else
  // it holds one per position. vertex(i) gives the whole record either way.
  std::vector<Vec3> vertices;
  std::vector<VertexAttributes> vertexAttributes;
  std::vector<SourcePolygon> sourcePolygons;
  std::vector<BrushRecord> brushes;
  std::vector<std::string> materials;
  // One outline per source polygon (empty in a version 1 file, which does not store them).
  std::vector<Outline> outlines;
  std::vector<Vec3> outlineVertices;
  // Pre-order (see above); at least one in a built or decoded tree.
  std::vector<Leaf> leaves;
  // Fragments nothing visible faces, by node (pre-order), in their former order at the node.
  std::vector<HiddenFragment> hiddenFragments;

  bool empty() const { return nodes.empty(); }
  bool hasVertexAttributes() const { return !vertexAttributes.empty(); }
  // Vertex i with its attributes (zero when the tree holds none).
  Vertex vertex(size_t i) const {
    return vertexOf(vertices[i], vertexAttributes.empty() ? nullptr : &vertexAttributes[i]);
  }
  // A fragment's positions (its range must lie in the table).
  std::span<const Vec3> positions(const Fragment& fragment) const {
    return std::span<const Vec3>(vertices).subspan(fragment.firstVertex, fragment.vertexCount);
  }
  // A fragment's vertices with their attributes, as whole records.
  std::vector<Vertex> fragmentVertices(const Fragment& fragment) const;
  // The root as a child value: node 0, or the single leaf of an empty tree.
  uint32_t rootChild() const { return nodes.empty() ? leafChild(0) : 0u; }
};

// Numbers the leaves: every child slot holding kNoNode becomes leafChild(k), k in pre-order,
// and Tree::leaves is rebuilt (contents empty); an empty tree gets its one leaf. Slots that
// already hold a leaf are renumbered too. Returns false, changing nothing, when the child
// links do not form a tree rooted at node 0 (an index out of range, a node reached twice).
bool attachLeaves(Tree& tree);

}  // namespace gbsp
