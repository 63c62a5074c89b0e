// The Graphviz DOT picture of a tree's top levels (gbsp/viz/viz.h).
#include "gbsp/model/diagnostics.h"
#include "gbsp/viz/viz.h"
#include "gbsp/viz/viz_common.h"

namespace gbsp {

using namespace viz_detail;

std::string treeDot(const Tree& tree, uint32_t levels) {
  const std::vector<uint32_t> depth = nodeDepths(tree);
  // Subtree sizes from the pre-order layout: walk backwards, children before parents.
  std::vector<uint32_t> size(tree.nodes.size(), 1);
  for (size_t i = tree.nodes.size(); i-- > 0;) {
    const Node& node = tree.nodes[i];
    if (!isLeaf(node.back)) size[i] += size[node.back];
    if (!isLeaf(node.front)) size[i] += size[node.front];
  }
  uint32_t maxDepth = 0;
  for (uint32_t d : depth) maxDepth = std::max(maxDepth, d);

  std::string dot = "digraph bsp {\n";
  dot += "  graph [ordering=out, label=\"BSP tree: " + std::to_string(tree.nodes.size()) + " nodes, depth " +
         std::to_string(maxDepth) + "; back child left, front child right\"];\n";
  dot += "  node [shape=box, style=filled, fontname=\"monospace\", fontsize=10];\n";
  for (size_t i = 0; i < tree.nodes.size(); ++i) {
    if (depth[i] > levels) continue;
    const Node& node = tree.nodes[i];
    const Plane& plane = tree.planes[node.plane];
    const std::string color = svgColor(hueColor(depthHue(depth[i], maxDepth), 1.0));
    dot += "  n" + std::to_string(i) + " [fillcolor=\"" + color + "40\", label=\"node " + std::to_string(i) +
           "\\nplane " + std::to_string(node.plane) + ": (" + formatNumber(plane.normal.x) + ", " +
           formatNumber(plane.normal.y) + ", " + formatNumber(plane.normal.z) +
           ")·p = " + formatNumber(plane.distance) + "\\n" + std::to_string(node.fragmentCount()) + " fragment" +
           (node.fragmentCount() == 1 ? "" : "s") + "\"];\n";
    const uint32_t children[2] = {node.back, node.front};
    const char* side[2] = {"back", "front"};
    for (int c = 0; c < 2; ++c) {
      const uint32_t child = children[c];
      const std::string from = "n" + std::to_string(i);
      if (isLeaf(child)) {
        const std::string leaf = from + (c == 0 ? "b" : "f");
        dot += "  " + leaf + " [shape=point, width=0.08, label=\"\"];\n";
        dot += "  " + from + " -> " + leaf + " [label=\"" + side[c] + "\", style=dotted];\n";
      } else if (depth[child] > levels) {
        const std::string cut = "n" + std::to_string(child);
        dot += "  " + cut + " [shape=ellipse, style=dashed, label=\"" + std::to_string(size[child]) + " node" +
               (size[child] == 1 ? "" : "s") + "\"];\n";
        dot += "  " + from + " -> " + cut + " [label=\"" + side[c] + "\"];\n";
      } else {
        dot += "  " + from + " -> n" + std::to_string(child) + " [label=\"" + side[c] + "\"];\n";
      }
    }
  }
  dot += "}\n";
  return dot;
}

}  // namespace gbsp
