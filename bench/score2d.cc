#include "bench/score2d.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <tuple>

#include "geometry/iou.h"
#include "geometry/offsets.h"
#include "util/error.h"

namespace occ {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
using Key = std::tuple<int, int, int>;  // scene, image, obj

// One image and class: its GTs, its detections (score order, capped) and
// their IoUs and angle errors.
struct Group {
  std::vector<int> gt, det;            // indices into the inputs
  std::vector<double> iou, angle_deg;  // det-major [d * G + g]
};

struct Groups {
  std::map<Key, Group> by_key;
};

Groups MakeGroups(const std::vector<GtItem>& gts, const std::vector<Detection>& dets,
                  int max_dets) {
  Groups out;
  for (int g = 0; g < static_cast<int>(gts.size()); ++g) {
    out.by_key[{gts[g].scene_id, gts[g].im_id, gts[g].obj_id}].gt.push_back(g);
  }
  for (int d = 0; d < static_cast<int>(dets.size()); ++d) {
    out.by_key[{dets[d].scene_id, dets[d].im_id, dets[d].obj_id}].det.push_back(d);
  }
  for (auto& [key, grp] : out.by_key) {
    std::stable_sort(grp.det.begin(), grp.det.end(),
                     [&](int a, int b) { return dets[a].score > dets[b].score; });
    if (static_cast<int>(grp.det.size()) > max_dets) grp.det.resize(max_dets);
    const size_t G = grp.gt.size();
    grp.iou.assign(grp.det.size() * G, 0);
    grp.angle_deg.assign(grp.det.size() * G, 0);
    for (size_t i = 0; i < grp.det.size(); ++i) {
      const Ellipse e = DetectionEllipse(dets[grp.det[i]]);
      for (size_t j = 0; j < G; ++j) {
        const Ellipse& t = gts[grp.gt[j]].ellipse;
        grp.iou[i * G + j] = EllipseIoU(e, t);
        grp.angle_deg[i * G + j] = std::abs(RectifiedAngleDifference(t.theta, e.theta)) * 180 / kPi;
      }
    }
  }
  return out;
}

enum class State { kTp, kFp, kIgnored };

struct Outcome {
  State state = State::kFp;
  int gt = -1;  // position in the group's GTs when matched
};

// COCO's evaluateImg for one criterion: each detection's outcome. pass(i, j)
// says whether det i may match GT j; among those the highest IoU wins, ties
// to the later GT in order (as COCO's "if iou < best: continue").
template <typename Pass>
std::vector<Outcome> MatchGroup(const Group& grp, const std::vector<bool>& ig, Pass pass) {
  const size_t G = grp.gt.size();
  // GT order: counted first, then ignored (stable).
  std::vector<int> order(G);
  std::iota(order.begin(), order.end(), 0);
  std::stable_partition(order.begin(), order.end(), [&](int j) { return !ig[j]; });
  std::vector<bool> taken(G, false);
  std::vector<Outcome> out(grp.det.size());
  for (size_t i = 0; i < grp.det.size(); ++i) {
    int m = -1;
    double best = -std::numeric_limits<double>::infinity();
    for (int j : order) {
      if (taken[j]) continue;
      if (m >= 0 && !ig[m] && ig[j]) break;
      const double q = grp.iou[i * G + j];
      if (!pass(i, j) || q < best) continue;
      best = q;
      m = j;
    }
    if (m >= 0) {
      taken[m] = true;
      out[i] = {ig[m] ? State::kIgnored : State::kTp, m};
      continue;
    }
    // Unmatched: ignored when the GT it overlaps most is ignored.
    int top = -1;
    double top_iou = 0;
    for (size_t j = 0; j < G; ++j) {
      if (grp.iou[i * G + j] > top_iou) {
        top_iou = grp.iou[i * G + j];
        top = static_cast<int>(j);
      }
    }
    if (top >= 0 && ig[top]) out[i].state = State::kIgnored;
  }
  return out;
}

struct Ranked {
  double score;
  State state;
};

// AP (percent) of one class's ranked detections; npig > 0.
double AveragePrecision(const std::vector<Ranked>& r, int npig) {
  std::vector<double> rc, pr;
  int tp = 0, fp = 0;
  for (const Ranked& x : r) {
    if (x.state == State::kIgnored) continue;
    (x.state == State::kTp ? tp : fp)++;
    rc.push_back(double(tp) / npig);
    pr.push_back(double(tp) / (tp + fp));
  }
  for (int i = static_cast<int>(pr.size()) - 1; i > 0; --i) {
    pr[i - 1] = std::max(pr[i - 1], pr[i]);
  }
  double sum = 0;
  for (int k = 0; k <= 100; ++k) {
    const double t = k / 100.0;
    const size_t p = std::lower_bound(rc.begin(), rc.end(), t) - rc.begin();
    if (p < pr.size()) sum += pr[p];
  }
  return 100 * sum / 101;
}

double MissRate(const std::vector<Ranked>& r, int npig, int images) {
  std::vector<double> fppi, mr;
  int tp = 0, fp = 0;
  for (const Ranked& x : r) {
    if (x.state == State::kIgnored) continue;
    (x.state == State::kTp ? tp : fp)++;
    fppi.push_back(double(fp) / std::max(1, images));
    mr.push_back(1 - double(tp) / npig);
  }
  return 100 * LogAverageMissRate(fppi, mr);
}

double Mean(const std::vector<double>& v) {
  if (v.empty()) return kNaN;
  double s = 0;
  for (double x : v) s += x;
  return s / v.size();
}

}  // namespace

