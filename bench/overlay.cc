#include "bench/overlay.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "dataset/atomic_io.h"
#include "dataset/layout.h"
#include "dataset/manifest.h"
#include "dataset/models.h"
#include "geometry/projection.h"
#include "util/error.h"

namespace occ {

namespace fs = std::filesystem;

namespace {

// RGB order: the Mat holds the PNG's bytes as they are.
const cv::Scalar kGreen(40, 230, 40);
const cv::Scalar kRed(255, 50, 50);
const cv::Scalar kCyan(0, 225, 255);
const cv::Scalar kWhite(255, 255, 255);
const cv::Scalar kOutline(0, 0, 0);
constexpr int kShift = 4;  // sub-pixel bits of the polyline vertices
constexpr int kGap = 2;    // px between the tiles of a contact sheet

// Pixel-centre coordinates of the view, scaled: u' = (u + 0.5) s - 0.5.
struct ViewMap {
  double sx = 1, sy = 1;
  cv::Point2d operator()(const Eigen::Vector2d& p) const {
    return {(p.x() + 0.5) * sx - 0.5, (p.y() + 0.5) * sy - 0.5};
  }
};

void DrawEllipse(cv::Mat& img, const Ellipse& e, const ViewMap& map, const cv::Scalar& colour,
                 int thickness) {
  // Far larger than any view (an object at the camera): nothing to show.
  if (!(e.a < 1e5) || std::abs(e.cx) > 1e5 || std::abs(e.cy) > 1e5) return;
  const double r = e.a * std::max(map.sx, map.sy);
  const int n = std::clamp(static_cast<int>(std::ceil(2 * kPi * r / 2)), 24, 720);
  std::vector<cv::Point> pts(n);
  for (int i = 0; i < n; ++i) {
    const cv::Point2d p = map(PointAt(e, 2 * kPi * i / n));
    pts[i] = cv::Point(static_cast<int>(std::lround(p.x * (1 << kShift))),
                       static_cast<int>(std::lround(p.y * (1 << kShift))));
  }
  cv::polylines(img, pts, true, colour, thickness, cv::LINE_AA, kShift);
}

struct TextStyle {
  double font_scale = 0.4;
  int thickness = 1;
};

TextStyle StyleFor(const cv::Mat& img) {
  TextStyle s;
  s.font_scale = std::clamp(img.cols / 1400.0, 0.3, 0.45);
  return s;
}

// Text with a dark outline, kept inside the image and, where it can be
// moved up or down a few lines to a free place, off the labels already put.
class Labeller {
 public:
  explicit Labeller(cv::Mat& img) : img_(img), st_(StyleFor(img)) {}

  // A block of lines; anchor: the point it hangs from, above: the block's
  // bottom sits just above anchor.y (else its top just below). A block moved
  // away from its anchor gets a thin leader line to it. Returns the box.
  cv::Rect Put(const std::vector<std::string>& lines, cv::Point2d anchor, bool above,
               const cv::Scalar& colour) {
    int base = 0, w = 0, h = 0;
    for (const std::string& t : lines) {
      const cv::Size sz =
          cv::getTextSize(t, cv::FONT_HERSHEY_SIMPLEX, st_.font_scale, st_.thickness, &base);
      w = std::max(w, sz.width);
      h = std::max(h, sz.height);
    }
    const int line_h = h + base + 2;
    const int bh = line_h * static_cast<int>(lines.size());
    const double x0 = anchor.x - w / 2.0;
    const double y0 = above ? anchor.y - 3 - bh : anchor.y + 3;  // block top
    const double step = h + 5;
    // Candidates: shifted by whole lines (the preferred side first) and by
    // half widths; the nearest free one, else the one overlapping least.
    cv::Rect chosen;
    double best = 1e300;
    for (int dx : {0, -1, 1, -2, 2}) {
      for (int k = 0; k < 13; ++k) {
        const int n = (k + 1) / 2 * (k % 2 ? 1 : -1) * (above ? -1 : 1);
        const double x = std::clamp(x0 + dx * w / 2.0, 1.0, std::max(1.0, img_.cols - w - 1.0));
        const double y = std::clamp(y0 + n * step, 1.0, std::max(1.0, img_.rows - bh - 1.0));
        const cv::Rect r(static_cast<int>(x), static_cast<int>(y), w, bh);
        const cv::Rect grown(r.x - 2, r.y - 2, r.width + 4, r.height + 4);
        double overlap = 0;
        for (const cv::Rect& o : placed_) overlap += (o & grown).area();
        const double cost =
            (overlap > 0 ? 1e6 + overlap : 0) + std::abs(n) * step + std::abs(dx) * 0.6 * step;
        if (cost < best) {
          best = cost;
          chosen = r;
        }
      }
    }
    placed_.push_back(chosen);
    // Leader: from the block's nearest edge point to the anchor.
    const cv::Point2d near(std::clamp(anchor.x, double(chosen.x), double(chosen.x + w)),
                           std::clamp(anchor.y, double(chosen.y), double(chosen.y + bh)));
    if (cv::norm(near - anchor) > step + 3) {
      cv::line(img_, near, anchor, colour, 1, cv::LINE_AA);
    }
    for (size_t i = 0; i < lines.size(); ++i) {
      const cv::Point org(chosen.x, chosen.y + static_cast<int>(i) * line_h + h);
      cv::putText(img_, lines[i], org, cv::FONT_HERSHEY_SIMPLEX, st_.font_scale, kOutline,
                  st_.thickness + 2, cv::LINE_AA);
      cv::putText(img_, lines[i], org, cv::FONT_HERSHEY_SIMPLEX, st_.font_scale, colour,
                  st_.thickness, cv::LINE_AA);
    }
    return chosen;
  }
  cv::Rect Put(const std::string& text, cv::Point2d anchor, bool above, const cv::Scalar& colour) {
    return Put(std::vector<std::string>{text}, anchor, above, colour);
  }

