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

// The heap on transparent huge pages. A compile of a large level touches a heap of hundreds
// of MiB to GiB in 4 KiB pages: a fifth of its run goes to page faults and TLB misses. glibc
// backs its heap with huge pages when its tunable glibc.malloc.hugetlb=1 is set, and reads the
// tunables only as a program starts; so the tool runs itself again with it set.
//
// runAgainWithHugePageHeap: execv of this program (/proc/self/exe) with the same arguments,
// GLIBC_TUNABLES extended by glibc.malloc.hugetlb=1, when every one of these holds:
//   the C library is glibc 2.35 or later (the tunable's first release);
//   the kernel offers transparent huge pages (/sys/kernel/mm/transparent_hugepage/enabled
//   says [madvise] or [always]);
//   GLIBC_TUNABLES does not name the tunable yet (this is the run again, or a user's choice);
//   the program does not run under valgrind (whose tools would not follow the exec).
// It returns only when it does not run again: the conditions fail, or the exec does (the
// environment is then restored). Nothing has been written or created before it is called.
void runAgainWithHugePageHeap(char** argv);
// Whether this process's heap is on huge pages: GLIBC_TUNABLES held glibc.malloc.hugetlb=1
// as it started, under glibc (the line -v prints).
bool hugePageHeap();
// GBSP_HUGE_PAGES: "0" never, "1" always (when the conditions above hold), unset (or
// anything else) for inputs of at least kHugePageHeapInputBytes.
enum class HugePagePolicy { Never, Always, BySize };
HugePagePolicy hugePagePolicy();
inline constexpr uint64_t kHugePageHeapInputBytes = uint64_t(16) << 20;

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
