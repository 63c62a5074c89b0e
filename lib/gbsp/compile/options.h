// The compiler's options in one place: one struct with the defaults, and one table that
// names each field for the command line, for `-v`, for the provenance lump and for the
// help text. A new option is one field and one row; nothing else repeats it.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "gbsp/bsp/build.h"
#include "gbsp/bsp/chooser.h"

namespace gbsp {

struct CompileOptions {
  // Input shaping.
  bool merge = true;  // merge coplanar adjacent triangles of a brush before partitioning
  bool fill = true;   // remove the fragments nothing visible faces; flag the outside of a sealed level
  bool cut = true;    // fill: cut a fragment partly seen into drawn and hidden pieces (else only whole ones go)
  // fill: treat the sealed pockets no entity reaches like the outside (else keep them as they are)
  bool fillUnreached = true;
  // Add the corners of drawn fragments lying on a drawn neighbour's edge to that edge (lib/gbsp/space/tjunctions.h).
  bool tjunctions = true;
  // Quake 1 brush entities keep the liquid or sky contents their textures give (qbsp's
  // -bmodelcontents); by default they are solid (docs/quake-map.md, Submodels).
  bool bmodelContents = false;
  // Splitter choice (docs/benchmarks.md has what each setting costs and buys).
  std::string chooser = "sampled";
  double splitWeight = SplitWeights{}.split;
  double balanceWeight = SplitWeights{}.balance;
  double coplanarWeight = SplitWeights{}.coplanar;
  double axialBonus = SplitWeights{}.axial;
  uint32_t candidates = SampledChooserConfig{}.candidates;
  uint32_t exhaustiveBelow = SampledChooserConfig{}.exhaustiveBelow;
  uint64_t exhaustiveWork = SampledChooserConfig{}.exhaustiveWork;
  uint32_t scoreSample = SampledChooserConfig{}.scoreSample;
  // Execution (never changes the output).
  uint32_t threads = 0;  // 0: all cores
  // Stages.
  bool verify = false;      // run the exact oracle on the tree (lib/gbsp/verify)
  bool mapEntities = true;  // the geometry source's entities join the manifest's
  bool allowUnknownClasses = false;
  std::string vis = "full";       // the PVS of a sealed level: none, fast or full (lib/gbsp/vis; docs/benchmarks.md)
  uint64_t visLimit = 200000000;  // full vis: the flow's total work (VisOptions::maxFlowSteps)
  // A chooser object to use instead of the one `chooser` names (a program's own, a test's);
  // not an option users set, so not in the table.
  const SplitterChooser* chooserObject = nullptr;
  // What the output keeps (never changes the file). keepPortals false frees
  // CompileOutput::portals after the last stage that reads it (vis), keeping its box, and cuts
  // it without windings when no stage reads them (a level without leak sources: no leak path,
  // no vis); leafVolumes fills CompileOutput::leafVolumes as the portals are cut
  // (PortalOptions::leafVolumes). A program that only writes the file needs neither the graph
  // nor the volumes (bspc: the volumes for --stats-json).
  bool keepPortals = true;
  bool leafVolumes = false;

  SplitWeights weights() const { return {balanceWeight, splitWeight, coplanarWeight, axialBonus}; }
  SampledChooserConfig sampledConfig() const { return {candidates, exhaustiveBelow, exhaustiveWork, scoreSample}; }
};

// One row of the table: a field of CompileOptions and how users see it.
struct CompileOptionSpec {
  using Field = std::variant<bool CompileOptions::*, double CompileOptions::*, uint32_t CompileOptions::*,
                             uint64_t CompileOptions::*, std::string CompileOptions::*>;
  std::string_view name;  // the long option, without dashes ("split-weight")
  Field field;
  std::string_view help;              // for users, without the default (the table adds it)
  std::string_view environment = {};  // an environment variable that may set it, or empty
  // Whether the provenance lump records it: the options that shape the tree do.
  bool inProvenance = true;
  // Numbers: the accepted range. Strings: the accepted values (empty: any).
  double minimum = 0.0;
  double maximum = 1e300;
  std::span<const std::string_view> choices = {};
  // Flags: the option turns the default off ("no-merge") rather than on ("verify").
  bool negated = false;
};

// Every option, in the order help and provenance list them.
std::span<const CompileOptionSpec> compileOptionSpecs();

// The field's value as users read and write it: numbers in their shortest round-trip form,
// flags as "on"/"off".
std::string formatOptionValue(const CompileOptions& options, const CompileOptionSpec& spec);

// The provenance entries of the options that shape the output, in table order.
std::vector<std::pair<std::string, std::string>> provenanceEntries(const CompileOptions& options);

}  // namespace gbsp