double LogAverageMissRate(const std::vector<double>& fppi, const std::vector<double>& mr) {
  double sum = 0;
  for (int k = 0; k < 9; ++k) {
    const double ref = std::pow(10.0, -2 + 0.25 * k);
    double m = 1;  // the curve's start (no detection)
    for (size_t i = 0; i < fppi.size(); ++i) {
      if (fppi[i] <= ref * (1 + 1e-12)) m = mr[i];
    }
    sum += std::log(std::max(m, 1e-10));
  }
  return std::exp(sum / 9);
}

std::vector<GtItem> CollectGt2d(const std::map<int, SceneAnnotations>& scenes) {
  std::vector<GtItem> out;
  for (const auto& [scene_id, s] : scenes) {
    for (const auto& [im_id, ells] : s.gt_ellipse) {
      const auto& infos = s.gt_info.at(im_id);
      const auto& gts = s.gt.at(im_id);
      for (size_t g = 0; g < ells.size(); ++g) {
        if (!ells[g].ellipse || infos[g].px_count_visib <= 0) continue;
        out.push_back({scene_id, im_id, gts[g].obj_id, ells[g].inst_id, *ells[g].ellipse,
                       ells[g].visib_fract});
      }
    }
  }
  return out;
}

int CountImages(const std::map<int, SceneAnnotations>& scenes) {
  int n = 0;
  for (const auto& [id, s] : scenes) n += static_cast<int>(s.camera.size());
  return n;
}

Metrics2d Evaluate2d(const std::vector<GtItem>& gts, const std::vector<Detection>& dets,
                     int num_images, double vis_lo, double vis_hi, const Score2dOptions& o) {
  const Groups groups = MakeGroups(gts, dets, o.max_dets);
  auto ignored = [&](const GtItem& g) {
    const double v = g.visib_fract;
    return !(v >= vis_lo && (v < vis_hi || (vis_hi >= 1 && v <= vis_hi)));
  };
  // Per class: counted GTs.
  std::map<int, int> npig;
  Metrics2d m;
  for (const GtItem& g : gts) {
    if (!ignored(g)) {
      ++npig[g.obj_id];
      ++m.gts;
    }
  }
  m.classes = static_cast<int>(npig.size());
  // One criterion: per class, ranked detections over all images.
  auto evaluate = [&](auto pass, bool want_mr, double* ap, double* mr) {
    std::map<int, std::vector<Ranked>> ranked;
    // Not a structured binding: clang 14 (the fuzz build) cannot capture one.
    for (const auto& entry : groups.by_key) {
      const auto& key = entry.first;
      const Group& grp = entry.second;
      if (!npig.count(std::get<2>(key))) continue;
      std::vector<bool> ig(grp.gt.size());
      for (size_t j = 0; j < grp.gt.size(); ++j) ig[j] = ignored(gts[grp.gt[j]]);
      const std::vector<Outcome> st =
          MatchGroup(grp, ig, [&](size_t i, size_t j) { return pass(grp, i, j); });
      auto& list = ranked[std::get<2>(key)];
      for (size_t i = 0; i < st.size(); ++i) {
        list.push_back({dets[grp.det[i]].score, st[i].state});
      }
    }
    std::vector<double> aps, mrs;
    for (const auto& [cls, n] : npig) {
      std::vector<Ranked>& r = ranked[cls];
      std::stable_sort(r.begin(), r.end(),
                       [](const Ranked& a, const Ranked& b) { return a.score > b.score; });
      aps.push_back(AveragePrecision(r, n));
      if (want_mr) mrs.push_back(MissRate(r, n, num_images));
    }
    *ap = Mean(aps);
    if (want_mr) *mr = Mean(mrs);
  };
  for (double t : o.iou_thresholds) {
    double ap = kNaN, mr = kNaN;
    evaluate([t](const Group& g, size_t i, size_t j) { return g.iou[i * g.gt.size() + j] >= t; },
             true, &ap, &mr);
    m.ap.push_back(ap);
    m.mr.push_back(mr);
    if (std::abs(t - 0.8) < 1e-12) {
      m.AP80 = ap;
      m.MR80 = mr;
    }
  }
  for (double t : o.angle_thresholds_deg) {
    double ap = kNaN, unused = kNaN;
    const double iou = o.angle_iou;
    evaluate(
        [t, iou](const Group& g, size_t i, size_t j) {
          const size_t k = i * g.gt.size() + j;
          return g.iou[k] >= iou && g.angle_deg[k] <= t;
        },
        false, &ap, &unused);
    m.ap_theta.push_back(ap);
  }
  m.AP_star = Mean(m.ap);
  m.MR_star = Mean(m.mr);
  m.APtheta_star = Mean(m.ap_theta);
  if (m.classes == 0) m.AP_star = m.MR_star = m.APtheta_star = m.AP80 = m.MR80 = kNaN;
  return m;
}

