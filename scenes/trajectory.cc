#include "scenes/trajectory.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "util/error.h"

namespace occ {
namespace {

constexpr double kPiD = 3.14159265358979323846;

struct Jitter {
  Eigen::Vector3d position, look_at;
  double elevation, radius, roll;
};

// Nine normal draws per view, whatever the standard deviations.
Jitter DrawJitter(const CameraJitter& j, Rng* rng) {
  Jitter out;
  for (int k = 0; k < 3; ++k) out.position[k] = j.position_mm * rng->Normal();
  out.elevation = j.elevation_rad * rng->Normal();
  out.radius = j.radius_mm * rng->Normal();
  for (int k = 0; k < 3; ++k) out.look_at[k] = j.look_at_mm * rng->Normal();
  out.roll = j.roll_rad * rng->Normal();
  return out;
}

void CheckJitter(const CameraJitter& j) {
  for (double v : {j.position_mm, j.elevation_rad, j.radius_mm, j.look_at_mm, j.roll_rad}) {
    if (!std::isfinite(v) || v < 0)
      throw BadInput("", "jitter", "expected standard deviations >= 0");
  }
}

Camera ViewAt(const Eigen::Vector3d& target, double radius, double elevation, double azimuth,
              const Jitter& jit, const Eigen::Matrix3d& K) {
  const double el = elevation + jit.elevation;
  const double r = std::max(1e-3, radius + jit.radius);
  const Eigen::Vector3d dir(std::cos(el) * std::cos(azimuth), std::cos(el) * std::sin(azimuth),
                            std::sin(el));
  return LookAt(target + r * dir + jit.position, target + jit.look_at, K, jit.roll);
}

}  // namespace

Eigen::Matrix3d Intrinsics(double fx, double fy, double cx, double cy) {
  Eigen::Matrix3d K;
  K << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return K;
}

Eigen::Matrix3d IntrinsicsFromFov(int width, int height, double hfov_rad) {
  if (width < 1) throw BadInput("", "width", "expected a width >= 1 pixel");
  if (height < 1) throw BadInput("", "height", "expected a height >= 1 pixel");
  if (!(hfov_rad > 0 && hfov_rad < kPiD))
    throw BadInput("", "hfov_rad", "expected a field of view in (0, pi) rad");
  const double f = 0.5 * width / std::tan(0.5 * hfov_rad);
  return Intrinsics(f, f, 0.5 * (width - 1), 0.5 * (height - 1));
}

Camera LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Matrix3d& K,
              double roll_rad) {
  const Eigen::Vector3d f = target - eye;
  if (!(f.norm() > 0) || !f.allFinite())
    throw BadInput("", "camera", "the camera sits on its look-at target");
  const Eigen::Vector3d z = f.normalized();
  Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ());
  x = x.norm() > 1e-12 ? Eigen::Vector3d(x.normalized()) : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d y = z.cross(x);
  Camera cam;
  cam.K = K;
  cam.R_w2c.row(0) = x.transpose();
  cam.R_w2c.row(1) = y.transpose();
  cam.R_w2c.row(2) = z.transpose();
  if (roll_rad != 0)
    cam.R_w2c =
        Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix() * cam.R_w2c;
  cam.t_w2c = -cam.R_w2c * eye;
  return cam;
}

std::vector<Camera> OrbitTrajectory(const OrbitParams& p, const Eigen::Matrix3d& K, Rng* rng) {
  if (p.views < 1) throw BadInput("", "views", "expected at least 1 view");
  if (!(p.radius_mm > 0) || !std::isfinite(p.radius_mm))
    throw BadInput("", "radius_mm", "expected a distance in mm > 0");
  if (!(std::abs(p.elevation_rad) < 0.5 * kPiD))
    throw BadInput("", "elevation_rad", "expected an angle in (-pi/2, pi/2)");
  if (!std::isfinite(p.arc_rad) || !std::isfinite(p.start_azimuth_rad))
    throw BadInput("", "arc_rad", "expected a finite angle");
  CheckJitter(p.jitter);
  const bool full = std::abs(p.arc_rad) >= 2 * kPiD - 1e-9;
  std::vector<Camera> out;
  for (int k = 0; k < p.views; ++k) {
    const double frac =
        full ? double(k) / p.views : (p.views == 1 ? 0.0 : double(k) / (p.views - 1));
    const Jitter jit = DrawJitter(p.jitter, rng);
    out.push_back(ViewAt(p.target, p.radius_mm, p.elevation_rad,
                         p.start_azimuth_rad + frac * p.arc_rad, jit, K));
  }
  return out;
}

namespace {

void CheckHemisphere(const HemisphereParams& p) {
  if (p.views < 1) throw BadInput("", "views", "expected at least 1 view");
  if (!(p.radius_mm > 0) || !std::isfinite(p.radius_mm))
    throw BadInput("", "radius_mm", "expected a distance in mm > 0");
  if (!(p.min_elevation_rad >= -0.5 * kPiD && p.min_elevation_rad <= p.max_elevation_rad &&
        p.max_elevation_rad <= 0.5 * kPiD))
    throw BadInput("", "min_elevation_rad",
                   "expected -pi/2 <= min_elevation_rad <= max_elevation_rad <= pi/2");
  CheckJitter(p.jitter);
}

}  // namespace

std::vector<Camera> HemisphereTrajectory(const HemisphereParams& p, const Eigen::Matrix3d& K,
                                         Rng* rng) {
  CheckHemisphere(p);
  const double s0 = std::sin(p.min_elevation_rad), s1 = std::sin(p.max_elevation_rad);
  const double golden = kPiD * (3 - std::sqrt(5.0));
  std::vector<double> el(p.views), az(p.views);
  for (int i = 0; i < p.views; ++i) {
    el[i] = std::asin(std::clamp(s0 + (s1 - s0) * (i + 0.5) / p.views, -1.0, 1.0));
    az[i] = std::fmod(i * golden, 2 * kPiD);
  }
  std::vector<int> order(p.views);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return az[a] < az[b]; });
  std::vector<Camera> out;
  for (int i : order) {
    const Jitter jit = DrawJitter(p.jitter, rng);
    out.push_back(ViewAt(p.target, p.radius_mm, el[i], az[i], jit, K));
  }
  return out;
}

Camera RandomHemisphereView(const HemisphereParams& p, const Eigen::Matrix3d& K, Rng* rng) {
  CheckHemisphere(p);
  const double s0 = std::sin(p.min_elevation_rad), s1 = std::sin(p.max_elevation_rad);
  const double el = std::asin(std::clamp(rng->Uniform(s0, s1), -1.0, 1.0));
  const double az = rng->Uniform(0, 2 * kPiD);
  const Jitter jit = DrawJitter(p.jitter, rng);
  return ViewAt(p.target, p.radius_mm, el, az, jit, K);
}

std::optional<size_t> CameraInsideEllipsoid(const Camera& camera,
                                            const std::vector<Ellipsoid>& ellipsoids) {
  const Eigen::Vector3d c = camera.Centre();
  for (size_t i = 0; i < ellipsoids.size(); ++i)
    if (NormalisedRadiusSquared(ellipsoids[i], c) <= 1) return i;
  return std::nullopt;
}

}  // namespace occ
