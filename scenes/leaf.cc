#include "scenes/leaf.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "geometry/ellipse.h"
#include "scenes/procedural.h"

namespace occ {
Model MakeLeaf(const LeafParams& p) {
  const int R = std::max(p.rings, 2), S = std::max(p.segments, 3);
  TriangleMesh m;
  // Sheet side: +1 top, -1 bottom. Ring i in 1..R-1 of side `side` starts at
  // Index(side, i, 0); ring R (the rim) is shared; the two centres come first.
  auto point = [&](double s, double phi, int side) {
    const double x = 0.5 * p.length * s * std::cos(phi);
    const double y = 0.5 * p.width * s * std::sin(phi);
    const double u = 2 * x / p.length, v = 2 * y / p.width;
    const double z = p.bend * u * u + p.curl * v * v + side * 0.5 * p.thickness * (1 - s * s);
    return Eigen::Vector3d(x, y, z);
  };
  m.positions.push_back(point(0, 0, +1));  // 0: top centre
  m.positions.push_back(point(0, 0, -1));  // 1: bottom centre
  auto index = [&](int side, int i, int k) {
    k %= S;
    if (i == R) return 2 + 2 * (R - 1) * S + k;  // rim
    return 2 + (side > 0 ? 0 : (R - 1) * S) + (i - 1) * S + k;
  };
  for (int side : {+1, -1})
    for (int i = 1; i < R; ++i)
      for (int k = 0; k < S; ++k)
        m.positions.push_back(point(double(i) / R, 2 * kPi * k / S, side));
  for (int k = 0; k < S; ++k) m.positions.push_back(point(1, 2 * kPi * k / S, 0));
  for (int side : {+1, -1}) {
    // Counter-clockwise seen from outside: +z for the top, -z for the bottom.
    auto tri = [&](int a, int b, int c) {
      if (side > 0)
        m.triangles.emplace_back(a, b, c);
      else
        m.triangles.emplace_back(a, c, b);
    };
    const int centre = side > 0 ? 0 : 1;
    for (int k = 0; k < S; ++k) tri(centre, index(side, 1, k), index(side, 1, k + 1));
    for (int i = 1; i < R; ++i) {
      for (int k = 0; k < S; ++k) {
        const int a = index(side, i, k), b = index(side, i, k + 1);
        const int c = index(side, i + 1, k), d = index(side, i + 1, k + 1);
        tri(a, c, d);
        tri(a, d, b);
      }
    }
  }
  return ProceduralModel(std::move(m), p.color, "leaf");
}

}  // namespace occ
