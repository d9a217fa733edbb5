#include "generator/streams.h"

#include <string>

#include "util/error.h"

namespace occ {
namespace {

constexpr uint64_t k2e32 = 1ull << 32;

}  // namespace

StreamKeys KeysOf(Stream stream) {
  switch (stream) {
    case Stream::kSceneObjects:
      return {Purpose::kLayout, 0, 1};
    case Stream::kLayoutPlacement:
      return {Purpose::kLayout, 1, 1};
    case Stream::kTrajectory:
      return {Purpose::kCamera, 0, 1};
    case Stream::kAimedCamera:
      return {Purpose::kCamera, 1, k2e32 - 1};
    case Stream::kRedrawnCamera:
      return {Purpose::kCamera, k2e32 + 1, k2e32 - 1};
    case Stream::kOccluderDraw:
      return {Purpose::kOccluders, 0, k2e32};
    case Stream::kAimedOccluderModels:
      return {Purpose::kOccluders, k2e32 + 1, k2e32 - 1};
    case Stream::kRedrawnOccluderDraw:
      return {Purpose::kOccluders, 2 * k2e32, UINT64_MAX - 2 * k2e32};
    case Stream::kAimedGroup:
      return {Purpose::kAimedOccluders, 0, UINT64_MAX};
    case Stream::kLight:
      return {Purpose::kLight, 0, 1};
    case Stream::kBackground:
      return {Purpose::kBackground, 0, 1};
    case Stream::kObjectAppearance:
      return {Purpose::kMaterial, 0, k2e32};
    case Stream::kPlaneAppearance:
      return {Purpose::kMaterial, k2e32, 1};
    case Stream::kExtraAppearance:
      return {Purpose::kMaterial, 2 * k2e32, k2e32};
  }
  throw Failure("unknown random stream " + std::to_string(static_cast<int>(stream)));
}

const std::vector<Stream>& AllStreams() {
  static const std::vector<Stream> all = {
      Stream::kSceneObjects,        Stream::kLayoutPlacement,
      Stream::kTrajectory,          Stream::kAimedCamera,
      Stream::kRedrawnCamera,       Stream::kOccluderDraw,
      Stream::kRedrawnOccluderDraw, Stream::kAimedOccluderModels,
      Stream::kAimedGroup,          Stream::kLight,
      Stream::kBackground,          Stream::kObjectAppearance,
      Stream::kPlaneAppearance,     Stream::kExtraAppearance};
  return all;
}

Rng StreamRng(uint64_t seed, uint64_t scene, uint64_t view, Stream stream, uint64_t index) {
  const StreamKeys k = KeysOf(stream);
  if (index >= k.count)
    throw Failure("random stream " + std::to_string(static_cast<int>(stream)) + ": index " +
                  std::to_string(index) + " past its " + std::to_string(k.count) + " keys");
  return Rng(DeriveSeed(seed, scene, view, k.purpose, k.first + index));
}

}  // namespace occ
