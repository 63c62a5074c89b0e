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

#include <string>
#include <string_view>

#include "gbsp/model/diagnostics.h"
#include "gbsp/model/map.h"

namespace gbsp {

// Parses OBJ text. `fileName` is used in diagnostics. Throws Error(BadInput) with the line
// number on malformed input; warnings (ignored statements, empty objects) go to `diagnostics`.
Map parseObj(std::string_view text, const std::string& fileName, Diagnostics& diagnostics);

// Reads and parses a file; throws Error(Io) when it cannot be read.
Map readObjFile(const std::string& path, Diagnostics& diagnostics);

}  // namespace gbsp
