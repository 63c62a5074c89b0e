// make_hostile: writes the inputs that once made a stage grow much faster than the input
// (docs/exit-codes.md, "Growth"), so that tests and benchmarks make them at the size they need
// instead of keeping big files in the tree.
//
//   make_hostile convex N OUT.obj        one closed convex brush of N faces (tangent planes of a
//                                        sphere of radius 1000 at N points spread evenly over it)
//   make_hostile corridor LEGS LENGTH OUT.map
//                                        a zig-zag corridor of LEGS straight legs of LENGTH units,
//                                        open at its far end, a player start at the other: the leak
//                                        runs the whole corridor
//   make_hostile keys N OUT.map          a sealed box whose worldspawn and point entity have N keys each
//   make_hostile far OUT.obj             two unit cubes 1e8 apart; the manifest beside it (OUT.ents.json)
//                                        puts an entity in the open space between them
//
// Output is deterministic: the same arguments write the same bytes.
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "hostile_maps.h"

namespace {

int writeText(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.close();
  if (!out) {
    std::cerr << "make_hostile: cannot write " << path << "\n";
    return 5;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace gbsp::hostile;
  const std::vector<std::string> args(argv + 1, argv + argc);
  auto usage = [] {
    std::cerr << "usage: make_hostile convex N OUT.obj | corridor LEGS LENGTH OUT.map | keys N OUT.map | far OUT.obj\n";
    return 2;
  };
  if (args.empty()) return usage();
  const std::string& mode = args[0];
  if (mode == "convex" && args.size() == 3) {
    const long n = std::atol(args[1].c_str());
    if (n < 8 || n > 2000000) {
      std::cerr << "make_hostile: convex: N must be 8 to 2000000\n";
      return 2;
    }
    const std::string text = convexBrushObj(size_t(n));
    if (text.empty()) {
      std::cerr << "make_hostile: convex: a face is not closed by its neighbours\n";
      return 1;
    }
    return writeText(args[2], text);
  }
  if (mode == "corridor" && args.size() == 4) {
    const long legs = std::atol(args[1].c_str());
    const double length = std::atof(args[2].c_str());
    if (legs < 1 || legs > 100000 || !(length >= 128.0 && length <= 1e6)) {
      std::cerr << "make_hostile: corridor: LEGS must be 1 to 100000 and LENGTH 128 to 1000000\n";
      return 2;
    }
    return writeText(args[3], corridorMap(legs, length));
  }
  if (mode == "keys" && args.size() == 3) {
    const long n = std::atol(args[1].c_str());
    if (n < 1 || n > 10000000) {
      std::cerr << "make_hostile: keys: N must be 1 to 10000000\n";
      return 2;
    }
    return writeText(args[2], keysMap(n));
  }
  if (mode == "far" && args.size() == 2) {
    const std::string& path = args[1];
    const std::string stem =
        path.size() > 4 && path.compare(path.size() - 4, 4, ".obj") == 0 ? path.substr(0, path.size() - 4) : path;
    const int code = writeText(path, farObj());
    return code != 0 ? code : writeText(stem + ".ents.json", farManifest());
  }
  return usage();
}
