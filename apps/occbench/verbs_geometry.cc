// mvee (one mesh, or --bundled: the table of every bundled model):
// argument parsing and dispatch to scenes/mvee_report.h.
#include <iostream>
#include <string>

#include "apps/occbench/verbs.h"
#include "scenes/bundled_models.h"
#include "scenes/mvee_report.h"
#include "util/error.h"

namespace occ::app {
namespace {

struct MveeArgs {
  std::string mesh;
  bool json = false;
  bool bundled = false;
};

int RunMvee(const MveeArgs& a) {
  if (a.bundled) {
    PrintBundledMveeTable(DefaultModelsDir(), std::cout);
    return 0;
  }
  if (a.mesh.empty()) throw BadInput("", "MESH", "give a mesh file, or --bundled");
  const MeshMvee m = MveeOfMeshFile(a.mesh);
  std::cout << (a.json ? MeshMveeJson(m) : FormatMeshMvee(m));
  return 0;
}

}  // namespace

void AddGeometryVerbs(CLI::App& app, VerbTable& verbs) {
  static MveeArgs mvee;
  CLI::App* m =
      app.add_subcommand("mvee", "Minimum-volume enclosing ellipsoid of a mesh's vertices");
  m->add_option("MESH", mvee.mesh, "Any mesh file assimp reads");
  m->add_flag("--json", mvee.json, "Print JSON");
  m->add_flag("--bundled", mvee.bundled, "The table of every bundled model");
  verbs[m] = [] { return RunMvee(mvee); };
}

}  // namespace occ::app
