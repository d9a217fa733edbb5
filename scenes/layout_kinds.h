// Internal to scenes/: the placement algorithms behind MakeLayout, one per
// layout kind. Each draws poses for `models` in the order given and returns
// false (with *failed set to the position in that order) when an object could
// not be placed within params.max_attempts draws.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "geometry/ellipsoid.h"
#include "scenes/layout.h"
#include "scenes/model_library.h"
#include "util/random.h"

namespace occ {

struct Pose {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
};

bool PlaceTable(const std::vector<const LibraryModel*>& models, const LayoutParams& params,
                Rng* rng, std::vector<Pose>* poses, size_t* failed);

bool PlacePile(const std::vector<const LibraryModel*>& models, const LayoutParams& params, Rng* rng,
               std::vector<Pose>* poses, size_t* failed);

bool PlaceCanopyFruit(const std::vector<const LibraryModel*>& models, const LayoutParams& params,
                      Rng* rng, std::vector<Pose>* poses, size_t* failed);

// params.canopy.leaves leaves clear of the fruit MVEEs `fruit`.
bool PlaceLeaves(const std::vector<Ellipsoid>& fruit, const LayoutParams& params, Rng* rng,
                 std::vector<Pose>* poses, size_t* failed);

}  // namespace occ
