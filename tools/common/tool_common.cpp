#include "common/tool_common.h"

#include "common/pipeline.h"

#include <fmt/format.h>

#include <charconv>
#include <cstdio>
#include <exception>
#include <new>

namespace gbsp::tools {

int exitCodeFor(ErrorKind kind) {
  switch (kind) {
    case ErrorKind::BadInput: return kExitBadInput;
    case ErrorKind::Io: return kExitIo;
    case ErrorKind::Verification: return kExitVerifyFailed;
    case ErrorKind::Internal: return kExitInternal;
  }
  return kExitInternal;
}

void printDiagnostic(const char* tool, const Diagnostic& diagnostic) {
  const bool warning = diagnostic.severity == Severity::Warning;
  const char* label = warning ? "warning" : "error";
  // Bold magenta / bold red labels on a terminal, plain text otherwise or with NO_COLOR.
  if (stderrColor()) {
    fmt::print(stderr, "{}: {}{}:\x1b[0m {}\n", tool, warning ? "\x1b[1;35m" : "\x1b[1;31m", label, diagnostic.format());
    return;
  }
  fmt::print(stderr, "{}: {}: {}\n", tool, label, diagnostic.format());
}

void printDiagnostics(const char* tool, const Diagnostics& diagnostics) {
  for (const Diagnostic& d : diagnostics.list()) printDiagnostic(tool, d);
}

int runGuarded(const char* tool, const std::function<int()>& body) {
  try {
    return body();
  } catch (const Error& error) {
    printDiagnostic(tool, error.diagnostic());
    return exitCodeFor(error.kind());
  } catch (const std::bad_alloc&) {
    fmt::print(stderr, "{}: error: out of memory\n", tool);
    return kExitInternal;
  } catch (const std::exception& error) {
    fmt::print(stderr, "{}: internal error: {}\n", tool, error.what());
    return kExitInternal;
  }
}

std::string formatNumber(double value) {
  if (value == 0.0) value = 0.0;
  char buffer[64];
  auto [ptr, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  return ec == std::errc() ? std::string(buffer, ptr) : std::string("nan");
}

}  // namespace gbsp::tools
