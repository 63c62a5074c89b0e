#include "bspinfo/bspinfo_options.h"

#include <memory>

#include "common/tool_common.h"

namespace gbsp::tools {

namespace {

// Options that cannot go together, or that do nothing without another, are usage errors
// (docs/cli.md): stdout carries one output, and an option for another output is not silently
// ignored.
void checkCombinations(const CLI::App& app, const BspinfoOptions& options) {
  const auto given = [&](const char* name) { return app.count(name) > 0; };
  // What prints on stdout, in the order the error names them. --fsm NAME --dot is one output
  // (the state machine's DOT), so --dot counts as the tree's DOT only without --fsm.
  std::vector<std::string> stdoutOutputs;
  if (given("--draw-order")) stdoutOutputs.push_back("--draw-order");
  if (given("--verify")) stdoutOutputs.push_back("--verify");
  if (given("--entities")) stdoutOutputs.push_back("--entities");
  if (given("--fsm")) stdoutOutputs.push_back("--fsm");
  if (given("--dot") && !given("--fsm")) stdoutOutputs.push_back("--dot");
  if (given("--canonical")) stdoutOutputs.push_back("--canonical");
  if (options.canonicalDump == "-") stdoutOutputs.push_back("--canonical-dump -");
  for (const char* query : {"--query", "--point", "--trace"}) {  // answered together: one output
    if (given(query)) {
      stdoutOutputs.push_back(query);
      break;
    }
  }
  if (stdoutOutputs.size() > 1) {
    throw CLI::ValidationError(stdoutOutputs[0] + " and " + stdoutOutputs[1] +
                               " both print on standard output; ask for one at a time");
  }
  const std::string output = stdoutOutputs.empty() ? "" : stdoutOutputs[0];
  const bool statistics = output.empty() && options.outputs().empty();
  // An option that shapes one output needs that output.
  const auto needs = [&](const char* option, bool present, const std::string& what) {
    if (given(option) && !present) throw CLI::ValidationError(std::string(option) + " needs " + what);
  };
  needs("--svg-cut", given("--svg"), "--svg (it sets the picture's cut height)");
  needs("--svg-leaves", given("--svg"), "--svg (it draws the leaves in the picture)");
  needs("--gltf-leaves", given("--export-gltf"), "--export-gltf (it adds the leaves to the export)");
  needs("--pointfile", given("--svg") || given("--export-gltf") || given("--html"),
        "--svg, --export-gltf or --html (it draws the leak there)");
  needs("--front-to-back", given("--draw-order"), "--draw-order");
  needs("--dot-levels", output == "--dot", "--dot (the tree; --fsm draws a whole state machine)");
  needs("--model", given("--point") || given("--trace"), "--point or --trace (a --query line names its model itself)");
  // The output asked for instead of the statistics.
  const std::string other = !output.empty()          ? output
                            : given("--svg")         ? "--svg"
                            : given("--export-gltf") ? "--export-gltf"
                            : given("--html")        ? "--html"
                                                     : "--canonical-dump";
  if (given("--top") && !statistics) {
    throw CLI::ValidationError("--top and " + other +
                               " cannot go together: --top applies to the statistics, which are printed only when "
                               "no other output is asked for");
  }
  if (given("--json") && !statistics && output != "--draw-order" && output != "--verify") {
    throw CLI::ValidationError("--json and " + other +
                               " cannot go together: --json applies to the statistics, --draw-order and --verify" +
                               (output == "--entities" ? " (--entities prints JSON already)" : ""));
  }
}

// --help for users: an option's value is shown by its placeholder alone (FILE, N, X,Y,Z), never
// with the parser's type, validator or captured default (`INT:NONNEGATIVE=-1`, `{false}`);
// the descriptions say what the defaults are.
class HelpFormatter : public CLI::Formatter {
 public:
  std::string make_option_opts(const CLI::Option* option) const override {
    if (option->get_type_size() == 0 || option->get_type_name().empty()) return "";
    return " " + option->get_type_name();
  }
};

}  // namespace

Vec3 parseEye(const std::string& text) {
  // Exactly three comma-separated finite numbers: "1,2,3," and "" are errors.
  Vec3 eye;
  if (!parseTriple(text, eye)) {
    throw CLI::ValidationError("--draw-order", "expects X,Y,Z (three finite numbers), found '" + text + "'");
  }
  return eye;
}

void addBspinfoOptions(CLI::App& app, BspinfoOptions& options) {
  app.option_defaults()->always_capture_default();
  app.formatter(std::make_shared<HelpFormatter>());
  app.footer(kExitCodeHelp);
  app.set_version_flag("--version", std::string("bspinfo (gbsp) ") + GBSP_VERSION);
  app.add_option("file", options.input, "the .gbsp file to read")->required()->type_name("");
  app.add_flag("--json", options.json, "print JSON on stdout (with a schema_version)");
  app.add_flag("--verify", options.verify,
               "check the tree with the exact oracle (docs/verify.md); exit 4 on any violation");
  app.add_option("--draw-order", options.eye, "print the back-to-front drawing order seen from the point X,Y,Z")
      ->type_name("X,Y,Z");
  app.add_flag("--front-to-back", options.frontToBack, "with --draw-order: nearest polygons first");
  app.add_option("--top", options.top, "how many of the most split brushes to list (default 10)")->type_name("N");
  app.add_flag("--canonical", options.canonical,
               "print the SHA-256 of the canonical bytes (the file without its provenance lump)");
  app.add_option("--canonical-dump", options.canonicalDump, "write the canonical bytes to FILE (- for stdout)")
      ->type_name("FILE");
  app.add_option("--svg", options.svg, "write a top-down SVG of the partition to FILE")->type_name("FILE");
  app.add_option("--svg-cut", options.svgCut,
                 "with --svg: leave out fragments wholly above height Z (default: 16 above the player start, else "
                 "halfway up the map)")
      ->default_str("16 above the player start, else halfway up")
      ->type_name("Z");
  app.add_option("--svg-leaves", options.svgLeaves,
                 "with --svg: draw each leaf's cross-section at the cut under the plan, filled by its contents or by "
                 "how many leaves it sees (visible: needs a visibility lump)")
      ->type_name("contents|visible");
  app.add_flag("--dot", options.dot, "print the top levels of the tree as Graphviz DOT");
  app.add_option("--dot-levels", options.dotLevels, "with --dot: how many levels below the root to draw (default 4)")
      ->type_name("N");
  app.add_option("--export-gltf", options.gltf, "write the fragments coloured by node to FILE (.gltf or .glb)")
      ->type_name("FILE");
  app.add_flag("--gltf-leaves", options.gltfLeaves,
               "with --export-gltf: add the cells of the leaves neither empty nor solid (water, slime, lava, sky, "
               "clip and the other kinds) as translucent meshes, one node per contents");
  app.add_option("--html", options.html,
                 "write the level viewer to FILE: one self-contained page drawing the level in 3D (WebGL; "
                 "docs/viewer.md)")
      ->type_name("FILE");
  app.add_option("--pointfile", options.pointfile,
                 "with --svg, --export-gltf or --html: draw the leak path of FILE (the .pts file bspc writes for a "
                 "leak; --html finds one beside a level written with --allow-leak)")
      ->type_name("FILE");
  app.add_flag("--entities", options.entities, "print the entity lump as JSON (the canonical form of its manifest)");
  app.add_option("--fsm", options.fsm,
                 "print state machine NAME of the entity lump as Graphviz DOT (with or without --dot)")
      ->type_name("NAME");
  addQueryOptions(app, options.query);
  app.add_flag("-q,--quiet", options.quiet, "print nothing but diagnostics and the requested data");
  app.add_flag("-v,--verbose", options.verbose, "print the effective options and where each came from");
  app.add_flag(
      "--MD", options.depfile,
      "-MD: write a depfile for the first file written (--svg, --export-gltf, --html or --canonical-dump FILE)");
  app.add_option("--MF", options.depfileOut,
                 "-MF FILE: the depfile's path (default: that file's name + .d); implies -MD")
      ->type_name("FILE");
}

void checkBspinfoOptions(const CLI::App& app, BspinfoOptions& options) {
  if (app.count("--draw-order") > 0) parseEye(options.eye);
  if (app.count("--svg-leaves") > 0 && options.svgLeaves != "contents" && options.svgLeaves != "visible") {
    throw CLI::ValidationError("--svg-leaves", "expects contents or visible, found '" + options.svgLeaves + "'");
  }
  for (const char* name : {"--svg", "--export-gltf", "--html", "--canonical-dump", "--MF"}) {
    for (const std::string& value : app.get_option(name)->results()) {
      if (value.empty()) throw CLI::ValidationError(name, "the path is empty");
    }
  }
  if (!options.depfileOut.empty()) options.depfile = true;
  if (options.depfile && options.outputs().empty()) {
    throw CLI::ValidationError("-MD", "needs a file to write (--svg, --export-gltf, --html or --canonical-dump FILE)");
  }
  checkCombinations(app, options);
}

}  // namespace gbsp::tools
