#include "gbsp/compile/context.h"

namespace gbsp {

std::string_view stageName(Stage stage) {
  switch (stage) {
    case Stage::Merge:
      return "merging triangles";
    case Stage::Entities:
      return "compiling entities";
    case Stage::Prepare:
      return "preparing faces";
    case Stage::Build:
      return "building tree";
    case Stage::Leaves:
      return "assigning leaf contents";
    case Stage::Portals:
      return "cutting portals";
    case Stage::Seal:
      return "checking for leaks";
    case Stage::Fill:
      return "removing hidden faces";
    case Stage::Vis:
      return "computing visibility";
    case Stage::Models:
      return "building submodels";
    case Stage::TJunctions:
      return "repairing T-junctions";
    case Stage::Verify:
      return "verifying";
    case Stage::Lumps:
      return "encoding lumps";
  }
  return "working";
}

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
