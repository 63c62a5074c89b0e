#include "common/tool_common.h"

#include "common/pipeline.h"
#include "common/process.h"

#include <fmt/format.h>

#include <charconv>
#include <cstdio>
#include <exception>
#include <map>
#include <new>
#include <vector>

namespace gbsp::tools {

int exitCodeFor(ErrorKind kind) {
  switch (kind) {
    case ErrorKind::BadInput:
      return kExitBadInput;
    case ErrorKind::Io:
      return kExitIo;
    case ErrorKind::Verification:
      return kExitVerifyFailed;
    case ErrorKind::Internal:
      return kExitInternal;
  }
  return kExitInternal;
}

void printDiagnostic(const char* tool, const Diagnostic& diagnostic) {
  const bool warning = diagnostic.severity == Severity::Warning;
  const char* label = warning ? "warning" : "error";
  // Bold magenta / bold red labels on a terminal, plain text otherwise or with NO_COLOR.
  const std::string colored = stderrColor() ? std::string(warning ? "\x1b[1;35m" : "\x1b[1;31m") + label + ":\x1b[0m"
                                            : std::string(label) + ":";
  // A warning about a place in a file reads as compilers write it, "FILE:LINE:COL: warning:
  // ...", which editors' problem matchers link to the place. Errors keep the tool's name in
  // front (every failing run says "TOOL: error:", docs/exit-codes.md).
  if (warning && !diagnostic.file.empty()) {
    Diagnostic rest = diagnostic;
    rest.file.clear();
    std::string where = diagnostic.file;
    if (diagnostic.line != 0) where += ":" + std::to_string(diagnostic.line);
    if (diagnostic.line != 0 && diagnostic.column != 0) where += ":" + std::to_string(diagnostic.column);
    printStderr("{}: {} {}\n", where, colored, rest.format());
    return;
  }
  printStderr("{}: {} {}\n", tool, colored, diagnostic.format());
}

namespace {

// The kind of a warning: its message with every run of digits as '#' ("face 3 has 2
// distinct vertices" and "face 9 has 1 distinct vertices" are one kind).
std::string warningKind(const Diagnostic& diagnostic) {
  std::string kind;
  bool inDigits = false;
  for (char c : diagnostic.message) {
    const bool digit = c >= '0' && c <= '9';
    if (digit && inDigits) continue;
    kind += digit ? '#' : c;
    inDigits = digit;
  }
  return kind;
}

}  // namespace

DiagnosticPrinter::DiagnosticPrinter(const char* tool) : tool_(tool) {}

void DiagnosticPrinter::print(const Diagnostic& diagnostic) {
  // The first kMaxWarningsOfAKind warnings of each kind, then one line per kind with the rest
  // counted (finish): a small file with a million bad faces must not print a million lines.
  // Errors are always printed.
  if (diagnostic.severity != Severity::Warning) {
    printDiagnostic(tool_, diagnostic);
    return;
  }
  auto [it, inserted] = kinds_.try_emplace(warningKind(diagnostic));
  if (inserted) {
    it->second.firstMessage = diagnostic.message;
    order_.push_back(it->first);
  }
  if (++it->second.count <= kMaxWarningsOfAKind) printDiagnostic(tool_, diagnostic);
}

void DiagnosticPrinter::finish() {
  for (const std::string& kind : order_) {
    const Seen& seen = kinds_[kind];
    if (seen.count <= kMaxWarningsOfAKind) continue;
    printStderr("{}: note: {} more warning(s) like \"{}\" not shown ({} of that kind in all)\n", tool_,
                seen.count - kMaxWarningsOfAKind, seen.firstMessage, seen.count);
  }
  order_.clear();
  kinds_.clear();
}

void printDiagnostics(const char* tool, const Diagnostics& diagnostics) {
  DiagnosticPrinter printer(tool);
  for (const Diagnostic& d : diagnostics.list()) printer.print(d);
  printer.finish();
}

int runGuarded(const char* tool, const std::function<int()>& body) {
  try {
    return body();
  } catch (const Error& error) {
    printDiagnostic(tool, error.diagnostic());
    return exitCodeFor(error.kind());
  } catch (const std::bad_alloc&) {
    printStderr("{}: error: out of memory\n", tool);
    return kExitInternal;
  } catch (const std::exception& error) {
    printStderr("{}: internal error: {}\n", tool, error.what());
    return kExitInternal;
  }
}

}  // namespace gbsp::tools
