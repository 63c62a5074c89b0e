#include "io/file_io.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "map/diagnostics.h"

namespace gbsp {

namespace {

[[noreturn]] void ioError(const std::string& path, const std::string& what) {
  throw Error(ErrorKind::Io, Diagnostic{Severity::Error, path, 0, "", what});
}

// Holds back the interrupting signals for its lifetime, for the whole process: while a
// temporary file exists, SIGINT, SIGTERM and SIGHUP (on whichever thread they arrive) are
// only recorded; once the file is renamed or removed the previous handlers come back and the
// first recorded signal is raised again, so the process still ends as the user asked.
// The recorded signal is the one process-wide datum here; the tools write files one at a time.
volatile sig_atomic_t gDeferredSignal = 0;

extern "C" void deferSignal(int signal) {
  if (gDeferredSignal == 0) gDeferredSignal = signal;
}

class SignalHold {
 public:
  SignalHold() {
    gDeferredSignal = 0;
    struct sigaction action {};
    action.sa_handler = deferSignal;
    sigemptyset(&action.sa_mask);
    for (int i = 0; i < kCount; ++i) sigaction(kSignals[i], &action, &previous_[i]);
  }
  ~SignalHold() {
    for (int i = 0; i < kCount; ++i) sigaction(kSignals[i], &previous_[i], nullptr);
    const int pending = gDeferredSignal;
    gDeferredSignal = 0;
    if (pending != 0) ::raise(pending);
  }
  SignalHold(const SignalHold&) = delete;
  SignalHold& operator=(const SignalHold&) = delete;

 private:
  static constexpr int kCount = 3;
  static constexpr int kSignals[kCount] = {SIGINT, SIGTERM, SIGHUP};
  struct sigaction previous_[kCount];
};

// Reads the whole file into a byte container (std::vector<uint8_t> or std::string). A
// regular file is read straight into a buffer of its size (a 400 MB map is then never copied
// while the buffer grows); anything else, and a file that grew, into one that doubles.
template <typename Bytes>
Bytes readWhole(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) ioError(path, std::string("cannot open: ") + std::strerror(errno));
  auto fail = [&](const char* what) {
    const int saved = errno;
    ::close(fd);
    ioError(path, std::string(what) + std::strerror(saved));
  };
  struct stat info {};
  if (::fstat(fd, &info) != 0) fail("cannot read: ");
  Bytes bytes;
  // One byte more than the size, so the read that finds the end needs no growth.
  if (S_ISREG(info.st_mode) && info.st_size > 0) bytes.resize(static_cast<size_t>(info.st_size) + 1);
  size_t used = 0;
  for (;;) {
    if (used == bytes.size()) bytes.resize(std::max<size_t>(bytes.size() * 2, size_t(1) << 16));
    const ssize_t got = ::read(fd, reinterpret_cast<uint8_t*>(bytes.data()) + used, bytes.size() - used);
    if (got < 0) {
      if (errno == EINTR) continue;
      fail("cannot read: ");
    }
    if (got == 0) break;
    used += static_cast<size_t>(got);
  }
  ::close(fd);
  bytes.resize(used);
  return bytes;
}

}  // namespace

std::vector<uint8_t> readFileBytes(const std::string& path) { return readWhole<std::vector<uint8_t>>(path); }

std::string readFileText(const std::string& path) { return readWhole<std::string>(path); }

struct AtomicFileWriter::Held {
  SignalHold hold;  // from before the temporary file exists until after it is gone or renamed
};

AtomicFileWriter::AtomicFileWriter(const std::string& path)
    : path_(path), temporary_(path + ".tmp." + std::to_string(::getpid())), held_(std::make_unique<Held>()) {
  fd_ = ::open(temporary_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    const int saved = errno;
    held_.reset();
    ioError(path_, std::string("cannot create a temporary file beside it: ") + std::strerror(saved));
  }
}

AtomicFileWriter::~AtomicFileWriter() {
  if (fd_ >= 0) {
    ::close(fd_);
    ::unlink(temporary_.c_str());
  }
}

void AtomicFileWriter::fail(const char* what) {
  const int saved = errno;
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  ::unlink(temporary_.c_str());
  held_.reset();
  ioError(path_, std::string(what) + std::strerror(saved));
}

void AtomicFileWriter::append(std::span<const uint8_t> bytes) {
  size_t written = 0;
  while (written < bytes.size()) {
    const ssize_t n = ::write(fd_, bytes.data() + written, bytes.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("cannot write: ");
    }
    written += static_cast<size_t>(n);
  }
  size_ += bytes.size();
}

void AtomicFileWriter::overwrite(uint64_t offset, std::span<const uint8_t> bytes) {
  size_t written = 0;
  while (written < bytes.size()) {
    const ssize_t n = ::pwrite(fd_, bytes.data() + written, bytes.size() - written, off_t(offset + written));
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("cannot write: ");
    }
    written += static_cast<size_t>(n);
  }
}

void AtomicFileWriter::commit() {
  if (::fsync(fd_) != 0) fail("cannot flush to disk: ");
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) {
    const int saved = errno;
    ::unlink(temporary_.c_str());
    held_.reset();
    ioError(path_, std::string("cannot close: ") + std::strerror(saved));
  }
  if (::rename(temporary_.c_str(), path_.c_str()) != 0) {
    const int saved = errno;
    ::unlink(temporary_.c_str());
    held_.reset();
    ioError(path_, std::string("cannot rename the temporary file into place: ") + std::strerror(saved));
  }
  held_.reset();
}

void writeFileAtomically(const std::string& path, std::span<const uint8_t> bytes) {
  AtomicFileWriter file(path);
  file.append(bytes);
  file.commit();
}

void writeFileAtomically(const std::string& path, const std::string& text) {
  writeFileAtomically(path, std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(text.data()), text.size()));
}

}  // namespace gbsp
