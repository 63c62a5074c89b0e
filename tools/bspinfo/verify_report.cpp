#include <span>

#include "bspinfo/verify_report.h"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include <vector>

#include "bspinfo/query_cli.h"
#include "common/process.h"
#include "common/tool_common.h"
#include "gbsp/verify/verify.h"

namespace gbsp::tools {

using nlohmann::ordered_json;

std::string runVerify(const BspinfoOptions& options, const GbspFile& file, int& code) {
  // Every model's tree, the world first (the world's report is the document's, with the PVS
  // checked; the submodels' are listed).
  std::vector<VerifyReport> reports;
  uint64_t violations = 0;
  for (const ModelView& model : fileModels(file)) {
    VerifyOptions verifyOptions;
    if (model.index == 0 && !file.visibility.empty()) verifyOptions.visibility = &file.visibility;
    reports.push_back(verifyTree(*model.tree, verifyOptions));
    violations += reports.back().totalViolations;
  }
  const VerifyReport& report = reports.front();
  const std::span<const VerifyReport> models = std::span<const VerifyReport>(reports).subspan(1);
  if (violations > 0) {
    // Every non-zero exit says why on stderr (docs/exit-codes.md); the report is on stdout.
    printStderr("bspinfo: error: {}: the exact oracle found {} violation(s)\n", options.input, violations);
  }
  code = violations == 0 ? kExitSuccess : kExitVerifyFailed;
  if (!options.json) {
    std::string text = formatVerifyReport(report);
    for (size_t k = 0; k < models.size(); ++k) {
      const std::string prefix = fmt::format("model {}: ", k + 1);
      text += models[k].ok() ? prefix + "0 violations\n" : formatVerifyReport(models[k], prefix);
    }
    return text;
  }
  auto check = [](const CheckCount& c) { return ordered_json{{"tested", c.tested}, {"violations", c.violations}}; };
  ordered_json j;
  j["schema_version"] = kJsonSchemaVersion;
  j["epsilon"] = report.epsilon;
  j["ok"] = violations == 0;  // every model's tree
  j["checks"] = {{"structure", check(report.structure)}, {"splitter", check(report.splitter)},
                 {"facing", check(report.facing)},       {"on_plane", check(report.onPlane)},
                 {"sides", check(report.sides)},         {"overlap", check(report.overlap)},
                 {"winding", check(report.winding)}};
  if (report.coverageChecked) j["checks"]["area"] = check(report.area);
  if (report.spaceChecked) {
    j["checks"]["leaf_table"] = check(report.leaves);
    j["checks"]["leaf_contents"] = check(report.leafContents);
    j["checks"]["traces"] = check(report.traces);
    if (report.boxTraces.tested) j["checks"]["box_traces"] = check(report.boxTraces);
  }
  if (report.hidden.tested) j["checks"]["hidden_fragments"] = check(report.hidden);
  if (report.coplanar.tested) j["checks"]["coplanar"] = check(report.coplanar);
  if (report.visibilityChecked) j["checks"]["visibility"] = check(report.visibility);
  j["classifications"] = report.classifications;
  j["float_exact_disagreements"] = report.classificationDisagreements;
  j["sign_disagreements"] = report.signDisagreements;
  j["expansion_evaluations"] = report.expansionEvaluations;
  j["rational_evaluations"] = report.exactEvaluations;
  j["source_polygons_without_fragments"] = report.sourcesWithoutFragments;
  j["total_violations"] = report.totalViolations;
  // An array, not an object keyed by kind: keys are snake_case names of the format, and a
  // kind is a value (the same as each violation's "kind").
  ordered_json kinds = ordered_json::array();
  for (size_t k = 0; k < kViolationKindCount; ++k) {
    if (report.violationsByKind[k]) {
      kinds.push_back(
          {{"kind", violationKindName(static_cast<ViolationKind>(k))}, {"violations", report.violationsByKind[k]}});
    }
  }
  j["violations_by_kind"] = kinds;
  ordered_json list = ordered_json::array();
  for (const Violation& v : report.violations) {
    ordered_json item{{"kind", violationKindName(v.kind)}, {"detail", v.detail}};
    if (v.node != kNoIndex) item["node"] = v.node;
    if (v.fragment != kNoIndex) item["fragment"] = v.fragment;
    if (v.otherFragment != kNoIndex) item["other_fragment"] = v.otherFragment;
    if (v.vertex != kNoIndex) item["vertex"] = v.vertex;
    if (v.sourcePolygon != kNoIndex) item["source_polygon"] = v.sourcePolygon;
    if (v.sourcePolygon != kNoIndex && v.sourcePolygon < file.tree.sourcePolygons.size()) {
      item["brush"] = file.tree.sourcePolygons[v.sourcePolygon].brush;
    }
    if (!v.brush.empty()) item["brush_name"] = v.brush;
    if (v.hasSides) {
      const char* names[] = {"front", "back", "on"};
      item["signed_distance"] = v.value;
      item["epsilon"] = v.limit;
      item["float_side"] = names[static_cast<int>(v.floatSide)];
      item["exact_side"] = names[static_cast<int>(v.exactSide)];
    }
    list.push_back(item);
  }
  j["violations"] = list;
  if (!models.empty()) {
    ordered_json modelList = ordered_json::array();
    for (size_t k = 0; k < models.size(); ++k) {
      modelList.push_back({{"index", k + 1}, {"ok", models[k].ok()}, {"total_violations", models[k].totalViolations}});
    }
    j["models"] = modelList;
  }
  return j.dump(1) + "\n";
}

}  // namespace gbsp::tools
