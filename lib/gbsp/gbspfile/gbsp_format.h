// The .gbsp file, version 4 (docs/gbsp-format.md; versions 1 to 3 are still read): a header, a directory of typed
// lumps (type, element size, offset, size, CRC-32) and the lumps, all little-endian fixed width.
//
// The one codec of the file: GbspFile holds everything a file holds, decoded (the tree, the
// models, the entity lump, the visibility, the provenance, and the lumps of types it does not
// know as bytes); encodeGbsp writes it and decodeGbsp reads it, every lump through its codec
// in this folder (gbsp/gbspfile/entity_lump.h, gbsp/gbspfile/visibility_lump.h, the models
// lump below). The sources are split by direction: gbsp_encode.cpp, gbsp_decode.cpp,
// gbsp_validate.cpp (and entity_lump_*.cpp, visibility_lump_*.cpp).
//
// encodeGbsp is deterministic: the same file gives the same bytes.
// decodeGbsp treats its input as untrusted: every offset, size, count and index is checked
// before use, and a bad file yields a DecodeStatus with a message, never an exception or a
// read out of bounds.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "gbsp/bsp/tree.h"
#include "gbsp/entity/entity_model.h"
#include "gbsp/gbspfile/decode_status.h"
#include "gbsp/vis/areas.h"
#include "gbsp/vis/visibility.h"

