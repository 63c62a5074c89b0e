// Located diagnostics for user input. The library collects them; the tools print them.
#pragma once

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace gbsp {

enum class Severity : uint8_t { Warning, Error };

// What went wrong, where. `file` is as the user named it; `line` is 1-based (0: none);
// `place` names an object, a brush, a node or a JSON path when a line does not apply.
struct Diagnostic {
  Severity severity = Severity::Error;
  std::string file;
  uint32_t line = 0;
  std::string place;
  std::string message;
  uint32_t column = 0;  // 1-based byte column on `line` (0: none)

  // "file:line:column: place: message" with the parts that are present.
  std::string format() const;
};

// The category decides the tool's exit code (docs/exit-codes.md).
enum class ErrorKind : uint8_t {
  BadInput,      // the input is malformed or violates a documented rule
  Io,            // a file could not be opened, read or written
  Verification,  // the oracle found a violation
  Internal,      // a bug: an invariant of the library itself failed
};

// Thrown by readers and stages for errors that stop the run.
class Error : public std::runtime_error {
 public:
  Error(ErrorKind kind, Diagnostic diagnostic)
      : std::runtime_error(diagnostic.format()), kind_(kind), diagnostic_(std::move(diagnostic)) {}
  ErrorKind kind() const { return kind_; }
  const Diagnostic& diagnostic() const { return diagnostic_; }

 private:
  ErrorKind kind_;
  Diagnostic diagnostic_;
};

// Collects warnings (and non-fatal errors) in the order they were found.
// Input text as it can be quoted in a message: at most 40 bytes (then "..."), bytes outside
// printable ASCII as \xNN.
std::string printableExcerpt(std::string_view text);

// A number as every output of the project prints it (messages, reports, provenance, JSON
// written as text): the shortest text that reads back as the same double, -0 as 0, and
// "nan", "inf", "-inf" for the values that are not finite.
std::string formatNumber(double value);

// A listener, when set, hears each diagnostic as it is added (a tool prints warnings while a
// long stage still runs instead of at its end); the list keeps them all either way.
class Diagnostics {
 public:
  using Listener = std::function<void(const Diagnostic&)>;

  void warn(std::string file, uint32_t line, std::string place, std::string message);
  void add(Diagnostic diagnostic);
  const std::vector<Diagnostic>& list() const { return list_; }
  size_t warningCount() const;
  void setListener(Listener listener) { listener_ = std::move(listener); }

 private:
  std::vector<Diagnostic> list_;
  Listener listener_;
};

[[noreturn]] void throwInputError(const std::string& file, uint32_t line, const std::string& place,
                                  const std::string& message);

}  // namespace gbsp
