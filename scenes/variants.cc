#include "scenes/variants.h"

#include "util/random.h"

namespace occ {
namespace {

Rng VariantRng(uint64_t variant) { return Rng(DeriveSeed(variant, 0, 0, Purpose::kModelVariant)); }

}  // namespace

FruitParams FruitVariant(uint64_t variant) {
  FruitParams p;
  if (variant == 0) return p;
  Rng rng = VariantRng(variant);
  p.height_ratio = rng.Uniform(0.78, 1.0);
  p.dimple = rng.Uniform(0.08, 0.22);
  p.lobes = rng.Uniform(0.0, 0.06);
  p.tilt = rng.Uniform(0.0, 0.1);
  return p;
}

CupParams CupVariant(uint64_t variant) {
  CupParams p;
  if (variant == 0) return p;
  Rng rng = VariantRng(variant);
  p.radius_top = rng.Uniform(34, 46);
  p.radius_bottom = p.radius_top * rng.Uniform(0.65, 0.95);
  p.height = rng.Uniform(75, 115);
  p.wall = rng.Uniform(2.5, 4);
  p.bottom = rng.Uniform(4, 7);
  p.handle_radius = rng.Uniform(0.25, 0.33) * p.height;
  p.handle_thickness = rng.Uniform(4, 6);
  return p;
}

LeafParams LeafVariant(uint64_t variant) {
  LeafParams p;
  if (variant == 0) return p;
  Rng rng = VariantRng(variant);
  p.length = rng.Uniform(50, 70);
  p.width = p.length * rng.Uniform(0.4, 0.6);
  p.bend = rng.Uniform(2, 8);
  p.curl = rng.Uniform(0.5, 3);
  const float g = static_cast<float>(rng.Uniform(0.32, 0.5));
  p.color = Eigen::Vector3f(0.4f * g, g, 0.3f * g);
  return p;
}

}  // namespace occ
