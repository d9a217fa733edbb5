// Multi-view ellipsoid estimation of one object from its 2D detections in
// views with known cameras (paper section IV; SPEC sections 2 and 5).
//
// Methods (one shape, as COLMAP's estimators: a typed input, a minimum view
// count, Estimate()):
//  - kBboxPlus (QuadricSLAM): linear solution of the planes through the
//    detected box edges tangent to the dual quadric (pi^T Q* pi = 0), edges
//    on the image border dropped (truncated boxes), then Ceres refinement of
//    the box residuals: the box of the projected ellipse, clipped to the
//    image, against the detected box (pixels).
//  - kEllipsePlus (Rubino et al. 2018): the closed form on dual conics,
//    vech(P Q* P^T) = s_i vech(C*_i), with the per-view scales s_i
//    eliminated exactly (variable projection), after 2D preconditioning of
//    each view (the ellipse moved to the origin and scaled to unit size) and
//    in a 3D frame re-centred twice (see linear_solvers.h).
//  - kEVar: from the closed form, Ceres minimisation of the offset residuals
//    (e_ij - tau(T_i, q_j)) / sigma_ij (eq. 9, second term of eq. 12).
//  - kEVarKl: kEVar plus the divergence residuals kappa_ij / sigma_obs_ij
//    (first term of eq. 12), kappa the Gaussian KL divergence between the
//    projected and the detected ellipse, both normalised by Q (eq. 4, 8).
// Every solution must be a real ellipsoid lying wholly in front of every
// camera used (a phantom ellipse from an ellipsoid behind a camera is not
// accepted); otherwise, or with fewer than kMinViews views, the instance
// fails with a reason and no numbers.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "geometry/ellipse.h"
#include "geometry/ellipsoid.h"
#include "geometry/offsets.h"
#include "geometry/projection.h"

namespace occ {

enum class EstimationMethod { kBboxPlus, kEllipsePlus, kEVar, kEVarKl };

// "bbox-plus", "ellipse-plus", "e-var", "evar-kl".
const char* ToString(EstimationMethod method);
std::optional<EstimationMethod> ParseEstimationMethod(const std::string& name);
std::vector<EstimationMethod> AllEstimationMethods();

inline constexpr int kMinViews = 3;

// One detection of the object in one view. What each method reads:
// bbox-plus: bbox; ellipse-plus: ellipse; e-var: q, offsets, sigma;
// evar-kl: those and sigma_obs (and ellipse for the divergence).
struct Observation {
  int im_id = 0;
  Camera camera;
  // [x, y, w, h] in BOP's convention (as bbox_visib): x, y the centre of the
  // first pixel, w, h the distance to the last one's (BoxEdges).
  Eigen::Vector4d bbox = Eigen::Vector4d::Zero();
  std::optional<Ellipse> ellipse;
  std::optional<Square> q;
  std::optional<Offsets> offsets;
  std::optional<std::array<double, 6>> sigma;  // std devs of the offsets
  std::optional<double> sigma_obs;             // std dev of the divergence
};

struct Track {
  int scene_id = 0;
  int inst_id = 0;
  int obj_id = 0;
  int width = 0, height = 0;  // image size (px); 0: unknown (no clipping)
  std::vector<Observation> views;
};

struct EstimatorOptions {
  int max_iterations = 100;
  // Floors on the predicted standard deviations (an exact detector may
  // predict 0, which would make one view's weight infinite).
  double min_sigma = 1e-3;
  double min_sigma_obs = 1e-3;
  // A box edge within this distance (px) of the image border is truncated.
  double border_px = 1.5;
};

struct EstimateOutcome {
  bool ok = false;
  Ellipsoid ellipsoid;          // canonical, set when ok
  std::string reason;           // why it failed, set when !ok
  std::vector<int> views_used;  // im_ids of the observations used
  std::string note;             // e.g. the initialisation used when not closed form
};

// The continuous extent [u0, v0, u1, v1] of a BOP box's pixels:
// [x - 0.5, y - 0.5, x + w + 0.5, y + h + 0.5] (pixel centres at integers).
Eigen::Vector4d BoxEdges(const Eigen::Vector4d& bbox);

// What a method needs from each observation, checked before estimating:
// empty when the track has it all, else the first missing field's name.
std::string MissingInput(EstimationMethod method, const Observation& o);

EstimateOutcome Estimate(EstimationMethod method, const Track& track,
                         const EstimatorOptions& options = {});

// Estimates every track (TBB over tracks). outcomes[i] belongs to tracks[i]
// and does not depend on the thread count.
std::vector<EstimateOutcome> EstimateAll(EstimationMethod method, const std::vector<Track>& tracks,
                                         const EstimatorOptions& options = {});

}  // namespace occ
