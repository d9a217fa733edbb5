// Cameras in a world frame and instances of a BOP scene, for `annotate
// --bop` (the method: generator/bop_annotate.h).
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <optional>

#include "dataset/layout.h"
#include "generator/internal/bop_annotate_internal.h"
#include "util/error.h"

namespace occ::bop_annotate {

namespace {

// Matches the GTs of one image (camera w2c) to instances: per GT the inst_id
// or -1. Nearest first, one to one, within each model's radius.
std::vector<int> MatchGts(const std::vector<GtPose>& gts, const Rigid& w2c,
                          const std::vector<Instance>& instances,
                          const std::map<int, ModelData>& models, double* residual) {
  struct Pair {
    double d;
    size_t g;
    int k;
  };
  const Rigid c2w = w2c.Inverse();
  std::vector<Pair> pairs;
  for (size_t g = 0; g < gts.size(); ++g) {
    const ModelData& m = models.at(gts[g].obj_id);
    const Eigen::Vector3d c = c2w(GtPoseRigid(gts[g])(m.mvee.center));
    for (size_t k = 0; k < instances.size(); ++k) {
      if (instances[k].obj_id != gts[g].obj_id) continue;
      const double d = (instances[k].centre_w - c).norm();
      if (d <= m.radius) pairs.push_back({d, g, static_cast<int>(k)});
    }
  }
  std::stable_sort(pairs.begin(), pairs.end(),
                   [](const Pair& a, const Pair& b) { return a.d < b.d; });
  std::vector<int> out(gts.size(), -1);
  std::vector<char> used(instances.size(), 0);
  double sum = 0;
  for (const Pair& p : pairs) {
    if (out[p.g] >= 0 || used[p.k]) continue;
    out[p.g] = p.k;
    used[p.k] = 1;
    sum += p.d;
  }
  if (residual) *residual = sum;
  return out;
}

// The rigid motion mapping points a onto b (least squares, Kabsch), or
// nullopt when they do not fix one (fewer than 3, or collinear).
std::optional<Rigid> Kabsch(const std::vector<Eigen::Vector3d>& a,
                            const std::vector<Eigen::Vector3d>& b) {
  if (a.size() < 3) return std::nullopt;
  Eigen::Vector3d ca = Eigen::Vector3d::Zero(), cb = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < a.size(); ++i) ca += a[i], cb += b[i];
  ca /= double(a.size());
  cb /= double(b.size());
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < a.size(); ++i) H += (a[i] - ca) * (b[i] - cb).transpose();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d sv = svd.singularValues();
  if (!(sv(1) > 1e-6 * std::max(sv(0), 1e-300))) return std::nullopt;
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0) D(2, 2) = -1;
  Rigid T;
  T.R = svd.matrixV() * D * svd.matrixU().transpose();
  T.t = cb - T.R * ca;
  return T;
}

Eigen::Matrix3d NearestRotation(const Eigen::Matrix3d& M) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) D(2, 2) = -1;
  return svd.matrixU() * D * svd.matrixV().transpose();
}

}  // namespace

Ellipsoid Transformed(const Ellipsoid& e, const Rigid& T) {
  Ellipsoid out = e;
  out.center = T(e.center);
  out.R = T.R * e.R;
  return Canonical(out);
}

