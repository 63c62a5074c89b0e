// The compile context of a tool (lib/gbsp/compile/context.h): warnings printed as they arrive
// (at most kMaxWarningsOfAKind of a kind), the stage and its progress on the status line.
#pragma once

#include <string>

#include "common/pipeline.h"
#include "common/tool_common.h"
#include "gbsp/compile/context.h"

namespace gbsp::tools {

class ToolContext final : public Context {
 public:
  ToolContext(const char* tool, bool showProgress) : printer_(tool), progress_(tool, showProgress) {}
  ~ToolContext() override { finish(); }

  // A stage of the tool's own, outside the driver ("reading maps/hall.obj").
  void toolStage(const std::string& name) { progress_.stage(name); }
  // Ends the status line and prints the notes of warnings not shown.
  void finish() {
    progress_.finish();
    printer_.finish();
  }

 protected:
  void onStageBegin(Stage stage) override { progress_.stage(std::string(stageName(stage))); }
  void onProgress(Stage, uint64_t done, uint64_t total) override { progress_.update(done, total); }
  void onDiagnostic(const Diagnostic& diagnostic) override { printer_.print(diagnostic); }

 private:
  DiagnosticPrinter printer_;
  Progress progress_;
};

}  // namespace gbsp::tools
