// libFuzzer target: bspinfo's query input (--query FILE: tools/bspinfo/query_cli.h) on
// arbitrary bytes, answered against a small sealed level compiled once (a room with a pillar,
// a door as model 1, a player start: every kind of query has something to find, the PVS
// included). The bytes go through answerQueryStream as a query file's would. Checks beyond
// "no crash, no sanitizer report, only gbsp::Error": a stream that stops names its line and
// says why; every answer line is a JSON object with a "query" member and no null (a NaN or
// an infinity would print as null).
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <string_view>

#include "bspinfo/query_cli.h"
#include "gbsp/compile/compile.h"
#include "gbsp/formats/quake/quake_map_reader.h"

namespace {

std::string box(int x0, int y0, int z0, int x1, int y1, int z1, const char* texture = "wall") {
  auto p = [](int x, int y, int z) {
    return "( " + std::to_string(x) + " " + std::to_string(y) + " " + std::to_string(z) + " ) ";
  };
  const std::string t = std::string(texture) + " 0 0 0 1 1\n";
  return "{\n" + p(x0, y0, z0) + p(x0, y0 + 1, z0) + p(x0, y0, z0 + 1) + t + p(x1, y0, z0) + p(x1, y0, z0 + 1) +
         p(x1, y0 + 1, z0) + t + p(x0, y0, z0) + p(x0, y0, z0 + 1) + p(x0 + 1, y0, z0) + t + p(x0, y1, z0) +
         p(x0 + 1, y1, z0) + p(x0, y1, z0 + 1) + t + p(x0, y0, z0) + p(x0 + 1, y0, z0) + p(x0, y0 + 1, z0) + t +
         p(x0, y0, z1) + p(x0, y0 + 1, z1) + p(x0 + 1, y0, z1) + t + "}\n";
}

struct Level {
  gbsp::GbspFile file;
  gbsp::Visibility visibility;
  bool hasVisibility = false;
};

const Level& level() {
  static const std::unique_ptr<Level> built = [] {
    const std::string text =
        "{\n\"classname\" \"worldspawn\"\n" + box(-16, -16, -16, 272, 272, 0) + box(-16, -16, 256, 272, 272, 272) +
        box(-16, -16, 0, 0, 272, 256) + box(256, -16, 0, 272, 272, 256) + box(0, -16, 0, 256, 0, 256) +
        box(0, 256, 0, 256, 272, 256) + box(112, 112, 0, 144, 144, 256) + "}\n" + "{\n\"classname\" \"func_door\"\n" +
        box(32, 200, 0, 64, 232, 96) + "}\n" + "{\n\"classname\" \"info_player_start\"\n\"origin\" \"64 64 32\"\n}\n";
    gbsp::Diagnostics diagnostics;
    gbsp::CompileInput input;
    input.map = gbsp::parseQuakeMap(text, "fuzz_query.map", diagnostics);
    gbsp::Context context(&diagnostics);
    const gbsp::CompileOutput output = gbsp::compile(context, std::move(input), gbsp::CompileOptions{});
    auto level = std::make_unique<Level>();
    const std::vector<uint8_t> bytes = gbsp::encodeGbsp(output.world().tree, output.lumps);
    if (!gbsp::decodeGbsp(bytes, level->file).ok) __builtin_trap();
    level->visibility = level->file.visibility;
    level->hasVisibility = !level->visibility.empty();
    if (!level->hasVisibility || level->file.models.empty()) __builtin_trap();  // the level must have both
    return level;
  }();
  return *built;
}

class BytesSource final : public gbsp::tools::QueryByteSource {
 public:
  explicit BytesSource(std::string_view bytes) : bytes_(bytes) {}
  size_t read(char* buffer, size_t size) override {
    // Uneven pieces, so that line ends fall at every place of a read.
    const size_t n = std::min({size, bytes_.size() - at_, size_t(1) + (at_ * 7919) % 4093});
    std::memcpy(buffer, bytes_.data() + at_, n);
    at_ += n;
    return n;
  }

 private:
  std::string_view bytes_;
  size_t at_ = 0;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const Level& built = level();
  BytesSource source(std::string_view(reinterpret_cast<const char*>(data), size));
  gbsp::tools::QueryAnswerer answerer(built.file, built.hasVisibility ? &built.visibility : nullptr);
  std::string answers;
  try {
    const gbsp::tools::QueryStreamStatus status =
        gbsp::tools::answerQueryStream(source, answerer, [&](std::string_view text) { answers.append(text); });
    if (!status.ok && (status.error.empty() || status.line == 0)) __builtin_trap();
  } catch (const gbsp::Error&) {
    return 0;
  }
  size_t from = 0;
  while (from < answers.size()) {
    const size_t end = answers.find('\n', from);
    if (end == std::string::npos) __builtin_trap();  // every answer is a whole line
    const std::string_view line(answers.data() + from, end - from);
    const nlohmann::json answer = nlohmann::json::parse(line, nullptr, false);
    if (!answer.is_object() || !answer.contains("query")) __builtin_trap();
    // No NaN or infinity (printed null); a leaf without a vis cluster is the one null meant.
    std::string numbers(line);
    for (const std::string_view allowed : {"\"cluster\":null", "\"from_cluster\":null", "\"to_cluster\":null"}) {
      for (size_t at; (at = numbers.find(allowed)) != std::string::npos;) numbers.erase(at, allowed.size());
    }
    if (numbers.find("null") != std::string::npos) __builtin_trap();
    from = end + 1;
  }
  return 0;
}
