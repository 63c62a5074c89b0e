// bspinfo's point and trace queries (docs/queries.md): --query FILE (- for stdin), one query a
// line, one JSON object a line on stdout; --point X,Y,Z and --trace X1,Y1,Z1 X2,Y2,Z2 for one.
// Also the leaf lines of bspinfo's statistics.
#pragma once

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

#include "gbsp/bsp/stats.h"
#include "gbsp/format/gbsp_format.h"
#include "gbsp/vis/vis.h"

namespace gbsp::tools {

struct QueryOptions {
  std::string queryFile;           // --query FILE ("-": stdin)
  std::string point;               // --point X,Y,Z
  std::vector<std::string> trace;  // --trace X1,Y1,Z1 X2,Y2,Z2
  int64_t model = 0;               // --model N: the model --point and --trace ask (0: the world)
  bool requested() const { return !queryFile.empty() || !point.empty() || !trace.empty(); }
};

void addQueryOptions(CLI::App& app, QueryOptions& options);

// A finite number in full ("+1", "2.5e3"; not "1x", "nan"), and "X,Y,Z": exactly three of
// them, comma-separated. The command line's points (--point, --trace, --draw-order) use these.
bool parseNumber(const std::string& text, double& value);
bool parseTriple(const std::string& text, Vec3& out);

// Answers the queries on stdout, each against the world (model 0) or the model it names
// ("model N" at the end of a line, --model N). Returns the exit code: 0, or 2 for a malformed
// query or a model the file does not have (the message, naming the file and line, on stderr). Throws gbsp::Error (bad
// input) for a file written before format version 3, whose leaves have no contents.
int runQueries(const QueryOptions& options, const std::string& input, const GbspFile& file);

// The file's Visibility lump, decoded (false when it has none). Throws gbsp::Error (bad
// input) naming `input` and what is wrong for a damaged lump.
bool readVisibility(const std::string& input, const GbspFile& file, Visibility& out);

// The statistics' PVS lines: "pvs" in the JSON (mode none without a Visibility lump), a line
// in text.
void addVisStatsJson(nlohmann::ordered_json& json, const std::string& input, const GbspFile& file);
void printVisStatsText(const std::string& input, const GbspFile& file);

// The statistics' leaf lines: "leaves" and "leaves_by_contents" in the JSON, a table in text.
// Nothing for a file before version 3 (its leaves have no contents).
// With the leaf volumes (stats.hasVolumes): each contents' volume, the outside leaves' volume,
// and `volumeBox`, the box the cells are clipped to.
void addLeafStatsJson(nlohmann::ordered_json& json, const GbspFile& file, const TreeStats& stats,
                      const std::optional<Box>& volumeBox);
void printLeafStatsText(const GbspFile& file, const TreeStats& stats, const std::optional<Box>& volumeBox);

// A volume to a thousandth of a cubic unit, -0 as 0 (stable for golden files).
double roundVolume(double v);

}  // namespace gbsp::tools
