// A finely tessellated sphere rendered: silhouette against the projected
// ellipse of the sphere (geometry/projection.h), depth against the analytic
// ray-sphere intersection.
#include <gtest/gtest.h>

#include <cmath>

#include "geometry/ellipse.h"
#include "geometry/projection.h"
#include "renderer/renderer.h"
#include "scenes/trajectory.h"
#include "tests/renderer/render_test_util.h"

namespace occ {
namespace {

constexpr double kRadius = 80;

struct SphereScene {
  Renderer renderer;
  Eigen::Vector3d center{200, 0, -100};
  ViewSpec view;
  Ellipse ellipse;

  SphereScene() {
    const int model = renderer.AddModel(test::MakeSphere(kRadius, 160, 320));
    RenderInstance inst;
    inst.model = model;
    inst.t_m2w = center;
    inst.label = 7;
    inst.bound = test::Sphere(center, kRadius);
    renderer.SetLayout({inst});
    view.width = 320;
    view.height = 240;
    // 29 degrees off the axis, so that the sphere's image is a proper
    // ellipse (around u = 260, v = 170).
    view.camera = LookAt({0, -400, 0}, {0, 0, 0}, Intrinsics(200, 200, 160, 120));
    const Projection p = ProjectEllipsoid(test::Sphere(center, kRadius), view.camera);
    EXPECT_EQ(p.status, ProjectionStatus::kEllipse);
    ellipse = *p.ellipse;
  }
};

Ellipse Grown(const Ellipse& e, double d) {
  Ellipse g = e;
  g.a += d;
  g.b += d;
  return g;
}

TEST(Silhouette, MatchesProjectedEllipseWithinOnePixel) {
  SphereScene s;
  ASSERT_LT(s.ellipse.b * 1.05, s.ellipse.a);  // really an ellipse
  const Frame f = s.renderer.Render(s.view);
  const Ellipse inner = Grown(s.ellipse, -1), outer = Grown(s.ellipse, 1);
  int inside = 0, boundary = 0;
  for (int v = 0; v < f.height; ++v) {
    for (int u = 0; u < f.width; ++u) {
      const Eigen::Vector2d x(u, v);
      const int label = f.visible_label[v * f.width + u];
      if (ImplicitValue(inner, x) < 0) {
        EXPECT_EQ(label, 7) << u << "," << v;
        ++inside;
      } else if (ImplicitValue(outer, x) > 0) {
        EXPECT_EQ(label, -1) << u << "," << v;
      } else {
        ++boundary;
      }
    }
  }
  EXPECT_GT(inside, 2000);
  EXPECT_LT(boundary, 4 * 2 * kPi * s.ellipse.a);
  // The amodal mask of the unoccluded sphere has the same silhouette.
  ASSERT_EQ(f.amodal.size(), 1u);
  const AmodalMask& m = f.amodal[0];
  EXPECT_EQ(m.label, 7);
  EXPECT_TRUE(m.complete);
  int64_t count = 0;
  for (int v = m.y0 - 2; v < m.y0 + m.h + 2; ++v) {
    for (int u = m.x0 - 2; u < m.x0 + m.w + 2; ++u) {
      const Eigen::Vector2d x(u, v);
      if (ImplicitValue(inner, x) < 0) {
        EXPECT_EQ(m.At(u, v), 1) << u << "," << v;
      }
      if (ImplicitValue(outer, x) > 0) {
        EXPECT_EQ(m.At(u, v), 0) << u << "," << v;
      }
      count += m.At(u, v);
    }
  }
  EXPECT_EQ(count, m.px_count_all);
  EXPECT_NEAR(static_cast<double>(m.px_count_all), s.ellipse.area(), 2 * kPi * s.ellipse.a);
}

TEST(Depth, EqualsAnalyticRaySphereZ) {
  SphereScene s;
  s.view.want_rgb = false;
  const Frame f = s.renderer.Render(s.view);
  int checked = 0;
  double max_gap = 0;
  for (int v = 0; v < f.height; ++v) {
    for (int u = 0; u < f.width; ++u) {
      const float depth = f.depth[v * f.width + u];
      const double value = ImplicitValue(s.ellipse, Eigen::Vector2d(u, v));
      if (value > 0.02) {
        EXPECT_EQ(depth, 0.0f) << u << "," << v;
        continue;
      }
      if (value > -0.2) continue;  // grazing rays near the silhouette
      const double z = test::RaySphereDepth(s.view.camera, u, v, s.center, kRadius);
      ASSERT_GT(z, 0);
      // The inscribed mesh lies within 0.01 mm inside the sphere, so the
      // ray meets it at most 0.01 / cos(incidence) behind the sphere.
      EXPECT_GE(depth - z, -0.002) << u << "," << v;
      EXPECT_LE(depth - z, 0.03) << u << "," << v;
      // z along the optical axis, not the ray length.
      const double length = z * Eigen::Vector3d((u - 160.0) / 200, (v - 120.0) / 200, 1).norm();
      max_gap = std::max(max_gap, length - depth);
      ++checked;
    }
  }
  EXPECT_GT(checked, 2000);
  EXPECT_GT(max_gap, 1.0);
}

}  // namespace
}  // namespace occ
