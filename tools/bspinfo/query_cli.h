// bspinfo's point and trace queries (docs/queries.md): --query FILE (- for stdin), one query a
// line, one JSON object a line on stdout; --point X,Y,Z and --trace X1,Y1,Z1 X2,Y2,Z2 for one.
// Also the leaf lines of bspinfo's statistics.
#pragma once

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "gbsp/bsp/stats.h"
#include "gbsp/gbspfile/gbsp_format.h"
#include "gbsp/query/query.h"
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
// query or a model the file does not have (the message, naming the file and line, on stderr).
// Throws gbsp::Error (bad input) for a file written before format version 3, whose leaves
// have no contents, and Error(Io) for a query file that cannot be read or is not a regular
// file (a FIFO, a device: --query - reads a pipe).
int runQueries(const QueryOptions& options, const std::string& input, const GbspFile& file);

// A query line holds at most this many bytes (its line end excluded); a longer one is a
// malformed query (docs/queries.md), so no input makes a line grow without bound.
inline constexpr size_t kMaxQueryLineBytes = 65536;

// The words of a query line: split at the C locale's blanks (space, tab, line feed, vertical
// tab, form feed, carriage return).
std::vector<std::string_view> queryTokens(std::string_view line);

// Answers query lines against one file: `visibility` is its decoded Visibility lump, or null
// when it has none (pvs and visible queries are then an error). Box hulls are built for a
// tree when its first box query comes.
class QueryAnswerer {
 public:
  QueryAnswerer(const GbspFile& file, const Visibility* visibility);
  ~QueryAnswerer();
  QueryAnswerer(const QueryAnswerer&) = delete;
  QueryAnswerer& operator=(const QueryAnswerer&) = delete;

  enum class Outcome { Blank, Answer, Error };
  // Blank: a line of blanks or a comment ('#' first); Answer: `out` holds the answer; Error:
  // `error` says what is wrong with the line.
  Outcome answer(std::string_view line, nlohmann::ordered_json& out, std::string& error);

 private:
  const BoxHulls& hullsOf(const Tree& tree);
  const GbspFile& file_;
  const Visibility* visibility_;
  std::map<const Tree*, BoxHulls> hulls_;
};

// Where query lines come from: read() gives up to `size` bytes, 0 at the end; throws Error(Io).
class QueryByteSource {
 public:
  virtual ~QueryByteSource() = default;
  virtual size_t read(char* buffer, size_t size) = 0;
};

// A query file (a regular file only, checked before a byte is read, without blocking on a
// FIFO), or standard input for an empty path. Throws Error(Io) naming the path.
class FileQuerySource final : public QueryByteSource {
 public:
  explicit FileQuerySource(const std::string& path);
  ~FileQuerySource() override;
  FileQuerySource(const FileQuerySource&) = delete;
  FileQuerySource& operator=(const FileQuerySource&) = delete;
  size_t read(char* buffer, size_t size) override;

 private:
  std::string path_;
  int fd_ = 0;  // standard input unless a file is opened
  bool owned_ = false;
};

struct QueryStreamStatus {
  bool ok = true;
  uint64_t line = 0;  // the malformed line's number (from 1) when !ok
  std::string error;
};

// Answers the lines of `source` in order (a line ends at '\n'; the last one may have no line
// end), handing the answer lines to `emit` a few dozen KiB at a time. Stops at the first
// malformed line or one longer than kMaxQueryLineBytes, after emitting the answers before it.
QueryStreamStatus answerQueryStream(QueryByteSource& source, QueryAnswerer& answerer,
                                    const std::function<void(std::string_view)>& emit);

// The statistics' PVS lines: "pvs" in the JSON (mode none without a Visibility lump), a line
// in text.
void addVisStatsJson(nlohmann::ordered_json& json, const GbspFile& file);
void printVisStatsText(const GbspFile& file);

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
