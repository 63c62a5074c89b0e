// File access for the readers and writers. Writes are atomic: the bytes go to a temporary
// file in the destination's folder, are flushed to disk, then renamed over the destination,
// so a failed or interrupted run never leaves a partial file and never harms an existing one.
// SIGINT, SIGTERM and SIGHUP are held back while the temporary file exists and delivered
// once it is renamed or removed.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace gbsp {

// Throw Error(Io) naming the path and the system's reason.
std::string readFileText(const std::string& path);
std::vector<uint8_t> readFileBytes(const std::string& path);
void writeFileAtomically(const std::string& path, std::span<const uint8_t> bytes);
void writeFileAtomically(const std::string& path, const std::string& text);

// The same atomic write for output produced piece by piece (a large .gbsp is streamed, never
// held whole in memory). The temporary file is created by the constructor; commit() flushes
// it and renames it into place; destruction without commit() removes it. Errors throw
// Error(Io) naming `path`.
class AtomicFileWriter {
 public:
  explicit AtomicFileWriter(const std::string& path);
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;

  void append(std::span<const uint8_t> bytes);
  // Writes over bytes already appended (a header completed at the end).
  void overwrite(uint64_t offset, std::span<const uint8_t> bytes);
  void commit();
  uint64_t size() const { return size_; }

 private:
  struct Held;
  [[noreturn]] void fail(const char* what);
  std::string path_, temporary_;
  std::unique_ptr<Held> held_;
  int fd_ = -1;
  uint64_t size_ = 0;
};

}  // namespace gbsp
