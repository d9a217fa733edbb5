#include "scenes/footprint.h"

#include <algorithm>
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
  // Greedy merging: the pair whose hull adds the least area, lowest indices
  // first on ties.
  max_pieces = std::max(1, max_pieces);
  while (static_cast<int>(pieces.size()) > max_pieces) {
    size_t bi = 0, bj = 1;
    double best = INFINITY;
    Polygon best_hull;
    for (size_t i = 0; i < pieces.size(); ++i) {
      for (size_t j = i + 1; j < pieces.size(); ++j) {
        Polygon h = Merged(pieces[i], pieces[j]);
        const double added =
            PolygonArea(h) - PolygonArea(pieces[i]) - PolygonArea(pieces[j]);
        if (added < best) {
          best = added;
          bi = i;
          bj = j;
          best_hull = std::move(h);
        }
      }
    }
    pieces[bi] = std::move(best_hull);
    pieces.erase(pieces.begin() + bj);
  }
  return pieces;
}

}  // namespace occ
