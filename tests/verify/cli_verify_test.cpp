// bspc --verify and bspinfo --verify as a user runs them: exit codes and the report.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <sys/wait.h>
#include <unistd.h>

#include "gbsp/gbspfile/gbsp_format.h"
#include "gbsp/io/file_io.h"
#include "verify_helpers.h"

namespace gbsp {
namespace {

struct ToolRun {
  int exitCode = -1;
  std::string output;  // stdout and stderr
};

ToolRun runTool(const std::string& command) {
  const std::string log =
      (std::filesystem::temp_directory_path() / ("gbsp_verify_cli_" + std::to_string(::getpid()) + ".log")).string();
  const int status = std::system((command + " > " + log + " 2>&1").c_str());
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  std::filesystem::remove(log);
  return ToolRun{WIFEXITED(status) ? WEXITSTATUS(status) : -1, text.str()};
}

std::filesystem::path scratchDir() {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("gbsp_verify_cli_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

TEST(verifyCli, bspcVerifiesBeforeWriting) {
  const std::filesystem::path out = scratchDir() / "hall.gbsp";
  std::filesystem::remove(out);
  const ToolRun r =
      runTool(std::string(BSPC_PATH) + " " + GBSP_SOURCE_DIR + "/maps/hall.obj -o " + out.string() + " --verify");
  EXPECT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("exact oracle"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("0 violations"), std::string::npos) << r.output;
  EXPECT_TRUE(std::filesystem::exists(out));

  const ToolRun info = runTool(std::string(BSPINFO_PATH) + " --verify " + out.string());
  EXPECT_EQ(info.exitCode, 0) << info.output;
  EXPECT_NE(info.output.find("side of ancestors"), std::string::npos) << info.output;
  // A version 2 file keeps the outlines: the area check runs from the file as well.
  EXPECT_EQ(info.output.find("not run"), std::string::npos) << info.output;
  EXPECT_NE(info.output.find("area coverage"), std::string::npos) << info.output;
  std::filesystem::remove_all(out.parent_path());
}

// A file whose tree has its first two-child node's children swapped: bspinfo --verify must
// exit 4 and name the violation, in text and in JSON.
TEST(verifyCli, bspinfoReportsViolationsWithExitCode4) {
  verifytest::Compiled compiled = verifytest::compileFile(std::string(GBSP_SOURCE_DIR) + "/maps/hall.obj");
  for (Node& node : compiled.tree.nodes) {
    if (!isLeaf(node.back) && !isLeaf(node.front)) {
      std::swap(node.back, node.front);
      break;
    }
  }
  const std::filesystem::path bad = scratchDir() / "swapped.gbsp";
  writeFileAtomically(bad.string(), encodeGbsp(compiled.tree));
  const ToolRun text = runTool(std::string(BSPINFO_PATH) + " --verify " + bad.string());
  EXPECT_EQ(text.exitCode, 4) << text.output;
  EXPECT_NE(text.output.find("violation wrong-side node"), std::string::npos) << text.output;
  EXPECT_NE(text.output.find("float"), std::string::npos);
  EXPECT_NE(text.output.find("bspinfo: error: "), std::string::npos) << "every non-zero exit prints an error line\n"
                                                                     << text.output;
  const ToolRun json = runTool(std::string(BSPINFO_PATH) + " --verify --json " + bad.string());
  EXPECT_EQ(json.exitCode, 4) << json.output;
  EXPECT_NE(json.output.find("\"kind\": \"wrong-side\""), std::string::npos) << json.output;
  EXPECT_NE(json.output.find("\"ok\": false"), std::string::npos) << json.output;
  std::filesystem::remove_all(bad.parent_path());
}

// A planted overlap (one fragment stored twice): the oracle on the tree in memory, as bspc
// --verify runs it, and bspinfo --verify on the written file report the same violations,
// the area check included.
TEST(verifyCli, bspinfoRunsTheAreaCheckFromTheFile) {
  verifytest::Compiled compiled = verifytest::compileFile(std::string(GBSP_SOURCE_DIR) + "/maps/hall.obj");
  Tree& tree = compiled.tree;
  const Fragment copy = tree.fragments[0];
  Node& owner = tree.nodes[copy.node];
  ++owner.sameCount;  // fragment 0 is the first of its node's same-facing part
  tree.fragments.insert(tree.fragments.begin() + 1, copy);
  for (uint32_t x = 0; x < tree.nodes.size(); ++x) {
    if (x != copy.node && tree.nodes[x].firstFragment > 0) ++tree.nodes[x].firstFragment;
  }
  const VerifyReport inMemory = verifyTree(tree);
  ASSERT_EQ(verifytest::count(inMemory, ViolationKind::AreaMismatch), 1u) << formatVerifyReport(inMemory);
  const std::filesystem::path bad = scratchDir() / "overlap.gbsp";
  writeFileAtomically(bad.string(), encodeGbsp(tree));
  const ToolRun text = runTool(std::string(BSPINFO_PATH) + " --verify " + bad.string());
  EXPECT_EQ(text.exitCode, 4) << text.output;
  EXPECT_NE(text.output.find("violation area-mismatch"), std::string::npos) << text.output;
  EXPECT_NE(text.output.find(std::to_string(inMemory.totalViolations) + " violations"), std::string::npos)
      << text.output;
  std::filesystem::remove_all(bad.parent_path());
}

}  // namespace
}  // namespace gbsp
