// Autopartition BSP construction: the seed's BSPTSimplu (the BSP article), iterative.
#include "bsp/build.h"


namespace gbsp {

namespace {

struct Task {
  std::vector<BuildPolygon> polygons;
  uint32_t parent = kNoNode;
  bool frontChild = false;
  uint32_t depth = 0;
};

}  // namespace

Tree buildTree(PreparedInput&& input, const BuildOptions& options, BuildReport* report) {
  const ExhaustiveChooser defaultChooser;
  const SplitterChooser& chooser = options.chooser ? *options.chooser : defaultChooser;
  const double epsilon = input.tolerance.distance;
  const PlaneTable& planes = input.planes;
  BuildReport local;

  Tree tree;
  tree.epsilon = epsilon;
  tree.sourcePolygons = std::move(input.sources);
  tree.brushes = std::move(input.brushes);
  tree.materials = std::move(input.materials);

  std::vector<Task> stack;
  if (!input.polygons.empty()) stack.push_back(Task{std::move(input.polygons), kNoNode, false, 0});

  std::vector<BuildPolygon> same, opposite, back, front;
  while (!stack.empty()) {
    Task task = std::move(stack.back());
    stack.pop_back();

    const uint32_t nodeIndex = static_cast<uint32_t>(tree.nodes.size());
    if (task.parent != kNoNode) {
      (task.frontChild ? tree.nodes[task.parent].front : tree.nodes[task.parent].back) = nodeIndex;
    }
    local.maxDepth = std::max(local.maxDepth, task.depth);

    const size_t chosen =
        chooser.choose(ChooserInput{task.polygons, planes, epsilon, options.weights, task.depth});
    const uint32_t splitterPlane = task.polygons[chosen].plane;
    const Plane& plane = planes[splitterPlane];

    same.clear();
    opposite.clear();
    back.clear();
    front.clear();
    for (BuildPolygon& polygon : task.polygons) {
      Classification where = PlaneTable::coplanar(polygon.plane, splitterPlane)
                                 ? Classification::Coincident
                                 : classifyPolygon(polygon.vertices, plane, epsilon);
      switch (where) {
        case Classification::Coincident: {
          const bool sameFacing = dot(planes[polygon.plane].normal, plane.normal) > 0.0;
          (sameFacing ? same : opposite).push_back(std::move(polygon));
          break;
        }
        case Classification::Back: back.push_back(std::move(polygon)); break;
        case Classification::Front: front.push_back(std::move(polygon)); break;
        case Classification::Spanning: {
          ++local.splits;
          SplitResult parts = splitPolygon(polygon.vertices, plane, epsilon);
          if (!parts.back.empty()) back.push_back(BuildPolygon{std::move(parts.back), polygon.plane, polygon.source});
          else ++local.droppedSlivers;
          if (!parts.front.empty()) front.push_back(BuildPolygon{std::move(parts.front), polygon.plane, polygon.source});
          else ++local.droppedSlivers;
          break;
        }
      }
    }
    task.polygons.clear();
    task.polygons.shrink_to_fit();

    Node node;
    node.plane = splitterPlane;
    node.firstFragment = static_cast<uint32_t>(tree.fragments.size());
    node.sameCount = static_cast<uint32_t>(same.size());
    node.oppositeCount = static_cast<uint32_t>(opposite.size());
    for (std::vector<BuildPolygon>* list : {&same, &opposite}) {
      for (BuildPolygon& polygon : *list) {
        Fragment fragment;
        fragment.firstVertex = static_cast<uint32_t>(tree.vertices.size());
        fragment.vertexCount = static_cast<uint32_t>(polygon.vertices.size());
        fragment.sourcePolygon = polygon.source;
        fragment.node = nodeIndex;
        tree.vertices.insert(tree.vertices.end(), polygon.vertices.begin(), polygon.vertices.end());
        tree.fragments.push_back(fragment);
      }
    }
    tree.nodes.push_back(node);

    // Front first onto the stack so the back subtree is built (and numbered) first: pre-order.
    if (!front.empty()) stack.push_back(Task{std::move(front), nodeIndex, true, task.depth + 1});
    if (!back.empty()) stack.push_back(Task{std::move(back), nodeIndex, false, task.depth + 1});
    front = {};
    back = {};
  }

  tree.planes = planes.planes();
  if (report) *report = local;
  return tree;
}

}  // namespace gbsp
