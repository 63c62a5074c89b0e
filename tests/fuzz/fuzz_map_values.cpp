// libFuzzer target: the key/values of a Quake .map's entities, from the reader to the entity
// lump. The bytes, cut at each zero byte into key, value, key, value..., are written as the
// quoted strings (with \" and \\ escapes) of three entities: worldspawn and a func_wall, each
// with a box brush, and an info_null point entity, each followed by its own "classname" (which
// wins, being last). The map is read (parseQuakeMap), its entities compiled
// (compileEntities), the lump encoded and decoded again. Only gbsp::Error may be thrown (a
// control byte in a string, an origin that is not three numbers); when the map is accepted,
// every entity of the decoded lump holds exactly the keys given, byte for byte, each once with
// its last value, in the order of their first appearance (as Quake reads an entity).
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

#include "gbsp/entity/manifest.h"
#include "gbsp/formats/quake/quake_map_reader.h"
#include "gbsp/gbspfile/entity_lump.h"

namespace {

using KeyValues = std::vector<std::pair<std::string, std::string>>;

std::string quoted(std::string_view text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

const char* const kBox =
    "{\n( 0 0 0 ) ( 0 1 0 ) ( 0 0 1 ) wall 0 0 0 1 1\n( 64 0 0 ) ( 64 0 1 ) ( 64 1 0 ) wall 0 0 0 1 1\n"
    "( 0 0 0 ) ( 0 0 1 ) ( 1 0 0 ) wall 0 0 0 1 1\n( 0 64 0 ) ( 1 64 0 ) ( 0 64 1 ) wall 0 0 0 1 1\n"
    "( 0 0 0 ) ( 1 0 0 ) ( 0 1 0 ) wall 0 0 0 1 1\n( 0 0 64 ) ( 0 1 64 ) ( 1 0 64 ) wall 0 0 0 1 1\n}\n";

// The keys as Quake keeps them: each once, at its first place, with its last value.
KeyValues lastWins(const KeyValues& given) {
  KeyValues kept;
  std::unordered_map<std::string, size_t> at;
  for (const auto& [key, value] : given) {
    const auto [it, added] = at.try_emplace(key, kept.size());
    if (added)
      kept.emplace_back(key, value);
    else
      kept[it->second].second = value;
  }
  return kept;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  KeyValues given;
  size_t from = 0;
  while (from <= bytes.size() && given.size() < 64) {
    const size_t keyEnd = std::min(bytes.find('\0', from), bytes.size());
    const size_t valueEnd = keyEnd < bytes.size() ? std::min(bytes.find('\0', keyEnd + 1), bytes.size()) : keyEnd;
    given.emplace_back(std::string(bytes.substr(from, keyEnd - from)),
                       std::string(keyEnd < bytes.size() ? bytes.substr(keyEnd + 1, valueEnd - keyEnd - 1) : ""));
    from = valueEnd + 1;
  }
  const char* const classes[3] = {"worldspawn", "func_wall", "info_null"};
  std::string text;
  std::vector<KeyValues> expected;
  for (int e = 0; e < 3; ++e) {
    text += "{\n";
    for (const auto& [key, value] : given) text += quoted(key) + " " + quoted(value) + "\n";
    text += "\"classname\" " + quoted(classes[e]) + "\n";
    if (e < 2) text += kBox;
    text += "}\n";
    KeyValues all = given;
    all.emplace_back("classname", classes[e]);
    expected.push_back(lastWins(all));
  }
  gbsp::Diagnostics diagnostics;
  gbsp::Map map;
  gbsp::entity::EntityLump lump;
  try {
    map = gbsp::parseQuakeMap(text, "fuzz.map", diagnostics);
    gbsp::entity::EntitySources sources;
    sources.map = &map;
    gbsp::entity::ManifestOptions options;
    options.allowUnknownClasses = true;
    lump = gbsp::entity::compileEntities(sources, options, diagnostics);
  } catch (const gbsp::Error&) {
    return 0;  // rejected: a control byte, an origin of a brush entity that is not three numbers, ...
  }
  gbsp::entity::EntityLump decoded;
  if (!gbsp::entity::decodeEntityLump(gbsp::entity::encodeEntityLump(lump), decoded).ok) __builtin_trap();
  if (decoded.entities.size() != 3) __builtin_trap();
  // The lump lists the point entity first, then worldspawn and the func_wall (Map::entities).
  const int order[3] = {2, 0, 1};
  for (int k = 0; k < 3; ++k) {
    const gbsp::entity::Entity& entity = decoded.entities[k];
    const int e = order[k];
    if (entity.classname != classes[e]) __builtin_trap();
    KeyValues keys;
    for (const auto& kv : expected[e]) {
      if (kv.first != "classname") keys.push_back(kv);
    }
    if (entity.keys != keys) __builtin_trap();
  }
  return 0;
}
