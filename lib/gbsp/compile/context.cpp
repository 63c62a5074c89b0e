#include "gbsp/compile/context.h"

namespace gbsp {

const StageInfo& stageInfo(Stage stage) {
  // kStages holds every stage once (checked when the table is built, below).
  static const std::array<const StageInfo*, kStageCount> byStage = [] {
    std::array<const StageInfo*, kStageCount> table{};
    for (const StageInfo& info : kStages) table[size_t(info.stage)] = &info;
    return table;
  }();
  return *byStage[size_t(stage)];
}

namespace {
// The table names each stage exactly once.
constexpr bool everyStageOnce() {
  std::array<int, kStageCount> seen{};
  for (const StageInfo& info : kStages) ++seen[size_t(info.stage)];
  for (int n : seen) {
    if (n != 1) return false;
  }
  return true;
}
static_assert(everyStageOnce(), "kStages must list every Stage exactly once");
}  // namespace

Context::Context(Diagnostics* diagnostics) : diagnostics_(diagnostics ? diagnostics : &own_) {
  diagnostics_->setListener([this](const Diagnostic& diagnostic) { onDiagnostic(diagnostic); });
}

Context::~Context() { diagnostics_->setListener(nullptr); }

void Context::beginStage(Stage stage) {
  started_[size_t(stage)] = std::chrono::steady_clock::now();
  ran_[size_t(stage)] = true;
  onStageBegin(stage);
}

void Context::endStage(Stage stage) {
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started_[size_t(stage)]).count();
  seconds_[size_t(stage)] += seconds;
  onStageEnd(stage, seconds);
}

}  // namespace gbsp
