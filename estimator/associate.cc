#include "estimator/associate.h"

#include <algorithm>
#include <tuple>

#include "geometry/iou.h"
#include "util/error.h"

namespace occ {
namespace {

std::string EntryName(size_t i) { return "detections[" + std::to_string(i) + "]"; }

const std::string& CategoryOf(const ModelCategories& categories, int obj_id) {
  static const std::string kNone;
  auto it = categories.find(obj_id);
  return it == categories.end() ? kNone : it->second;
}

// The instance of entry g of an image and its scene_gt position.
struct GtCandidate {
  int g = 0;
  int inst_id = 0, obj_id = 0;
  Ellipse ellipse;
};

std::vector<GtCandidate> Candidates(const SceneAnnotations& s, int im_id) {
  std::vector<GtCandidate> out;
  const auto& ells = s.gt_ellipse.at(im_id);
  const auto& infos = s.gt_info.at(im_id);
  const auto& gts = s.gt.at(im_id);
  for (size_t g = 0; g < ells.size(); ++g) {
    if (!ells[g].ellipse || infos[g].px_count_visib <= 0) continue;
    out.push_back({static_cast<int>(g), ells[g].inst_id, gts[g].obj_id, *ells[g].ellipse});
  }
  return out;
}

Association ByInstId(const std::vector<Detection>& dets,
                     const std::map<int, SceneAnnotations>& scenes,
                     const ModelCategories& categories, const std::string& file) {
  Association out;
  int without = 0;
  for (const Detection& d : dets) without += !d.inst_id;
  for (size_t i = 0; i < dets.size(); ++i) {
    Detection d = dets[i];
    const std::string name = EntryName(i);
    if (!d.inst_id) {
      throw BadInput(file, name + ".inst_id",
                     "missing: " + std::to_string(without) + " of " + std::to_string(dets.size()) +
                         " detections carry no inst_id, so estimate cannot tell which "
                         "instance each shows; --associate gt gives oracle association "
                         "(each detection matched to a GT instance of its image and "
                         "class by ellipse IoU >= 0.5, as in the paper's evaluation)");
    }
    const SceneGtEllipsoid& inst = scenes.at(d.scene_id).ellipsoids;
    if (*d.inst_id < 0 || *d.inst_id >= static_cast<int>(inst.size())) {
      throw BadInput(
          file, name + ".inst_id",
          "scene " + std::to_string(d.scene_id) + " has no instance " + std::to_string(*d.inst_id));
    }
    if (!d.category.empty()) {
      const int obj_id = inst[*d.inst_id].obj_id;
      const std::string& c = CategoryOf(categories, obj_id);
      if (c != d.category) {
        throw BadInput(file, name + ".category",
                       "instance " + std::to_string(*d.inst_id) + " is object " +
                           std::to_string(obj_id) + " of category '" + c + "', not '" + d.category +
                           "'");
      }
      d.obj_id = obj_id;
      d.category.clear();
    }
    out.detections.push_back(std::move(d));
  }
  out.matched = static_cast<int>(out.detections.size());
  return out;
}

Association ByGt(const std::vector<Detection>& dets, const std::map<int, SceneAnnotations>& scenes,
                 const ModelCategories& categories, double min_iou) {
  // Detections per image, in file order.
  std::map<std::pair<int, int>, std::vector<size_t>> by_image;
  int ignored = 0;
  for (size_t i = 0; i < dets.size(); ++i) {
    ignored += dets[i].inst_id.has_value();
    by_image[{dets[i].scene_id, dets[i].im_id}].push_back(i);
  }
  std::vector<const GtCandidate*> match(dets.size(), nullptr);
  std::map<std::pair<int, int>, std::vector<GtCandidate>> image_gts;
  for (const auto& [key, idx] : by_image) {
    const std::vector<GtCandidate>& gts = image_gts[key] =
        Candidates(scenes.at(key.first), key.second);
    // (IoU, detection, candidate) of every admissible pair.
    std::vector<std::tuple<double, size_t, int>> pairs;
    for (size_t i : idx) {
      const Detection& d = dets[i];
      const Ellipse e = DetectionEllipse(d);
      for (int c = 0; c < static_cast<int>(gts.size()); ++c) {
        const bool same = d.category.empty() ? gts[c].obj_id == d.obj_id
                                             : CategoryOf(categories, gts[c].obj_id) == d.category;
        if (!same) continue;
        const double iou = EllipseIoU(e, gts[c].ellipse);
        if (iou >= min_iou) pairs.emplace_back(iou, i, c);
      }
    }
    std::sort(pairs.begin(), pairs.end(), [](const auto& a, const auto& b) {
      if (std::get<0>(a) != std::get<0>(b)) return std::get<0>(a) > std::get<0>(b);
      if (std::get<1>(a) != std::get<1>(b)) return std::get<1>(a) < std::get<1>(b);
      return std::get<2>(a) < std::get<2>(b);
    });
    std::vector<bool> taken(gts.size(), false);
    for (const auto& [iou, i, c] : pairs) {
      if (match[i] || taken[c]) continue;
      match[i] = &gts[c];
      taken[c] = true;
    }
  }
  Association out;
  out.ignored_inst_ids = ignored;
  for (size_t i = 0; i < dets.size(); ++i) {
    if (!match[i]) {
      ++out.unmatched;
      continue;
    }
    Detection d = dets[i];
    const GtCandidate& g = *match[i];
    d.inst_id = g.inst_id;
    d.obj_id = g.obj_id;
    d.category.clear();
    out.detections.push_back(std::move(d));
  }
  out.matched = static_cast<int>(out.detections.size());
  return out;
}

}  // namespace

AssociationMode ParseAssociation(const std::string& name) {
  if (name == "gt") return AssociationMode::kGt;
  throw BadInput("", "--associate",
                 "expected gt (oracle association by ellipse IoU with the GT), "
                 "got '" +
                     name + "'");
}

Association AssociateDetections(const std::vector<Detection>& detections,
                                const std::map<int, SceneAnnotations>& scenes,
                                const ModelCategories& categories, AssociationMode mode,
                                const std::string& file, double min_iou) {
  for (size_t i = 0; i < detections.size(); ++i) {
    const Detection& d = detections[i];
    auto s = scenes.find(d.scene_id);
    if (s == scenes.end() || !s->second.gt.count(d.im_id)) {
      throw BadInput(file, EntryName(i) + ".im_id",
                     "image " + std::to_string(d.im_id) + " of scene " +
                         std::to_string(d.scene_id) + " is not in the dataset");
    }
  }
  return mode == AssociationMode::kGt ? ByGt(detections, scenes, categories, min_iou)
                                      : ByInstId(detections, scenes, categories, file);
}

}  // namespace occ
