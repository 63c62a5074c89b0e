// Helpers shared by the oracle tests.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "gbsp/compile/compile.h"
#include "gbsp/formats/map_input.h"
#include "gbsp/verify/verify.h"

namespace gbsp::verifytest {

inline std::vector<std::string> objFiles(const std::string& folder, bool recursive) {
  std::vector<std::string> files;
  std::error_code error;
  if (!std::filesystem::is_directory(folder, error)) return files;
  if (recursive) {
    for (const auto& entry : std::filesystem::recursive_directory_iterator(folder, error)) {
      if (entry.path().extension() == ".obj") files.push_back(entry.path().string());
    }
  } else {
    for (const auto& entry : std::filesystem::directory_iterator(folder, error)) {
      if (entry.path().extension() == ".obj") files.push_back(entry.path().string());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

struct Compiled {
  Map map;
  Tree tree;
};

inline Compiled compile(Map map) {
  Diagnostics diagnostics;
  CompileOutput result = compileMap(map, unmergedOptions(), diagnostics);
  return Compiled{std::move(map), std::move(result.world().tree)};
}

inline Compiled compileFile(const std::string& path) {
  Diagnostics diagnostics;
  return compile(readMapFile(path, InputOptions{}, diagnostics));
}

inline uint64_t count(const VerifyReport& report, ViolationKind kind) {
  return report.violationsByKind[static_cast<size_t>(kind)];
}

}  // namespace gbsp::verifytest
