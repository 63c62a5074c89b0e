// Reads a compiled map and asks its tree two questions: what is at a point, and where a
// segment from it first runs into something solid.
// usage: query_map FILE.gbsp X Y Z X2 Y2 Z2
#include <cstdio>
#include <cstdlib>
#include <string_view>

#include <gbsp/gbspfile/gbsp_format.h>
#include <gbsp/model/contents.h>
#include <gbsp/query/query.h>

namespace {

// 17 significant digits read back to the same double; adding 0.0 prints -0 as 0.
void printVector(const char* name, const gbsp::Vec3& v) {
  std::printf(" %s=%.17g,%.17g,%.17g", name, v.x + 0.0, v.y + 0.0, v.z + 0.0);
}

void printContents(uint32_t contents) {
  const std::string_view name = gbsp::contentsName(contents);
  std::printf(" contents=%.*s", int(name.size()), name.data());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 8) {
    std::fprintf(stderr, "usage: query_map FILE.gbsp X Y Z X2 Y2 Z2\n");
    return 2;
  }
  gbsp::GbspFile file;
  const gbsp::DecodeStatus status = gbsp::readGbspFile(argv[1], file);
  if (!status.ok) {
    std::fprintf(stderr, "query_map: %s\n", status.message.c_str());  // names the file and what is wrong
    return 3;
  }
  const gbsp::Vec3 start{std::atof(argv[2]), std::atof(argv[3]), std::atof(argv[4])};
  const gbsp::Vec3 end{std::atof(argv[5]), std::atof(argv[6]), std::atof(argv[7])};

  const gbsp::PointContents point = gbsp::pointContents(file.tree, start);
  std::printf("point leaf=%u", point.leaf);
  printContents(point.contents);
  std::printf("\n");

  const gbsp::TraceResult trace = gbsp::traceLine(file.tree, start, end);
  std::printf("trace fraction=%.17g", trace.fraction);
  printVector("end", trace.end);
  std::printf(" hit=%d", trace.hit ? 1 : 0);
  printVector("normal", trace.normal);
  std::printf(" dist=%.17g leaf=%u", trace.distance + 0.0, trace.leaf);
  printContents(trace.contents);
  std::printf(" start_solid=%d all_solid=%d\n", trace.startSolid ? 1 : 0, trace.allSolid ? 1 : 0);
  return 0;
}
