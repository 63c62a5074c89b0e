// Names of the violation kinds and the plain-text report (the tools print it).
#include <charconv>
#include <string>

#include "gbsp/verify/verify.h"

namespace gbsp {

const char* violationKindName(ViolationKind kind) {
  switch (kind) {
    case ViolationKind::BadEpsilon:
      return "bad-epsilon";
    case ViolationKind::BadPlane:
      return "bad-plane";
    case ViolationKind::PlaneIndex:
      return "plane-index";
    case ViolationKind::NodeIndex:
      return "node-index";
    case ViolationKind::NodeReachedTwice:
      return "node-reached-twice";
    case ViolationKind::UnreachableNode:
      return "unreachable-node";
    case ViolationKind::NotPreOrder:
      return "not-pre-order";
    case ViolationKind::FragmentRange:
      return "fragment-range";
    case ViolationKind::FragmentOwner:
      return "fragment-owner";
    case ViolationKind::VertexRange:
      return "vertex-range";
    case ViolationKind::DegenerateFragment:
      return "degenerate-fragment";
    case ViolationKind::NonFiniteVertex:
      return "non-finite-vertex";
    case ViolationKind::SourceIndex:
      return "source-index";
    case ViolationKind::BrushIndex:
      return "brush-index";
    case ViolationKind::MaterialIndex:
      return "material-index";
    case ViolationKind::SplitterMissing:
      return "splitter-missing";
    case ViolationKind::Facing:
      return "facing";
    case ViolationKind::OffPlane:
      return "off-plane";
    case ViolationKind::WrongSide:
      return "wrong-side";
    case ViolationKind::Overlap:
      return "overlap";
    case ViolationKind::Winding:
      return "winding";
    case ViolationKind::AreaMismatch:
      return "area-mismatch";
    case ViolationKind::WorkLimit:
      return "work-limit";
    case ViolationKind::LeafIndex:
      return "leaf-index";
    case ViolationKind::LeafContents:
      return "leaf-contents";
    case ViolationKind::TraceMismatch:
      return "trace-mismatch";
    case ViolationKind::BoxTraceMismatch:
      return "box-trace-mismatch";
    case ViolationKind::HiddenVisible:
      return "hidden-visible";
    case ViolationKind::CoplanarOverlap:
      return "z-fight";
    case ViolationKind::SourceCount:
      return "source-count";
    case ViolationKind::PvsMissing:
      return "pvs-missing";
  }
  return "unknown";
}

const char* sideName(Side side) {
  switch (side) {
    case Side::Front:
      return "front";
    case Side::Back:
      return "back";
    case Side::On:
      return "on";
  }
  return "?";
}

namespace {

std::string padded(const std::string& text, size_t width) {
  return text.size() >= width ? text : text + std::string(width - text.size(), ' ');
}

void line(std::string& out, const std::string& prefix, const std::string& name, const CheckCount& count) {
  out += prefix + padded(name, 22) + padded(std::to_string(count.tested) + " tested", 18) +
         std::to_string(count.violations) + " violations\n";
}

}  // namespace

std::string formatVerifyReport(const VerifyReport& report, const std::string& prefix) {
  std::string out;
  out += prefix + "exact oracle, epsilon " + formatNumber(report.epsilon) + ": " +
         (report.ok() ? "0 violations" : std::to_string(report.totalViolations) + " violations") + "\n";
  line(out, prefix, "  structure", report.structure);
  line(out, prefix, "  splitter plane", report.splitter);
  line(out, prefix, "  facing", report.facing);
  line(out, prefix, "  on node plane", report.onPlane);
  line(out, prefix, "  side of ancestors", report.sides);
  line(out, prefix, "  no overlap", report.overlap);
  line(out, prefix, "  winding", report.winding);
  if (report.coverageChecked) {
    line(out, prefix, "  area coverage", report.area);
  } else {
    out +=
        prefix + padded("  area coverage", 22) + "not run (needs the outlines, which a version 1 file does not hold)\n";
    if (report.sourcesWithoutFragments) {
      out += prefix + "  source polygons without fragments: " + std::to_string(report.sourcesWithoutFragments) + "\n";
    }
  }
  if (report.spaceChecked) {
    line(out, prefix, "  leaf table", report.leaves);
    line(out, prefix, "  leaf contents", report.leafContents);
    line(out, prefix, "  traces", report.traces);
    if (report.boxTraces.tested) line(out, prefix, "  box traces", report.boxTraces);
    if (report.leavesUncertified || report.tracesAmbiguous || report.boxTracesAmbiguous) {
      out += prefix + "  not decided: " + std::to_string(report.leavesUncertified) +
             " leaves without a certified point, " + std::to_string(report.tracesAmbiguous) +
             " traces within the tolerance of a boundary, " + std::to_string(report.boxTracesAmbiguous) +
             " box traces near a boundary or a brush not swept\n";
    }
  }
  if (report.hidden.tested) line(out, prefix, "  hidden fragments", report.hidden);
  if (report.hiddenNeverDrawn) {
    out += prefix + "  hidden fragments of never-drawn brushes (clip, trigger, ...), not tested: " +
           std::to_string(report.hiddenNeverDrawn) + "\n";
  }
  if (report.coplanar.tested) line(out, prefix, "  no z-fight", report.coplanar);
  if (report.visibilityChecked) line(out, prefix, "  pvs conservative", report.visibility);
  out += prefix + "  vertex-plane classifications " + std::to_string(report.classifications) +
         ": float vs exact disagreements " + std::to_string(report.classificationDisagreements) + " (with epsilon), " +
         std::to_string(report.signDisagreements) +
         " (sign only); filter undecided: " + std::to_string(report.expansionEvaluations) + " exact expansions, " +
         std::to_string(report.exactEvaluations) + " rational evaluations\n";
  for (size_t k = 0; k < kViolationKindCount; ++k) {
    if (report.violationsByKind[k] == 0) continue;
    out += prefix + "  " + padded(violationKindName(static_cast<ViolationKind>(k)), 20) +
           std::to_string(report.violationsByKind[k]) + "\n";
  }
  for (const Violation& v : report.violations) {
    std::string text = prefix + "  violation " + violationKindName(v.kind);
    if (v.node != kNoIndex) text += " node " + std::to_string(v.node);
    if (v.fragment != kNoIndex) text += " fragment " + std::to_string(v.fragment);
    if (v.otherFragment != kNoIndex) text += " and " + std::to_string(v.otherFragment);
    if (v.vertex != kNoIndex) text += " vertex " + std::to_string(v.vertex);
    if (v.sourcePolygon != kNoIndex) text += " source " + std::to_string(v.sourcePolygon);
    if (!v.brush.empty()) text += " brush \"" + v.brush + "\"";
    text += ": " + v.detail;
    if (v.hasSides) {
      text += " (signed distance " + formatNumber(v.value) + ", epsilon " + formatNumber(v.limit) + ", float " +
              sideName(v.floatSide) + ", exact " + sideName(v.exactSide) + ")";
    } else if (v.kind == ViolationKind::AreaMismatch || v.kind == ViolationKind::Winding) {
      text += " (value " + formatNumber(v.value) + ", tolerance " + formatNumber(v.limit) + ")";
    }
    out += text + "\n";
  }
  if (report.totalViolations > report.violations.size()) {
    out += prefix + "  ... " + std::to_string(report.totalViolations - report.violations.size()) +
           " more violations not listed\n";
  }
  return out;
}

}  // namespace gbsp
