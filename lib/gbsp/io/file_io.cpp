#include "gbsp/io/file_io.h"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string_view>

#include "gbsp/model/diagnostics.h"

namespace gbsp {

namespace {

[[noreturn]] void ioError(const std::string& path, const std::string& what) {
  throw Error(ErrorKind::Io, Diagnostic{Severity::Error, path, 0, "", what});
}

// Reads the whole file into a byte container (std::vector<uint8_t> or std::string). Only a
// regular file is read: it is opened without blocking (a FIFO would otherwise wait for a
// writer forever) and checked with fstat before a byte is read, then read straight into a
// buffer of its size (a 400 MB map is then never copied while the buffer grows); a file that
// grew while being read goes on into one that doubles.
// Opens a regular file for reading (see readWhole), setting `info`; throws Error(Io).
int openRegularFile(const std::string& path, struct stat& info) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) ioError(path, std::string("cannot open: ") + std::strerror(errno));
  if (::fstat(fd, &info) != 0) {
    const int saved = errno;
    ::close(fd);
    ioError(path, std::string("cannot read: ") + std::strerror(saved));
  }
  if (!S_ISREG(info.st_mode)) {
    ::close(fd);
    ioError(path, "is " + fileKindName(info.st_mode) + ", not a regular file (only regular files are read)");
  }
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags >= 0) ::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK);
  return fd;
}

template <typename Bytes>
Bytes readWhole(const std::string& path) {
  struct stat info {};
  const int fd = openRegularFile(path, info);
  auto fail = [&](const char* what) {
    const int saved = errno;
    ::close(fd);
    ioError(path, std::string(what) + std::strerror(saved));
  };
  Bytes bytes;
  // One byte more than the size, so the read that finds the end needs no growth.
  if (info.st_size > 0) bytes.resize(static_cast<size_t>(info.st_size) + 1);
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

// The folder part of `path` ("." when none) and the name part.
std::string folderOf(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

std::string nameOf(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

std::string joinPath(const std::string& folder, const std::string& name) {
  if (folder == ".") return name;
  if (!folder.empty() && folder.back() == '/') return folder + name;
  return folder + "/" + name;
}

// Throws Error(Io) for `path` naming the first part of `folder`, as the path spells it, that
// does not exist or is not a folder; returns when every part is a folder.
void requireFolderChain(const std::string& path, const std::string& folder) {
  for (size_t slash = folder.find('/', 1);; slash = folder.find('/', slash + 1)) {
    const std::string part = folder.substr(0, slash);
    struct stat info {};
    if (::stat(part.c_str(), &info) != 0) {
      if (errno == ENOENT) ioError(path, "cannot create it: the folder '" + part + "' does not exist");
      return;
    }
    if (!S_ISDIR(info.st_mode)) {
      ioError(path, "cannot create it: '" + part + "' is " + fileKindName(info.st_mode) + ", not a folder");
    }
    if (slash == std::string::npos) return;
  }
}

std::string randomHex() {
  uint8_t bytes[8] = {};
  size_t got = 0;
  while (got < sizeof bytes) {
    const ssize_t n = ::getrandom(bytes + got, sizeof bytes - got, 0);
    if (n < 0) {
      if (errno == EINTR) continue;
      break;
    }
    got += static_cast<size_t>(n);
  }
  if (got < sizeof bytes) {
    // No random source: still unpredictable enough to defeat a planted name, and O_EXCL
    // refuses whatever exists.
    struct timespec now {};
    ::clock_gettime(CLOCK_MONOTONIC, &now);
    uint64_t mix = uint64_t(now.tv_nsec) * 0x9e3779b97f4a7c15ull ^ uint64_t(now.tv_sec) ^ uint64_t(::getpid()) << 32;
    for (int i = 0; i < 8; ++i) bytes[i] ^= uint8_t(mix >> (8 * i));
  }
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string hex;
  for (uint8_t b : bytes) {
    hex += kDigits[b >> 4];
    hex += kDigits[b & 15];
  }
  return hex;
}

}  // namespace

std::string fileKindName(unsigned mode) {
  if (S_ISDIR(mode)) return "a folder";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISFIFO(mode)) return "a FIFO (named pipe)";
  if (S_ISSOCK(mode)) return "a socket";
  if (S_ISLNK(mode)) return "a symbolic link";
  if (S_ISREG(mode)) return "a regular file";
  return "not a regular file";
}

void requireRegularOrAbsent(const std::string& path, const char* role) {
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) return;
  if (!S_ISREG(info.st_mode)) {
    ioError(path, std::string("the ") + role + " is " + fileKindName(info.st_mode) +
                      ", not a regular file; refusing to replace it (write to a regular file or a new path)");
  }
}

void requireWritableDestination(const std::string& path, const char* role) {
  if (path.empty()) ioError(path, std::string("the ") + role + " path is empty");
  if (path.back() == '/') ioError(path, std::string("the ") + role + " path names a folder, not a file");
  requireRegularOrAbsent(path, role);
  const std::string folder = folderOf(path);
  requireFolderChain(path, folder);
  if (::access(folder.c_str(), W_OK | X_OK) != 0 && (errno == EACCES || errno == EROFS || errno == EPERM)) {
    ioError(path, "cannot create it: the folder '" + folder + "' is not writable: " + std::strerror(errno));
  }
}

std::vector<uint8_t> readFileBytes(const std::string& path) { return readWhole<std::vector<uint8_t>>(path); }

std::string readFileText(const std::string& path) { return readWhole<std::string>(path); }

