// The Embree 3 ray-casting renderer: one call renders a view into buffers.
//
// Each model's BVH is built once (AddModel) and instanced into a small
// top-level scene per layout (SetLayout: a commit of instances only). A view
// is traced with 16-wide coherent packets over TBB tiles, one ray through
// every pixel centre for the masks, depth and RGB. With rgb_samples = n > 1
// the RGB of edge pixels (next to a pixel that shows another instance, the
// background, or a depth jump over 2 %) is the mean of n x n samples on a
// regular sub-pixel grid instead (adaptive antialiasing: interiors keep
// their centre sample, which bilinear texture filtering already smooths).
//
// Conventions: pixels (u, v) at integer centres, u right, v down; camera as
// geometry/projection.h (x_c = R_w2c x_w + t_w2c, OpenCV pinhole, K with the
// last row (0, 0, 1)). Depth is z_c in millimetres (not the ray length); 0
// where no surface is hit. Colours in this header are linear RGB in [0, 1];
// Frame::rgb is sRGB-encoded 8-bit.
//
// Shading (linear RGB): albedo * (ambient + color * max(0, n . l)), with l =
// -direction_w / |direction_w|, n the shading normal (interpolated vertex
// normals, else the face normal) turned towards the camera, and the direct
// term 0 where a shadow ray towards the light is blocked (cast_shadows).
// The albedo is the model's texture at the interpolated UV (bilinear, UVs
// repeat, v up as assimp), else the interpolated vertex colour, else
// base_color. Embedded ("*N") or unreadable textures fall back to base_color
// and leave a line in Warnings().
//
// Amodal masks: every labelled instance is traced alone (a one-instance
// scene sharing the model's BVH and the instance's transform) with one ray
// per pixel centre of the image grid, over the pixel box of the projected
// ellipse of its bound grown by one pixel (pixels outside that grown ellipse
// get no ray), which may extend beyond the image: px_count_all counts the
// whole silhouette, also outside the image. Pixels where the instance is
// visible are in its mask without a ray, so mask_visib is a subset of mask
// by construction. complete is false, and px_count_all a lower bound, when
// the region cannot hold the whole silhouette: the bound is missing, not
// wholly in front of the camera (the silhouette may be unbounded in pixels:
// the mask then covers the image only), its box reaches beyond the image
// grown by its size on every side (the mask is clipped there), or a visible
// pixel lies outside the box (the bound does not enclose the instance). A
// bound wholly behind the camera gives an empty, complete mask.
//
// Output bytes depend only on the inputs, never on the number of threads.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "geometry/ellipsoid.h"
#include "geometry/projection.h"
#include "scenes/mesh.h"