void ToCategoryClasses(const ModelCategories& categories, std::vector<GtItem>* gts,
                       std::vector<Detection>* dets) {
  std::map<std::string, int> cls;
  for (const auto& [obj_id, c] : categories) cls.emplace(c, 0);
  int next = 1;
  for (auto& [name, id] : cls) id = next++;
  for (GtItem& g : *gts) {
    auto c = categories.find(g.obj_id);
    if (c == categories.end()) {
      throw Failure("ToCategoryClasses: object " + std::to_string(g.obj_id) + " has no category");
    }
    g.obj_id = cls.at(c->second);
  }
  for (Detection& d : *dets) {
    auto c = cls.find(d.category);
    if (c == cls.end()) {
      throw Failure("ToCategoryClasses: category '" + d.category + "' is not one of the models'");
    }
    d.obj_id = c->second;
    d.category.clear();
  }
}

Score2d ScoreDetections(const std::vector<Detection>& dets_in,
                        const std::map<int, SceneAnnotations>& scenes, const Score2dOptions& o,
                        const ModelCategories* categories) {
  Score2d out;
  std::vector<GtItem> gts = CollectGt2d(scenes);
  std::vector<Detection> by_category;
  const bool category = !dets_in.empty() && !dets_in[0].category.empty();
  if (category) {
    if (!categories) throw Failure("ScoreDetections: categories needed");
    by_category = dets_in;
    ToCategoryClasses(*categories, &gts, &by_category);
  }
  const std::vector<Detection>& dets = category ? by_category : dets_in;
  out.images = CountImages(scenes);
  out.detections = static_cast<int>(dets.size());
  out.overall = Evaluate2d(gts, dets, out.images, 0, 1, o);
  if (o.bin_width > 0) {
    const int n = VisibilityBinCount(o.bin_width);
    for (int k = 0; k < n; ++k) {
      VisibilityBin b;
      // Edges rounded to 1e-9 so that 3 * 0.1 reads 0.3 in result files.
      b.lo = std::round(k * o.bin_width * 1e9) / 1e9;
      b.hi = k + 1 == n ? 1.0 : std::round((k + 1) * o.bin_width * 1e9) / 1e9;
      b.metrics = Evaluate2d(gts, dets, out.images, b.lo, b.hi, o);
      out.bins.push_back(b);
    }
  }
  return out;
}

std::vector<std::pair<int, int>> MatchDetections(const std::vector<GtItem>& gts,
                                                 const std::vector<Detection>& dets,
                                                 double iou_threshold, int max_dets) {
  const Groups groups = MakeGroups(gts, dets, max_dets);
  std::vector<std::pair<int, int>> out;
  for (const auto& entry : groups.by_key) {  // clang 14 cannot capture a structured binding
    const Group& grp = entry.second;
    const std::vector<bool> ig(grp.gt.size(), false);
    const std::vector<Outcome> st = MatchGroup(grp, ig, [&](size_t i, size_t j) {
      return grp.iou[i * grp.gt.size() + j] >= iou_threshold;
    });
    for (size_t i = 0; i < st.size(); ++i) {
      if (st[i].state == State::kTp) {
        out.emplace_back(grp.det[i], grp.gt[st[i].gt]);
      }
    }
  }
  return out;
}

int VisibilityBinCount(double width) { return static_cast<int>(std::ceil(1 / width - 1e-9)); }

std::string VisibilityBinWidthProblem(double width) {
  if (!(width > 0 && width <= 1)) return "expected a width in (0, 1]";
  // Scoring is linear in the number of bins (compared before the cast: a
  // tiny width makes more bins than an int holds).
  if (std::ceil(1 / width - 1e-9) > kMaxVisibilityBins) {
    char least[32];
    std::snprintf(least, sizeof least, "%g", 1.0 / kMaxVisibilityBins);
    return "expected a width giving at most " + std::to_string(kMaxVisibilityBins) +
           " visibility bins (a width of at least " + least + "; README, Input limits)";
  }
  return "";
}

}  // namespace occ
