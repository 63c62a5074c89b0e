// What makes the tools good citizens of build pipelines (docs/cli.md):
//   depfiles      Make/Ninja dependency files listing every input that was read (-MD, -MF)
//   terminal      colour and progress only when stderr is a terminal, NO_COLOR respected
//   progress      a status line on stderr for work longer than about a second
//   -v            the effective options and where each value came from
//   provenance    tool version and options in their own lump, skipped by canonical hashing
//   canonical     the bytes of a .gbsp file without its provenance, and their SHA-256
#pragma once

#include <CLI/CLI.hpp>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "gbsp/format/gbsp_format.h"

namespace gbsp::tools {

// ---- command line ---------------------------------------------------------------------

// The compiler-style -MD and -MF are spelled --MD and --MF for the parser (it takes one
// letter after a single dash): this rewrites "-MD", "-MF path" and "-MFpath" and keeps every
// other argument as it is. argv[0] is kept.
std::vector<std::string> makeStyleArguments(int argc, const char* const* argv);

// ---- depfiles -------------------------------------------------------------------------

// A Makefile fragment "target: input1 input2 ..." followed by one empty rule per input (so
// deleting an input makes Make rebuild instead of failing). Spaces, '#' and '\' in paths are
// escaped with '\', '$' as "$$"; duplicates are dropped, first occurrence kept.
std::string formatDepfile(const std::string& target, const std::vector<std::string>& inputs);

// The depfile path for -MD: `explicitPath` when given (-MF), else target + ".d".
std::string depfilePath(const std::string& target, const std::string& explicitPath);

// Writes the depfile atomically (Error(Io) on failure).
void writeDepfile(const std::string& path, const std::string& target, const std::vector<std::string>& inputs);

// ---- terminal -------------------------------------------------------------------------

bool stderrIsTerminal();
// Colour on stderr: only on a terminal, and never when NO_COLOR is set to a non-empty value.
bool stderrColor();

// ---- progress -------------------------------------------------------------------------

// A one-line status on stderr, redrawn in place: the stage, and once the stage reports how
// far it is, a bar with the percentage and an estimate of the time left
// ("bspc: building tree [#########-----------]  45%  12.3 s, about 15 s left"). It appears
// only when `enabled` and stderr is a terminal, and only once the work has lasted longer
// than the delay (1 s; GBSP_PROGRESS_DELAY overrides it, in seconds). Any message printed
// meanwhile erases it first (process.h); the line is erased when the work ends.
class Progress {
 public:
  Progress(const char* tool, bool enabled);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  // The stage shown from now on ("reading", "building tree", ...); its fraction is unknown
  // until the first update.
  void stage(const std::string& name);
  // `done` of `total` of the stage's work. Thread-safe and cheap: call it as often as needed.
  void update(uint64_t done, uint64_t total);
  // Stops and erases the line (also done by the destructor).
  void finish();
  bool active() const { return thread_.joinable(); }

  // The line drawn for `stage` at `elapsed` seconds into the stage with `done` of `total`
  // (total 0: unknown), `spinner` the tick; `secondsLeft` < 0 when there is no estimate yet.
  static std::string formatLine(const std::string& tool, const std::string& stage, uint64_t done, uint64_t total,
                                double elapsed, double secondsLeft, unsigned spinner);

 private:
  void run();

  std::string tool_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::string stage_;
  std::chrono::steady_clock::time_point stageStart_;
  std::atomic<uint64_t> done_{0};
  std::atomic<uint64_t> total_{0};
  bool stop_ = false;
  std::chrono::steady_clock::time_point start_;
  std::chrono::duration<double> delay_{1.0};
  std::thread thread_;
};

// ---- -v -------------------------------------------------------------------------------

// Prints every option of `app` (after parsing) with its effective value and its source —
// "command line", "environment (NAME)" or "default" — one per line on stderr.
void printEffectiveOptions(const char* tool, const CLI::App& app, int argc, const char* const* argv);

// A command-line parse result: --help and --version print on stdout and give exit 0; any
// other parse error prints `TOOL: error: MESSAGE` and a pointer to --help on stderr and
// gives the usage exit code (docs/exit-codes.md: every non-zero exit has an error line).
int reportParseError(const char* tool, const CLI::App& app, const CLI::ParseError& error);

// ---- provenance and canonical bytes ---------------------------------------------------

// The canonical bytes of a decoded file: the tree and every extra lump except Provenance,
// encoded again (encodeGbsp is deterministic). Two files compiled from the same input with
// the same geometry options have the same canonical bytes whatever their provenance says.
std::vector<uint8_t> canonicalBytes(const GbspFile& file);

// SHA-256 (FIPS 180-4) of `bytes`, 64 lowercase hex digits (OpenSSL's libcrypto).
std::string sha256Hex(std::span<const uint8_t> bytes);

}  // namespace gbsp::tools
