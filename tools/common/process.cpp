#include "common/process.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <mutex>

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

}  // namespace gbsp::tools
