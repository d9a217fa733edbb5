// mvee (one mesh, or --bundled: the table of every bundled model).
#include <chrono>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "apps/occbench/verbs.h"
#include "geometry/error.h"
#include "geometry/mvee.h"
#include "scenes/bundled_models.h"
#include "scenes/mesh_loader.h"

namespace occ::app {
namespace {

struct MveeArgs {
  std::string mesh;
  bool json = false;
  bool bundled = false;
};

MveeResult MveeOfFile(const std::string& path, size_t* vertices) {
  const Model model = LoadModel(path);
  const std::vector<Eigen::Vector3d> pts = model.AllVertices();
  *vertices = pts.size();
  try {
    return ComputeMvee(pts);
  } catch (const Error& e) {
    throw e.WithFile(path);
  }
}

int RunMveeTable();

int RunMvee(const MveeArgs& a) {
  if (a.bundled) return RunMveeTable();
  if (a.mesh.empty()) throw BadInput("", "MESH", "give a mesh file, or --bundled");
  size_t n = 0;
  const MveeResult r = MveeOfFile(a.mesh, &n);
  const Ellipsoid& e = r.ellipsoid;
  if (a.json) {
    nlohmann::json j;
    j["file"] = a.mesh;
    j["vertices"] = n;
    j["hull_vertices"] = r.hull_vertices;
    j["center"] = {e.center.x(), e.center.y(), e.center.z()};
    j["axes"] = {e.axes.x(), e.axes.y(), e.axes.z()};
    nlohmann::json R = nlohmann::json::array();
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 3; ++k) R.push_back(e.R(i, k));
    j["R"] = R;
    j["volume"] = e.volume();
    j["volume_gap"] = r.volume_gap;
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::printf("file:     %s\n", a.mesh.c_str());
  std::printf("vertices: %zu (hull %d)\n", n, r.hull_vertices);
  std::printf("center:   %.9g %.9g %.9g\n", e.center.x(), e.center.y(),
              e.center.z());
  std::printf("axes:     %.9g %.9g %.9g\n", e.axes.x(), e.axes.y(),
              e.axes.z());
  for (int i = 0; i < 3; ++i)
    std::printf("%s%.9f %.9f %.9f\n", i == 0 ? "R:        " : "          ",
                e.R(i, 0), e.R(i, 1), e.R(i, 2));
  std::printf("volume:   %.9g\n", e.volume());
  return 0;
}

int RunMveeTable() {
  std::printf("MVEE of every bundled model\n\n");
  std::printf("%-8s %9s %6s  %-32s %14s %9s\n", "model", "vertices", "hull",
              "semi-axes", "volume", "ms");
  for (const BundledModel& bm : BundledModels()) {
    const Model model = LoadBundledModel(bm.name);
    const std::vector<Eigen::Vector3d> pts = model.AllVertices();
    const auto t0 = std::chrono::steady_clock::now();
    const MveeResult r = ComputeMvee(pts);
    const auto t1 = std::chrono::steady_clock::now();
    const Ellipsoid& e = r.ellipsoid;
    char axes[64];
    std::snprintf(axes, sizeof axes, "%.4g %.4g %.4g", e.axes.x(), e.axes.y(),
                  e.axes.z());
    std::printf("%-8s %9zu %6d  %-32s %14.6g %9.3f\n", bm.name.c_str(),
                pts.size(), r.hull_vertices, axes, e.volume(),
                std::chrono::duration<double, std::milli>(t1 - t0).count());
  }
  std::printf("\n(units are each model's own; models from %s and procedural)\n",
              DefaultModelsDir().c_str());
  return 0;
}

}  // namespace

void AddGeometryVerbs(CLI::App& app, VerbTable& verbs) {
  static MveeArgs mvee;
  CLI::App* m = app.add_subcommand(
      "mvee", "Minimum-volume enclosing ellipsoid of a mesh's vertices");
  m->add_option("MESH", mvee.mesh, "Any mesh file assimp reads");
  m->add_flag("--json", mvee.json, "Print JSON");
  m->add_flag("--bundled", mvee.bundled, "The table of every bundled model");
  verbs[m] = [] { return RunMvee(mvee); };
}

}  // namespace occ::app
