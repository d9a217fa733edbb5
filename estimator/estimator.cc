#include "estimator/estimator.h"

#include <tbb/parallel_for.h>

#include <cmath>

#include "estimator/internal/refine.h"
#include "estimator/linear_solvers.h"

namespace occ {
namespace {

struct Method {
  EstimationMethod id;
  const char* name;
};
constexpr Method kMethods[] = {{EstimationMethod::kBboxPlus, "bbox-plus"},
                               {EstimationMethod::kEllipsePlus, "ellipse-plus"},
                               {EstimationMethod::kEVar, "e-var"},
                               {EstimationMethod::kEVarKl, "evar-kl"}};

EstimateOutcome Fail(EstimateOutcome out, std::string reason) {
  out.ok = false;
  out.reason = std::move(reason);
  out.ellipsoid = Ellipsoid();
  return out;
}

// The detected ellipse of an observation (from its offsets when it has them).
std::optional<Ellipse> DetectedEllipse(const Observation& o) {
  if (o.offsets && o.q) return EllipseFromOffsets(*o.offsets, *o.q);
  return o.ellipse;
}

// The first conditioning frame: the rays through the detections' centres
// intersected, the scale the object's size seen in the images.
std::optional<ConditioningFrame> FirstFrame(const std::vector<ProjectionMatrix>& P,
                                            const std::vector<Eigen::Vector2d>& centres,
                                            const std::vector<double>& sizes_px,
                                            const Track& track) {
  const std::optional<Eigen::Vector3d> x = TriangulateRays(P, centres);
  if (!x) return std::nullopt;
  ConditioningFrame f;
  f.centre = *x;
  double sum = 0;
  int n = 0;
  for (size_t i = 0; i < P.size(); ++i) {
    const Camera& cam = track.views[i].camera;
    const double depth = cam.ToCamera(*x).z();
    const double focal = std::sqrt(std::abs(cam.K(0, 0) * cam.K(1, 1)));
    if (depth > 0 && focal > 0) {
      sum += sizes_px[i] * depth / focal;
      ++n;
    }
  }
  if (n == 0 || !(sum > 0)) return std::nullopt;
  f.scale = sum / n;
  return f;
}

// Every view must see the estimate wholly in front of it.
std::string CheckInFront(const Ellipsoid& e, const Track& track) {
  if (!e.center.allFinite() || !e.axes.allFinite() || !(e.axes.minCoeff() > 0)) {
    return "degenerate solution (non-finite or zero axes)";
  }
  for (const Observation& o : track.views) {
    const Projection p = ProjectEllipsoid(e, o.camera);
    if (p.status != ProjectionStatus::kEllipse) {
      return std::string("the solution is not in front of view ") + std::to_string(o.im_id) + " (" +
             ToString(p.status) + ")";
    }
  }
  return "";
}

std::optional<Ellipsoid> ClosedForm(const Track& track, std::string* reason,
                                    std::optional<ConditioningFrame>* frame) {
  std::vector<ProjectionMatrix> P;
  std::vector<Ellipse> ellipses;
  std::vector<Eigen::Vector2d> centres;
  std::vector<double> sizes;
  for (const Observation& o : track.views) {
    const std::optional<Ellipse> e = DetectedEllipse(o);
    if (!e) {
      *reason = "view " + std::to_string(o.im_id) + ": no detected ellipse";
      return std::nullopt;
    }
    P.push_back(o.camera.P());
    ellipses.push_back(*e);
    centres.push_back(e->center());
    sizes.push_back(std::sqrt(e->a * e->b));
  }
  *frame = FirstFrame(P, centres, sizes, track);
  if (!*frame) {
    *reason = "the views' rays do not meet (degenerate viewpoints)";
    return std::nullopt;
  }
  return TwoPassConics(P, ellipses, **frame, reason);
}

// bbox-plus's linear initialisation: planes P^T l through every box edge
// that is not on the image border; a sphere at the rays' meeting point when
// the linear solution is no ellipsoid.
std::optional<Ellipsoid> BoxInit(const Track& track, const EstimatorOptions& options,
                                 std::string* note, std::string* reason) {
  std::vector<ProjectionMatrix> P;
  std::vector<Eigen::Vector2d> centres;
  std::vector<double> sizes;
  std::vector<Eigen::Vector4d> planes;
  const bool known = track.width > 0 && track.height > 0;
  for (const Observation& o : track.views) {
    const Eigen::Vector4d edges = BoxEdges(o.bbox);
    P.push_back(o.camera.P());
    centres.emplace_back((edges(0) + edges(2)) / 2, (edges(1) + edges(3)) / 2);
    sizes.push_back(std::sqrt((edges(2) - edges(0)) * (edges(3) - edges(1))) / 2);
    const double lo = -0.5, hi[2] = {track.width - 0.5, track.height - 0.5};
    for (int k = 0; k < 4; ++k) {
      const int axis = k % 2;
      if (known &&
          (edges(k) <= lo + options.border_px || edges(k) >= hi[axis] - options.border_px)) {
        continue;  // truncated by the image border: not tangent
      }
      // The line u = edge (axis 0) or v = edge (axis 1).
      const Eigen::Vector3d l =
          axis == 0 ? Eigen::Vector3d(1, 0, -edges(k)) : Eigen::Vector3d(0, 1, -edges(k));
      planes.push_back(P.back().transpose() * l);
    }
  }
  const std::optional<ConditioningFrame> f0 = FirstFrame(P, centres, sizes, track);
  if (!f0) {
    *reason = "the views' rays do not meet (degenerate viewpoints)";
    return std::nullopt;
  }
  std::string why;
  std::optional<Ellipsoid> e;
  if (planes.size() >= 9) e = TwoPassPlanes(planes, *f0, &why);
  if (e && CheckInFront(*e, track).empty()) return e;
  if (why == kRankDeficient) {
    *reason = why;
    return std::nullopt;
  }
  *note = "linear box solution unusable (" + (why.empty() ? std::string("behind a camera") : why) +
          "); initialised as a sphere";
  Ellipsoid sphere;
  sphere.center = f0->centre;
  sphere.axes = Eigen::Vector3d::Constant(f0->scale);
  return sphere;
}

}  // namespace

const char* ToString(EstimationMethod method) {
  for (const Method& m : kMethods) {
    if (m.id == method) return m.name;
  }
  return "unknown";
}

std::optional<EstimationMethod> ParseEstimationMethod(const std::string& name) {
  for (const Method& m : kMethods) {
    if (name == m.name) return m.id;
  }
  return std::nullopt;
}

std::vector<EstimationMethod> AllEstimationMethods() {
  std::vector<EstimationMethod> out;
  for (const Method& m : kMethods) out.push_back(m.id);
  return out;
}

Eigen::Vector4d BoxEdges(const Eigen::Vector4d& b) {
  return {b(0) - 0.5, b(1) - 0.5, b(0) + b(2) + 0.5, b(1) + b(3) + 0.5};
}

std::string MissingInput(EstimationMethod method, const Observation& o) {
  switch (method) {
    case EstimationMethod::kBboxPlus:
      if (!(o.bbox(2) >= 0 && o.bbox(3) >= 0)) return "bbox";
      return "";
    case EstimationMethod::kEllipsePlus:
      if (!o.ellipse && !(o.offsets && o.q)) return "ellipse";
      return "";
    case EstimationMethod::kEVarKl:
      if (!o.sigma_obs) return "sigma_obs";
      [[fallthrough]];
    case EstimationMethod::kEVar:
      if (!o.q) return "Q";
      if (!o.offsets && !o.ellipse) return "offsets";
      if (!o.sigma) return "sigma";
      return "";
  }
  return "";
}

EstimateOutcome Estimate(EstimationMethod method, const Track& track,
                         const EstimatorOptions& options) {
  EstimateOutcome out;
  for (const Observation& o : track.views) out.views_used.push_back(o.im_id);
  const int n = static_cast<int>(track.views.size());
  if (n < kMinViews) {
    return Fail(out, "seen in " + std::to_string(n) + " view" + (n == 1 ? "" : "s") + ", needs " +
                         std::to_string(kMinViews));
  }
  for (const Observation& o : track.views) {
    const std::string missing = MissingInput(method, o);
    if (!missing.empty()) {
      return Fail(out, "view " + std::to_string(o.im_id) + " has no " + missing);
    }
  }
  std::string reason;
  std::optional<Ellipsoid> e;
  if (method == EstimationMethod::kBboxPlus) {
    std::optional<Ellipsoid> init = BoxInit(track, options, &out.note, &reason);
    if (init) e = internal::RefineBoxes(track, *init, options, &reason);
  } else {
    std::optional<ConditioningFrame> frame;
    e = ClosedForm(track, &reason, &frame);
    if (method != EstimationMethod::kEllipsePlus && frame && reason != kRankDeficient) {
      // The closed form starts the refinement; where it is unusable, a
      // sphere at the rays' meeting point of the object's seen size does.
      std::string why = reason;
      if (e) why = CheckInFront(*e, track);
      if (!e || !why.empty()) {
        out.note = "closed form unusable (" + why + "); initialised as a sphere";
        e = Ellipsoid();
        e->center = frame->centre;
        e->axes = Eigen::Vector3d::Constant(frame->scale);
      }
      e = internal::RefineOffsets(track, *e, method == EstimationMethod::kEVarKl, options, &reason);
    }
  }
  if (!e) return Fail(out, reason);
  const std::string front = CheckInFront(*e, track);
  if (!front.empty()) return Fail(out, front);
  out.ok = true;
  out.ellipsoid = Canonical(*e);
  return out;
}

std::vector<EstimateOutcome> EstimateAll(EstimationMethod method, const std::vector<Track>& tracks,
                                         const EstimatorOptions& options) {
  std::vector<EstimateOutcome> out(tracks.size());
  tbb::parallel_for(size_t{0}, tracks.size(),
                    [&](size_t i) { out[i] = Estimate(method, tracks[i], options); });
  return out;
}

}  // namespace occ
