// The binary entity lump: deterministic bytes, decode(encode(x)) == x, the canonical manifest
// compiles back to the same bytes, and untrusted bytes never crash the decoder.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "gbsp/entity/canonical.h"
#include "gbsp/entity/manifest.h"
#include "gbsp/gbspfile/entity_lump.h"

using namespace gbsp;
using namespace gbsp::entity;

namespace {

EntityLump knights() {
  const std::string path = std::string(GBSP_SOURCE_DIR) + "/maps/knights/knights.ents.json";
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  Diagnostics diagnostics;
  return compileManifest(path, s.str(), ManifestOptions{}, diagnostics);
}

}  // namespace

TEST(encodeEntityLump, isDeterministicAndDecodesToTheSameLump) {
  const EntityLump lump = knights();
  const std::vector<uint8_t> bytes = encodeEntityLump(lump);
  EXPECT_EQ(bytes, encodeEntityLump(knights()));
  EXPECT_EQ(bytes.size() % 4, 0u);
  EntityLump decoded;
  const DecodeStatus status = decodeEntityLump(bytes, decoded);
  ASSERT_TRUE(status.ok) << status.message;
  EXPECT_EQ(decoded, lump);
}

TEST(encodeEntityLump, startsWithTheDocumentedHeader) {
  EntityLump lump;
  lump.messages.push_back({"Hi", 3});
  const std::vector<uint8_t> bytes = encodeEntityLump(lump);
  // Header (64) + 2 string offsets (8) + "Hi" padded to 4 + one message record (8).
  ASSERT_EQ(bytes.size(), 64u + 8u + 4u + 8u);
  EXPECT_EQ(std::string(bytes.begin(), bytes.begin() + 4), "GENT");
  EXPECT_EQ(bytes[4], 1u);   // version
  EXPECT_EQ(bytes[8], 1u);   // one string
  EXPECT_EQ(bytes[12], 2u);  // of two bytes
  EXPECT_EQ(bytes[16], 1u);  // one message
  EXPECT_EQ(std::string(bytes.begin() + 72, bytes.begin() + 74), "Hi");
  EXPECT_EQ(bytes[76], 0u);  // message name: string 0
  EXPECT_EQ(bytes[80], 3u);  // message id
}

TEST(canonicalManifest, compilesBackToTheSameBytes) {
  const EntityLump lump = knights();
  const std::vector<uint8_t> bytes = encodeEntityLump(lump);
  const std::string json = canonicalManifest(lump);
  Diagnostics diagnostics;
  const EntityLump again = compileManifest("canonical.json", json, ManifestOptions{}, diagnostics);
  EXPECT_EQ(encodeEntityLump(again), bytes);
  EXPECT_EQ(canonicalManifest(again), json);  // a fixed point
}

TEST(canonicalManifest, normalizesOrderSoEquivalentManifestsGiveEqualBytes) {
  const std::string a = R"J({"messages": [{"name": "M2", "id": 2}, {"name": "M1", "id": 1}],
    "entities": [{"classname": "x", "fsm": {"name": "f", "initial": "A",
      "states": [{"name": "A", "exit": "leave", "messages": [{"message": "M2", "action": "two"}, {"message": "M1", "action": "one"}]}, {"name": "B"}],
      "transitions": [{"from": "B", "condition": "q", "to": "A"}, {"from": "A", "condition": "((p))", "to": "B"}]}}]})J";
  const std::string b = R"J({"messages": [{"name": "M1", "id": 1}, {"name": "M2", "id": 2}],
    "entities": [{"classname": "x", "fsm": {"name": "f", "initial": "A",
      "states": [{"name": "A", "exit": "leave", "messages": [{"message": "M1", "action": "one"}, {"message": "M2", "action": "two"}]}, {"name": "B"}],
      "transitions": [{"from": "A", "condition": "p", "to": "B"}, {"from": "B", "condition": "q", "to": "A"}]}}]})J";
  Diagnostics diagnostics;
  EXPECT_EQ(encodeEntityLump(compileManifest("a", a, {}, diagnostics)),
            encodeEntityLump(compileManifest("b", b, {}, diagnostics)));
}

TEST(decodeEntityLump, rejectsEveryTruncatedPrefix) {
  const std::vector<uint8_t> bytes = encodeEntityLump(knights());
  for (size_t size = 0; size < bytes.size(); ++size) {
    EntityLump out;
    const DecodeStatus status = decodeEntityLump(std::span(bytes).first(size), out);
    EXPECT_FALSE(status.ok) << size;
    EXPECT_FALSE(status.message.empty());
  }
}

TEST(decodeEntityLump, survivesEverySingleByteCorruption) {
  const std::vector<uint8_t> bytes = encodeEntityLump(knights());
  size_t rejected = 0;
  for (size_t i = 0; i < bytes.size(); ++i) {
    for (uint8_t value : {uint8_t{0x00}, uint8_t{0xFF}, uint8_t(bytes[i] ^ 0x01)}) {
      if (value == bytes[i]) continue;
      std::vector<uint8_t> copy = bytes;
      copy[i] = value;
      EntityLump out;
      const DecodeStatus status = decodeEntityLump(copy, out);
      if (!status.ok) {
        ++rejected;
        continue;
      }
      // Whatever decodes must print and re-encode without tripping over an index.
      EXPECT_FALSE(canonicalManifest(out).empty());
      for (const StateMachine& m : out.stateMachines) EXPECT_FALSE(stateMachineDot(out, m).empty());
      EXPECT_FALSE(encodeEntityLump(out).empty());
    }
  }
  EXPECT_GT(rejected, bytes.size() / 2);
}

TEST(decodeEntityLump, rejectsAnUndeclaredMessageInAHandler) {
  EntityLump lump = knights();
  std::vector<uint8_t> bytes = encodeEntityLump(lump);
  lump.messages.erase(lump.messages.begin() + 1);  // WeaponsGiven, still handled by the knight
  bytes = encodeEntityLump(lump);
  EntityLump out;
  const DecodeStatus status = decodeEntityLump(bytes, out);
  EXPECT_FALSE(status.ok);
  EXPECT_NE(status.message.find("undeclared message id 2"), std::string::npos) << status.message;
}