std::vector<std::string> readFileTextInPieces(const std::string& path, size_t pieceBytes) {
  struct stat info {};
  const int fd = openRegularFile(path, info);
  pieceBytes = std::max<size_t>(pieceBytes, 1);
  std::vector<std::string> pieces;
  std::string current;  // the text after the last piece's end
  // The last '\n' in `current`, found in each read's new bytes alone: a file of one long line
  // is then scanned once, not once per read.
  size_t lastNewline = std::string::npos;
  std::string buffer(std::max<size_t>(pieceBytes, size_t(1) << 16), '\0');
  for (;;) {
    const ssize_t got = ::read(fd, buffer.data(), buffer.size());
    if (got < 0) {
      if (errno == EINTR) continue;
      const int saved = errno;
      ::close(fd);
      ioError(path, std::string("cannot read: ") + std::strerror(saved));
    }
    if (got == 0) break;
    const std::string_view added(buffer.data(), size_t(got));
    if (const size_t at = added.rfind('\n'); at != std::string_view::npos) lastNewline = current.size() + at;
    current.append(added);
    if (current.size() < pieceBytes || lastNewline == std::string::npos) continue;  // a long line goes on
    pieces.emplace_back(current, 0, lastNewline + 1);
    current.erase(0, lastNewline + 1);
    lastNewline = std::string::npos;  // the rest holds no '\n': it followed the last one
  }
  ::close(fd);
  if (!current.empty()) pieces.push_back(std::move(current));
  return pieces;
}

std::string temporaryPrefix(const std::string& path) { return "." + nameOf(path) + ".gbsp-tmp."; }

size_t removeStaleTemporaries(const std::string& path) {
  const std::string folder = folderOf(path);
  const std::string prefix = temporaryPrefix(path);
  DIR* dir = ::opendir(folder.c_str());
  if (!dir) return 0;
  size_t removed = 0;
  while (const dirent* entry = ::readdir(dir)) {
    const std::string name = entry->d_name;
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    // ".NAME.gbsp-tmp.PID.RANDOM": the PID, then one dot and 16 hex digits.
    const std::string rest = name.substr(prefix.size());
    const size_t dot = rest.find('.');
    if (dot == std::string::npos || dot == 0 || dot > 10 || rest.size() - dot - 1 != 16) continue;
    if (!std::all_of(rest.begin(), rest.begin() + long(dot), [](char c) { return c >= '0' && c <= '9'; })) continue;
    if (!std::all_of(rest.begin() + long(dot) + 1, rest.end(),
                     [](char c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'); })) {
      continue;
    }
    const long pid = std::strtol(rest.substr(0, dot).c_str(), nullptr, 10);
    if (pid <= 0 || pid == long(::getpid())) continue;
    if (::kill(pid_t(pid), 0) == 0 || errno != ESRCH) continue;  // alive (or not ours to judge)
    const std::string full = joinPath(folder, name);
    struct stat info {};
    if (::lstat(full.c_str(), &info) != 0 || !(S_ISREG(info.st_mode) || S_ISLNK(info.st_mode))) continue;
    if (::unlink(full.c_str()) == 0) ++removed;
  }
  ::closedir(dir);
  return removed;
}

AtomicFileWriter::AtomicFileWriter(const std::string& path) : path_(path) {
  if (path_.empty()) ioError(path_, "the output path is empty");
  if (path_.back() == '/') ioError(path_, "the output path names a folder, not a file");
  requireRegularOrAbsent(path_, "output");
  removeStaleTemporaries(path_);
  const std::string folder = folderOf(path_);
  // A fresh name each try: O_EXCL refuses a name that exists, whatever it is.
  for (int attempt = 0; attempt < 8; ++attempt) {
    temporary_ = joinPath(folder, temporaryPrefix(path_) + std::to_string(::getpid()) + "." + randomHex());
    fd_ = ::open(temporary_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
    if (fd_ >= 0 || errno != EEXIST) break;
  }
  if (fd_ < 0) {
    const int error = errno;
    if (error == ENOENT || error == ENOTDIR) requireFolderChain(path_, folder);
    ioError(path_, "cannot create a temporary file in the folder '" + folder + "': " + std::strerror(error));
  }
  exists_ = true;
}

AtomicFileWriter::~AtomicFileWriter() { abandon(); }

void AtomicFileWriter::abandon() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (exists_) ::unlink(temporary_.c_str());
  exists_ = false;
}

void AtomicFileWriter::fail(const char* what) {
  const int saved = errno;
  abandon();
  ioError(path_, std::string(what) + std::strerror(saved));
}

void AtomicFileWriter::append(std::span<const uint8_t> bytes) {
  if (fd_ < 0) {
    errno = EBADF;
    fail("cannot write: ");
  }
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
  if (fd_ < 0) {
    errno = EBADF;
    fail("cannot write: ");
  }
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

void AtomicFileWriter::finish() {
  if (finished_) return;
  if (!exists_) {
    errno = EBADF;
    fail("cannot write: ");
  }
  if (::fsync(fd_) != 0) fail("cannot flush to disk: ");
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) fail("cannot close: ");
  finished_ = true;
}

void AtomicFileWriter::publish() {
  finish();
  // The destination may have become a folder or a device since the writer was made.
  try {
    requireRegularOrAbsent(path_, "output");
  } catch (...) {
    abandon();
    throw;
  }
  if (::rename(temporary_.c_str(), path_.c_str()) != 0) fail("cannot rename the temporary file into place: ");
  exists_ = false;
  // The rename itself reaches the disk with the folder's entry.
  const int folder = ::open(folderOf(path_).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (folder >= 0) {
    ::fsync(folder);
    ::close(folder);
  }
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
