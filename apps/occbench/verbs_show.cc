// show (overlay pictures, bench/overlay.h), SPEC section 4: argument parsing
// and dispatch only.
#include <cstdio>
#include <string>

#include "apps/occbench/verbs.h"
#include "bench/overlay.h"
#include "util/error.h"

namespace occ::app {
namespace {

struct ShowArgs {
  std::string data, detections, estimates, out, images;
  int scene = 0;
  int image = -1;
  bool grid = false;
  bool no_labels = false;
  int every = 1;
  int tile_width = 320;
  int columns = 0;
};

int RunShow(const ShowArgs& a) {
  if (!a.grid && a.image < 0) {
    throw BadInput("", "--image", "expected an image id (or --grid)");
  }
  if (!a.grid && (!a.images.empty() || a.every != 1)) {
    throw BadInput("", "--images/--every", "only with --grid");
  }
  const OverlayInputs in = LoadOverlayInputs(a.data, a.scene, a.detections, a.estimates);
  ImageRgb8 picture;
  if (a.grid) {
    std::string list = a.images;
    if (list.empty() && a.image >= 0) list = std::to_string(a.image);
    GridOptions o;
    o.tile_width = a.tile_width;
    o.columns = a.columns;
    o.labels = !a.no_labels;
    picture = DrawContactSheet(in, SelectImages(in, list, a.every), o);
  } else {
    picture = DrawOverlay(in, a.image, 1, !a.no_labels);
  }
  WriteOverlayPng(a.out, picture);
  std::printf("wrote %s (%dx%d)\n", a.out.c_str(), picture.width, picture.height);
  return 0;
}

}  // namespace

void AddShowVerbs(CLI::App& app, VerbTable& verbs) {
  static ShowArgs s;
  CLI::App* show =
      app.add_subcommand("show",
                         "Overlay picture of one image: GT ellipses (green) with visib_fract, "
                         "detections (red) with their sigmas, estimated ellipsoids projected "
                         "(cyan)");
  show->add_option("--data", s.data, "Dataset folder")->required();
  show->add_option("--scene", s.scene, "Scene id")->required();
  show->add_option("--image", s.image, "Image id (required without --grid)");
  show->add_option("--detections", s.detections, "Detections file");
  show->add_option("--estimates", s.estimates, "Estimates file");
  show->add_option("--out", s.out, "Output PNG")->required();
  show->add_flag("--grid", s.grid, "Contact sheet of many views of the scene (all by default)");
  show->add_option("--images", s.images, "--grid: image ids and ranges, e.g. 0,4,8-11");
  show->add_option("--every", s.every, "--grid: every K-th image")->check(CLI::Range(1, 1 << 20));
  show->add_option("--tile-width", s.tile_width, "--grid: tile width in pixels (default 320)")
      ->check(CLI::Range(16, 4096));
  show->add_option("--columns", s.columns, "--grid: tiles per row (default: about square)")
      ->check(CLI::Range(0, 1024));
  show->add_flag("--no-labels", s.no_labels,
                 "Shapes only: no visibilities, scores, sigmas or legend");
  verbs[show] = [] { return RunShow(s); };
}

}  // namespace occ::app
