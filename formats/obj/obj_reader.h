// Wavefront OBJ brushes: each `o` object (or each `g` group when the file has no `o`) is one
// brush and keeps its name; `usemtl` gives the material of the faces that follow; `vt` and
// `vn` become per-vertex attributes; faces keep all their vertices (never triangulated).
//
// Why a reader of our own: OpenMesh's OBJ reader merges the whole file into one mesh and
// drops `o`/`g` names, and tinyobjloader triangulates by default and reports errors as a text
// blob without a stable line number per problem. Brushes need the object boundaries, the
// polygons as drawn, and errors a user can act on ("map.obj:118: ..."), so we parse the few
// statements that matter ourselves.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

#include "gbsp/model/diagnostics.h"
#include "gbsp/model/map.h"

namespace gbsp {

// The bytes of text one task of the reader parses: the text is cut after the first line end
// past each multiple of it.
inline constexpr size_t kObjChunkBytes = size_t(1) << 20;

struct ObjOptions {
  unsigned threads = 0;  // the reader's tasks run on at most this many threads; 0: one per core
  size_t chunkBytes = kObjChunkBytes;
};

// Parses OBJ text. `fileName` is used in diagnostics. Throws Error(BadInput) with the line
// number on malformed input; warnings (ignored statements, empty objects) go to `diagnostics`.
// The text is parsed in chunks of whole lines in parallel; the map, the warnings and the
// error (the first failing line's) are the same for any thread count and chunk size.
Map parseObj(std::string_view text, const std::string& fileName, Diagnostics& diagnostics,
             const ObjOptions& options = {});

// Reads and parses a file; throws Error(Io) when it cannot be read.
Map readObjFile(const std::string& path, Diagnostics& diagnostics, const ObjOptions& options = {});

}  // namespace gbsp
