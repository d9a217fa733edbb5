#include "detector/oracle.h"

#include <cmath>

#include "util/random.h"

namespace occ {

std::array<double, 6> OracleSigma(double scale, double visib_fract) {
  const double grow = 1 + 3 * (1 - std::clamp(visib_fract, 0.0, 1.0));
  std::array<double, 6> s;
  for (int j = 0; j < 6; ++j) s[j] = scale * kOracleBaseSigma[j] * grow;
  return s;
}

namespace {

// The GT offsets plus one draw; nullopt if the draw leaves no ellipse.
std::optional<Ellipse> Draw(const Offsets& gt, const std::array<double, 6>& sd, const Square& q,
                            Rng& rng, Offsets* out) {
  Offsets d = gt;
  for (int j = 0; j < 6; ++j) d[j] += sd[j] * rng.Normal();
  if (out) *out = d;
  return EllipseFromOffsets(d, q);
}

}  // namespace

std::vector<Detection> OracleDetections(const SceneAnnotations& scene, int scene_id, int im_id,
                                        double scale, uint64_t seed) {
  std::vector<Detection> out;
  const auto& gts = scene.gt.at(im_id);
  const auto& infos = scene.gt_info.at(im_id);
  const auto& ells = scene.gt_ellipse.at(im_id);
  for (size_t g = 0; g < gts.size(); ++g) {
    const GtEllipse& ge = ells[g];
    if (!ge.ellipse || !ge.q || infos[g].px_count_visib <= 0) continue;
    const Box& b = infos[g].bbox_visib;
    Detection d;
    d.scene_id = scene_id;
    d.im_id = im_id;
    d.obj_id = gts[g].obj_id;
    d.inst_id = ge.inst_id;
    d.score = 1;
    d.bbox = Eigen::Vector4d(b[0], b[1], b[2], b[3]);
    const Square q = SquareFromBox(d.bbox);
    d.q = q;
    const Offsets gt = OffsetsFromEllipse(*ge.ellipse, q);
    const std::array<double, 6> sd = OracleSigma(scale, ge.visib_fract);
    d.sigma = sd;
    if (scale == 0) {
      d.ellipse = *ge.ellipse;
      d.offsets = gt;
      d.sigma_obs = 0;
      out.push_back(d);
      continue;
    }
    Rng rng(DeriveSeed(seed, scene_id, im_id, Purpose::kDetectorNoise, g));
    Offsets drawn;
    std::optional<Ellipse> e;
    for (int tries = 0; tries < 16 && !e; ++tries) e = Draw(gt, sd, q, rng, &drawn);
    if (!e) continue;
    d.ellipse = *e;
    d.offsets = drawn;
    double sum2 = 0;
    int count = 0;
    for (int k = 0; k < 64; ++k) {
      if (const auto f = Draw(gt, sd, q, rng, nullptr)) {
        const double div = NormalisedDivergence(*ge.ellipse, *f, q);
        sum2 += div * div;
        ++count;
      }
    }
    d.sigma_obs = count ? std::sqrt(sum2 / count) : 0;
    out.push_back(d);
  }
  return out;
}

}  // namespace occ