namespace gbsp {

inline constexpr uint32_t kGbspVersion = 4;
// The oldest version decodeGbsp still reads (version 1: no outlines, no brush contents;
// versions 1 and 2: no leaf contents, their leaves decode as empty).
inline constexpr uint32_t kGbspOldestReadableVersion = 1;

enum class LumpType : uint32_t {
  Info = 1,
  Planes = 2,
  Nodes = 3,
  Fragments = 4,
  Vertices = 5,
  SourcePolygons = 6,
  Brushes = 7,
  Materials = 8,
  Strings = 9,
  Outlines = 10,             // version 2: per source polygon, its outline's vertex range
  OutlineVertices = 11,      // version 2: the outlines' positions
  BrushContents = 12,        // version 2: per brush, its contents (lib/gbsp/model/contents.h)
  Leaves = 13,               // version 3: per leaf (pre-order), its contents and child slot (version 4: and flags)
  HiddenFragments = 14,      // version 4: fragments nothing visible faces, out of the draw order
  Entities = 16,             // compiled entity lump (docs/gbsp-format.md)
  Provenance = 17,           // tool version and options; skipped by canonical comparisons
  Visibility = 18,           // the potentially visible set as rows per leaf: read from older files, no longer written
  ClusterVisibility = 20,    // the potentially visible set per vis cluster, compressed rows (lib/gbsp/vis)
  Models = 19,               // the submodels of brush entities, each a complete tree (docs/gbsp-format.md)
  Areas = 21,                // Quake 2: the world's areas, per leaf and per areaportal (gbsp/gbspfile/areas_lump.h)
  BrushQuake2Contents = 22,  // Quake 2: per world brush, its content bits as written
};

const char* lumpName(uint32_t type);

// A lump the tree tables do not cover, as bytes: an optional lump encoded (encodeOptionalLumps)
// or one of a type this codec does not know (GbspFile::unknown).
struct ExtraLump {
  uint32_t type = 0;
  uint32_t elementSize = 1;
  std::vector<uint8_t> bytes;
};

// One directory entry as read.
struct LumpInfo {
  uint32_t type = 0;
  uint32_t elementSize = 0;
  uint64_t offset = 0;
  uint64_t size = 0;
  uint32_t checksum = 0;
};

// Where the encoder puts a file: its bytes in order, then the directory once more over its
// place, when every lump's checksum is known.
class ByteSink {
 public:
  virtual ~ByteSink() = default;
  virtual void append(std::span<const uint8_t> bytes) = 0;
  virtual void overwrite(uint64_t offset, std::span<const uint8_t> bytes) = 0;
};

// The container alone: the tree's lumps, then `extra` in the order given. The streaming form
// goes through a 1 MiB buffer and returns the file's size. encodeGbsp(const GbspFile&) is
// this with extra = encodeOptionalLumps(file).
std::vector<uint8_t> encodeGbsp(const Tree& tree, std::span<const ExtraLump> extra = {});
uint64_t encodeGbsp(const Tree& tree, std::span<const ExtraLump> extra, ByteSink& sink);

// Encodes straight into `path`, atomically (lib/gbsp/io): the file is never held in memory.
// Returns its size; throws Error(Io) naming the path.
uint64_t writeGbspFile(const std::string& path, const Tree& tree, std::span<const ExtraLump> extra = {});

// Submodel::entity when the model belongs to no entity of the entity lump.
inline constexpr uint32_t kNoModelEntity = 0xFFFFFFFFu;

// A brush entity's model (a door, a lift, a trigger): a complete tree of its own, in
// coordinates relative to `origin`. The world is model 0 (the file's tree); the models lump
// holds models 1, 2, ... in order.
struct Submodel {
  uint32_t entity = kNoModelEntity;  // index into the entity lump's entities
  Vec3 origin;                       // the entity's origin; the tree's coordinates are relative to it
  Tree tree;
};

// The models lump (type 19, element size 1): the submodels in order, each tree encoded as a
// complete .gbsp file of the current version without optional lumps (docs/gbsp-format.md).
ExtraLump encodeModelsLump(std::span<const Submodel> models);

// Everything a .gbsp file holds, decoded.
struct GbspFile {
  uint32_t version = kGbspVersion;  // as read (encodeGbsp writes kGbspVersion)
  Tree tree;                        // the world, model 0
  // The models lump (type 19), decoded and validated like the file's own tree: model k + 1
  // is models[k]. Empty: no models lump.
  std::vector<Submodel> models;
  std::optional<entity::EntityLump> entities;  // the entity lump (type 16), when the file has one
  // The potentially visible set: the cluster visibility lump (type 20), or the leaf rows of
  // an older file (type 18) decoded into clusters; mode None when the file has neither.
  Visibility visibility;
  // The areas lump (type 21): the world's Quake 2 areas; empty without the lump.
  Areas areas;
  // The brush content bits lump (type 22): per brush of the world's tree its Quake 2 content
  // bits (decodeGbsp also sets them in tree.brushes[i].quake2Contents); empty without the lump.
  std::vector<uint32_t> brushQuake2Contents;
  // The provenance lump's text (type 17: "key=value" lines, provenanceText), when present.
  std::optional<std::string> provenance;
  std::vector<ExtraLump> unknown;  // the lumps of types this codec does not know, in file order
  std::vector<LumpInfo> lumps;     // the directory as read, in file order
};

// One model of a decoded file, as a reader walks them all in one loop: model 0 is the world
// (the file's tree, origin (0, 0, 0), no entity index), model k + 1 is file.models[k].
struct ModelView {
  uint32_t index = 0;
  const Tree* tree = nullptr;
  Vec3 origin;
  uint32_t entity = kNoModelEntity;
};

// Every model of `file`, the world first; the views point into `file`.
std::vector<ModelView> fileModels(const GbspFile& file);

// The optional lumps of `file` in the order encodeGbsp writes them: entities, cluster
// visibility, models, areas, brush content bits, provenance, then the unknown lumps in their order. The tree is not
// read (the compiler encodes these beside a tree it streams to its output).
std::vector<ExtraLump> encodeOptionalLumps(const GbspFile& file);

// The whole file. Deterministic; decodeGbsp(encodeGbsp(f)) gives f back (the version the
// current one, the leaf rows of an old file as a cluster visibility lump).
std::vector<uint8_t> encodeGbsp(const GbspFile& file);
uint64_t encodeGbsp(const GbspFile& file, ByteSink& sink);

// The file's bytes without what varies between runs of the same command (the provenance
// lump): two files compiled from the same input with the same options have the same
// canonical bytes (bspinfo --canonical).
std::vector<uint8_t> canonicalBytes(const GbspFile& file);

// The provenance lump's text: one "key=value" line per entry, in the order given.
std::string provenanceText(const std::vector<std::pair<std::string, std::string>>& entries);

// Decodes every lump: the tree, then the optional lumps through their codecs (a failure names
// the lump: "lump cluster_visibility (type 20): ..."; the entity lump's own messages start
// "entity lump: "). A known optional lump appears once (the two visibility lumps count as
// one) with element size 1.
DecodeStatus decodeGbsp(std::span<const uint8_t> bytes, GbspFile& out);

// The checks decodeGbsp runs once every tree lump is parsed, over the tree: finite values,
// every index and range inside its table, the nodes a tree rooted at node 0 whose children
// come after their parents, the leaf records naming the tree's empty child slots in
// pre-order, the hidden fragments in node order. The first failure is the status. A file
// decodeGbsp returned passes (its submodels were checked when they were decoded).
DecodeStatus validateGbsp(const GbspFile& file);

// The tree's links, as validateGbsp checks them and the oracle (lib/gbsp/verify) reports
// them: one walk from node 0 in pre-order (back subtree first) that follows each node once.
enum class LinkIssueKind : uint8_t {
  NotPreOrder,        // `node` is met at pre-order `position`, not at its own index
  ChildOutOfRange,    // `child` is not a node index
  ChildReachedTwice,  // `child` was met already (a cycle or a shared subtree); the link is not followed
  ChildBeforeParent,  // `child` has a lower index than its parent (the link is followed)
  Unreachable,        // `node` is not met from the root
};

struct LinkIssue {
  LinkIssueKind kind = LinkIssueKind::NotPreOrder;
  uint32_t node = kNoNode;   // the node met (Unreachable: the node never met)
  uint32_t child = kNoNode;  // the child link at fault
  bool front = false;        // which link of `node` it is
  uint32_t position = 0;     // NotPreOrder: where the walk met the node
};

// What the walk followed: the nodes in the order met, and per node the links followed
// (kNoNode for a leaf or a link not followed), its parent and where it was met (kNoNode for
// a node never met).
struct TreeLinks {
  std::vector<uint32_t> order;
  std::vector<uint32_t> back, front, parent, entry;
};

// Walks the links of `nodes`, calling `onIssue` for each issue in the order met (the
// unreachable nodes last, by index); the walk stops when it returns false. Fills `links`
// when given. Returns true when there was no issue.
bool walkTreeLinks(std::span<const Node> nodes, TreeLinks* links, const std::function<bool(const LinkIssue&)>& onIssue);

// Reads and decodes the .gbsp file at `path`: one call for a game or a tool. Never throws; a
// file that cannot be read gives a status naming the path and the system's reason, a file
// that does not decode gives "PATH: " and the decoder's message.
DecodeStatus readGbspFile(const std::string& path, GbspFile& out);

}  // namespace gbsp
