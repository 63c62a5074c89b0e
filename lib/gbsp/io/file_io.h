// File access for the readers and writers (docs/exit-codes.md, "Files").
//
// Reads accept regular files only: a FIFO, a device (/dev/zero), a folder or a socket is an
// Error(Io) saying what it is, before a byte is read (a FIFO is opened without blocking).
//
// Writes are atomic: the bytes go to a temporary file in the destination's folder, named
// ".NAME.gbsp-tmp.PID.RANDOM" (RANDOM: 16 hex digits from the system's random source) and
// created with O_CREAT | O_EXCL | O_NOFOLLOW, so a planted file or symlink is never written
// through; it is flushed to disk, then renamed over the destination, so a failed or
// interrupted run never leaves a partial file and never harms an existing one. A destination
// that exists and is not a regular file (a folder, a device, a FIFO) is refused: Error(Io),
// nothing created. Opening a writer first removes the temporaries that dead processes
// (SIGKILL, power loss) left for the same destination: the PID in the name is checked with
// kill(PID, 0).
//
// The library installs no signal handler and blocks no signal: deferring SIGINT, SIGTERM and
// SIGHUP while temporaries exist, and SIGXFSZ, are the tools' business (tools/common).
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace gbsp {

// Throw Error(Io) naming the path and the system's reason (also for a non-regular file).
std::string readFileText(const std::string& path);
std::vector<uint8_t> readFileBytes(const std::string& path);
// The text of a file as consecutive pieces, each of at least `pieceBytes` (the last may be
// shorter) and each but the last ending with '\n' (a line is never cut); none for an empty
// file. The same errors as readFileText. A reader that is done with a piece can free it.
std::vector<std::string> readFileTextInPieces(const std::string& path, size_t pieceBytes);
void writeFileAtomically(const std::string& path, std::span<const uint8_t> bytes);
void writeFileAtomically(const std::string& path, const std::string& text);

// Throws Error(Io) naming `path` when it exists and is not a regular file ("is a folder",
// "is a character device", ...); `role` says what the file is for in the message ("input",
// "output"). Does nothing when the path does not exist.
void requireRegularOrAbsent(const std::string& path, const char* role);
// Throws Error(Io) naming `path` when a file could not be written there: the path is empty or
// ends in '/', it exists and is not a regular file, a part of its folder does not exist or is
// not a folder ("cannot create it: the folder 'no' does not exist"), or the folder is not
// writable. Creates nothing: the tools check every output this way before any work, so a
// typo in an output path costs no compile (docs/exit-codes.md, "Files").
void requireWritableDestination(const std::string& path, const char* role);
// What kind of file `mode` (st_mode) is, for messages: "a folder", "a FIFO", ...
std::string fileKindName(unsigned mode);

// The prefix of every temporary file of destination `path` (".NAME.gbsp-tmp.") and the
// removal of those left by dead processes; returns how many were removed.
std::string temporaryPrefix(const std::string& path);
size_t removeStaleTemporaries(const std::string& path);

// The same atomic write for output produced piece by piece (a large .gbsp is streamed, never
// held whole in memory). The temporary file is created by the constructor; finish() flushes
// and closes it; publish() renames it into place (finishing first when needed); commit() is
// both; destruction before publish() removes it. Several writers let a run commit all its
// outputs or none: finish every one, then publish every one. Errors throw Error(Io) naming
// `path`, and remove the temporary.
class AtomicFileWriter {
 public:
  explicit AtomicFileWriter(const std::string& path);
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;

  void append(std::span<const uint8_t> bytes);
  // Writes over bytes already appended (a header completed at the end).
  void overwrite(uint64_t offset, std::span<const uint8_t> bytes);
  void finish();
  void publish();
  void commit() { publish(); }
  // Removes the temporary now (as the destructor would).
  void abandon();
  uint64_t size() const { return size_; }
  const std::string& path() const { return path_; }
  const std::string& temporaryPath() const { return temporary_; }

 private:
  [[noreturn]] void fail(const char* what);
  std::string path_, temporary_;
  int fd_ = -1;
  bool finished_ = false;
  bool exists_ = false;  // the temporary file exists
  uint64_t size_ = 0;
};

}  // namespace gbsp