namespace occ {

// Per-instance changes to a model's albedo (domain randomisation for
// training data); the default leaves the model's colours as they are, bit
// for bit. First a blend towards a colour, albedo' = (1 - mix) * albedo +
// mix * color (textured models keep their texture's detail, shifted), then
// a procedural texture: albedo' *= 1 - texture * pattern(x_m), pattern in
// [0, 1] a pure function of texture_seed and the hit point x_m in model
// coordinates (mm): two sets of stripes and a 3D checkerboard of random
// directions, period about texture_period_mm, mixed with random weights.
struct Appearance {
  Eigen::Vector3f color = Eigen::Vector3f::Zero();
  float mix = 0;      // in [0, 1]
  float texture = 0;  // in [0, 1]
  float texture_period_mm = 20;
  uint64_t texture_seed = 0;
  bool IsDefault() const { return mix == 0 && texture == 0; }
};

// An instance of a model in the layout: x_w = R_m2w x_m + t_m2w.
struct RenderInstance {
  int model = 0;                                        // handle from Renderer::AddModel
  Eigen::Matrix3d R_m2w = Eigen::Matrix3d::Identity();  // invertible (a rotation)
  Eigen::Vector3d t_m2w = Eigen::Vector3d::Zero();
  // >= 0: an annotated instance (its inst_id, unique in the layout); visible
  // labels and amodal masks are reported for it. -1: unannotated geometry
  // (leaves, table, walls) that occludes but is not reported.
  int label = -1;
  // World-space ellipsoid enclosing the instance (its MVEE): its projected
  // ellipse bounds the amodal pass. Needed for a complete amodal mask.
  std::optional<Ellipsoid> bound;
  Appearance appearance;  // default: the model's own colours
};

struct Light {
  Eigen::Vector3d direction_w = Eigen::Vector3d(0, 0, -1);  // light travels along
  Eigen::Vector3f color = Eigen::Vector3f(1, 1, 1);
  Eigen::Vector3f ambient = Eigen::Vector3f(0.25f, 0.25f, 0.25f);
  bool cast_shadows = false;  // one shadow ray per lit RGB sample
};

struct Background {
  enum class Kind { kSolid, kPattern, kImage };
  Kind kind = Kind::kSolid;
  Eigen::Vector3f color = Eigen::Vector3f(0.5f, 0.5f, 0.5f);   // solid / pattern base
  Eigen::Vector3f color2 = Eigen::Vector3f(0.3f, 0.3f, 0.3f);  // pattern second colour
  // kPattern: smooth noise, stripes and checks mixed between color and
  // color2, every parameter a pure function of this seed.
  uint64_t pattern_seed = 0;
  // kImage: the image, scaled to cover the view (centred, cropped), bilinear.
  // Loaded once per path and cached; unreadable: occ::Error kBadInput.
  std::string image_path;
};

struct ViewSpec {
  Camera camera;
  int width = 640, height = 480;
  int rgb_samples = 1;  // supersampling per axis for RGB, 1..8 (1 = pixel centre)
  bool want_rgb = true;
  bool want_amodal = true;
  // Visibility checks: trace the visible pass only over the pixel box that
  // holds every labelled instance's projected bound (grown by one pixel);
  // the pixels outside read as background (label -1, depth 0). A labelled
  // instance's silhouette lies inside its bound's projection, so its
  // visible pixels, amodal mask and counts are those of a whole frame.
  // Falls back to the whole frame when a labelled instance has no bound or
  // one not wholly in front of the camera. Needs want_rgb = false.
  bool labelled_region_only = false;
  Light light;
  Background background;
};

// The silhouette of one labelled instance rendered alone, on the image's
// pixel grid but over its whole projected extent (possibly beyond the image).
struct AmodalMask {
  int label = -1;
  // Region of the raster: pixels u in [x0, x0 + w), v in [y0, y0 + h).
  int x0 = 0, y0 = 0, w = 0, h = 0;
  std::vector<uint8_t> mask;  // w * h, row-major, 1 inside
  int64_t px_count_all = 0;   // pixels of the silhouette, inside or outside the image
  // False when the region could not cover the whole silhouette (the bound is
  // missing or not wholly in front of the camera): px_count_all is then a
  // lower bound (the pixels inside the image).
  bool complete = true;

  // 1 inside the silhouette; (u, v) anywhere on the raster.
  uint8_t At(int u, int v) const {
    return u >= x0 && u < x0 + w && v >= y0 && v < y0 + h
               ? mask[static_cast<size_t>(v - y0) * w + (u - x0)]
               : 0;
  }
};

struct Frame {
  int width = 0, height = 0;
  std::vector<int32_t> visible_label;  // per pixel: label, or -1 (background or unlabelled)
  std::vector<float> depth;            // per pixel z_c (mm), 0 = no hit
  std::vector<uint8_t> rgb;            // width * height * 3, sRGB 8-bit (empty unless want_rgb)
  std::vector<AmodalMask> amodal;  // labelled instances in layout order (empty unless want_amodal)
};

class Renderer {
 public:
  Renderer();
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Builds the model's BVH once and loads its texture; returns its handle.
  // A mesh with no triangles, a vertex index out of range or attribute
  // arrays of the wrong size: occ::Error kBadInput.
  int AddModel(const TriangleMesh& mesh);

  // Replaces the instances of the top-level scene (cheap: a top-level commit
  // and one small scene per labelled instance). An unknown model handle, a
  // repeated label or a singular R_m2w: occ::Error kBadInput.
  void SetLayout(const std::vector<RenderInstance>& instances);

  // Renders one view of the current layout. Call from one thread at a time;
  // internally parallel over tiles (TBB). A bad view (size, samples, K):
  // occ::Error kBadInput.
  Frame Render(const ViewSpec& view) const;
  // The same into *frame, reusing its buffers: no allocation when the image
  // size and the labelled instances are unchanged (for loops over views).
  void Render(const ViewSpec& view, Frame* frame) const;

  // Messages about inputs that were replaced by defaults (textures).
  const std::vector<std::string>& Warnings() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace occ
