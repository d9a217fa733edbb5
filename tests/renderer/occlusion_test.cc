// Visible labels under occlusion, amodal masks against renders of the
// instance alone, truncation at the image border, and input errors.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "renderer/renderer.h"
#include "scenes/trajectory.h"
#include "tests/renderer/render_test_util.h"
#include "util/error.h"

namespace occ {
namespace {

struct Models {
  Renderer renderer;
  int sphere, box, plane;
  Models() {
    sphere = renderer.AddModel(test::MakeSphere(50, 64, 128));
    box = renderer.AddModel(test::MakeBox({30, 30, 30}));
    plane = renderer.AddModel(test::MakePlane(1000));
  }
  RenderInstance Sphere(const Eigen::Vector3d& c, int label) const {
    RenderInstance i;
    i.model = sphere;
    i.t_m2w = c;
    i.label = label;
    i.bound = test::Sphere(c, 50);
    return i;
  }
  RenderInstance Box(const Eigen::Vector3d& c, int label) const {
    RenderInstance i;
    i.model = box;
    i.t_m2w = c;
    i.R_m2w = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    i.label = label;
    i.bound = test::Sphere(c, 30 * std::sqrt(3.0) + 1e-6);
    return i;
  }
  RenderInstance Wall() const {  // unlabelled, behind everything
    RenderInstance i;
    i.model = plane;
    i.R_m2w = Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
    i.t_m2w = {0, 300, 0};
    return i;
  }
};

ViewSpec View(int w, int h, double f, double cx, double cy) {
  ViewSpec v;
  v.width = w;
  v.height = h;
  v.want_rgb = false;
  v.camera = LookAt({0, -500, 80}, {0, 0, 0}, Intrinsics(f, f, cx, cy));
  return v;
}

const Eigen::Vector3d kSphereAt(0, 0, 0), kBoxAt(25, -250, 20);

TEST(Occlusion, VisibleLabelsHonourDepthOrder) {
  Models m;
  const ViewSpec view = View(240, 180, 300, 120, 90);
  m.renderer.SetLayout({m.Sphere(kSphereAt, 0), m.Box(kBoxAt, 1), m.Wall()});
  const Frame all = m.renderer.Render(view);
  m.renderer.SetLayout({m.Sphere(kSphereAt, 0)});
  const Frame sphere = m.renderer.Render(view);
  m.renderer.SetLayout({m.Box(kBoxAt, 1)});
  const Frame box = m.renderer.Render(view);
  int occluded = 0, wall = 0;
  for (size_t p = 0; p < all.visible_label.size(); ++p) {
    // The box lies wholly in front of the sphere.
    const int expected = box.visible_label[p] == 1 ? 1 : sphere.visible_label[p] == 0 ? 0 : -1;
    EXPECT_EQ(all.visible_label[p], expected) << p;
    occluded += box.visible_label[p] == 1 && sphere.visible_label[p] == 0;
    if (expected == -1) {
      EXPECT_GT(all.depth[p], 700.0f);  // the unlabelled wall, still in depth
      ++wall;
    } else {
      EXPECT_FLOAT_EQ(all.depth[p], expected == 1 ? box.depth[p] : sphere.depth[p]);
    }
  }
  EXPECT_GT(occluded, 500);
  EXPECT_GT(wall, 1000);
  ASSERT_EQ(all.amodal.size(), 2u);  // the wall is not reported
}

TEST(Amodal, OccludedInstanceEqualsItsUnoccludedRender) {
  Models m;
  const ViewSpec view = View(240, 180, 300, 120, 90);
  m.renderer.SetLayout({m.Wall(), m.Box(kBoxAt, 1), m.Sphere(kSphereAt, 4)});
  ViewSpec with_amodal = view;
  with_amodal.want_amodal = true;
  const Frame all = m.renderer.Render(with_amodal);
  m.renderer.SetLayout({m.Sphere(kSphereAt, 4)});
  const Frame alone = m.renderer.Render(view);
  ASSERT_EQ(all.amodal.size(), 2u);
  const AmodalMask& mask = all.amodal[1];
  ASSERT_EQ(mask.label, 4);
  EXPECT_TRUE(mask.complete);
  int64_t alone_count = 0, visible = 0;
  for (int v = 0; v < view.height; ++v) {
    for (int u = 0; u < view.width; ++u) {
      const bool in_alone = alone.visible_label[v * view.width + u] == 4;
      alone_count += in_alone;
      visible += all.visible_label[v * view.width + u] == 4;
      EXPECT_EQ(mask.At(u, v), in_alone ? 1 : 0) << u << "," << v;
    }
  }
  EXPECT_EQ(mask.px_count_all, alone_count);  // wholly inside the image
  EXPECT_LT(visible, alone_count * 0.9);      // and really occluded
}

TEST(Amodal, MaskVisibIsInsideMask) {
  Models m;
  ViewSpec view = View(240, 180, 300, 120, 90);
  view.want_amodal = true;
  m.renderer.SetLayout(
      {m.Sphere(kSphereAt, 0), m.Box(kBoxAt, 1), m.Box({-40, -120, -10}, 2), m.Wall()});
  const Frame f = m.renderer.Render(view);
  ASSERT_EQ(f.amodal.size(), 3u);
  for (const AmodalMask& mask : f.amodal) {
    int64_t visible = 0;
    for (int v = 0; v < view.height; ++v) {
      for (int u = 0; u < view.width; ++u) {
        if (f.visible_label[v * view.width + u] != mask.label) continue;
        ++visible;
        EXPECT_EQ(mask.At(u, v), 1) << mask.label << " " << u << "," << v;
      }
    }
    EXPECT_GT(visible, 0);
    EXPECT_GE(mask.px_count_all, visible);
  }
}

// Visibility checks trace only the box of the labelled instances' bounds:
// their visible pixels, depths there and amodal masks are the whole frame's,
// the occluders outside read as background, and RGB is refused.
TEST(Renderer, LabelledRegionOnlyKeepsTheLabelledInstancesExact) {
  Models m;
  ViewSpec view = View(240, 180, 300, 120, 90);
  view.want_amodal = true;
  RenderInstance occluder = m.Box(kBoxAt, 1);
  occluder.label = -1;
  m.renderer.SetLayout({m.Sphere(kSphereAt, 0), occluder, m.Wall()});
  const Frame whole = m.renderer.Render(view);
  ViewSpec part_view = view;
  part_view.labelled_region_only = true;
  const Frame part = m.renderer.Render(part_view);
  int inside = 0, outside = 0, occluded = 0;
  for (size_t p = 0; p < whole.visible_label.size(); ++p) {
    EXPECT_EQ(part.visible_label[p] == 0, whole.visible_label[p] == 0) << p;
    EXPECT_LE(part.visible_label[p], 0);
    if (whole.visible_label[p] == 0) {
      EXPECT_EQ(part.depth[p], whole.depth[p]) << p;
      ++inside;
    } else if (part.depth[p] == 0) {
      ++outside;  // not traced: beyond the sphere's bound
    } else {
      ++occluded;  // traced: the occluder or wall within the bound's box
    }
  }
  EXPECT_GT(inside, 500);
  EXPECT_GT(outside, 10000);
  EXPECT_GT(occluded, 100);
  ASSERT_EQ(part.amodal.size(), 1u);
  ASSERT_EQ(whole.amodal.size(), 1u);
  EXPECT_EQ(part.amodal[0].mask, whole.amodal[0].mask);
  EXPECT_EQ(part.amodal[0].px_count_all, whole.amodal[0].px_count_all);
  EXPECT_EQ(part.amodal[0].complete, whole.amodal[0].complete);
  EXPECT_TRUE(part.amodal[0].complete);
  part_view.want_rgb = true;
  EXPECT_THROW(m.renderer.Render(part_view), Error);
}

TEST(Amodal, ExtendsBeyondTheImageBorder) {
  Models m;
  // The sphere is cut by the right border of the small image; the big image
  // has the same pixel grid shifted by (margin, margin) and holds it whole.
  const int margin = 70;
  ViewSpec small = View(200, 150, 300, 100, 75);
  small.want_amodal = true;
  ViewSpec big = View(200 + 2 * margin, 150 + 2 * margin, 300, 100 + margin, 75 + margin);
  big.want_amodal = true;
  const Eigen::Vector3d c(170, 0, 0);
  m.renderer.SetLayout({m.Sphere(c, 3)});
  const Frame fs = m.renderer.Render(small);
  const Frame fb = m.renderer.Render(big);
  ASSERT_EQ(fs.amodal.size(), 1u);
  ASSERT_EQ(fb.amodal.size(), 1u);
  const AmodalMask &ms = fs.amodal[0], &mb = fb.amodal[0];
  EXPECT_TRUE(ms.complete);
  EXPECT_GT(ms.x0 + ms.w, small.width);  // the region leaves the image
  int64_t big_visible = 0, small_visible = 0;
  for (int v = 0; v < big.height; ++v) {
    for (int u = 0; u < big.width; ++u) {
      EXPECT_EQ(ms.At(u - margin, v - margin), mb.At(u, v)) << u << "," << v;
      big_visible += fb.visible_label[v * big.width + u] == 3;
    }
  }
  for (int32_t label : fs.visible_label) small_visible += label == 3;
  EXPECT_EQ(ms.px_count_all, mb.px_count_all);
  EXPECT_EQ(mb.px_count_all, big_visible);  // wholly inside the big image
  EXPECT_GT(small_visible, 100);
  EXPECT_LT(small_visible, ms.px_count_all * 0.8);  // truncation is occlusion
}

TEST(Amodal, BoundsNotInFrontOfTheCamera) {
  Models m;
  ViewSpec view = View(160, 120, 200, 80, 60);
  view.want_amodal = true;
  // Behind the camera (at y = -500): nothing to see, a complete empty mask.
  // Around the camera: the mask covers the image only and is incomplete.
  m.renderer.SetLayout({m.Sphere({0, -900, 80}, 1), m.Sphere({0, -480, 80}, 2)});
  const Frame f = m.renderer.Render(view);
  ASSERT_EQ(f.amodal.size(), 2u);
  EXPECT_TRUE(f.amodal[0].complete);
  EXPECT_EQ(f.amodal[0].px_count_all, 0);
  EXPECT_FALSE(f.amodal[1].complete);
  EXPECT_EQ(f.amodal[1].w, view.width);
  EXPECT_EQ(f.amodal[1].h, view.height);
}

TEST(Renderer, RejectsBadInput) {
  Models m;
  EXPECT_THROW(m.renderer.AddModel(TriangleMesh{}), Error);
  TriangleMesh bad = test::MakeBox({1, 1, 1});
  bad.triangles[3] = {0, 1, 8};
  EXPECT_THROW(m.renderer.AddModel(bad), Error);
  RenderInstance unknown;
  unknown.model = 99;
  EXPECT_THROW(m.renderer.SetLayout({unknown}), Error);
  EXPECT_THROW(m.renderer.SetLayout({m.Sphere(kSphereAt, 1), m.Box(kBoxAt, 1)}), Error);
  ViewSpec view = View(64, 48, 100, 32, 24);
  view.camera.K(2, 2) = 2;
  EXPECT_THROW(m.renderer.Render(view), Error);
  view = View(0, 48, 100, 32, 24);
  EXPECT_THROW(m.renderer.Render(view), Error);
  view = View(64, 48, 100, 32, 24);
  view.want_rgb = true;
  view.background.kind = Background::Kind::kImage;
  view.background.image_path = "/nonexistent/background.png";
  try {
    m.renderer.Render(view);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kBadInput);
    EXPECT_EQ(e.file(), view.background.image_path);
  }
}

}  // namespace
}  // namespace occ
