// Camera intrinsics and trajectories around a cluster (world: mm, +z up).
//
// Cameras are occ::Camera (geometry/projection.h): x_c = R_w2c x_w + t_w2c,
// z_c forward, x_c right, y_c down (image v down). LookAt cameras keep world
// +z up in the image: the camera's x axis is horizontal (no roll) unless a
// roll is asked for. Pixel centres are at integer (u, v), so the image spans
// [-0.5, width - 0.5] and its centre is ((width - 1) / 2, (height - 1) / 2).
//
// Sequences are ordered like a video: orbit views by azimuth along the
// circle, hemisphere views by azimuth. Jitter draws come from the Rng handed
// in, a fixed number per view, so a sequence is a pure function of its seed.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "geometry/ellipsoid.h"
#include "geometry/projection.h"
#include "util/random.h"

namespace occ {

// K with fx = fy = (width / 2) / tan(hfov / 2) and the principal point at the
// image centre. Throws occ::Error kBadInput (fields "width", "height",
// "hfov_rad") for sizes < 1 or a field of view outside (0, pi).
Eigen::Matrix3d IntrinsicsFromFov(int width, int height, double hfov_rad);
Eigen::Matrix3d Intrinsics(double fx, double fy, double cx, double cy);

// Camera at `eye` looking at `target` (which lands on the principal point),
// then rolled by roll_rad about its optical axis (positive: the image turns
// from +u towards +v). Looking straight up or down, x_c is world +x. Throws
// kBadInput (field "camera") when eye and target coincide.
Camera LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Matrix3d& K,
              double roll_rad = 0);

// Standard deviations of the jitter added to each view (0: none).
struct CameraJitter {
  double position_mm = 0;    // isotropic, added to the eye
  double elevation_rad = 0;  // added to the elevation before the eye is set
  double radius_mm = 0;      // added to the distance
  double look_at_mm = 0;     // isotropic, added to the target
  double roll_rad = 0;       // about the optical axis
};

struct OrbitParams {
  Eigen::Vector3d target = Eigen::Vector3d::Zero();  // look-at point
  double radius_mm = 500;                            // distance from the target
  double elevation_rad = 0.5;                        // above the horizontal plane through target
  int views = 60;
  double start_azimuth_rad = 0;        // azimuth of view 0 (from +x to +y)
  double arc_rad = 6.283185307179586;  // 2 pi: a full circle, no repeat
  CameraJitter jitter;
};

struct HemisphereParams {
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
  double radius_mm = 500;
  double min_elevation_rad = 0.2, max_elevation_rad = 1.2;
  int views = 60;
  CameraJitter jitter;
};

// N views on a circle about the vertical through target, evenly spaced by
// azimuth (a full circle: 2 pi k / N; a partial arc: its two ends included).
// Throws kBadInput (field "views", "radius_mm", "elevation_rad") on bad params.
std::vector<Camera> OrbitTrajectory(const OrbitParams& params, const Eigen::Matrix3d& K, Rng* rng);

// N views on the spherical cap between the two elevations, spread evenly by
// area (Fibonacci spiral, sin(elevation) uniform), then sorted by azimuth.
std::vector<Camera> HemisphereTrajectory(const HemisphereParams& params, const Eigen::Matrix3d& K,
                                         Rng* rng);

// One view drawn at random on the same cap, by area (sin(elevation) and
// azimuth uniform), with the params' jitter; params.views is not used.
// Throws as HemisphereTrajectory.
Camera RandomHemisphereView(const HemisphereParams& params, const Eigen::Matrix3d& K, Rng* rng);

// The first ellipsoid (index) whose closed interior holds the camera centre,
// e.g. the world MVEEs of a layout: a camera inside an object is bad input.
std::optional<size_t> CameraInsideEllipsoid(const Camera& camera,
                                            const std::vector<Ellipsoid>& ellipsoids);

}  // namespace occ
