// RGB against analytic shading: Lambert plus ambient on planes, shadows,
// textures, and the three kinds of background.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>

#include "renderer/renderer.h"
#include "scenes/trajectory.h"
#include "tests/common/temp_folder.h"
#include "tests/renderer/render_test_util.h"

namespace occ {
namespace {

std::array<int, 3> Pixel(const Frame& f, int u, int v) {
  const size_t p = 3 * (static_cast<size_t>(v) * f.width + u);
  return {f.rgb[p], f.rgb[p + 1], f.rgb[p + 2]};
}

void ExpectRgbNear(const std::array<int, 3>& got, const Eigen::Vector3d& linear, int tol,
                   const std::string& where) {
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(got[k], test::SrgbByte(linear[k]), tol) << where << " channel " << k;
}

ViewSpec Oblique(int w, int h) {
  ViewSpec v;
  v.width = w;
  v.height = h;
  v.want_amodal = false;
  v.camera = LookAt({0, -300, 400}, {0, 0, 0}, Intrinsics(300, 300, w / 2.0, h / 2.0));
  return v;
}

TEST(Shading, LambertPlaneEqualsAmbientPlusDiffuse) {
  Renderer r;
  TriangleMesh plane = test::MakePlane(80);
  plane.base_color = {0.6f, 0.4f, 0.2f};
  const int model = r.AddModel(plane);
  RenderInstance inst;
  inst.model = model;
  inst.label = 0;
  r.SetLayout({inst});
  const Eigen::Vector3d albedo(0.6, 0.4, 0.2), ambient(0.2, 0.25, 0.3), color(0.9, 0.8, 0.7);
  for (const Eigen::Vector3d& dir : {Eigen::Vector3d(0.3, 0.2, -1), Eigen::Vector3d(0, 0, 1)}) {
    ViewSpec view = Oblique(160, 120);
    view.light.direction_w = dir;
    view.light.ambient = ambient.cast<float>();
    view.light.color = color.cast<float>();
    view.background.color = {0.05f, 0.9f, 0.05f};
    const Frame f = r.Render(view);
    const double n_dot_l = std::max(0.0, Eigen::Vector3d::UnitZ().dot(-dir.normalized()));
    const Eigen::Vector3d expected = albedo.cwiseProduct(ambient + color * n_dot_l);
    int plane_px = 0, bg_px = 0;
    for (int v = 0; v < f.height; ++v) {
      for (int u = 0; u < f.width; ++u) {
        if (f.visible_label[v * f.width + u] == 0) {
          ExpectRgbNear(Pixel(f, u, v), expected, 1, "plane");
          ++plane_px;
        } else {
          EXPECT_EQ(f.depth[v * f.width + u], 0.0f);
          ExpectRgbNear(Pixel(f, u, v), {0.05, 0.9, 0.05}, 0, "background");
          ++bg_px;
        }
      }
    }
    EXPECT_GT(plane_px, 2000);
    EXPECT_GT(bg_px, 2000);
  }
}

TEST(Shading, VertexColoursAndSupersampling) {
  Renderer r;
  TriangleMesh plane = test::MakePlane(80);
  plane.uvs.clear();
  plane.colors.assign(4, Eigen::Vector3f(0.1f, 0.5f, 0.9f));
  RenderInstance inst;
  inst.model = r.AddModel(plane);
  inst.label = 0;
  r.SetLayout({inst});
  ViewSpec view = Oblique(160, 120);
  view.light.direction_w = {0, 0, -1};
  view.light.ambient = {0.1f, 0.1f, 0.1f};
  view.light.color = {0.5f, 0.5f, 0.5f};
  view.background.color = {0, 0, 0};
  view.rgb_samples = 3;
  const Frame f = r.Render(view);
  const Eigen::Vector3d lit = Eigen::Vector3d(0.1, 0.5, 0.9) * 0.6;
  int mixed = 0;
  for (int v = 1; v + 1 < f.height; ++v) {
    for (int u = 1; u + 1 < f.width; ++u) {
      bool all_in = true, all_out = true;  // the 3 x 3 neighbourhood
      for (int dv = -1; dv <= 1; ++dv)
        for (int du = -1; du <= 1; ++du) {
          const bool in = f.visible_label[(v + dv) * f.width + u + du] == 0;
          all_in = all_in && in;
          all_out = all_out && !in;
        }
      if (all_in) ExpectRgbNear(Pixel(f, u, v), lit, 1, "inside");
      if (all_out) ExpectRgbNear(Pixel(f, u, v), {0, 0, 0}, 0, "outside");
      if (!all_in && !all_out) {
        const int g = Pixel(f, u, v)[2];
        mixed += g > 0 && g < test::SrgbByte(lit[2]) - 1;
      }
    }
  }
  EXPECT_GT(mixed, 50);  // edges are antialiased
}

TEST(Shading, ShadowRaysDarkenWhatTheLightCannotSee) {
  Renderer r;
  TriangleMesh ground = test::MakePlane(1000);
  ground.base_color = {0.5f, 0.5f, 0.5f};
  RenderInstance floor, box;
  floor.model = r.AddModel(ground);
  box.model = r.AddModel(test::MakeBox({30, 30, 30}));
  box.t_m2w = {0, 0, 60};
  box.label = 0;
  r.SetLayout({floor, box});
  ViewSpec view;
  view.width = 160;
  view.height = 120;
  view.want_amodal = false;
  view.camera = LookAt({0, -400, 300}, {0, 0, 0}, Intrinsics(200, 200, 80, 60));
  view.light.direction_w = {0, 0, -1};
  view.light.ambient = {0.2f, 0.2f, 0.2f};
  view.light.color = {0.8f, 0.8f, 0.8f};
  view.light.cast_shadows = true;
  const Frame f = r.Render(view);
  // Under the box: ambient only. Far from it: fully lit.
  ASSERT_EQ(f.visible_label[60 * 160 + 80], -1);
  ExpectRgbNear(Pixel(f, 80, 60), Eigen::Vector3d::Constant(0.1), 1, "shadow");
  const Eigen::Vector2d far = view.camera.Project({150, 0, 0});
  ExpectRgbNear(Pixel(f, std::lround(far.x()), std::lround(far.y())),
                Eigen::Vector3d::Constant(0.5), 1, "lit");
  view.light.cast_shadows = false;
  const Frame g = r.Render(view);
  ExpectRgbNear(Pixel(g, 80, 60), Eigen::Vector3d::Constant(0.5), 1, "no shadows");
}

TEST(Shading, TextureIsSampledAtTheInterpolatedUv) {
  // 2 x 2 texture, row 0 on top: red, green / blue, white.
  const uint8_t texels[12] = {200, 30, 30, 30, 200, 30, 30, 30, 200, 220, 220, 220};
  const test::TempFolder tmp("occ_render_test");
  const std::string path = (tmp.path() / "texture.png").string();
  test::WriteRgbImage(path, 2, 2, texels);
  Renderer r;
  TriangleMesh plane = test::MakePlane(100);
  plane.texture_path = path;
  plane.colors.assign(4, Eigen::Vector3f(0, 0, 0));  // the texture wins
  RenderInstance inst;
  inst.model = r.AddModel(plane);
  EXPECT_TRUE(r.Warnings().empty());
  r.SetLayout({inst});
  ViewSpec view;
  view.width = view.height = 200;
  view.want_amodal = false;
  // Straight down (x_c world +x, y_c world -y: scenes/trajectory.h): pixel
  // (50 + 100 i, 50 + 100 j) sees uv (0.25 + 0.5 i, 0.75 - 0.5 j), the
  // centre of texel (i, j).
  view.camera = LookAt({0, 0, 500}, {0, 0, 0}, Intrinsics(500, 500, 100, 100));
  view.light.ambient = {1, 1, 1};
  view.light.color = {0, 0, 0};
  const Frame f = r.Render(view);
  for (int j = 0; j < 2; ++j) {
    for (int i = 0; i < 2; ++i) {
      const uint8_t* t = texels + 3 * (2 * j + i);
      const std::array<int, 3> got = Pixel(f, 50 + 100 * i, 50 + 100 * j);
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(got[k], t[k], 1) << i << j << k;
    }
  }
  std::filesystem::remove(path);
  // A missing texture falls back to the base colour, with a warning.
  plane.texture_path = (tmp.path() / "missing.png").string();
  r.AddModel(plane);
  EXPECT_EQ(r.Warnings().size(), 1u);
}

TEST(Background, PatternIsAPureFunctionOfTheSeed) {
  Renderer r;
  ViewSpec view = Oblique(96, 64);
  view.background.kind = Background::Kind::kPattern;
  view.background.color = {0.8f, 0.2f, 0.1f};
  view.background.color2 = {0.1f, 0.3f, 0.9f};
  view.background.pattern_seed = 11;
  const Frame a = r.Render(view);
  const Frame b = r.Render(view);
  view.background.pattern_seed = 12;
  const Frame c = r.Render(view);
  EXPECT_EQ(a.rgb, b.rgb);
  EXPECT_NE(a.rgb, c.rgb);
  std::array<int, 3> lo{255, 255, 255}, hi{0, 0, 0};
  for (size_t p = 0; p < a.rgb.size(); ++p) {
    lo[p % 3] = std::min<int>(lo[p % 3], a.rgb[p]);
    hi[p % 3] = std::max<int>(hi[p % 3], a.rgb[p]);
  }
  const std::array<int, 3> c1{test::SrgbByte(0.8), test::SrgbByte(0.2), test::SrgbByte(0.1)};
  const std::array<int, 3> c2{test::SrgbByte(0.1), test::SrgbByte(0.3), test::SrgbByte(0.9)};
  for (int k = 0; k < 3; ++k) {
    EXPECT_GE(lo[k], std::min(c1[k], c2[k]) - 1);
    EXPECT_LE(hi[k], std::max(c1[k], c2[k]) + 1);
  }
  EXPECT_GT(hi[2] - lo[2], 40);  // a pattern, not a flat colour
}

// A static scene's views share a background: from the second view on the
// renderer reads its pixel-centre colours from a table. Every frame, with
// supersampled edges (whose sub-pixel samples still compute the pattern),
// equals the first frame and a fresh renderer's, and a view with another
// background in between changes nothing.
TEST(Background, RepeatedViewsReadTheSameColoursAsTheFirst) {
  const TriangleMesh box = test::MakeBox({40, 40, 40});
  ViewSpec view = Oblique(120, 90);
  view.rgb_samples = 2;
  view.background.kind = Background::Kind::kPattern;
  view.background.pattern_seed = 5;
  ViewSpec other = view;
  other.background.pattern_seed = 6;
  Renderer fresh;
  RenderInstance inst;
  inst.model = fresh.AddModel(box);
  fresh.SetLayout({inst});
  const Frame expected = fresh.Render(view);
  Renderer r;
  inst.model = r.AddModel(box);
  r.SetLayout({inst});
  std::vector<Frame> frames;
  for (const ViewSpec* v : {&view, &view, &view, &other, &view, &view})
    frames.push_back(r.Render(*v));
  int background_pixels = 0;
  for (int label : expected.visible_label) background_pixels += label < 0;
  EXPECT_GT(background_pixels, 1000);
  for (size_t i : {0, 1, 2, 4, 5}) EXPECT_EQ(frames[i].rgb, expected.rgb) << i;
  EXPECT_NE(frames[3].rgb, expected.rgb);
}

TEST(Background, ImageIsScaledToCover) {
  // 4 x 2: left half red, right half blue. An 80 x 80 view covers it at 40x
  // and shows its middle two columns: pixel u sees texel x = (u + 0.5) / 40
  // + 1, pure red up to u = 19, pure blue from u = 60.
  uint8_t rgb[24];
  for (int p = 0; p < 8; ++p) {
    const bool left = p % 4 < 2;
    rgb[3 * p] = left ? 255 : 0;
    rgb[3 * p + 1] = 0;
    rgb[3 * p + 2] = left ? 0 : 255;
  }
  const test::TempFolder tmp("occ_render_test");
  const std::string path = (tmp.path() / "background.png").string();
  test::WriteRgbImage(path, 4, 2, rgb);
  Renderer r;
  ViewSpec view = Oblique(80, 80);
  view.background.kind = Background::Kind::kImage;
  view.background.image_path = path;
  const Frame f = r.Render(view);
  std::filesystem::remove(path);
  for (int v : {0, 40, 79}) {
    EXPECT_EQ(Pixel(f, 0, v), (std::array<int, 3>{255, 0, 0}));
    EXPECT_EQ(Pixel(f, 19, v), (std::array<int, 3>{255, 0, 0}));
    EXPECT_EQ(Pixel(f, 60, v), (std::array<int, 3>{0, 0, 255}));
    EXPECT_EQ(Pixel(f, 79, v), (std::array<int, 3>{0, 0, 255}));
  }
  const std::array<int, 3> mid = Pixel(f, 39, 40);
  EXPECT_GT(mid[0], 0);
  EXPECT_GT(mid[2], 0);
}

}  // namespace
}  // namespace occ
