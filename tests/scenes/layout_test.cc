// Layouts never interpenetrate, rest where they should and are reproducible.
// The checks are made a different way from the code under test: ellipsoid
// separation by the algebraic condition (tests/scenes/separation.h), mesh
// separation by a scan for a separating line over the transformed vertices
// of each connected component, leaves against fruit by dense surface samples.
#include "scenes/layout.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "scenes/collision.h"
#include "scenes/model_library.h"
#include "tests/scenes/separation.h"
#include "util/error.h"

namespace occ {
namespace {

std::vector<Eigen::Vector3d> WorldVertices(const Layout& l, const PlacedObject& o) {
  std::vector<Eigen::Vector3d> out;
  for (const Eigen::Vector3d& v : l.models[o.model]->mesh.positions)
    out.push_back(o.R_m2w * v + o.t_m2w);
  return out;
}

// Largest gap between the x, y projections of two vertex sets over 7200
// directions (a lower bound on their distance when positive).
double BestLineGap(const std::vector<Eigen::Vector3d>& p, const std::vector<Eigen::Vector3d>& q) {
  double best = -INFINITY;
  for (int k = 0; k < 7200; ++k) {
    const double a = 2 * 3.14159265358979 * k / 7200;
    const Eigen::Vector3d w(std::cos(a), std::sin(a), 0);
    double max_p = -INFINITY, min_q = INFINITY;
    for (const Eigen::Vector3d& v : p) max_p = std::max(max_p, w.dot(v));
    for (const Eigen::Vector3d& v : q) min_q = std::min(min_q, w.dot(v));
    best = std::max(best, min_q - max_p);
  }
  return best;
}

// The vertices of each connected component of the object's triangles (a
// component lies in the convex hull of its vertices).
std::vector<std::vector<Eigen::Vector3d>> Components(const Layout& l, const PlacedObject& o) {
  const TriangleMesh& m = l.models[o.model]->mesh;
  std::vector<int> label(m.positions.size(), -1);
  std::vector<std::vector<int>> adj(m.positions.size());
  for (const Eigen::Vector3i& t : m.triangles)
    for (int k = 0; k < 3; ++k) {
      adj[t[k]].push_back(t[(k + 1) % 3]);
      adj[t[(k + 1) % 3]].push_back(t[k]);
    }
  std::vector<std::vector<Eigen::Vector3d>> out;
  for (size_t s = 0; s < m.positions.size(); ++s) {
    if (label[s] >= 0) continue;
    out.emplace_back();
    std::vector<int> stack = {static_cast<int>(s)};
    label[s] = static_cast<int>(out.size()) - 1;
    while (!stack.empty()) {
      const int v = stack.back();
      stack.pop_back();
      out.back().push_back(o.R_m2w * m.positions[v] + o.t_m2w);
      for (int w : adj[v])
        if (label[w] < 0) {
          label[w] = label[s];
          stack.push_back(w);
        }
    }
  }
  return out;
}

// The smallest separating-line gap over the pairs of components of two
// objects that could be within `near` of each other (bounding circles).
double SmallestComponentGap(const Layout& l, const PlacedObject& a, const PlacedObject& b,
                            double near) {
  double worst = INFINITY;
  for (const auto& ca : Components(l, a)) {
    for (const auto& cb : Components(l, b)) {
      Eigen::Vector2d ma = Eigen::Vector2d::Zero(), mb = ma;
      for (const auto& v : ca) ma += v.head<2>() / ca.size();
      for (const auto& v : cb) mb += v.head<2>() / cb.size();
      double ra = 0, rb = 0;
      for (const auto& v : ca) ra = std::max(ra, (v.head<2>() - ma).norm());
      for (const auto& v : cb) rb = std::max(rb, (v.head<2>() - mb).norm());
      if ((ma - mb).norm() > ra + rb + near) continue;
      worst = std::min(worst, BestLineGap(ca, cb));
    }
  }
  return worst;
}

class Layouts : public ::testing::Test {
 protected:
  static ModelLibrary& Lib() {
    static ModelLibrary lib;
    return lib;
  }
  static const LibraryModel* Get(const char* name, double size, uint64_t v = 0) {
    return Lib().Get({name, size, v, ""}).get();
  }
};

void ExpectBitwiseEqual(const Layout& a, const Layout& b) {
  ASSERT_EQ(a.objects.size(), b.objects.size());
  for (size_t i = 0; i < a.objects.size(); ++i) {
    EXPECT_EQ(a.objects[i].model, b.objects[i].model);
    EXPECT_EQ(a.objects[i].R_m2w, b.objects[i].R_m2w);
    EXPECT_EQ(a.objects[i].t_m2w, b.objects[i].t_m2w);
  }
}

TEST_F(Layouts, TableOfNineteenCupsIsTightRestsOnZeroAndNeverOverlaps) {
  std::vector<LayoutItem> items;
  items.push_back({Get("cup", 95, 1), 1, Role::kTarget});
  for (uint64_t v = 2; v <= 7; ++v) items.push_back({Get("cup", 95, v), 3, Role::kDistractor});
  LayoutParams p;
  p.kind = LayoutKind::kTable;
  p.table.radius_mm = 300;
  Rng rng(DeriveSeed(7, 0, 0, Purpose::kLayout));
  const Layout l = MakeLayout(items, p, &rng);
  ASSERT_EQ(l.objects.size(), 19u);
  ASSERT_EQ(l.statics.size(), 1u);
  EXPECT_EQ(l.objects[0].role, Role::kTarget);
  EXPECT_EQ(l.objects[1].role, Role::kDistractor);
  std::vector<std::vector<Eigen::Vector3d>> w;
  double reach = 0;
  for (const PlacedObject& o : l.objects) {
    EXPECT_TRUE(o.annotated);
    EXPECT_NEAR(o.R_m2w.determinant(), 1, 1e-12);
    w.push_back(WorldVertices(l, o));
    double min_z = INFINITY;
    for (const Eigen::Vector3d& v : w.back()) {
      min_z = std::min(min_z, v.z());
      reach = std::max(reach, v.head<2>().norm());
    }
    EXPECT_NEAR(min_z, 0, 1e-6);
  }
  EXPECT_LE(reach, 300 + 1e-9);
  EXPECT_LT(reach, 290);  // compact: well inside the disc
  int touching = 0;
  for (size_t i = 0; i < w.size(); ++i) {
    for (size_t j = i + 1; j < w.size(); ++j) {
      const double gap = SmallestComponentGap(l, l.objects[i], l.objects[j], 5);
      EXPECT_GT(gap, 0.5 * p.table.gap_mm) << i << " " << j;
      touching += gap < 5;
    }
  }
  EXPECT_GE(touching, 19);  // packed: many neighbours within 5 mm
}

TEST_F(Layouts, UniformTableAndDucksAmongDistractors) {
  const std::vector<LayoutItem> items = {{Get("duck", 90), 1, Role::kTarget},
                                         {Get("teapot", 120), 2, Role::kDistractor},
                                         {Get("wuson", 100), 2, Role::kDistractor}};
  LayoutParams p;
  p.table.compact = false;
  p.table.radius_mm = 260;
  Rng rng(DeriveSeed(1, 2, 0, Purpose::kLayout));
  const Layout l = MakeLayout(items, p, &rng);
  ASSERT_EQ(l.objects.size(), 5u);
  for (size_t i = 0; i < l.objects.size(); ++i)
    for (size_t j = i + 1; j < l.objects.size(); ++j)
      EXPECT_GT(SmallestComponentGap(l, l.objects[i], l.objects[j], 1), 0.5);
}

TEST_F(Layouts, PileStacksWithoutOverlapAboveThePlane) {
  const std::vector<LayoutItem> items = {{Get("duck", 60), 4, Role::kTarget},
                                         {Get("fruit", 50, 3), 6, Role::kDistractor}};
  LayoutParams p;
  p.kind = LayoutKind::kPile;
  p.pile.radius_mm = 40;
  Rng rng(DeriveSeed(3, 0, 0, Purpose::kLayout));
  const Layout l = MakeLayout(items, p, &rng);
  ASSERT_EQ(l.objects.size(), 10u);
  int on_plane = 0;
  double top = 0;
  for (const PlacedObject& o : l.objects) {
    double min_z = INFINITY;
    for (const Eigen::Vector3d& v : WorldVertices(l, o)) {
      min_z = std::min(min_z, v.z());
      EXPECT_LE(NormalisedRadiusSquared(o.mvee_w, v), 1 + 1e-9);
    }
    EXPECT_GE(min_z, -1e-9);
    on_plane += min_z < 1e-6;
    top = std::max(top, min_z);
  }
  EXPECT_GE(on_plane, 1);
  EXPECT_GT(top, 30);  // a pile, not a single layer
  for (size_t i = 0; i < l.objects.size(); ++i)
    for (size_t j = i + 1; j < l.objects.size(); ++j)
      EXPECT_TRUE(AlgebraicallySeparated(l.objects[i].mvee_w, l.objects[j].mvee_w))
          << i << " " << j;
}

TEST_F(Layouts, CanopyFruitApartAndLeavesOutsideFruitMvees) {
  const std::vector<LayoutItem> items = {{Get("fruit", 70, 1), 3, Role::kTarget},
                                         {Get("fruit", 65, 2), 5, Role::kDistractor}};
  LayoutParams p;
  p.kind = LayoutKind::kCanopy;
  p.canopy.half_extent_mm = Eigen::Vector3d(90, 90, 70);
  p.canopy.center = Eigen::Vector3d(0, 0, 400);
  p.canopy.leaves = 30;
  p.canopy.leaf = Get("leaf", 60, 5);
  Rng rng(DeriveSeed(5, 1, 0, Purpose::kLayout));
  const Layout l = MakeLayout(items, p, &rng);
  ASSERT_EQ(l.objects.size(), 38u);
  EXPECT_TRUE(l.statics.empty());
  std::vector<Ellipsoid> fruit;
  for (size_t i = 0; i < 8; ++i) {
    const PlacedObject& o = l.objects[i];
    EXPECT_TRUE(o.annotated);
    EXPECT_LE((o.mvee_w.center - p.canopy.center).cwiseAbs().maxCoeff(), 90 + 1e-9);
    fruit.push_back(o.mvee_w);
  }
  for (size_t i = 0; i < fruit.size(); ++i)
    for (size_t j = i + 1; j < fruit.size(); ++j)
      EXPECT_TRUE(AlgebraicallySeparated(fruit[i], fruit[j]));
  for (size_t i = 8; i < l.objects.size(); ++i) {
    const PlacedObject& o = l.objects[i];
    EXPECT_EQ(o.role, Role::kOccluder);
    EXPECT_FALSE(o.annotated);
    EXPECT_EQ(l.models[o.model], p.canopy.leaf);
    const std::vector<Eigen::Vector3d> w = WorldVertices(l, o);
    for (const Eigen::Vector3i& t : l.models[o.model]->mesh.triangles) {
      for (int a = 0; a <= 6; ++a) {
        for (int b = 0; a + b <= 6; ++b) {
          const Eigen::Vector3d x = (a * w[t[0]] + b * w[t[1]] + (6 - a - b) * w[t[2]]) / 6;
          for (const Ellipsoid& f : fruit) ASSERT_GT(NormalisedRadiusSquared(f, x), 1);
        }
      }
    }
    for (size_t j = i + 1; j < l.objects.size(); ++j)
      EXPECT_TRUE(AlgebraicallySeparated(o.mvee_w, l.objects[j].mvee_w));
  }
  // Per-view occluders: new leaves, the same fruit.
  Layout again = l;
  Rng rng2(DeriveSeed(5, 1, 1, Purpose::kOccluders));
  RedrawOccluders(p, &rng2, &again);
  ASSERT_EQ(again.objects.size(), l.objects.size());
  for (size_t i = 0; i < 8; ++i) EXPECT_EQ(again.objects[i].t_m2w, l.objects[i].t_m2w);
  EXPECT_NE(again.objects[8].t_m2w, l.objects[8].t_m2w);
}

TEST_F(Layouts, SameSeedSameLayoutOtherSeedOther) {
  const std::vector<LayoutItem> items = {{Get("duck", 60), 3, Role::kTarget},
                                         {Get("cup", 80), 3, Role::kDistractor}};
  for (LayoutKind kind : {LayoutKind::kTable, LayoutKind::kPile, LayoutKind::kCanopy}) {
    LayoutParams p;
    p.kind = kind;
    p.canopy.leaves = 5;
    p.canopy.leaf = Get("leaf", 60);
    Rng r1(11), r2(11), r3(12);
    const Layout a = MakeLayout(items, p, &r1), b = MakeLayout(items, p, &r2);
    ExpectBitwiseEqual(a, b);
    const Layout c = MakeLayout(items, p, &r3);
    EXPECT_NE(a.objects[0].t_m2w, c.objects[0].t_m2w);
  }
}

TEST_F(Layouts, ClusterCentreOfOneObjectIsItsMveeCentre) {
  LayoutParams p;
  p.kind = LayoutKind::kPile;
  Rng rng(8);
  const Layout l = MakeLayout({{Get("teapot", 100), 1, Role::kTarget}}, p, &rng);
  ASSERT_EQ(AnnotatedMvees(l).size(), 1u);
  EXPECT_TRUE(ClusterCentre(l).isApprox(l.objects[0].mvee_w.center, 1e-12));
  // The world MVEE is the model's moved by the pose.
  const LibraryModel& m = *l.models[0];
  for (const Eigen::Vector3d& v : m.mesh.positions)
    EXPECT_NEAR(
        NormalisedRadiusSquared(m.mvee, v),
        NormalisedRadiusSquared(l.objects[0].mvee_w, l.objects[0].R_m2w * v + l.objects[0].t_m2w),
        1e-9);
}

TEST_F(Layouts, ImpossibleLayoutsNameTheParameter) {
  auto field_of = [](const std::vector<LayoutItem>& items, const LayoutParams& p) {
    Rng rng(1);
    try {
      MakeLayout(items, p, &rng);
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), Error::Kind::kBadInput);
      return e.field();
    }
    return std::string("no error");
  };
  LayoutParams table;
  table.table.radius_mm = 120;
  table.max_attempts = 20;
  table.max_restarts = 1;
  EXPECT_EQ(field_of({{Get("cup", 90), 12, Role::kTarget}}, table), "layout.radius_mm");
  table.table.compact = false;
  EXPECT_EQ(field_of({{Get("cup", 90), 12, Role::kTarget}}, table), "layout.radius_mm");
  LayoutParams canopy;
  canopy.kind = LayoutKind::kCanopy;
  canopy.canopy.half_extent_mm = Eigen::Vector3d(10, 10, 10);
  canopy.max_attempts = 30;
  canopy.canopy.leaves = 0;
  canopy.field = "scenes[0].layout";
  EXPECT_EQ(field_of({{Get("fruit", 70), 5, Role::kTarget}}, canopy),
            "scenes[0].layout.half_extent_mm");
  canopy.canopy.half_extent_mm = Eigen::Vector3d(60, 60, 60);
  canopy.canopy.leaves = 400;
  canopy.canopy.leaf = Get("leaf", 60);
  canopy.canopy.leaf_margin_mm = 0;
  EXPECT_EQ(field_of({{Get("fruit", 40), 1, Role::kTarget}}, canopy), "scenes[0].layout.leaves");
  canopy.canopy.leaf = nullptr;
  EXPECT_EQ(field_of({{Get("fruit", 40), 1, Role::kTarget}}, canopy), "scenes[0].layout.leaf");
  LayoutParams bad;
  bad.table.radius_mm = -3;
  EXPECT_EQ(field_of({{Get("cup", 90), 1, Role::kTarget}}, bad), "layout.radius_mm");
  EXPECT_EQ(field_of({{Get("cup", 90), -1, Role::kTarget}}, LayoutParams{}),
            "layout.objects[0].count");
  EXPECT_EQ(field_of({{Get("cup", 90), 1, Role::kOccluder}}, LayoutParams{}),
            "layout.objects[0].role");
}

}  // namespace
}  // namespace occ
