// Loads a .gbsp with the installed library and prints the back-to-front drawing order from
// an eye, in bspinfo --draw-order's text format: "fragment brush source_polygon" per line.
// usage: draw_order FILE.gbsp X Y Z
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <vector>

#include <gbsp/bsp/traverse.h>
#include <gbsp/gbspfile/gbsp_format.h>

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: draw_order FILE.gbsp X Y Z\n");
    return 2;
  }
  std::ifstream in(argv[1], std::ios::binary);
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  gbsp::GbspFile file;
  const gbsp::DecodeStatus status = gbsp::decodeGbsp(bytes, file);
  if (!status.ok) {
    std::fprintf(stderr, "%s: %s\n", argv[1], status.message.c_str());
    return 3;
  }
  const gbsp::Vec3 eye{std::atof(argv[2]), std::atof(argv[3]), std::atof(argv[4])};
  const gbsp::Tree& tree = file.tree;
  for (uint32_t f : gbsp::drawOrder(tree, eye, gbsp::DrawOrder::BackToFront)) {
    const gbsp::Fragment& fragment = tree.fragments[f];
    const gbsp::SourcePolygon& source = tree.sourcePolygons[fragment.sourcePolygon];
    std::printf("%u %s %u\n", f, tree.brushes[source.brush].name.c_str(), fragment.sourcePolygon);
  }
  return 0;
}
