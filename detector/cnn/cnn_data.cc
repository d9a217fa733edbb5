#include "detector/cnn/cnn_data.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <set>

#include "dataset/estimates_file.h"
#include "dataset/layout.h"
#include "dataset/manifest.h"
#include "dataset/models.h"
#include "dataset/png_io.h"
#include "dataset/scene_io.h"
#include "util/error.h"
#include "util/threads.h"

namespace occ::cnn {
namespace {

// Dataset pixels -> base canvas, as cv::resize maps pixel centres.
Affine BaseMap(const TrainImage& im) {
  Affine b;
  const double fx = double(im.canvas_w) / im.width;
  const double fy = double(im.canvas_h) / im.height;
  b.L << fx, 0, 0, fy;
  b.t << (fx - 1) / 2, (fy - 1) / 2;
  return b;
}

Affine Inverse(const Affine& m) {
  Affine r;
  r.L = m.L.inverse();
  r.t = -r.L * m.t;
  return r;
}

std::vector<PixelRun> Runs(const ImageGray8& mask) {
  std::vector<PixelRun> runs;
  for (int y = 0; y < mask.height; ++y) {
    const uint8_t* row = mask.data.data() + size_t(y) * mask.width;
    int x = 0;
    while (x < mask.width) {
      if (!row[x]) {
        ++x;
        continue;
      }
      const int x0 = x;
      while (x < mask.width && row[x]) ++x;
      runs.push_back({y, x0, x - 1});
    }
  }
  return runs;
}

// The integer t in [0, n - 1] for which lo <= a + b t <= hi (t_min > t_max
// when none).
void Clip(double a, double b, double lo, double hi, double* t_min, double* t_max) {
  if (std::abs(b) < 1e-12) {
    if (a < lo || a > hi) *t_max = -1, *t_min = 1;
    return;
  }
  double t0 = (lo - a) / b, t1 = (hi - a) / b;
  if (t0 > t1) std::swap(t0, t1);
  *t_min = std::max(*t_min, t0);
  *t_max = std::min(*t_max, t1);
}

}  // namespace

double BaseScale(int width, int height, int input_long) {
  return double(input_long) / std::max(width, height);
}

Affine Compose(const Affine& second, const Affine& first) {
  Affine r;
  r.L = second.L * first.L;
  r.t = second.L * first.t + second.t;
  return r;
}

Ellipse TransformEllipse(const Ellipse& e, const Affine& m) {
  const Eigen::Matrix2d S = ShapeMatrix(e);  // R diag(a^2, b^2) R^T
  const Eigen::Matrix2d S2 = m.L * S * m.L.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(S2);
  const Eigen::Vector2d ev = es.eigenvalues();  // ascending
  const Eigen::Vector2d major = es.eigenvectors().col(1);
  Ellipse r;
  const Eigen::Vector2d c = m(e.center());
  r.cx = c.x();
  r.cy = c.y();
  r.a = std::sqrt(std::max(ev(1), 0.0));
  r.b = std::sqrt(std::max(ev(0), 0.0));
  r.theta = WrapAxisAngle(std::atan2(major.y(), major.x()));
  return Canonical(r);
}

TrainSet LoadTrainSet(const std::filesystem::path& dir, int input_long,
                      std::vector<std::string>* categories, bool add_missing, int threads) {
  TrainSet set;
  set.dir = dir;
  set.hash = DatasetHash(dir);
  const std::filesystem::path info_path = ModelsInfoPath(dir);
  const ModelsInfo models = ReadModelsInfo(info_path);
  std::map<int, int> category_of;
  for (const auto& [obj_id, info] : models) {
    auto it = std::find(categories->begin(), categories->end(), info.category);
    if (it == categories->end()) {
      if (!add_missing) {
        throw BadInput(info_path.string(), std::to_string(obj_id) + ".category",
                       "category '" + info.category + "' is not one the model was trained on");
      }
      categories->push_back(info.category);
      it = categories->end() - 1;
    }
    category_of[obj_id] = static_cast<int>(it - categories->begin());
  }
  struct Ref {
    std::filesystem::path scene_dir;
    std::shared_ptr<SceneAnnotations> scene;
    int scene_id, im_id;
  };
  std::vector<Ref> refs;
  for (const auto& [scene_id, scene_dir] : ListScenes(dir)) {
    auto scene = std::make_shared<SceneAnnotations>(ReadSceneAnnotations(scene_dir));
    for (const auto& [im_id, cam] : scene->camera) {
      refs.push_back({scene_dir, scene, scene_id, im_id});
    }
  }
  set.images.resize(refs.size());
  const ThreadLimit control(threads);
  tbb::enumerable_thread_specific<PngScratch> png;  // the PNG reader's, per thread
  tbb::parallel_for(size_t(0), refs.size(), [&](size_t i) {
    PngScratch* scratch = &png.local();
    const Ref& r = refs[i];
    TrainImage& im = set.images[i];
    im.scene_id = r.scene_id;
    im.im_id = r.im_id;
    const ImageRgb8 rgb = ReadPngRgb8(RgbPath(r.scene_dir, r.im_id), scratch);
    im.width = rgb.width;
    im.height = rgb.height;
    im.f = BaseScale(rgb.width, rgb.height, input_long);
    im.canvas_w = std::max(1, int(std::lround(rgb.width * im.f)));
    im.canvas_h = std::max(1, int(std::lround(rgb.height * im.f)));
    const cv::Mat src(rgb.height, rgb.width, CV_8UC3, const_cast<uint8_t*>(rgb.data.data()));
    im.rgb.assign(size_t(3) * im.canvas_w * im.canvas_h, 0);
    cv::Mat dst(im.canvas_h, im.canvas_w, CV_8UC3, im.rgb.data());
    cv::resize(src, dst, dst.size(), 0, 0, im.f < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
    const auto& gts = r.scene->gt.at(r.im_id);
    const auto& ells = r.scene->gt_ellipse.at(r.im_id);
    const auto& infos = r.scene->gt_info.at(r.im_id);
    for (size_t g = 0; g < gts.size(); ++g) {
      if (!ells[g].ellipse || infos[g].px_count_visib <= 0) continue;
      const auto cat = category_of.find(gts[g].obj_id);
      if (cat == category_of.end()) {
        throw BadInput(info_path.string(), std::to_string(gts[g].obj_id),
                       "obj_id of scene " + std::to_string(r.scene_id) + " image " +
                           std::to_string(r.im_id) + " has no entry");
      }
      const std::filesystem::path mp = MaskVisibPath(r.scene_dir, r.im_id, static_cast<int>(g));
      const ImageGray8 mask = ReadPngGray8(mp, scratch);
      if (mask.width != im.width || mask.height != im.height) {
        throw BadInput(mp.string(), "", "mask size differs from the image's");
      }
      TrainObject o;
      o.category = cat->second;
      o.ellipse = *ells[g].ellipse;
      o.visible = Runs(mask);
      if (o.visible.empty()) continue;
      im.objects.push_back(std::move(o));
    }
  });
  std::set<int> cats;
  for (const TrainImage& im : set.images) {
    set.objects += im.objects.size();
    for (const TrainObject& o : im.objects) cats.insert(o.category);
  }
  set.annotated.assign(cats.begin(), cats.end());
  return set;
}

Affine CropMap(const TrainImage& im, const Augment& a, int crop_w, int crop_h) {
  // Canvas -> crop: move a.centre to the origin, flip, scale and rotate
  // about it, then put it mid-crop.
  Affine to_origin;
  to_origin.t = -a.centre;
  Affine lin;
  const double c = std::cos(a.rotation), s = std::sin(a.rotation);
  Eigen::Matrix2d R;
  R << c, -s, s, c;
  Eigen::Matrix2d F = Eigen::Matrix2d::Identity();
  if (a.flip) F(0, 0) = -1;
  lin.L = a.scale * R * F;
  Affine to_crop;
  to_crop.t << (crop_w - 1) / 2.0, (crop_h - 1) / 2.0;
  return Compose(to_crop, Compose(lin, Compose(to_origin, BaseMap(im))));
}

std::vector<Label> TransformLabels(const TrainImage& im, const Affine& m, int crop_w, int crop_h) {
  std::vector<Label> out;
  const double lo = -0.5, hi_x = crop_w - 0.5, hi_y = crop_h - 0.5;
  for (const TrainObject& o : im.objects) {
    double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
    int pixels = 0;
    for (const PixelRun& r : o.visible) {
      // p(t) = m((r.x0 + t, r.y)), t in [0, n - 1]: a line of centres.
      const Eigen::Vector2d p0 = m(Eigen::Vector2d(r.x0, r.y));
      const Eigen::Vector2d d = m.L.col(0);
      double t_min = 0, t_max = r.x1 - r.x0;
      Clip(p0.x(), d.x(), lo, hi_x, &t_min, &t_max);
      Clip(p0.y(), d.y(), lo, hi_y, &t_min, &t_max);
      const double a = std::ceil(t_min - 1e-9), b = std::floor(t_max + 1e-9);
      if (a > b) continue;
      pixels += static_cast<int>(b - a) + 1;
      for (const double t : {a, b}) {
        const Eigen::Vector2d p = p0 + t * d;
        x0 = std::min(x0, p.x());
        y0 = std::min(y0, p.y());
        x1 = std::max(x1, p.x());
        y1 = std::max(y1, p.y());
      }
    }
    if (pixels == 0) continue;
    Label l;
    l.category = o.category;
    l.box << x0, y0, x1 - x0, y1 - y0;
    l.ellipse = TransformEllipse(o.ellipse, m);
    l.pixels = pixels;
    out.push_back(l);
  }
  return out;
}

std::vector<uint8_t> WarpCrop(const TrainImage& im, const Affine& m, int crop_w, int crop_h) {
  const Affine c2c = Compose(m, Inverse(BaseMap(im)));  // canvas -> crop
  cv::Mat M = (cv::Mat_<double>(2, 3) << c2c.L(0, 0), c2c.L(0, 1), c2c.t(0), c2c.L(1, 0),
               c2c.L(1, 1), c2c.t(1));
  const cv::Mat src(im.canvas_h, im.canvas_w, CV_8UC3, const_cast<uint8_t*>(im.rgb.data()));
  std::vector<uint8_t> out(size_t(3) * crop_w * crop_h);
  cv::Mat dst(crop_h, crop_w, CV_8UC3, out.data());
  cv::warpAffine(src, dst, M, dst.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
                 cv::Scalar(128, 128, 128));
  return out;
}

}  // namespace occ::cnn
