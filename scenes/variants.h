// Deterministic shape variants of the procedural models: variant 0 is the
// default shape; any other value jitters the parameters as a pure function of
// the variant (occ::Rng on DeriveSeed(variant, 0, 0, kModelVariant)). Sizes
// only set proportions here: the model library rescales to size_mm.
#pragma once

#include <cstdint>

#include "scenes/leaf.h"
#include "scenes/procedural.h"

namespace occ {

FruitParams FruitVariant(uint64_t variant);
CupParams CupVariant(uint64_t variant);
LeafParams LeafVariant(uint64_t variant);

}  // namespace occ
