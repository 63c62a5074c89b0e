#include "common/process.h"

#include <fcntl.h>
#include <malloc.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <mutex>
#include <string>

#include "gbsp/model/diagnostics.h"

namespace gbsp::tools {

namespace {

constexpr int kHeldSignals[] = {SIGINT, SIGTERM, SIGHUP};
volatile sig_atomic_t gDeferredSignal = 0;
int gHoldDepth = 0;  // the tools' main thread only

extern "C" void deferSignal(int signal) {
  if (gDeferredSignal == 0) gDeferredSignal = signal;
}

}  // namespace

void prepareProcess() {
  for (int fd = 0; fd <= 2; ++fd) {
    if (::fcntl(fd, F_GETFD) != -1 || errno != EBADF) continue;
    // stdout read-only: writes to it fail (EBADF) and bspinfo reports them (exit 5).
    const int opened = ::open("/dev/null", fd == 1 ? O_RDONLY : O_RDWR);
    if (opened >= 0 && opened != fd) {
      ::dup2(opened, fd);
      ::close(opened);
    }
  }
  std::signal(SIGXFSZ, SIG_IGN);
}

namespace {
// The status line (tools/common/progress.h, Progress) shares stderr with every message: a
// message first erases it, and the progress thread draws it again on its next tick.
std::mutex gStderrMutex;
bool gStatusLineDrawn = false;

void writeLocked(std::string_view text) {
  std::fwrite(text.data(), 1, text.size(), stderr);
  std::fflush(stderr);
  std::clearerr(stderr);
}
}  // namespace

void writeStderr(std::string_view text) noexcept {
  if (text.empty()) return;
  const std::lock_guard<std::mutex> lock(gStderrMutex);
  if (gStatusLineDrawn) writeLocked("\r\x1b[K");
  gStatusLineDrawn = false;
  writeLocked(text);
}

void writeStandardOutput(std::span<const uint8_t> bytes) {
  if (std::fwrite(bytes.data(), 1, bytes.size(), stdout) != bytes.size() || std::fflush(stdout) != 0) {
    throw Error(ErrorKind::Io, Diagnostic{Severity::Error, "-", 0, "",
                                          std::string("cannot write standard output: ") + std::strerror(errno)});
  }
}

void drawStatusLine(std::string_view text) noexcept {
  const std::lock_guard<std::mutex> lock(gStderrMutex);
  writeLocked("\r\x1b[K");
  writeLocked(text);
  gStatusLineDrawn = true;
}

void eraseStatusLine() noexcept {
  const std::lock_guard<std::mutex> lock(gStderrMutex);
  if (gStatusLineDrawn) writeLocked("\r\x1b[K");
  gStatusLineDrawn = false;
}

InterruptHold::InterruptHold() {
  if (gHoldDepth++ > 0) return;
  outermost_ = true;
  gDeferredSignal = 0;
  struct sigaction action {};
  action.sa_handler = deferSignal;
  sigemptyset(&action.sa_mask);
  for (int i = 0; i < kCount; ++i) {
    struct sigaction current {};
    if (::sigaction(kHeldSignals[i], nullptr, &current) != 0) continue;
    if (current.sa_handler == SIG_IGN) continue;  // ignored (nohup): stays ignored
    installed_[i] = ::sigaction(kHeldSignals[i], &action, &previous_[i]) == 0;
  }
}

InterruptHold::~InterruptHold() {
  --gHoldDepth;
  if (!outermost_) return;
  for (int i = 0; i < kCount; ++i) {
    if (installed_[i]) ::sigaction(kHeldSignals[i], &previous_[i], nullptr);
  }
  const int signal = gDeferredSignal;
  gDeferredSignal = 0;
  if (signal != 0) ::raise(signal);
}

int InterruptHold::pending() const { return gDeferredSignal; }

double peakMemoryMiB() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;  // in kB
  }
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return double(usage.ru_maxrss) / 1024.0;  // KiB on Linux
}

bool resetPeakMemory() {
  const int fd = ::open("/proc/self/clear_refs", O_WRONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool written = ::write(fd, "5", 1) == 1;
  ::close(fd);
  return written;
}

void StagePeaks::begin() {
  const double now = peakMemoryMiB();
  for (double& peak : open_) peak = std::max(peak, now);
  runPeak_ = std::max(runPeak_, now);
  if (resetting_) resetPeakMemory();
  open_.push_back(0.0);
}

double StagePeaks::end() {
  const double now = peakMemoryMiB();
  runPeak_ = std::max(runPeak_, now);
  if (open_.empty()) return now;
  const double peak = std::max(open_.back(), now);
  open_.pop_back();
  for (double& outer : open_) outer = std::max(outer, peak);
  return peak;
}

double StagePeaks::runPeak() const { return std::max(runPeak_, peakMemoryMiB()); }

namespace {
constexpr const char* kHugePageTunable = "glibc.malloc.hugetlb";

bool kernelOffersHugePages() {
  std::ifstream modes("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string line;
  if (!std::getline(modes, line)) return false;
  return line.find("[madvise]") != std::string::npos || line.find("[always]") != std::string::npos;
}

bool underValgrind() {
  const char* preload = std::getenv("LD_PRELOAD");
  return preload != nullptr && std::strstr(preload, "vgpreload") != nullptr;
}
}  // namespace

HugePagePolicy hugePagePolicy() {
  const char* value = std::getenv("GBSP_HUGE_PAGES");
  if (value == nullptr) return HugePagePolicy::BySize;
  if (std::strcmp(value, "0") == 0) return HugePagePolicy::Never;
  if (std::strcmp(value, "1") == 0) return HugePagePolicy::Always;
  return HugePagePolicy::BySize;
}

bool hugePageHeap() {
#if defined(__GLIBC__) && (__GLIBC__ > 2 || (__GLIBC__ == 2 && __GLIBC_MINOR__ >= 35))
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  return tunables != nullptr && std::strstr(tunables, "glibc.malloc.hugetlb=1") != nullptr;
#else
  return false;
#endif
}

void runAgainWithHugePageHeap(char** argv) {
#if defined(__GLIBC__) && (__GLIBC__ > 2 || (__GLIBC__ == 2 && __GLIBC_MINOR__ >= 35))
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  if (tunables != nullptr && std::strstr(tunables, kHugePageTunable) != nullptr) return;
  if (underValgrind() || !kernelOffersHugePages()) return;
  const std::string before = tunables != nullptr ? tunables : "";
  std::string after = before;
  if (!after.empty()) after += ':';
  after += kHugePageTunable;
  after += "=1";
  if (::setenv("GLIBC_TUNABLES", after.c_str(), 1) != 0) return;
  std::fflush(nullptr);
  ::execv("/proc/self/exe", argv);
  // Not run again: as before.
  if (tunables != nullptr)
    ::setenv("GLIBC_TUNABLES", before.c_str(), 1);
  else
    ::unsetenv("GLIBC_TUNABLES");
#else
  (void)argv;
#endif
}

bool releaseFreeMemory() {
#if defined(__GLIBC__)
  // No mallinfo2() check first: it walks every free block as the trim does, a second walk
  // costing as much on a large level's fragmented heap as it saves on a small one's.
  malloc_trim(0);
  return true;
#else
  return false;
#endif
}

}  // namespace gbsp::tools
