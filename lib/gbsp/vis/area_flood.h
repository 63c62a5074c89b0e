// The flood of the areas (lib/gbsp/vis/areas.h) over the world's portal graph, as qbsp3 floods
// them: every inside leaf that is not opaque (contentsOpaque: solid, sky, detail, detail_wall)
// and not an areaportal starts an area, in leaf order, that spreads through the portals into
// every such leaf it touches. Areaportal leaves stop it; each records the areas it touches,
// and an areaportal (the brush of a func_areaportal, numbered by its "style" key) joins the two
// areas its leaves touch. The flood is linear in the portals and deterministic.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "gbsp/bsp/tree.h"
#include "gbsp/model/diagnostics.h"
#include "gbsp/model/map.h"
#include "gbsp/portals/portals.h"
#include "gbsp/vis/areas.h"

namespace gbsp {

// The areas of the world `tree` (built from `map`'s brushes, one brush record per brush in
// order), its leaf portals `graph` and its inside leaves (`inside`, SealCheck::inside). Empty
// Areas when the map is neither Quake 2 (Map::quake2) nor holds an areaportal brush. Warns
// (naming the file, the func_areaportal's line and entity) about an areaportal that touches
// fewer than two areas or more than two (the first two are kept), and about areaportal brushes
// of no func_areaportal (they separate areas but join none).
Areas floodAreas(const Tree& tree, const PortalGraph& graph, const std::vector<uint8_t>& inside, const Map& map,
                 Diagnostics& diagnostics);

}  // namespace gbsp