// Cameras and instances of one scene (see the header).
SceneFrames FrameScene(const BopScene& scene, const std::map<int, ModelData>& models,
                       double tolerance_mm) {
  SceneFrames f;
  const std::string cam_file = (scene.dir / kSceneCameraName).string();
  int with_pose = 0;
  for (const auto& [im_id, im] : scene.images) with_pose += im.has_pose;
  if (with_pose != 0 && with_pose != static_cast<int>(scene.images.size())) {
    for (const auto& [im_id, im] : scene.images)
      if (!im.has_pose)
        throw BadInput(cam_file, std::to_string(im_id) + ".cam_R_w2c",
                       "missing, though other images of the scene have one (give every "
                       "image's camera pose or none)");
  }
  f.derived = with_pose == 0;
  std::map<int, int> most_per_image;  // obj_id -> most GTs in one image
  for (const auto& [im_id, im] : scene.images) {
    std::map<int, int> n;
    for (const GtPose& g : im.gts) ++n[g.obj_id];
    for (const auto& [obj, c] : n) most_per_image[obj] = std::max(most_per_image[obj], c);
  }
  bool first = true;
  for (const auto& [im_id, im] : scene.images) {
    Rigid w2c;
    if (!f.derived) {
      w2c = {im.R_w2c, im.t_w2c};
    } else if (!first) {
      // Proposals: each GT paired with each instance of its obj_id.
      int best_count = 0;
      double best_residual = 0;
      std::vector<int> best_match;
      for (const GtPose& g : im.gts) {
        const Rigid m2c = GtPoseRigid(g);
        for (const Instance& k : f.instances) {
          if (k.obj_id != g.obj_id) continue;
          const Rigid proposal = m2c * k.m2w.Inverse();
          double residual = 0;
          const std::vector<int> match = MatchGts(im.gts, proposal, f.instances, models, &residual);
          const int count = static_cast<int>(
              std::count_if(match.begin(), match.end(), [](int v) { return v >= 0; }));
          if (count > best_count ||
              (count == best_count && count > 0 && residual < best_residual)) {
            best_count = count;
            best_residual = residual;
            best_match = match;
            w2c = proposal;
          }
        }
      }
      if (best_count == 0) {
        if (im.gts.empty()) f.no_camera.push_back(im_id);
        if (!im.gts.empty()) {
          f.is_static = false;
          f.note = "image " + std::to_string(im_id) +
                   " shares no object with the earlier images: no common world frame";
          break;
        }
      } else {
        // Refit to every match.
        std::vector<Eigen::Vector3d> world, cam;
        Eigen::Matrix3d Rsum = Eigen::Matrix3d::Zero();
        Eigen::Vector3d tsum = Eigen::Vector3d::Zero();
        int n = 0;
        for (size_t g = 0; g < im.gts.size(); ++g) {
          if (best_match[g] < 0) continue;
          const Instance& k = f.instances[best_match[g]];
          const ModelData& m = models.at(k.obj_id);
          world.push_back(k.centre_w);
          cam.push_back(GtPoseRigid(im.gts[g])(m.mvee.center));
          const Rigid p = GtPoseRigid(im.gts[g]) * k.m2w.Inverse();
          Rsum += p.R;
          tsum += p.t;
          ++n;
        }
        if (const std::optional<Rigid> k = Kabsch(world, cam)) {
          w2c = *k;
        } else {
          w2c.R = NearestRotation(Rsum / n);
          w2c.t = tsum / n;
        }
      }
    }
    first = false;
    f.w2c[im_id] = w2c;
    // Instances of this image.
    const std::vector<int> match = MatchGts(im.gts, w2c, f.instances, models, nullptr);
    std::vector<int>& ids = f.inst[im_id];
    const Rigid c2w = w2c.Inverse();
    for (size_t g = 0; g < im.gts.size(); ++g) {
      const ModelData& m = models.at(im.gts[g].obj_id);
      const Rigid m2w = c2w * GtPoseRigid(im.gts[g]);
      if (match[g] >= 0) {
        Instance& k = f.instances[match[g]];
        k.disagreement = std::max(k.disagreement, (m2w(m.mvee.center) - k.centre_w).norm());
        ids.push_back(match[g]);
      } else {
        Instance k;
        k.obj_id = im.gts[g].obj_id;
        k.m2w = m2w;
        k.centre_w = m2w(m.mvee.center);
        k.first_im = im_id;
        ids.push_back(static_cast<int>(f.instances.size()));
        f.instances.push_back(k);
      }
    }
  }
  if (!f.is_static && f.derived) {
    // No common frame: every image its own world, every GT its own instance.
    f.w2c.clear();
    f.inst.clear();
    f.instances.clear();
    for (const auto& [im_id, im] : scene.images) {
      f.w2c[im_id] = Rigid();
      for (const GtPose& g : im.gts) {
        Instance k;
        k.obj_id = g.obj_id;
        k.m2w = GtPoseRigid(g);
        k.centre_w = k.m2w(models.at(g.obj_id).mvee.center);
        k.first_im = im_id;
        f.inst[im_id].push_back(static_cast<int>(f.instances.size()));
        f.instances.push_back(k);
      }
    }
    return f;
  }
  std::map<int, int> count;
  for (const Instance& k : f.instances) ++count[k.obj_id];
  for (const auto& [obj, c] : count)
    if (c > most_per_image[obj]) {
      f.is_static = false;
      f.note = "obj_id " + std::to_string(obj) + ": " + std::to_string(c) +
               " instances, but no image shows more than " + std::to_string(most_per_image[obj]) +
               " (an object moved)";
      break;
    }
  for (const Instance& k : f.instances)
    if (k.disagreement > tolerance_mm && f.is_static) {
      f.is_static = false;
      f.note = "an instance of obj_id " + std::to_string(k.obj_id) + " first seen in image " +
               std::to_string(k.first_im) + " moves by " + std::to_string(k.disagreement) +
               " mm (tolerance " + std::to_string(tolerance_mm) + " mm)";
    }
  return f;
}

}  // namespace occ::bop_annotate
