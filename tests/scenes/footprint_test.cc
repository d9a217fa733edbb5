// Footprint pieces: the same pieces as the plain greedy merge (every pair
// recomputed each round) for meshes of few components, and bounded work with
// every vertex still covered for meshes of very many (issue 14: Wuson.ply and
// 3DSMaxExport.STL, meshes of loose triangles, never finished).
#include "scenes/footprint.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <numeric>

#include "scenes/collision.h"
#include "scenes/mesh_loader.h"

namespace occ {
namespace {

// The merge as first written: all pairs recomputed every round.
std::vector<Polygon> PlainGreedy(std::vector<Polygon> pieces, size_t max_pieces) {
  while (pieces.size() > max_pieces) {
    size_t bi = 0, bj = 1;
    double best = INFINITY;
    Polygon best_hull;
    for (size_t i = 0; i < pieces.size(); ++i) {
      for (size_t j = i + 1; j < pieces.size(); ++j) {
        Polygon all = pieces[i];
        all.insert(all.end(), pieces[j].begin(), pieces[j].end());
        Polygon h = ConvexHull2d(all);
        const double added = PolygonArea(h) - PolygonArea(pieces[i]) - PolygonArea(pieces[j]);
        if (added < best) {
          best = added;
          bi = i;
          bj = j;
          best_hull = h;
        }
      }
    }
    pieces[bi] = best_hull;
    pieces.erase(pieces.begin() + bj);
  }
  return pieces;
}

// n loose triangles (each its own component) at pseudo-random places.
TriangleMesh LooseTriangles(int n, double spread) {
  TriangleMesh m;
  uint64_t s = 12345;
  auto next = [&s] {
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(s >> 11) / 9007199254740992.0;
  };
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d c(spread * next(), spread * next(), next());
    const int b = static_cast<int>(m.positions.size());
    m.positions.push_back(c);
    m.positions.push_back(c + Eigen::Vector3d(1 + next(), next(), 0));
    m.positions.push_back(c + Eigen::Vector3d(next(), 1 + next(), 1));
    m.triangles.emplace_back(b, b + 1, b + 2);
  }
  return m;
}

bool Covered(const std::vector<Polygon>& pieces, const Eigen::Vector2d& v) {
  for (const Polygon& f : pieces) {
    if (f.size() < 3) continue;
    bool inside = true;
    for (size_t i = 0; i < f.size() && inside; ++i) {
      const Eigen::Vector2d e = f[(i + 1) % f.size()] - f[i];
      const Eigen::Vector2d q = v - f[i];
      inside = e.x() * q.y() - e.y() * q.x() >= -1e-9 * e.norm();
    }
    if (inside) return true;
  }
  return false;
}

TEST(Footprint, SamePiecesAsThePlainGreedyMerge) {
  for (int n : {1, 2, 7, 40, 200}) {
    SCOPED_TRACE(n);
    const TriangleMesh m = LooseTriangles(n, 30);
    std::vector<Polygon> hulls;
    for (size_t t = 0; t < m.triangles.size(); ++t) {
      Polygon p;
      for (int k = 0; k < 3; ++k) p.push_back(m.positions[m.triangles[t][k]].head<2>());
      hulls.push_back(ConvexHull2d(p));
    }
    const std::vector<Polygon> want = PlainGreedy(hulls, 6);
    const std::vector<Polygon> got = FootprintPieces(m, 6);
    ASSERT_EQ(got.size(), want.size());
    for (size_t i = 0; i < got.size(); ++i) {
      ASSERT_EQ(got[i].size(), want[i].size());
      for (size_t j = 0; j < got[i].size(); ++j) EXPECT_EQ(got[i][j], want[i][j]);  // bit for bit
    }
  }
}

TEST(Footprint, ManyComponentsAreBoundedAndCovered) {
  const TriangleMesh m = LooseTriangles(50000, 1000);
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<Polygon> pieces = FootprintPieces(m, 6);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(s, 10.0);  // the plain merge: hours
  ASSERT_GE(pieces.size(), 1u);
  EXPECT_LE(pieces.size(), 6u);
  for (const Eigen::Vector3d& v : m.positions)
    ASSERT_TRUE(Covered(pieces, v.head<2>())) << v.transpose();
}

TEST(Footprint, WusonPlyIsBounded) {
  const Model model = LoadModel(std::string(OCC_MODELS_DIR) + "/PLY/Wuson.ply");
  TriangleMesh all;
  for (const TriangleMesh& p : model.parts) {
    const int b = static_cast<int>(all.positions.size());
    all.positions.insert(all.positions.end(), p.positions.begin(), p.positions.end());
    for (const Eigen::Vector3i& t : p.triangles)
      all.triangles.push_back(t + Eigen::Vector3i::Constant(b));
  }
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<Polygon> pieces = FootprintPieces(all, 6);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 20.0);
  EXPECT_LE(pieces.size(), 6u);
  for (const Eigen::Vector3d& v : all.positions) ASSERT_TRUE(Covered(pieces, v.head<2>()));
}

}  // namespace
}  // namespace occ
