#include "common/outputs.h"

#include <sys/stat.h>

#include <cstdlib>
#include <filesystem>

#include "gbsp/model/diagnostics.h"

namespace gbsp::tools {

namespace {

struct Identity {
  bool exists = false;
  dev_t device = 0;
  ino_t inode = 0;
  std::string normalized;
};

std::string normalizedPath(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code error;
  fs::path p(path);
  fs::path folder = p.parent_path();
  if (folder.empty()) folder = ".";
  if (char* real = ::realpath(folder.c_str(), nullptr)) {
    fs::path full = fs::path(real) / p.filename();
    std::free(real);
    return full.lexically_normal().string();
  }
  fs::path absolute = fs::absolute(p, error);
  return (error ? p : absolute).lexically_normal().string();
}

Identity identify(const std::string& path) {
  Identity id;
  struct stat info {};
  if (::stat(path.c_str(), &info) == 0) {
    id.exists = true;
    id.device = info.st_dev;
    id.inode = info.st_ino;
  }
  id.normalized = normalizedPath(path);
  return id;
}

bool sameFile(const Identity& a, const Identity& b) {
  if (a.exists && b.exists) return a.device == b.device && a.inode == b.inode;
  if (a.exists != b.exists) return false;
  return a.normalized == b.normalized;
}

}  // namespace

std::optional<std::string> findPathCollision(const std::vector<RolePath>& inputs,
                                             const std::vector<RolePath>& outputs) {
  std::vector<Identity> inputIds, outputIds;
  for (const RolePath& input : inputs) inputIds.push_back(identify(input.path));
  for (const RolePath& output : outputs) outputIds.push_back(identify(output.path));
  for (size_t o = 0; o < outputs.size(); ++o) {
    for (size_t i = 0; i < inputs.size(); ++i) {
      // An input that does not exist yet is reported by its reader, not here.
      if (outputIds[o].exists && inputIds[i].exists && sameFile(outputIds[o], inputIds[i])) {
        return "the " + outputs[o].role + " '" + outputs[o].path + "' is the same file as the " + inputs[i].role +
               " '" + inputs[i].path + "'; refusing to overwrite an input";
      }
    }
    for (size_t other = 0; other < o; ++other) {
      if (sameFile(outputIds[o], outputIds[other])) {
        return "the " + outputs[o].role + " '" + outputs[o].path + "' is the same file as the " + outputs[other].role +
               " '" + outputs[other].path + "'; every output needs its own file";
      }
    }
  }
  return std::nullopt;
}

void checkOutputDestinations(const std::vector<RolePath>& outputs) {
  for (const RolePath& output : outputs) requireWritableDestination(output.path, output.role.c_str());
}

OutputSet::~OutputSet() {
  files_.clear();  // removes every temporary not renamed
  hold_.reset();   // then a held signal ends the process
}

AtomicFileWriter& OutputSet::create(const std::string& path) {
  if (!hold_) hold_ = std::make_unique<InterruptHold>();
  files_.push_back(std::make_unique<AtomicFileWriter>(path));
  return *files_.back();
}

void OutputSet::add(const std::string& path, std::span<const uint8_t> bytes) {
  AtomicFileWriter& file = create(path);
  file.append(bytes);
  file.finish();
}

void OutputSet::add(const std::string& path, const std::string& text) {
  add(path, std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(text.data()), text.size()));
}

void OutputSet::commit() {
  for (auto& file : files_) file->finish();
  if (hold_ && hold_->pending() != 0) {
    // Interrupted while writing: replace nothing, remove the temporaries, then end as asked.
    files_.clear();
    hold_.reset();
    throw Error(ErrorKind::Io, Diagnostic{Severity::Error, "", 0, "", "interrupted; no output was replaced"});
  }
  for (auto it = files_.rbegin(); it != files_.rend(); ++it) (*it)->publish();
  files_.clear();
  hold_.reset();
}

namespace {
// The .gbsp encoder's byte sink over one of the run's temporary files.
class WriterSink final : public ByteSink {
 public:
  explicit WriterSink(AtomicFileWriter& file) : file_(file) {}
  void append(std::span<const uint8_t> data) override { file_.append(data); }
  void overwrite(uint64_t offset, std::span<const uint8_t> data) override { file_.overwrite(offset, data); }

 private:
  AtomicFileWriter& file_;
};
}  // namespace

uint64_t writeGbsp(AtomicFileWriter& file, const Tree& tree, std::span<const ExtraLump> lumps) {
  WriterSink sink(file);
  const uint64_t bytes = encodeGbsp(tree, lumps, sink);
  file.finish();
  return bytes;
}

}  // namespace gbsp::tools
