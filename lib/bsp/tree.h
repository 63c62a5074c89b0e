// The compiled tree: flat tables referenced by 32-bit index, the same shape as the .gbsp
// lumps (formats/gbsp converts between this and the on-disk structs at one point).
//
// Nodes are stored in pre-order: node 0 is the root, a node's back subtree follows it, then
// its front subtree. Each node keeps the fragments that lie on its plane, those facing the
// same way as the plane first, then those facing the opposite way.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "geom/plane.h"
#include "geom/polygon.h"

namespace gbsp {

inline constexpr uint32_t kNoNode = 0xFFFFFFFFu;

struct Node {
  uint32_t plane = 0;          // index into Tree::planes; front is where the plane's normal points
  uint32_t back = kNoNode;     // child holding what lies behind the plane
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
  uint32_t contents = 0;  // a gbsp::Contents value (map/contents.h), from Brush::contents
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
  std::vector<Vertex> vertices;
  std::vector<SourcePolygon> sourcePolygons;
  std::vector<BrushRecord> brushes;
  std::vector<std::string> materials;
  // One outline per source polygon (empty in a version 1 file, which does not store them).
  std::vector<Outline> outlines;
  std::vector<Vec3> outlineVertices;

  bool empty() const { return nodes.empty(); }
};

}  // namespace gbsp
