// The files a tool run writes (docs/exit-codes.md, "Files"): checked against the inputs and
// each other before any work, and committed all together or not at all.
#pragma once

#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "common/process.h"
#include "gbsp/bsp/tree.h"
#include "gbsp/gbspfile/gbsp_format.h"
#include "gbsp/io/file_io.h"

namespace gbsp::tools {

// A path and what it is for in messages ("input", "output (-o)", "depfile (-MF)", ...).
struct RolePath {
  std::string role;
  std::string path;
};

// The first output that is the same file as an input or as another output, as a message
// ("the output (-o) 'm.obj' is the same file as the input 'm.obj'"); nullopt when there is
// none. Existing files are compared by device and inode (so hard links, symlinks and
// different spellings of one path are caught); outputs that do not exist yet are compared by
// their normalized path (the real path of the folder, then the name).
std::optional<std::string> findPathCollision(const std::vector<RolePath>& inputs, const std::vector<RolePath>& outputs);

// Before any work: each output could be written (its folder exists and is writable, the path
// is no folder, device or FIFO); throws Error(Io) naming the first that could not, as the
// write would at the end (docs/exit-codes.md, "Files"). Outputs written only on some outcomes
// (a leak's point file) are not checked here: their failure is reported when they are written.
void checkOutputDestinations(const std::vector<RolePath>& outputs);

// Every output of one run. Each file goes to its own temporary file; commit() flushes every
// one and only then renames them all into place, the first one added (the main output,
// whose time stamp Make looks at) last. If anything fails before, or the object is destroyed
// without commit(), every temporary is removed and every existing output stays as it was.
// SIGINT, SIGTERM and SIGHUP are held from the first temporary until the last rename or
// removal; one that arrived before the renames cancels them (nothing replaced) and ends the
// process once the temporaries are gone.
class OutputSet {
 public:
  OutputSet() = default;
  ~OutputSet();
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;

  AtomicFileWriter& create(const std::string& path);
  void add(const std::string& path, std::span<const uint8_t> bytes);
  void add(const std::string& path, const std::string& text);
  void commit();

 private:
  std::unique_ptr<InterruptHold> hold_;  // made with the first temporary, released last
  std::vector<std::unique_ptr<AtomicFileWriter>> files_;
};

// Encodes a .gbsp file (the tree, then `lumps`) into `file` as it goes, and finishes it;
// returns its size in bytes. The file is committed with the rest of its OutputSet.
uint64_t writeGbsp(AtomicFileWriter& file, const Tree& tree, std::span<const ExtraLump> lumps);

}  // namespace gbsp::tools
