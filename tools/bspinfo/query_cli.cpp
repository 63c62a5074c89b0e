// bspinfo --query / --point / --trace (tools/bspinfo/query_cli.h, docs/queries.md).
#include "bspinfo/query_cli.h"

#include <fmt/format.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <map>

#include "common/process.h"
#include "common/tool_common.h"
#include "gbsp/io/file_io.h"
#include "gbsp/model/contents.h"
#include "gbsp/model/diagnostics.h"
#include "gbsp/query/query.h"
#include "gbsp/vis/areas.h"

namespace gbsp::tools {

bool parseNumber(const std::string& text, double& value) {
  const char* begin = text.data();
  const char* end = begin + text.size();
  if (begin != end && *begin == '+') ++begin;  // from_chars takes no '+'
  const auto [ptr, error] = std::from_chars(begin, end, value);
  return error == std::errc() && ptr == end && std::isfinite(value);
}

// "X,Y,Z": exactly three finite numbers.
bool parseTriple(const std::string& text, Vec3& out) {
  std::vector<std::string> items;
  size_t from = 0;
  for (;;) {
    const size_t comma = text.find(',', from);
    items.push_back(text.substr(from, comma == std::string::npos ? std::string::npos : comma - from));
    if (comma == std::string::npos) break;
    from = comma + 1;
  }
  if (items.size() != 3) return false;
  return parseNumber(items[0], out.x) && parseNumber(items[1], out.y) && parseNumber(items[2], out.z);
}

namespace {

using nlohmann::ordered_json;

ordered_json vec(const Vec3& v) {
  auto clean = [](double x) { return x == 0.0 ? 0.0 : x; };  // -0 as 0
  return ordered_json::array({clean(v.x), clean(v.y), clean(v.z)});
}

ordered_json pointJson(const Tree& tree, const Vec3& p) {
  const PointContents r = pointContents(tree, p);
  ordered_json json{{"query", "point"}, {"contents", std::string(contentsName(r.contents))}, {"leaf", r.leaf}};
  // Only in a filled level: the leaf is part of the void around it (docs/queries.md).
  if (r.leaf < tree.leaves.size() && tree.leaves[r.leaf].outside) json["outside"] = true;
  return json;
}

// A world point's Quake 2 facts, from the optional lumps: its area (the areas lump) and the raw
// content bits of the brushes holding it (the brush content bits lump, as "0x..." hex).
void addWorldPointFacts(ordered_json& json, const GbspFile& file, const Vec3& p) {
  if (!file.areas.empty()) json["area"] = file.areas.areaOfLeaf(json["leaf"].get<uint32_t>());
  if (!file.brushQuake2Contents.empty()) {
    json["quake2_contents"] = fmt::format("0x{:x}", quake2ContentsAt(file.tree, p, file.tree.epsilon));
  }
}

ordered_json traceJson(const char* kind, const TraceResult& r) {
  return ordered_json{{"query", kind},
                      {"fraction", r.fraction},
                      {"end", vec(r.end)},
                      {"hit", r.hit},
                      {"normal", vec(r.normal)},
                      {"dist", r.distance == 0.0 ? 0.0 : r.distance},
                      {"contents", std::string(contentsName(r.contents))},
                      {"leaf", r.leaf},
                      {"start_solid", r.startSolid},
                      {"all_solid", r.allSolid}};
}

// The tree of model `model` (0: the world), or null with `error` naming what the file has.
const Tree* modelTree(const GbspFile& file, int64_t model, std::string& error) {
  if (model == 0) return &file.tree;
  if (model > 0 && uint64_t(model) <= file.models.size()) return &file.models[size_t(model - 1)].tree;
  error = file.models.empty() ? fmt::format("model {} does not exist: the file has only model 0 (the world)", model)
                              : fmt::format("model {} does not exist: the file has models 0 (the world) to {}", model,
                                            file.models.size());
  return nullptr;
}

// The leaves visible from the leaf holding `p` (none for a leaf without a row: solid, sky,
// or reached by the outside).
ordered_json pvsJson(const Tree& tree, const Visibility& vis, const Vec3& p) {
  const uint32_t leaf = pointContents(tree, p).leaf;
  const bool inside = vis.hasRow(leaf);
  const std::vector<uint32_t> leaves = inside ? vis.visibleLeaves(leaf) : std::vector<uint32_t>{};
  const std::vector<uint32_t> clusters = inside ? vis.visibleClusters(vis.cluster(leaf)) : std::vector<uint32_t>{};
  return ordered_json{{"query", "pvs"},
                      {"leaf", leaf},
                      {"inside", inside},
                      {"cluster", inside ? ordered_json(vis.cluster(leaf)) : ordered_json(nullptr)},
                      {"mode", std::string(visModeName(vis.mode))},
                      {"count", leaves.size()},
                      {"leaves", leaves},
                      {"cluster_count", clusters.size()},
                      {"clusters", clusters}};
}

ordered_json clusterJson(const Visibility& vis, uint32_t leaf) {
  return vis.hasRow(leaf) ? ordered_json(vis.cluster(leaf)) : ordered_json(nullptr);
}

ordered_json visibleJson(const Tree& tree, const Visibility& vis, const Vec3& from, const Vec3& to) {
  const uint32_t a = pointContents(tree, from).leaf, b = pointContents(tree, to).leaf;
  return ordered_json{{"query", "visible"}, {"visible", vis.visible(a, b)},        {"from_leaf", a},
                      {"to_leaf", b},       {"from_cluster", clusterJson(vis, a)}, {"to_cluster", clusterJson(vis, b)}};
}

}  // namespace

std::vector<std::string_view> queryTokens(std::string_view line) {
  // The blanks of the C locale: a line of form feeds, vertical tabs or carriage returns alone
  // (a CR CR LF line end) is blank.
  constexpr std::string_view kBlanks = " \t\n\v\f\r";
  std::vector<std::string_view> tokens;
  for (size_t at = line.find_first_not_of(kBlanks); at != std::string_view::npos;
       at = line.find_first_not_of(kBlanks, at)) {
    const size_t end = std::min(line.find_first_of(kBlanks, at), line.size());
    tokens.push_back(line.substr(at, end - at));
    at = end;
  }
  return tokens;
}

QueryAnswerer::QueryAnswerer(const GbspFile& file, const Visibility* visibility)
    : file_(file), visibility_(visibility) {}

QueryAnswerer::~QueryAnswerer() = default;

const BoxHulls& QueryAnswerer::hullsOf(const Tree& tree) {
  auto [at, added] = hulls_.try_emplace(&tree);
  if (added) at->second = buildBoxHulls(tree);
  return at->second;
}

QueryAnswerer::Outcome QueryAnswerer::answer(std::string_view line, ordered_json& out, std::string& error) {
  std::vector<std::string_view> words = queryTokens(line);
  if (words.empty() || words[0][0] == '#') return Outcome::Blank;  // blank or a comment
  const GbspFile& file = file_;
  const Visibility* vis = visibility_;
  std::vector<std::string> tokens(words.begin(), words.end());
  // An optional trailing "model N": the model to ask (0, the world, when absent).
  const Tree* chosen = &file.tree;
  int64_t model = 0;
  if (tokens.size() >= 2 && tokens[tokens.size() - 2] == "model") {
    const std::string& number = tokens.back();
    const auto [end, status] = std::from_chars(number.data(), number.data() + number.size(), model);
    if (status != std::errc() || end != number.data() + number.size()) {
      error = "'model " + printableExcerpt(number) + "': the model is not a whole number";
      return Outcome::Error;
    }
    if (!(chosen = modelTree(file, model, error))) return Outcome::Error;
    tokens.resize(tokens.size() - 2);
    if (tokens.empty()) {
      error = "'model N' names the model a query asks; it follows a query (point, trace, box, pvs or visible)";
      return Outcome::Error;
    }
  }
  const Tree& tree = *chosen;
  const std::string kind = tokens[0];
  size_t expected = 0;
  if (kind == "point")
    expected = 3;
  else if (kind == "trace")
    expected = 6;
  else if (kind == "box")
    expected = 12;
  else if (kind == "pvs")
    expected = 3;
  else if (kind == "visible")
    expected = 6;
  else {
    error = "unknown query '" + printableExcerpt(kind) + "' (expected point, trace, box, pvs or visible)";
    return Outcome::Error;
  }
  if (tokens.size() != expected + 1) {
    error = fmt::format("'{}' takes {} numbers, found {}", kind, expected, tokens.size() - 1);
    return Outcome::Error;
  }
  std::vector<double> numbers(expected);
  for (size_t i = 0; i < expected; ++i) {
    if (!parseNumber(tokens[i + 1], numbers[i])) {
      error = "'" + printableExcerpt(tokens[i + 1]) + "' is not a finite number";
      return Outcome::Error;
    }
  }
  auto v = [&](size_t i) { return Vec3{numbers[i], numbers[i + 1], numbers[i + 2]}; };
  if ((kind == "pvs" || kind == "visible") && model != 0) {
    error = "'" + kind + "' asks the world's potentially visible set: it takes no model";
    return Outcome::Error;
  }
  if ((kind == "pvs" || kind == "visible") && !vis) {
    error = "'" + kind +
            "' needs the potentially visible set, and the file has no visibility lump (bspc stores one for a "
            "sealed level unless --vis none)";
    return Outcome::Error;
  }
  if (kind == "point") {
    out = pointJson(tree, v(0));
    if (model == 0) addWorldPointFacts(out, file, v(0));
  } else if (kind == "pvs")
    out = pvsJson(tree, *vis, v(0));
  else if (kind == "visible")
    out = visibleJson(tree, *vis, v(0), v(3));
  else if (kind == "trace")
    out = traceJson("trace", traceLine(tree, v(0), v(3)));
  else {
    const Vec3 mins = v(0), maxs = v(3);
    if (mins.x > maxs.x || mins.y > maxs.y || mins.z > maxs.z) {
      error = "box minimum is above its maximum on some axis";
      return Outcome::Error;
    }
    out = traceJson("box", traceBox(tree, hullsOf(tree), mins, maxs, v(6), v(9)));
  }
  if (model != 0) out["model"] = model;
  return Outcome::Answer;
}

void addQueryOptions(CLI::App& app, QueryOptions& options) {
  app.add_option("--query", options.queryFile,
                 "answer the point/trace/box queries in FILE (- for stdin), one JSON line each (docs/queries.md)")
      ->type_name("FILE");
  app.add_option("--point", options.point, "print the contents of the leaf holding X,Y,Z as JSON")->type_name("X,Y,Z");
  app.add_option("--trace", options.trace, "trace the segment X1,Y1,Z1 X2,Y2,Z2 and print the result as JSON")
      ->expected(2)
      ->type_name("A B");
  app.add_option("--model", options.model, "with --point or --trace: ask model N (0, the default, is the world)")
      ->type_name("N");
}

int runQueries(const QueryOptions& options, const std::string& input, const GbspFile& file) {
  if (file.version < 3) {
    throwInputError(input, 0, "",
                    "a version " + std::to_string(file.version) +
                        " file has no leaf contents (format version 3 added them); compile the map again to query it");
  }
  std::string modelError;
  const Tree* chosen = modelTree(file, options.model, modelError);
  if (!chosen) {
    printStderr("bspinfo: error: {}: --model: {}\n", input, modelError);
    return kExitUsage;
  }
  const Tree& tree = *chosen;
  auto withModel = [&](ordered_json answer) {
    if (options.model != 0) answer["model"] = options.model;
    return answer;
  };
  if (!options.point.empty()) {
    Vec3 p;
    if (!parseTriple(options.point, p)) {
      printStderr("bspinfo: error: --point: expects X,Y,Z (three finite numbers), found '{}'\n",
                  printableExcerpt(options.point));
      return kExitUsage;
    }
    ordered_json answer = pointJson(tree, p);
    if (options.model == 0) addWorldPointFacts(answer, file, p);
    fmt::print("{}\n", withModel(std::move(answer)).dump());
  }
  if (!options.trace.empty()) {
    Vec3 a, b;
    if (options.trace.size() != 2 || !parseTriple(options.trace[0], a) || !parseTriple(options.trace[1], b)) {
      printStderr("bspinfo: error: --trace: expects X1,Y1,Z1 X2,Y2,Z2 (two points of three finite numbers)\n");
      return kExitUsage;
    }
    fmt::print("{}\n", withModel(traceJson("trace", traceLine(tree, a, b))).dump());
  }
  if (options.queryFile.empty()) return kExitSuccess;
  const bool fromStdin = options.queryFile == "-";
  const std::string name = fromStdin ? "standard input" : options.queryFile;
  FileQuerySource source(fromStdin ? std::string() : options.queryFile);
  QueryAnswerer answerer(file, file.visibility.empty() ? nullptr : &file.visibility);
  const QueryStreamStatus status = answerQueryStream(
      source, answerer, [](std::string_view text) { std::fwrite(text.data(), 1, text.size(), stdout); });
  if (!status.ok) {
    printStderr("bspinfo: error: {}:{}: {}\n", name, status.line, status.error);
    return kExitUsage;
  }
  return kExitSuccess;
}

FileQuerySource::FileQuerySource(const std::string& path) : path_(path.empty() ? "standard input" : path) {
  if (path.empty()) return;  // standard input: a pipe or a terminal is what it is for
  // Opened without blocking (a FIFO without a writer would wait forever) and checked before a
  // byte is read: only a regular file is read, as every input (docs/exit-codes.md, "Files").
  fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd_ < 0) {
    throw Error(ErrorKind::Io, Diagnostic{Severity::Error, path, 0, "",
                                          std::string("cannot open the query file: ") + std::strerror(errno)});
  }
  struct stat info {};
  std::string problem;
  if (::fstat(fd_, &info) != 0) {
    problem = std::string("cannot read the query file: ") + std::strerror(errno);
  } else if (!S_ISREG(info.st_mode)) {
    problem = "the query file is " + fileKindName(info.st_mode) +
              ", not a regular file (only regular files are read; --query - reads a pipe)";
  }
  if (!problem.empty()) {
    ::close(fd_);
    throw Error(ErrorKind::Io, Diagnostic{Severity::Error, path, 0, "", problem});
  }
  const int flags = ::fcntl(fd_, F_GETFL);
  if (flags >= 0) ::fcntl(fd_, F_SETFL, flags & ~O_NONBLOCK);
  owned_ = true;
}

