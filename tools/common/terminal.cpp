#include "common/terminal.h"

#include <unistd.h>

#include <cstdlib>

namespace gbsp::tools {

bool stderrIsTerminal() { return ::isatty(STDERR_FILENO) == 1; }

bool stderrColor() {
  const char* noColor = std::getenv("NO_COLOR");
  if (noColor != nullptr && noColor[0] != '\0') return false;
  return stderrIsTerminal();
}

}  // namespace gbsp::tools
