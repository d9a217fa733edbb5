// The model library: scaling, re-centring, up axes, MVEE, BOP fields, cache.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cfloat>
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <thread>
#include <utility>

#include "scenes/bundled_models.h"
#include "scenes/leaf.h"
#include "scenes/model_library.h"
#include "util/error.h"

namespace occ {
namespace {

const char* const kNames[] = {"duck", "spider", "teapot", "wuson", "fruit", "cup", "leaf"};

std::pair<Eigen::Vector3d, Eigen::Vector3d> Bounds(const std::vector<Eigen::Vector3d>& v) {
  Eigen::Vector3d lo = v[0], hi = v[0];
  for (const Eigen::Vector3d& p : v) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return {lo, hi};
}

TEST(Library, ScalesToSizeCentresAndRestsOnThePlane) {
  ModelLibrary lib;
  for (const char* name : kNames) {
    SCOPED_TRACE(name);
    const auto m = lib.Get({name, 120, 0, ""});
    const auto [lo, hi] = Bounds(m->mesh.positions);
    EXPECT_NEAR((hi - lo).maxCoeff(), 120, 1e-9);
    EXPECT_EQ(lo.z(), 0.0);
    EXPECT_NEAR(lo.x() + hi.x(), 0, 1e-9);
    EXPECT_NEAR(lo.y() + hi.y(), 0, 1e-9);
    EXPECT_TRUE(m->bbox_min.isApprox(lo, 1e-12));
    EXPECT_TRUE(m->bbox_max.isApprox(hi, 1e-12));
    size_t in_parts = 0;
    for (const TriangleMesh& p : m->parts) in_parts += p.positions.size();
    EXPECT_EQ(in_parts, m->mesh.positions.size());
    EXPECT_EQ(m->mesh.normals.size(), m->mesh.positions.size());
  }
}

TEST(Library, MveeContainsEveryScaledVertexAndIsTight) {
  ModelLibrary lib;
  for (const char* name : kNames) {
    SCOPED_TRACE(name);
    const auto m = lib.Get({name, 80, 0, ""});
    double worst = 0;
    for (const Eigen::Vector3d& v : m->mesh.positions)
      worst = std::max(worst, NormalisedRadiusSquared(m->mvee, v));
    EXPECT_LE(worst, 1 + 1e-9);
    EXPECT_GT(worst, 1 - 1e-3);  // some vertex on the boundary
    // No semi-axis beyond the diameter; the volume below the bounding
    // sphere's (John: a minimum ellipsoid is much smaller).
    EXPECT_LE(m->mvee.axes.maxCoeff(), m->diameter);
    EXPECT_LT(m->mvee.volume(), 4.0 / 3.0 * 3.14159 * std::pow(m->diameter, 3));
  }
}

TEST(Library, DiameterIsTheLargestVertexDistance) {
  ModelLibrary lib;
  for (const char* name : {"duck", "cup", "spider"}) {
    SCOPED_TRACE(name);
    const auto m = lib.Get({name, 100, 0, ""});
    const std::vector<Eigen::Vector3d>& v = m->mesh.positions;
    double d2 = 0;
    for (size_t i = 0; i < v.size(); ++i)
      for (size_t j = i + 1; j < v.size(); ++j) d2 = std::max(d2, (v[i] - v[j]).squaredNorm());
    EXPECT_NEAR(m->diameter, std::sqrt(d2), 1e-9);
  }
}

bool InConvexPolygon(const std::vector<Eigen::Vector2d>& f, const Eigen::Vector2d& v) {
  for (size_t i = 0; i < f.size(); ++i) {
    const Eigen::Vector2d e = f[(i + 1) % f.size()] - f[i];
    const Eigen::Vector2d q = v - f[i];
    if (e.x() * q.y() - e.y() * q.x() < -1e-9 * e.norm()) return false;
  }
  return true;
}

TEST(Library, FootprintPiecesCoverEveryVertexFromAbove) {
  ModelLibrary lib;
  for (const char* name : kNames) {
    SCOPED_TRACE(name);
    const auto m = lib.Get({name, 90, 0, ""});
    ASSERT_GE(m->footprint.size(), 1u);
    EXPECT_LE(m->footprint.size(), 6u);
    for (const auto& piece : m->footprint) EXPECT_GE(piece.size(), 3u);
    for (const Eigen::Vector3d& v : m->mesh.positions) {
      bool covered = false;
      for (const auto& piece : m->footprint)
        covered = covered || InConvexPolygon(piece, v.head<2>());
      ASSERT_TRUE(covered) << v.transpose();
    }
  }
  // The cup's body and handle are separate pieces.
  EXPECT_EQ(lib.Get({"cup", 90, 0, ""})->footprint.size(), 2u);
}

TEST(Library, YUpFilesStandOnTheirFileYAxis) {
  // The library's z is the file's y (scaled, shifted): the duck stands.
  ModelLibrary lib;
  const auto m = lib.Get({"duck", 100, 0, ""});
  const Model raw = LoadBundledModel("duck");
  const std::vector<Eigen::Vector3d> rv = raw.AllVertices();
  ASSERT_EQ(rv.size(), m->mesh.positions.size());
  const auto [lo, hi] = Bounds(rv);
  const double s = 100 / (hi - lo).maxCoeff();
  // Vertices are rounded to float after normalising, as the PLY stores them
  // and Embree renders them: within half a float ulp of the exact value, and
  // floats exactly.
  const auto half_ulp = [](double v) { return std::abs(v) * FLT_EPSILON / 2 + 1e-12; };
  for (size_t i = 0; i < rv.size(); i += 7) {
    const Eigen::Vector3d want(s * (rv[i].x() - 0.5 * (lo.x() + hi.x())),
                               -s * (rv[i].z() - 0.5 * (lo.z() + hi.z())),
                               s * (rv[i].y() - lo.y()));
    for (int k = 0; k < 3; ++k) {
      const double got = m->mesh.positions[i][k];
      EXPECT_NEAR(got, want[k], half_ulp(want[k])) << "vertex " << i << " axis " << k;
      EXPECT_EQ(got, double(float(got))) << "vertex " << i << " axis " << k;
    }
  }
}

TEST(Library, UpRotationsAreProperAndLiftTheirAxis) {
  const std::map<std::string, Eigen::Vector3d> axes = {
      {"+x", Eigen::Vector3d::UnitX()}, {"-x", -Eigen::Vector3d::UnitX()},
      {"+y", Eigen::Vector3d::UnitY()}, {"-y", -Eigen::Vector3d::UnitY()},
      {"+z", Eigen::Vector3d::UnitZ()}, {"-z", -Eigen::Vector3d::UnitZ()}};
  for (const auto& [name, axis] : axes) {
    const Eigen::Matrix3d R = UpRotation(name);
    EXPECT_NEAR(R.determinant(), 1, 1e-15) << name;
    EXPECT_TRUE((R * R.transpose()).isIdentity(1e-15)) << name;
    EXPECT_TRUE((R * axis).isApprox(Eigen::Vector3d::UnitZ())) << name;
  }
  EXPECT_THROW(UpRotation("up"), Error);
}

TEST(Library, CacheHitReturnsTheSameObject) {
  ModelLibrary lib;
  const auto a = lib.Get({"duck", 100, 0, ""});
  EXPECT_EQ(a, lib.Get({"duck", 100, 0, ""}));
  EXPECT_EQ(a, lib.Get({"duck", 100, 7, "+y"}));  // variant ignored, default up
  const auto b = lib.Get({"duck", 50, 0, ""});
  EXPECT_NE(a, b);
  EXPECT_NE(a->content_hash, b->content_hash);
  EXPECT_NEAR(b->mvee.axes[0] * 2, a->mvee.axes[0], 1e-6 * a->mvee.axes[0]);
}

TEST(Library, ConcurrentGetsAgree) {
  ModelLibrary lib;
  std::vector<std::shared_ptr<const LibraryModel>> got(6);
  std::vector<std::thread> threads;
  for (int i = 0; i < 6; ++i)
    threads.emplace_back([&, i] { got[i] = lib.Get({i % 2 ? "cup" : "wuson", 70, 0, ""}); });
  for (std::thread& t : threads) t.join();
  for (int i = 2; i < 6; ++i) EXPECT_EQ(got[i], got[i % 2]);
  EXPECT_NE(got[0], got[1]);
}

TEST(Library, VariantsAreDeterministicAndDiffer) {
  ModelLibrary lib1, lib2;
  std::set<std::string> hashes;
  for (const char* name : {"fruit", "cup", "leaf"}) {
    for (uint64_t v : {0, 1, 2, 3}) {
      const auto a = lib1.Get({name, 80, v, ""});
      const auto b = lib2.Get({name, 80, v, ""});
      EXPECT_EQ(a->content_hash, b->content_hash);
      EXPECT_EQ(a->mesh.positions, b->mesh.positions);
      hashes.insert(a->content_hash);
    }
  }
  EXPECT_EQ(hashes.size(), 12u);
}

TEST(Library, PartsKeepOneMaterialEach) {
  ModelLibrary lib;
  const auto m = lib.Get({"spider", 100, 0, ""});
  const Model raw = LoadBundledModel("spider");
  std::set<std::string> textures;
  for (const TriangleMesh& p : raw.parts) textures.insert(p.texture_path);
  ASSERT_GT(textures.size(), 1u);
  EXPECT_EQ(m->parts.size(), textures.size());
  std::set<std::string> seen;
  for (const TriangleMesh& p : m->parts) seen.insert(p.texture_path);
  EXPECT_EQ(seen, textures);
  EXPECT_EQ(m->mesh.triangles.size(), raw.TriangleCount());
  EXPECT_EQ(m->mesh.colors.size(), m->mesh.positions.size());
  EXPECT_TRUE(m->mesh.texture_path.empty());
  for (const Eigen::Vector3i& t : m->mesh.triangles)
    EXPECT_TRUE((t.array() >= 0).all() && (t.array() < int(m->mesh.positions.size())).all());
}

TEST(Library, LeafIsAThinClosedBlade) {
  const Model leaf = MakeLeaf();
  ASSERT_EQ(leaf.parts.size(), 1u);
  const TriangleMesh& m = leaf.parts[0];
  std::map<std::pair<int, int>, int> edges;  // directed edge -> count
  double volume = 0;
  for (const Eigen::Vector3i& t : m.triangles) {
    for (int k = 0; k < 3; ++k) ++edges[{t[k], t[(k + 1) % 3]}];
    volume += m.positions[t[0]].dot(m.positions[t[1]].cross(m.positions[t[2]])) / 6;
  }
  for (const auto& [e, n] : edges) {
    EXPECT_EQ(n, 1);
    EXPECT_EQ(edges.count({e.second, e.first}), 1u);  // closed, oriented
  }
  EXPECT_GT(volume, 0);  // outward normals
  const auto [lo, hi] = Bounds(m.positions);
  EXPECT_NEAR(hi.x() - lo.x(), 60, 1e-9);
  EXPECT_NEAR(hi.y() - lo.y(), 30, 1e-9);
  EXPECT_LT(hi.z() - lo.z(), 10);
}

TEST(Library, BadSpecsAreBadInputNamingTheField) {
  ModelLibrary lib;
  auto field_of = [&](const ModelSpec& s) {
    try {
      lib.Get(s);
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), Error::Kind::kBadInput) << e.what();
      return e.field() + "|" + e.file();
    }
    return std::string("no error");
  };
  EXPECT_EQ(field_of({"dcuk", 10, 0, ""}), "source|");
  EXPECT_EQ(field_of({"duck", -1, 0, ""}), "size_mm|");
  EXPECT_EQ(field_of({"duck", NAN, 0, ""}), "size_mm|");
  EXPECT_EQ(field_of({"duck", 10, 0, "sideways"}), "up|");
  EXPECT_EQ(field_of({"/no/such/mesh.obj", 10, 0, ""}), "|/no/such/mesh.obj");
  // A failed spec is not cached: the same error again.
  EXPECT_EQ(field_of({"/no/such/mesh.obj", 10, 0, ""}), "|/no/such/mesh.obj");
}

}  // namespace
}  // namespace occ