FileQuerySource::~FileQuerySource() {
  if (owned_) ::close(fd_);
}

size_t FileQuerySource::read(char* buffer, size_t size) {
  for (;;) {
    const ssize_t got = ::read(fd_, buffer, size);
    if (got >= 0) return static_cast<size_t>(got);
    if (errno == EINTR) continue;
    throw Error(ErrorKind::Io, Diagnostic{Severity::Error, path_, 0, "",
                                          std::string("cannot read the query file: ") + std::strerror(errno)});
  }
}

QueryStreamStatus answerQueryStream(QueryByteSource& source, QueryAnswerer& answerer,
                                    const std::function<void(std::string_view)>& emit) {
  QueryStreamStatus status;
  std::string line, out;
  std::vector<char> buffer(size_t(1) << 16);
  size_t at = 0, filled = 0;
  bool end = false;
  // Answers the line held in `line`; false at a malformed one (the answers before it emitted).
  auto answerLine = [&]() {
    ++status.line;
    ordered_json answer;
    switch (answerer.answer(line, answer, status.error)) {
      case QueryAnswerer::Outcome::Blank:
        return true;
      case QueryAnswerer::Outcome::Error:
        status.ok = false;
        return false;
      case QueryAnswerer::Outcome::Answer:
        break;
    }
    out += answer.dump();
    out += '\n';
    if (out.size() > (size_t(1) << 16)) {
      emit(out);
      out.clear();
    }
    return true;
  };
  while (status.ok) {
    if (at == filled) {
      if (end) break;
      filled = source.read(buffer.data(), buffer.size());
      at = 0;
      if (filled == 0) {
        end = true;
        if (!line.empty()) answerLine();  // a last line without a line end
        break;
      }
    }
    const char* begin = buffer.data() + at;
    const char* newline = static_cast<const char*>(std::memchr(begin, '\n', filled - at));
    const size_t take = newline ? size_t(newline - begin) : filled - at;
    if (line.size() + take > kMaxQueryLineBytes) {
      ++status.line;
      status.ok = false;
      status.error = fmt::format("the line is longer than {} bytes (the limit for a query line)", kMaxQueryLineBytes);
      break;
    }
    line.append(begin, take);
    at += take;
    if (!newline) continue;
    ++at;  // the line end
    if (!answerLine()) break;
    line.clear();
  }
  if (!out.empty()) emit(out);
  return status;
}

