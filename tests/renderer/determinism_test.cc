// Output bytes do not depend on the number of threads (BVH builds included).
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <Eigen/Geometry>

#include "renderer/renderer.h"
#include "scenes/trajectory.h"
#include "tests/renderer/render_test_util.h"

namespace occ {
namespace {

Frame RenderWithThreads(int threads) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
  Renderer r;
  const int sphere = r.AddModel(test::MakeSphere(40, 48, 96));
  TriangleMesh box_mesh = test::MakeBox({25, 15, 35});
  box_mesh.colors.resize(8);
  for (int i = 0; i < 8; ++i) box_mesh.colors[i] = Eigen::Vector3f(0.1f * i, 1 - 0.1f * i, 0.5f);
  const int box = r.AddModel(box_mesh);
  const int plane = r.AddModel(test::MakePlane(2000));
  std::vector<RenderInstance> layout;
  for (int i = 0; i < 6; ++i) {
    RenderInstance inst;
    inst.model = i % 2 == 0 ? sphere : box;
    inst.R_m2w =
        Eigen::AngleAxisd(0.7 * i, Eigen::Vector3d(1, 1, 2).normalized()).toRotationMatrix();
    inst.t_m2w = Eigen::Vector3d(60 * std::cos(1.1 * i), 60 * std::sin(1.1 * i), 45 + 5 * i);
    inst.label = 10 + i;
    inst.bound = test::Sphere(inst.t_m2w, i % 2 == 0 ? 40 : 46);
    layout.push_back(inst);
  }
  RenderInstance floor;
  floor.model = plane;
  layout.push_back(floor);
  r.SetLayout(layout);
  ViewSpec view;
  view.width = 203;  // not a multiple of the tile size
  view.height = 151;
  view.camera = LookAt({250, -380, 260}, {0, 0, 40}, Intrinsics(260, 260, 101.5, 75));
  view.rgb_samples = 2;
  view.light.direction_w = {-0.4, 0.3, -1};
  view.light.cast_shadows = true;
  view.background.kind = Background::Kind::kPattern;
  view.background.pattern_seed = 5;
  return r.Render(view);
}

TEST(Determinism, SameBytesWithOneAndTwoThreads) {
  const Frame one = RenderWithThreads(1);
  const Frame two = RenderWithThreads(2);
  EXPECT_EQ(one.visible_label, two.visible_label);
  EXPECT_EQ(one.depth, two.depth);
  EXPECT_EQ(one.rgb, two.rgb);
  ASSERT_EQ(one.amodal.size(), 6u);
  ASSERT_EQ(one.amodal.size(), two.amodal.size());
  for (size_t i = 0; i < one.amodal.size(); ++i) {
    EXPECT_EQ(one.amodal[i].x0, two.amodal[i].x0);
    EXPECT_EQ(one.amodal[i].y0, two.amodal[i].y0);
    EXPECT_EQ(one.amodal[i].mask, two.amodal[i].mask);
    EXPECT_EQ(one.amodal[i].px_count_all, two.amodal[i].px_count_all);
    EXPECT_GT(one.amodal[i].px_count_all, 0);
  }
}

}  // namespace
}  // namespace occ
