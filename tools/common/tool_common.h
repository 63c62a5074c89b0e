// What both tools share: exit codes (docs/exit-codes.md), diagnostic printing, and the
// mapping from library errors to exit codes. Exit codes are decided here and nowhere else.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "gbsp/model/diagnostics.h"

namespace gbsp::tools {

enum ExitCode : int {
  kExitSuccess = 0,
  kExitInternal = 1,      // a bug: please report it
  kExitUsage = 2,         // bad command line
  kExitBadInput = 3,      // the input file is malformed or breaks a rule (also warnings with --werror)
  kExitVerifyFailed = 4,  // the oracle found violations
  kExitIo = 5,            // a file could not be read or written
  kExitLeak = 6,          // bspc: the level is open to the void (a point file shows where)
};

inline constexpr const char* kExitCodeHelp =
    "Exit codes:\n"
    "  0  success\n"
    "  1  internal error (a bug; please report it)\n"
    "  2  usage error (unknown option, bad value)\n"
    "  3  bad input (malformed file, broken rule; warnings too with --werror)\n"
    "  4  verification failed (the exact oracle found violations)\n"
    "  5  I/O error (a file could not be read or written)\n"
    "  6  bspc: the level leaks (the void reaches an entity; NAME.pts shows the way)\n";

int exitCodeFor(ErrorKind kind);

// Prints "tool: warning: ..." / "tool: error: ..." to stderr.
void printDiagnostic(const char* tool, const Diagnostic& diagnostic);
// At most kMaxWarningsOfAKind warnings of one kind (the same message but for its numbers)
// are printed; a "note:" line then counts the rest. Errors are always printed.
inline constexpr size_t kMaxWarningsOfAKind = 20;
void printDiagnostics(const char* tool, const Diagnostics& diagnostics);

// The same, one diagnostic at a time as they arrive; finish() prints the notes.
class DiagnosticPrinter {
 public:
  explicit DiagnosticPrinter(const char* tool);
  void print(const Diagnostic& diagnostic);
  void finish();

 private:
  struct Seen {
    size_t count = 0;
    std::string firstMessage;
  };
  const char* tool_;
  std::map<std::string, Seen> kinds_;
  std::vector<std::string> order_;
};

// Runs `body`, turning gbsp::Error and other exceptions into a message and an exit code.
int runGuarded(const char* tool, const std::function<int()>& body);

}  // namespace gbsp::tools
