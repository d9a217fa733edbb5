#include "scenes/mvee_report.h"

#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <ostream>
#include <vector>

#include "scenes/bundled_models.h"
#include "scenes/mesh_loader.h"
#include "util/error.h"

namespace occ {

MeshMvee MveeOfMeshFile(const std::string& path) {
  MeshMvee m;
  m.file = path;
  const Model model = LoadModel(path);
  const std::vector<Eigen::Vector3d> pts = model.AllVertices();
  m.vertices = pts.size();
  try {
    m.mvee = ComputeMvee(pts);
    m.hull_vertices = static_cast<int>(ConvexHullVertices(pts).size());
  } catch (const Error& e) {
    throw e.WithFile(path);
  }
  return m;
}

std::string FormatMeshMvee(const MeshMvee& m) {
  const Ellipsoid& e = m.mvee.ellipsoid;
  char buf[256];
  std::string out = "file:     " + m.file + "\n";
  std::snprintf(buf, sizeof buf, "vertices: %zu (hull %d)\n", m.vertices, m.hull_vertices);
  out += buf;
  std::snprintf(buf, sizeof buf, "center:   %.9g %.9g %.9g\n", e.center.x(), e.center.y(),
                e.center.z());
  out += buf;
  std::snprintf(buf, sizeof buf, "axes:     %.9g %.9g %.9g\n", e.axes.x(), e.axes.y(), e.axes.z());
  out += buf;
  for (int i = 0; i < 3; ++i) {
    // %.9f of an entry of a rotation: at most 13 characters each.
    std::snprintf(buf, sizeof buf, "%s%.9f %.9f %.9f\n", i == 0 ? "R:        " : "          ",
                  e.R(i, 0), e.R(i, 1), e.R(i, 2));
    out += buf;
  }
  std::snprintf(buf, sizeof buf, "volume:   %.9g\n", e.volume());
  out += buf;
  return out;
}

std::string MeshMveeJson(const MeshMvee& m) {
  const Ellipsoid& e = m.mvee.ellipsoid;
  nlohmann::json j;
  j["file"] = m.file;
  j["vertices"] = m.vertices;
  j["hull_vertices"] = m.hull_vertices;
  j["center"] = {e.center.x(), e.center.y(), e.center.z()};
  j["axes"] = {e.axes.x(), e.axes.y(), e.axes.z()};
  nlohmann::json R = nlohmann::json::array();
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) R.push_back(e.R(i, k));
  j["R"] = R;
  j["volume"] = e.volume();
  j["volume_gap"] = m.mvee.volume_gap;
  return j.dump(2) + "\n";
}

void PrintBundledMveeTable(const std::string& models_dir, std::ostream& out) {
  char buf[256];
  out << "MVEE of every bundled model\n\n";
  std::snprintf(buf, sizeof buf, "%-8s %9s %6s  %-32s %14s %9s\n", "model", "vertices", "hull",
                "semi-axes", "volume", "ms");
  out << buf;
  for (const BundledModel& bm : BundledModels()) {
    const Model model = LoadBundledModel(bm.name, models_dir);
    const std::vector<Eigen::Vector3d> pts = model.AllVertices();
    const auto t0 = std::chrono::steady_clock::now();
    const MveeResult r = ComputeMvee(pts);
    const auto t1 = std::chrono::steady_clock::now();
    const int hull = static_cast<int>(ConvexHullVertices(pts).size());
    const Ellipsoid& e = r.ellipsoid;
    char axes[64];
    std::snprintf(axes, sizeof axes, "%.4g %.4g %.4g", e.axes.x(), e.axes.y(), e.axes.z());
    std::snprintf(buf, sizeof buf, "%-8s %9zu %6d  %-32s %14.6g %9.3f\n", bm.name.c_str(),
                  pts.size(), hull, axes, e.volume(),
                  std::chrono::duration<double, std::milli>(t1 - t0).count());
    out << buf;
  }
  out << "\n(units are each model's own; models from " << models_dir << " and procedural)\n";
}

}  // namespace occ
