// show (overlay pictures) and verify (dataset check), SPEC section 4.
#include <string>

#include "apps/occbench/verbs.h"

namespace occ::app {

void AddShowVerbs(CLI::App& app, VerbTable& verbs) {
  static std::string data, scene, image, detections, estimates, out, vdata;
  CLI::App* show = app.add_subcommand("show", "Overlay picture of one image");
  show->add_option("--data", data, "Dataset folder")->required();
  show->add_option("--scene", scene, "Scene id")->required();
  show->add_option("--image", image, "Image id")->required();
  show->add_option("--detections", detections, "Detections file");
  show->add_option("--estimates", estimates, "Estimates file");
  show->add_option("--out", out, "Output PNG")->required();
  NotYetAvailable(show, verbs, "leaderboard issue");

  CLI::App* verify = app.add_subcommand("verify", "Check a dataset's manifest and formats");
  verify->add_option("--data", vdata, "Dataset folder")->required();
  NotYetAvailable(verify, verbs, "leaderboard issue");
}

}  // namespace occ::app