void addVisStatsJson(ordered_json& json, const GbspFile& file) {
  const Visibility& vis = file.visibility;
  const VisStats stats = visibilityStats(vis);
  json["pvs"] = {{"mode", std::string(visModeName(vis.mode))},
                 {"leaves_with_vis", stats.leavesWithVis},
                 {"clusters", stats.clusters},
                 {"average_visible_leaves", std::round(stats.averageVisible * 1e6) / 1e6},
                 {"max_visible_leaves", stats.maxVisible},
                 {"average_visible_clusters", std::round(stats.averageVisibleClusters * 1e6) / 1e6},
                 {"max_visible_clusters", stats.maxVisibleClusters}};
}

void printVisStatsText(const GbspFile& file) {
  const Visibility& vis = file.visibility;
  if (vis.empty()) {
    fmt::print("pvs                  none\n");
    return;
  }
  const VisStats stats = visibilityStats(vis);
  fmt::print(
      "pvs                  {}: {} leaves in {} clusters, {:.1f} leaves ({:.1f} clusters) visible on average, "
      "{} at most\n",
      visModeName(vis.mode), stats.leavesWithVis, stats.clusters, stats.averageVisible, stats.averageVisibleClusters,
      stats.maxVisible);
}

double roundVolume(double v) {
  const double r = std::round(v * 1e3) / 1e3;
  return r == 0.0 ? 0.0 : r;
}

