#include "gbsp/compile/options.h"

#include "gbsp/model/diagnostics.h"

#include <type_traits>

namespace gbsp {

namespace {

constexpr std::string_view kVisModes[] = {"none", "fast", "full"};

const CompileOptionSpec kSpecs[] = {
    {"chooser", &CompileOptions::chooser,
     "how each node's splitting plane is picked: sampled (every plane scored on small nodes, a sample of "
     "candidates on large ones), exhaustive (every plane scored on every node; slow on large maps) or first "
     "(the node's first polygon; a baseline)",
     "GBSP_CHOOSER", true, 0.0, 0.0, chooserNames()},
    {"split-weight", &CompileOptions::splitWeight,
     "cost of each polygon a candidate plane would split; higher gives fewer splits", "GBSP_SPLIT_WEIGHT"},
    {"balance-weight", &CompileOptions::balanceWeight,
     "cost of the difference between the polygons behind and in front of a candidate plane; higher gives a "
     "shallower tree",
     "GBSP_BALANCE_WEIGHT"},
    {"coplanar-weight", &CompileOptions::coplanarWeight, "reward for each polygon lying on a candidate plane"},
    {"axial-bonus", &CompileOptions::axialBonus, "reward for a candidate plane perpendicular to an axis"},
    {"candidates", &CompileOptions::candidates, "sampled chooser: planes scored at a large node", {}, true, 1.0, 1e6},
    {"exhaustive-below", &CompileOptions::exhaustiveBelow,
     "sampled chooser: nodes with at most this many distinct planes score all of them"},
    {"exhaustive-work", &CompileOptions::exhaustiveWork,
     "sampled chooser: nodes where distinct planes times polygons is at most this also score all planes "
     "(0: never)"},
    {"score-sample", &CompileOptions::scoreSample,
     "sampled chooser: nodes with more polygons score candidates against this many of them (0: all)"},
    {"no-merge",
     &CompileOptions::merge,
     "keep input triangles as they are instead of merging the coplanar neighbours of a brush into polygons",
     {},
     true,
     0.0,
     0.0,
     {},
     true},
    {"no-fill",
     &CompileOptions::fill,
     "keep every fragment: the ones buried in solids or facing only the void outside a sealed level are "
     "otherwise left out of the draw order (docs/gbsp-format.md, hidden fragments)",
     {},
     true,
     0.0,
     0.0,
     {},
     true},
    {"no-cut",
     &CompileOptions::cut,
     "hide fragments only whole: a fragment part of which is seen stays whole in the draw order (fewer, larger "
     "polygons) instead of being cut into drawn and hidden pieces",
     {},
     true,
     0.0,
     0.0,
     {},
     true},
    {"bmodel-contents", &CompileOptions::bmodelContents,
     "Quake 1 brush entities (func_wall, func_door, ...) keep the water, slime, lava or sky contents their "
     "textures give instead of being solid, as qbsp's -bmodelcontents (docs/quake-map.md, Submodels)"},
    {"no-fill-unreached",
     &CompileOptions::fillUnreached,
     "keep the sealed pockets no entity reaches as they are (drawn, not in the PVS) instead of filling them "
     "like the outside of the level (docs/cli.md, Leaks)",
     {},
     true,
     0.0,
     0.0,
     {},
     true},
    {"no-tjunc",
     &CompileOptions::tjunctions,
     "leave T-junctions: a corner of a drawn fragment lying in the middle of a neighbour's edge is otherwise "
     "added to that edge too, so neighbours share their edges exactly and a renderer draws no cracks between them",
     {},
     true,
     0.0,
     0.0,
     {},
     true},
    {"threads",
     &CompileOptions::threads,
     "worker threads (0: all cores); the output never depends on it",
     {},
     false,
     0.0,
     1024.0},
    {"verify",
     &CompileOptions::verify,
     "check the tree with the exact oracle before writing (docs/verify.md); a violation gives exit 4 and "
     "nothing is written",
     {},
     false},
    {"no-map-entities",
     &CompileOptions::mapEntities,
     "leave out the entities of the geometry source (glTF node extras, OBJ entity comments)",
     {},
     false,
     0.0,
     0.0,
     {},
     true},
    {"vis", &CompileOptions::vis,
     "the potentially visible set of a sealed level's clusters, stored in the file: full (the portal flow "
     "with separating planes), fast (a portal flood: looser, quicker) or none",
     "GBSP_VIS", true, 0.0, 0.0, kVisModes},
    {"vis-limit",
     &CompileOptions::visLimit,
     "full vis: the most work the portal flow may do, in clusters entered by its chains in all (0: no limit); "
     "past it the level gets the fast mode's sets, with a warning",
     {},
     true,
     0.0,
     1e12},
    {"allow-unknown-classes",
     &CompileOptions::allowUnknownClasses,
     "accept entity classnames that no declared plugin class provides",
     {},
     false},
};

}  // namespace

std::span<const CompileOptionSpec> compileOptionSpecs() { return kSpecs; }

std::string formatOptionValue(const CompileOptions& options, const CompileOptionSpec& spec) {
  return std::visit(
      [&](auto field) -> std::string {
        const auto& value = options.*field;
        using T = std::decay_t<decltype(value)>;
        if constexpr (std::is_same_v<T, bool>) {
          return value ? "on" : "off";
        } else if constexpr (std::is_same_v<T, double>) {
          return formatNumber(value);
        } else if constexpr (std::is_same_v<T, std::string>) {
          return value;
        } else {
          return std::to_string(value);
        }
      },
      spec.field);
}

std::vector<std::pair<std::string, std::string>> provenanceEntries(const CompileOptions& options) {
  std::vector<std::pair<std::string, std::string>> entries;
  for (const CompileOptionSpec& spec : compileOptionSpecs()) {
    if (!spec.inProvenance) continue;
    // The flag "no-merge" is recorded as what it sets: "merge=on|off".
    const std::string_view key = spec.negated ? spec.name.substr(3) : spec.name;
    entries.emplace_back(std::string(key), formatOptionValue(options, spec));
  }
  return entries;
}

}  // namespace gbsp
