// Inside `annotate --bop` (generator/bop_annotate.h, whose comment describes
// the method): the cameras and instances of a scene (bop_frames.cc) and
// what one image contributes (bop_image.cc), which AnnotateBop
// (bop_annotate.cc) composes from the source it reads and writes through the
// DatasetWriter. Not for use outside generator/bop_*.cc.
#pragma once

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "dataset/bop_scene.h"
#include "dataset/coco.h"
#include "dataset/ellipse_gt.h"
#include "dataset/png_io.h"
#include "generator/bop_source.h"
#include "geometry/ellipsoid.h"

namespace occ::bop_annotate {

// A rigid motion x_b = R x_a + t.
struct Rigid {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  Rigid operator*(const Rigid& o) const { return {R * o.R, R * o.t + t}; }
  Rigid Inverse() const { return {R.transpose(), -(R.transpose() * t)}; }
  Eigen::Vector3d operator()(const Eigen::Vector3d& x) const { return R * x + t; }
};

// e moved by T (canonical).
Ellipsoid Transformed(const Ellipsoid& e, const Rigid& T);

// A GT's model-to-camera pose.
inline Rigid GtPoseRigid(const GtPose& g) { return {g.R_m2c, g.t_m2c}; }

struct ModelData {
  Ellipsoid mvee;     // model frame, mm
  double radius = 0;  // matching radius: a quarter of the diameter
};

struct Instance {
  int obj_id = 1;
  Rigid m2w;                 // first sighting
  Eigen::Vector3d centre_w;  // its MVEE centre in the world
  double disagreement = 0;   // mm
  int first_im = 0;
};

// One scene's cameras and instances.
struct SceneFrames {
  std::map<int, Rigid> w2c;              // by im_id
  std::map<int, std::vector<int>> inst;  // by im_id: per GT, inst_id
  std::vector<Instance> instances;
  bool derived = false;
  bool is_static = true;
  std::string note;
  // Derived cameras: images with no GT to place their camera by (after
  // --objects); their camera is written as the world's, which it is not.
  std::vector<int> no_camera;
};

// Cameras and instances of one scene, and whether it is static (see
// generator/bop_annotate.h). BadInput naming scene_camera.json when only
// some of its images have a camera pose.
SceneFrames FrameScene(const BopScene& scene, const std::map<int, ModelData>& models,
                       double tolerance_mm);

// What one image contributes to the output.
struct ImageOut {
  ImageCamera camera;
  std::vector<GtPose> gts;
  std::vector<GtInfo> infos;
  std::vector<GtEllipse> ellipses;
  std::vector<CocoAnnotation> coco;
};

// One image's camera, visibility (scene_gt_info.json, else from the masks),
// GT ellipses and COCO annotations (regions from mask_visib/ when
// coco_from_masks, else the visible boxes). Reads the masks it needs.
ImageOut AnnotateImage(const BopScene& scene, int im_id, const BopImage& im,
                       const SceneFrames& frames, const std::map<int, ModelData>& models,
                       bool coco_from_masks, PngScratch* png);

}  // namespace occ::bop_annotate