 private:
  cv::Mat& img_;
  TextStyle st_;
  std::vector<cv::Rect> placed_;
};

// Short numbers for labels: ".12", "1.2", "12".
std::string Compact(double v) {
  char buf[32];
  const double a = std::abs(v);
  if (a < 0.995) {
    std::snprintf(buf, sizeof buf, "%.2f", a);
    std::string s = buf + 1;  // drop the leading 0
    return v < 0 ? "-" + s : s;
  }
  std::snprintf(buf, sizeof buf, a < 9.95 ? "%.1f" : "%.0f", v);
  return buf;
}

std::string Fixed(double v, int digits) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

// Top and bottom centre of an ellipse's bounding box, in the scaled view.
std::pair<cv::Point2d, cv::Point2d> TopBottom(const Ellipse& e, const ViewMap& map) {
  const Eigen::Vector4d b = BoundingBox(e);
  return {map(Eigen::Vector2d(e.cx, b[1])), map(Eigen::Vector2d(e.cx, b[1] + b[3]))};
}

std::string ListIds(const std::vector<int>& ids) {
  std::string out;
  for (size_t i = 0; i < ids.size() && i < 8; ++i) out += (i ? ", " : "") + std::to_string(ids[i]);
  if (ids.size() > 8) out += ", ... " + std::to_string(ids.back());
  return out;
}

int ParseId(const std::string& s, const std::string& item) {
  size_t used = 0;
  long v = -1;
  try {
    v = std::stol(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (s.empty() || used != s.size() || v < 0 || v > (1 << 30)) {
    throw BadInput("", "--images",
                   "expected ids and ranges such as \"0,4,8-11\", found \"" + item + "\"");
  }
  return static_cast<int>(v);
}

}  // namespace

OverlayInputs LoadOverlayInputs(const fs::path& data, int scene_id, const fs::path& detections,
                                const fs::path& estimates) {
  OverlayInputs in;
  in.data = data;
  in.scene_id = scene_id;
  const std::map<int, fs::path> scenes = ListScenes(data);
  auto it = scenes.find(scene_id);
  if (it == scenes.end()) {
    std::vector<int> ids;
    for (const auto& entry : scenes) ids.push_back(entry.first);
    throw BadInput(data.string(), "--scene",
                   "expected one of the dataset's scenes (" + ListIds(ids) + "), found " +
                       std::to_string(scene_id));
  }
  in.scene_dir = it->second;
  if (detections.empty() && estimates.empty()) {
    in.scene = ReadSceneAnnotations(in.scene_dir);
    return in;
  }
  // Method files are checked against every scene they name.
  const std::map<int, SceneAnnotations> all = ReadAllScenes(data);
  in.scene = all.at(scene_id);
  const std::string hash = DatasetHash(data);
  if (!detections.empty()) {
    in.detections = ReadDetections(detections);
    ModelCategories categories;
    if (CarriesCategories(*in.detections)) categories = ReadModelCategories(data);
    CheckDetectionsMatch(*in.detections, detections.string(), hash, all, &categories);
  }
  if (!estimates.empty()) {
    in.estimates = ReadEstimates(estimates);
    CheckEstimatesMatch(*in.estimates, estimates.string(), hash, all);
  }
  return in;
}

void CheckImageId(const OverlayInputs& in, int im_id, const std::string& option) {
  if (in.scene.camera.count(im_id)) return;
  std::vector<int> ids;
  for (const auto& entry : in.scene.camera) ids.push_back(entry.first);
  throw BadInput((in.scene_dir / kSceneCameraName).string(), option,
                 "expected an image of scene " + std::to_string(in.scene_id) + " (" + ListIds(ids) +
                     "), found " + std::to_string(im_id));
}

namespace {

// The labels of DrawOverlay, on top of every shape.
void DrawLabels(const OverlayInputs& in, int im_id, cv::Mat& img, const ViewMap& map, bool detailed,
                const std::vector<const Detection*>& dets,
                const std::vector<std::pair<int, Ellipse>>& ests) {
  const TextStyle st = StyleFor(img);
  const std::vector<GtEllipse>& gts = in.scene.gt_ellipse.at(im_id);
  const std::vector<GtInfo>& infos = in.scene.gt_info.at(im_id);
  Labeller labels(img);
  if (detailed) {  // legend, top left
    cv::Rect r = labels.Put("GT", cv::Point2d(12, 0), false, kGreen);
    auto next = [&](const std::string& t, const cv::Scalar& c) {
      int base = 0;
      const cv::Size sz =
          cv::getTextSize(t, cv::FONT_HERSHEY_SIMPLEX, st.font_scale, st.thickness, &base);
      r = labels.Put(t, cv::Point2d(r.x + r.width + 10 + sz.width / 2.0, 0), false, c);
    };
    if (in.detections) next("detections: " + in.detections->method, kRed);
    if (in.estimates) next("estimates: " + in.estimates->method, kCyan);
  }
  for (size_t g = 0; g < gts.size(); ++g) {
    const std::string text =
        "#" + std::to_string(gts[g].inst_id) + " v" + Fixed(gts[g].visib_fract, 2);
    if (gts[g].ellipse) {
      labels.Put(text, TopBottom(*gts[g].ellipse, map).first, true, kGreen);
    } else if (infos[g].bbox_visib != kNoBox) {
      const Box& b = infos[g].bbox_visib;
      labels.Put(text, map(Eigen::Vector2d(b[0] + b[2] / 2.0, b[1])), true, kGreen);
    }
  }
  for (const Detection* d : dets) {
    const cv::Point2d bottom = TopBottom(DetectionEllipse(*d), map).second;
    std::string line = (d->inst_id ? "#" + std::to_string(*d->inst_id) + " " : "") +
                       (d->category.empty() ? "" : d->category + " ") + Fixed(d->score, 2);
    if (d->sigma_obs) line += " so" + Compact(*d->sigma_obs);
    std::vector<std::string> block = {line};
    if (d->sigma && detailed) {
      std::string sd = "sd";
      for (double s : *d->sigma) sd += " " + Compact(s);
      block.push_back(sd);
    }
    labels.Put(block, bottom, false, kRed);
  }
  if (detailed) {
    for (const auto& [inst, e] : ests) {
      const Eigen::Vector4d b = BoundingBox(e);
      labels.Put("e" + std::to_string(inst), map(Eigen::Vector2d(b[0] + b[2], e.cy)), false, kCyan);
    }
  }
}

}  // namespace

ImageRgb8 DrawOverlay(const OverlayInputs& in, int im_id, double scale, bool with_labels) {
  CheckImageId(in, im_id);
  if (!(scale > 0 && scale <= 16)) {
    throw BadInput("", "scale", "expected a scale in (0, 16]");
  }
  ImageRgb8 rgb = ReadPngRgb8(RgbPath(in.scene_dir, im_id));
  cv::Mat view(rgb.height, rgb.width, CV_8UC3, rgb.data.data());
  cv::Mat img;
  const int W = std::max(1, static_cast<int>(std::lround(rgb.width * scale)));
  const int H = std::max(1, static_cast<int>(std::lround(rgb.height * scale)));
  if (W == rgb.width && H == rgb.height) {
    img = view.clone();
  } else {
    cv::resize(view, img, cv::Size(W, H), 0, 0, W < rgb.width ? cv::INTER_AREA : cv::INTER_LINEAR);
  }
  const ViewMap map{double(W) / rgb.width, double(H) / rgb.height};
  const bool full = scale >= 0.75;
  // Room for the legend, the sigmas and the estimates' labels.
  const bool detailed = full && W >= 320;
  const Camera& cam = in.scene.camera.at(im_id).camera;
  const std::vector<GtEllipse>& gts = in.scene.gt_ellipse.at(im_id);

  // Shapes first, labels on top of every shape.
  std::vector<const Detection*> dets;
  if (in.detections) {
    for (const Detection& d : in.detections->detections)
      if (d.scene_id == in.scene_id && d.im_id == im_id) dets.push_back(&d);
  }
  std::vector<std::pair<int, Ellipse>> ests;
  if (in.estimates) {
    for (const EstimateEntry& e : in.estimates->estimates) {
      if (e.scene_id != in.scene_id) continue;
      const Projection p = ProjectEllipsoid(e.ellipsoid, cam);
      if (p.status == ProjectionStatus::kEllipse) ests.emplace_back(e.inst_id, *p.ellipse);
    }
  }
  for (const GtEllipse& g : gts)
    if (g.ellipse) DrawEllipse(img, *g.ellipse, map, kGreen, full ? 2 : 1);
  for (const Detection* d : dets) DrawEllipse(img, DetectionEllipse(*d), map, kRed, 1);
  for (const auto& [inst, e] : ests) DrawEllipse(img, e, map, kCyan, 1);

  if (with_labels) DrawLabels(in, im_id, img, map, detailed, dets, ests);

  ImageRgb8 out;
  out.width = W;
  out.height = H;
  out.data.assign(img.data, img.data + size_t(W) * H * 3);
  return out;
}

ImageRgb8 DrawContactSheet(const OverlayInputs& in, const std::vector<int>& im_ids,
                           const GridOptions& options) {
  if (im_ids.empty()) throw BadInput("", "--images", "expected some images");
  if (options.tile_width < 16 || options.tile_width > 4096) {
    throw BadInput("", "--tile-width", "expected 16 to 4096 pixels");
  }
  if (options.columns < 0) {
    throw BadInput("", "--columns", "expected a positive number");
  }
  for (int im : im_ids) CheckImageId(in, im, "--images");
  const int n = static_cast<int>(im_ids.size());
  const int cols = options.columns > 0
                       ? std::min(options.columns, n)
                       : static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
  const int rows = (n + cols - 1) / cols;
  // The tile's width fixes the scale; every view of a scene has one size.
  const int tw = options.tile_width;
  const ImageRgb8 first = ReadPngRgb8(RgbPath(in.scene_dir, im_ids[0]));
  const double scale = double(tw) / first.width;
  std::vector<ImageRgb8> tiles;
  int th = 0;
  for (int im : im_ids) {
    tiles.push_back(DrawOverlay(in, im, scale, options.labels));
    if (tiles.back().width != tw) {
      throw BadInput(RgbPath(in.scene_dir, im).string(), "",
                     "expected the size of the scene's other views");
    }
    th = std::max(th, tiles.back().height);
  }
  ImageRgb8 sheet;
  sheet.width = cols * tw + (cols - 1) * kGap;
  sheet.height = rows * th + (rows - 1) * kGap;
  sheet.data.assign(size_t(sheet.width) * sheet.height * 3, 24);
  cv::Mat out(sheet.height, sheet.width, CV_8UC3, sheet.data.data());
  for (int i = 0; i < n; ++i) {
    ImageRgb8& t = tiles[i];
    cv::Mat tile(t.height, t.width, CV_8UC3, t.data.data());
    if (options.labels) {
      Labeller(tile).Put(std::to_string(im_ids[i]), cv::Point2d(0, 0), false, kWhite);
    }
    const int x = (i % cols) * (tw + kGap), y = (i / cols) * (th + kGap);
    tile.copyTo(out(cv::Rect(x, y, t.width, t.height)));
  }
  return sheet;
}

std::vector<int> SelectImages(const OverlayInputs& in, const std::string& list, int every) {
  if (every < 1) throw BadInput("", "--every", "expected a positive step");
  std::vector<int> ids;
  if (list.empty()) {
    for (const auto& entry : in.scene.camera) ids.push_back(entry.first);
  } else {
    size_t pos = 0;
    while (pos <= list.size()) {
      size_t end = list.find(',', pos);
      if (end == std::string::npos) end = list.size();
      const std::string item = list.substr(pos, end - pos);
      pos = end + 1;
      const size_t dash = item.find('-', 1);
      const int lo = ParseId(item.substr(0, dash), item);
      const int hi = dash == std::string::npos ? lo : ParseId(item.substr(dash + 1), item);
      if (lo > hi || hi - lo > 100000) {
        throw BadInput("", "--images",
                       "expected a range lo-hi with lo <= hi, found \"" + item + "\"");
      }
      for (int id = lo; id <= hi; ++id) {
        CheckImageId(in, id, "--images");
        ids.push_back(id);
      }
    }
  }
  std::vector<int> out;
  for (size_t i = 0; i < ids.size(); i += every) out.push_back(ids[i]);
  return out;
}

void WriteOverlayPng(const fs::path& path, const ImageRgb8& image) {
  PngOptions o;
  o.zlib_level = 9;
  o.fixed_filter = false;
  WriteFileAtomic(path, EncodePng(image, o));
}

}  // namespace occ
