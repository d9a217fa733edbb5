// estimator_diagnose DATA DETECTIONS RATIO: evar-kl against e-var on a
// dataset (a diagnostic program, not a test; BENCHMARKS.md, issue 5). Per
// estimable track (>= 3 kept views with a GT ellipse and visib_fract >= 0.1):
// O3D of e-var, evar-kl and evar-kl restarted from e-var's solution, then
// half the sum of squares of eq. 12 (all, offsets only, divergence only) at
// the GT ellipsoid and at the two solutions.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "dataset/detections_file.h"
#include "dataset/estimates_file.h"
#include "estimator/estimator.h"
#include "estimator/internal/refine.h"
#include "estimator/tracks.h"
#include "geometry/iou.h"

using namespace occ;
static double Cost(const Track& t, const Ellipsoid& e, bool kl, int part) {
  std::string why;
  auto r = internal::OffsetResiduals(t, e, kl, {}, &why);
  if (!r) return NAN;
  double s = 0;
  const int n = kl ? 7 : 6;
  for (size_t i = 0; i < r->size(); ++i) {
    const bool is_kl = kl && (i % n == 6);
    if (part == 0 || (part == 1 && !is_kl) || (part == 2 && is_kl)) s += (*r)[i] * (*r)[i];
  }
  return s / 2;
}
int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: estimator_diagnose DATA DETECTIONS RATIO\n");
    return 2;
  }
  const std::string data = argv[1], det = argv[2];
  const double ratio = std::atof(argv[3]);
  auto scenes = ReadAllScenes(data);
  auto [w, h] = DatasetImageSize(data);
  DetectionsFile f = ReadDetections(det);
  ViewSelection sel;
  sel.view_ratio = ratio;
  TrackSet ts = BuildTracks(f.detections, scenes, sel, EstimationMethod::kEVarKl, w, h, det);
  double s_ev = 0, s_kl = 0, s_kl2 = 0;
  int n = 0;
  std::printf(
      "scene inst views  O3D:ev  kl  kl_from_ev | eq12: gt  ev  kl | offs: gt "
      "ev kl | klpart: gt ev kl\n");
  for (const Track& t : ts.tracks) {
    int good = 0;
    for (const Observation& o : t.views) {
      for (const GtEllipse& g : scenes.at(t.scene_id).gt_ellipse.at(o.im_id))
        if (g.inst_id == t.inst_id && g.ellipse && g.visib_fract >= 0.1) ++good;
    }
    if (good < 3) continue;
    const Ellipsoid gt = scenes.at(t.scene_id).ellipsoids.at(t.inst_id).ellipsoid;
    EstimateOutcome ev = Estimate(EstimationMethod::kEVar, t);
    EstimateOutcome kl = Estimate(EstimationMethod::kEVarKl, t);
    std::string why;
    auto kl2 = ev.ok ? internal::RefineOffsets(t, ev.ellipsoid, true, {}, &why) : std::nullopt;
    double o_ev = ev.ok ? 100 * EllipsoidIoU(gt, ev.ellipsoid) : 0;
    double o_kl = kl.ok ? 100 * EllipsoidIoU(gt, kl.ellipsoid) : 0;
    double o_kl2 = kl2 ? 100 * EllipsoidIoU(gt, *kl2) : 0;
    s_ev += o_ev;
    s_kl += o_kl;
    s_kl2 += o_kl2;
    ++n;
    std::printf(
        "%d %3d %3zu  %6.1f %6.1f %6.1f | %9.1f %9.1f %9.1f | %7.1f %7.1f "
        "%7.1f | %9.1f %9.1f %9.1f\n",
        t.scene_id, t.inst_id, t.views.size(), o_ev, o_kl, o_kl2, Cost(t, gt, true, 0),
        ev.ok ? Cost(t, ev.ellipsoid, true, 0) : NAN, kl.ok ? Cost(t, kl.ellipsoid, true, 0) : NAN,
        Cost(t, gt, false, 0), ev.ok ? Cost(t, ev.ellipsoid, false, 0) : NAN,
        kl.ok ? Cost(t, kl.ellipsoid, false, 0) : NAN, Cost(t, gt, true, 2),
        ev.ok ? Cost(t, ev.ellipsoid, true, 2) : NAN, kl.ok ? Cost(t, kl.ellipsoid, true, 2) : NAN);
  }
  std::printf("mean O3D over %d: e-var %.2f evar-kl %.2f evar-kl from e-var %.2f\n", n, s_ev / n,
              s_kl / n, s_kl2 / n);
}
