#include "scenes/footprint.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numeric>

#include "scenes/collision.h"

namespace occ {
namespace {

int Find(std::vector<int>* parent, int x) {
  std::vector<int>& p = *parent;
  while (p[x] != x) x = p[x] = p[p[x]];
  return x;
}

Polygon Merged(const Polygon& a, const Polygon& b) {
  Polygon all = a;
  all.insert(all.end(), b.begin(), b.end());
  return ConvexHull2d(std::move(all));
}

// Above this many components (meshes of loose triangles, scans, CAD
// assemblies) the greedy merge, quadratic in memory and cubic in time, first
// gets a coarse start: the pieces are grouped by the grid cell (of a
// kGrid x kGrid grid over the footprint's bounding box) holding their
// bounding box's centre, each group merged into its hull, in order of the
// group's first piece.
constexpr int kMaxExactPieces = 256;
constexpr int kGrid = 12;

std::vector<Polygon> GridMerged(std::vector<Polygon> pieces) {
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(INFINITY), hi = -lo;
  std::vector<Eigen::Vector2d> centre(pieces.size());
  for (size_t i = 0; i < pieces.size(); ++i) {
    Eigen::Vector2d plo = Eigen::Vector2d::Constant(INFINITY), phi = -plo;
    for (const Eigen::Vector2d& p : pieces[i]) {
      plo = plo.cwiseMin(p);
      phi = phi.cwiseMax(p);
    }
    centre[i] = 0.5 * (plo + phi);
    lo = lo.cwiseMin(plo);
    hi = hi.cwiseMax(phi);
  }
  const Eigen::Vector2d extent = (hi - lo).cwiseMax(1e-300);
  std::vector<int> group_of_cell(kGrid * kGrid, -1);
  std::vector<Polygon> groups;
  for (size_t i = 0; i < pieces.size(); ++i) {
    int cell = 0;
    for (int d = 0; d < 2; ++d) {
      const double f = (centre[i][d] - lo[d]) / extent[d];
      const int c = std::clamp(static_cast<int>(f * kGrid), 0, kGrid - 1);
      cell = cell * kGrid + c;
    }
    if (group_of_cell[cell] < 0) {
      group_of_cell[cell] = static_cast<int>(groups.size());
      groups.emplace_back();
    }
    Polygon& g = groups[group_of_cell[cell]];
    g.insert(g.end(), pieces[i].begin(), pieces[i].end());
  }
  for (Polygon& g : groups) g = ConvexHull2d(std::move(g));
  return groups;
}

}  // namespace

double PolygonArea(const Polygon& p) {
  double a = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    const Eigen::Vector2d& u = p[i];
    const Eigen::Vector2d& v = p[(i + 1) % p.size()];
    a += u.x() * v.y() - u.y() * v.x();
  }
  return 0.5 * a;
}

std::vector<Polygon> FootprintPieces(const TriangleMesh& mesh, int max_pieces) {
  const int n = static_cast<int>(mesh.positions.size());
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const int r = Find(&parent, t[0]);
    parent[Find(&parent, t[1])] = r;
    parent[Find(&parent, t[2])] = r;
  }
  // Components in order of their smallest vertex index (deterministic).
  std::vector<int> slot(n, -1);
  std::vector<Polygon> points;
  for (int i = 0; i < n; ++i) {
    const int r = Find(&parent, i);
    if (slot[r] < 0) {
      slot[r] = static_cast<int>(points.size());
      points.emplace_back();
    }
    points[slot[r]].emplace_back(mesh.positions[i].x(), mesh.positions[i].y());
  }
  std::vector<Polygon> pieces;
  for (Polygon& p : points) pieces.push_back(ConvexHull2d(std::move(p)));
  if (static_cast<int>(pieces.size()) > kMaxExactPieces) pieces = GridMerged(std::move(pieces));
  // Greedy merging: the pair whose hull adds the least area, lowest indices
  // first on ties. A pair's added area depends on its two pieces alone, so
  // it is computed once and again only for pairs with the merged piece.
  max_pieces = std::max(1, max_pieces);
  if (static_cast<int>(pieces.size()) <= max_pieces) return pieces;
  const size_t k = pieces.size();
  std::vector<double> area(k);
  for (size_t i = 0; i < k; ++i) area[i] = PolygonArea(pieces[i]);
  std::vector<double> added(k * k, 0.0);  // [i * k + j], i < j (slots)
  auto cost = [&](size_t i, size_t j) {
    return PolygonArea(Merged(pieces[i], pieces[j])) - area[i] - area[j];
  };
  for (size_t i = 0; i < k; ++i)
    for (size_t j = i + 1; j < k; ++j) added[i * k + j] = cost(i, j);
  std::vector<size_t> alive(k);  // slots in order of position
  std::iota(alive.begin(), alive.end(), size_t{0});
  while (static_cast<int>(alive.size()) > max_pieces) {
    size_t bi = 0, bj = 1;
    double best = INFINITY;
    for (size_t i = 0; i < alive.size(); ++i) {
      const double* row = &added[alive[i] * k];
      for (size_t j = i + 1; j < alive.size(); ++j) {
        if (row[alive[j]] < best) {
          best = row[alive[j]];
          bi = i;
          bj = j;
        }
      }
    }
    // Slots follow positions (alive is increasing), so [a * k + b] is valid.
    const size_t a = alive[bi], b = alive[bj];
    pieces[a] = Merged(pieces[a], pieces[b]);
    area[a] = PolygonArea(pieces[a]);
    alive.erase(alive.begin() + static_cast<std::ptrdiff_t>(bj));
    for (size_t x : alive) {
      if (x < a) added[x * k + a] = cost(x, a);
      if (x > a) added[a * k + x] = cost(a, x);
    }
  }
  std::vector<Polygon> out;
  for (size_t x : alive) out.push_back(std::move(pieces[x]));
  return out;
}

}  // namespace occ
