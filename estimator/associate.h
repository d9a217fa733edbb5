// Which instance each detection shows, before multi-view estimation (SPEC
// section 4, `estimate [--associate gt]`).
//
// kInstId (no --associate): every detection must carry an inst_id (the
// bundled mask-reading detectors write the instance of the mask). A
// detection without one is BadInput naming "detections[i].inst_id" and
// saying that --associate gt gives oracle association; a detection that
// carries a category must name an instance of that category.
//
// kGt (--associate gt, oracle association as in the paper's evaluation):
// every detection is associated afresh; an inst_id it carries is ignored
// (counted), so that detectors with and without inst_ids that a sweep
// compares get the same association. Per image, each detection is compared
// with the image's GT instances
// of the same class (its category when it carries one, its obj_id otherwise)
// that have a GT ellipse and a visible pixel (the GTs that 2D scoring
// counts), by the IoU of its ellipse (DetectionEllipse: `ellipse`, else the
// ellipse of its offsets on Q, else the ellipse inscribed in its box, as 2D
// scoring does; so box-only detections, the input of bbox-plus, associate
// too) with the GT ellipse. Pairs with IoU >= min_iou are taken greedily,
// highest IoU first, one to one: a detection or a GT already taken is
// skipped; equal IoUs go to the detection earlier in the file, then to the
// GT earlier in scene_gt.json. Unmatched detections are dropped and counted.
//
// Either way the detections handed on carry the inst_id and the obj_id of
// their instance and no category (tracks.h associates by inst_id), in file
// order.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "dataset/detections_file.h"
#include "dataset/models.h"
#include "dataset/scene_io.h"

namespace occ {

enum class AssociationMode { kInstId, kGt };

// "gt" -> kGt; BadInput naming "--associate" for anything else.
AssociationMode ParseAssociation(const std::string& name);

inline constexpr double kAssociationMinIoU = 0.5;

struct Association {
  std::vector<Detection> detections;  // associated, in file order
  int matched = 0;                    // detections handed on
  int unmatched = 0;                  // kGt: dropped, no GT of their class at IoU >= min_iou
  int ignored_inst_ids = 0;           // kGt: detections whose own inst_id was ignored
};

// `categories` (obj_id -> category, models_info.json) is read only for
// detections that carry a category. The detections are assumed checked
// against the dataset (CheckDetectionsMatch); BadInput naming `file` and
// "detections[i].FIELD" otherwise.
Association AssociateDetections(const std::vector<Detection>& detections,
                                const std::map<int, SceneAnnotations>& scenes,
                                const ModelCategories& categories, AssociationMode mode,
                                const std::string& file, double min_iou = kAssociationMinIoU);

}  // namespace occ