void addLeafStatsJson(ordered_json& json, const GbspFile& file, const TreeStats& stats,
                      const std::optional<Box>& volumeBox) {
  if (file.version < 3) return;
  json["leaves"] = stats.leaves;
  json["outside_leaves"] = stats.outsideLeaves;
  ordered_json list = ordered_json::array();
  for (const TreeStats::LeafContentsCount& c : stats.leavesByContents) {
    ordered_json item{{"contents", std::string(contentsName(c.contents))}, {"leaves", c.leaves}};
    if (stats.hasVolumes) item["volume"] = roundVolume(c.volume);
    list.push_back(std::move(item));
  }
  json["leaves_by_contents"] = list;
  if (stats.hasVolumes && volumeBox) {
    json["outside_volume"] = roundVolume(stats.outsideVolume);
    json["volume_box"] = {{"min", vec(volumeBox->min)}, {"max", vec(volumeBox->max)}};
  }
}

void printLeafStatsText(const GbspFile& file, const TreeStats& stats, const std::optional<Box>& volumeBox) {
  if (file.version < 3) return;
  const bool volumes = stats.hasVolumes && volumeBox;
  fmt::print("leaves               {}{}\n", stats.leaves, volumes ? " (count, volume)" : "");
  auto volume = [&](double v) { return volumes ? fmt::format("  {:>16.1f}", roundVolume(v)) : std::string(); };
  if (stats.outsideLeaves) {
    fmt::print("  outside  {:>9}{} (the void around the sealed level)\n", stats.outsideLeaves,
               volume(stats.outsideVolume));
  }
  for (const TreeStats::LeafContentsCount& c : stats.leavesByContents) {
    fmt::print("  {:<8} {:>9}{}\n", contentsName(c.contents), c.leaves, volume(c.volume));
  }
  if (volumes) {
    const Vec3 &lo = volumeBox->min, &hi = volumeBox->max;
    fmt::print(
        "  volumes: the leaves' cells clipped to the box ({:.3f} {:.3f} {:.3f}) to ({:.3f} {:.3f} {:.3f}), the "
        "level's bounds with a margin\n",
        lo.x, lo.y, lo.z, hi.x, hi.y, hi.z);
  }
}

}  // namespace gbsp::tools
