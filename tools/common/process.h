// What the tools do to their own process, and the library never does (CONTRIBUTING.md):
// the standard streams, signal dispositions, and printing that a full or closed stderr
// cannot turn into a crash.
#pragma once

#include <fmt/format.h>

#include <csignal>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace gbsp::tools {

// First thing in main: file descriptors 0, 1 and 2 that are closed (`2>&-`) are opened on
// /dev/null (stdout read-only, so that writing to a closed stdout still fails and is
// reported, never lands in a file the tool opens later); SIGXFSZ (a file size limit,
// `ulimit -f`) is ignored, so that a write beyond the limit fails with EFBIG and is an I/O
// error (exit 5, the temporary removed) instead of killing the process.
void prepareProcess();

// Writes `text` to stderr. A failure (`2>/dev/full`, a closed stderr) is ignored: a
// diagnostic that cannot be shown must not turn a run into a crash; the exit code still tells
// the outcome.
void writeStderr(std::string_view text) noexcept;

// Writes `bytes` to standard output whole and flushes it; throws Error(Io) when it cannot
// (a closed pipe, a full disk).
void writeStandardOutput(std::span<const uint8_t> bytes);

// The one status line a tool may keep at the bottom of a terminal (its progress): drawn in
// place, erased by the next message on stderr and by eraseStatusLine.
void drawStatusLine(std::string_view text) noexcept;
void eraseStatusLine() noexcept;

template <typename... Args>
void printStderr(fmt::format_string<Args...> format, Args&&... args) {
  writeStderr(fmt::format(format, std::forward<Args>(args)...));
}

// Holds back SIGINT, SIGTERM and SIGHUP for its lifetime, for the whole process (on whichever
// thread they arrive): they are only recorded. On destruction the previous handlers come back
// and the first recorded signal is raised again, so the process still ends as the user asked.
// Signals the process ignores (nohup) stay ignored. Nested holds share the outermost one.
class InterruptHold {
 public:
  InterruptHold();
  ~InterruptHold();
  InterruptHold(const InterruptHold&) = delete;
  InterruptHold& operator=(const InterruptHold&) = delete;

  // The signal recorded so far, 0 when none.
  int pending() const;

 private:
  bool outermost_ = false;
  static constexpr int kCount = 3;
  struct sigaction previous_[kCount];
  bool installed_[kCount] = {};
};

// The peak resident memory of this process (MiB) since the last resetPeakMemory (VmHWM of
// /proc/self/status; the process's ru_maxrss where that cannot be read).
double peakMemoryMiB();
// Starts a new peak: the high-water mark becomes the current resident set (Linux's
// /proc/self/clear_refs, 5). Returns false where the kernel does not allow it: the peak then
// keeps counting from the start of the process. It also resets the process's ru_maxrss, so a
// tool that resets keeps the largest peak itself (StagePeaks).
bool resetPeakMemory();

// Returns the heap's free memory to the system (glibc's malloc_trim): a stage's freed working
// set would otherwise stay resident in the allocator's arenas under the next stage's. Returns
// whether it trimmed (false where the C library has no trim). The tools call it after the
// stages where it lowers a later peak (ToolContext::releasesAfter).
bool releaseFreeMemory();

// The peak memory of each stage of a run and of the whole run: begin() before a stage starts
// a new peak, end() after it reads it. A stage may run inside another (the submodels' builds):
// the outer one's peak then includes the inner one's.
class StagePeaks {
 public:
  void begin();
  double end();  // the peak in MiB of the stage begun last and not ended
  // The largest peak of the run so far, the running stages' included.
  double runPeak() const;
  // Whether begin() starts a new peak (resetPeakMemory). Off, the kernel's peak is left to
  // count the whole process (what /usr/bin/time reports), and each stage's figure is the
  // process's peak so far; a tool turns it on only when the per-stage figures are asked for.
  void setResetting(bool resetting) { resetting_ = resetting; }

 private:
  bool resetting_ = true;
  std::vector<double> open_;  // per stage begun and not ended: its peak before the last reset
  double runPeak_ = 0.0;
};

}  // namespace gbsp::tools
