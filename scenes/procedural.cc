#include "scenes/procedural.h"

#include <Eigen/Geometry>
#include <cmath>

#include "geometry/ellipse.h"

namespace occ {
namespace {

// A closed surface of revolution around z from a profile (r_i, z_i) that
// starts and ends on the axis (r = 0); rings share seam vertices.
TriangleMesh Revolve(const std::vector<Eigen::Vector2d>& profile, int segments) {
  TriangleMesh m;
  const int n = static_cast<int>(profile.size());
  // Vertex k of ring i at index i * segments + k; axis points are collapsed
  // rings (their triangles degenerate and are dropped).
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < segments; ++k) {
      const double phi = 2 * kPi * k / segments;
      m.positions.emplace_back(profile[i].x() * std::cos(phi), profile[i].x() * std::sin(phi),
                               profile[i].y());
    }
  }
  for (int i = 0; i + 1 < n; ++i) {
    for (int k = 0; k < segments; ++k) {
      const int k1 = (k + 1) % segments;
      const int a = i * segments + k, b = i * segments + k1;
      const int c = (i + 1) * segments + k, d = (i + 1) * segments + k1;
      if (profile[i].x() > 0) m.triangles.emplace_back(a, c, b);
      if (profile[i + 1].x() > 0) m.triangles.emplace_back(b, c, d);
    }
  }
  return m;
}

void Append(const TriangleMesh& src, TriangleMesh* dst) {
  const int base = static_cast<int>(dst->positions.size());
  dst->positions.insert(dst->positions.end(), src.positions.begin(), src.positions.end());
  for (const Eigen::Vector3i& t : src.triangles)
    dst->triangles.push_back(t + Eigen::Vector3i::Constant(base));
}

}  // namespace

Model ProceduralModel(TriangleMesh mesh, const Eigen::Vector3f& color, const std::string& name) {
  SmoothNormals(&mesh);
  mesh.base_color = color;
  Model model;
  model.source = "procedural:" + name;
  model.parts.push_back(std::move(mesh));
  return model;
}

Model MakeFruit(const FruitParams& p) {
  TriangleMesh m;
  const double h = p.height_ratio;
  m.positions.emplace_back(0, 0, 0);  // south pole, index 0
  for (int i = 1; i < p.rings; ++i) {
    const double v = kPi * i / p.rings;  // polar angle from the bottom
    for (int k = 0; k < p.segments; ++k) {
      const double phi = 2 * kPi * k / p.segments;
      // Dimples pull the surface in near both poles; lobes ripple it.
      const double pole = std::exp(-std::pow(std::sin(v) / 0.35, 2));
      const double r = p.radius * (1 + p.lobes * std::cos(5 * phi) * std::sin(v)) *
                       (1 + p.tilt * std::cos(phi) * std::sin(v));
      const double x = r * std::sin(v) * std::cos(phi);
      const double y = r * std::sin(v) * std::sin(phi);
      const double z = p.radius * h * (1 - std::cos(v)) - p.dimple * p.radius * pole * std::cos(v);
      m.positions.emplace_back(x, y, z);
    }
  }
  const int top = static_cast<int>(m.positions.size());
  m.positions.emplace_back(0, 0, 2 * p.radius * h - p.dimple * p.radius);
  const int S = p.segments;
  for (int k = 0; k < S; ++k) m.triangles.emplace_back(0, 1 + (k + 1) % S, 1 + k);
  for (int i = 0; i + 2 < p.rings; ++i) {
    for (int k = 0; k < S; ++k) {
      const int a = 1 + i * S + k, b = 1 + i * S + (k + 1) % S;
      const int c = a + S, d = b + S;
      m.triangles.emplace_back(a, b, c);
      m.triangles.emplace_back(b, d, c);
    }
  }
  const int last = 1 + (p.rings - 2) * S;
  for (int k = 0; k < S; ++k) m.triangles.emplace_back(top, last + k, last + (k + 1) % S);
  // Lift the calyx dimple so the lowest point sits at z = 0.
  double zmin = 0;
  for (const Eigen::Vector3d& v : m.positions) zmin = std::min(zmin, v.z());
  for (Eigen::Vector3d& v : m.positions) v.z() -= zmin;
  return ProceduralModel(std::move(m), Eigen::Vector3f(0.75f, 0.12f, 0.08f), "fruit");
}

Model MakeCup(const CupParams& p) {
  // Profile: bottom centre, outer wall up, rim, inner wall down, inner floor.
  const double ri_top = p.radius_top - p.wall;
  const double ri_bottom =
      p.radius_bottom - p.wall + (p.radius_top - p.radius_bottom) * p.bottom / p.height;
  const std::vector<Eigen::Vector2d> profile = {
      {0, 0},
      {p.radius_bottom, 0},
      {p.radius_top, p.height},
      {ri_top, p.height},
      {ri_bottom, p.bottom},
      {0, p.bottom},
  };
  TriangleMesh m = Revolve(profile, p.segments);
  if (p.handle_radius > 0 && p.handle_thickness > 0) {
    // A half torus on the +x side, its ends in the outer wall.
    TriangleMesh h;
    const int nu = 24, nv = 12;
    const double zc = 0.55 * p.height;
    const double xc = 0.5 * (p.radius_top + p.radius_bottom) - 0.5 * p.wall;
    for (int i = 0; i <= nu; ++i) {
      const double u = -kPi / 2 + kPi * i / nu;
      for (int j = 0; j < nv; ++j) {
        const double v = 2 * kPi * j / nv;
        const double rr = p.handle_radius + p.handle_thickness * std::cos(v);
        h.positions.emplace_back(xc + rr * std::cos(u), 0.9 * p.handle_thickness * std::sin(v),
                                 zc + rr * std::sin(u));
      }
    }
    for (int i = 0; i < nu; ++i) {
      for (int j = 0; j < nv; ++j) {
        const int a = i * nv + j, b = i * nv + (j + 1) % nv;
        const int c = a + nv, d = b + nv;
        h.triangles.emplace_back(a, c, b);
        h.triangles.emplace_back(b, c, d);
      }
    }
    Append(h, &m);
  }
  return ProceduralModel(std::move(m), Eigen::Vector3f(0.85f, 0.85f, 0.8f), "cup");
}

}  // namespace occ
