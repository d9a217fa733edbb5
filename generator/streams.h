// The generator's random sub-streams, each by name (SPEC section 2: every
// draw is a pure function of (seed, scene, view, purpose)).
//
//   Rng rng = StreamRng(seed, scene, view, Stream::kOccluderDraw, try_index);
//
// A stream is a util/random.h Purpose and a range of keys within it
// (DeriveSeed's `extra`); the stream's index (an attempt, a try, an
// instance) picks one key of the range, so a stream's draws depend on
// nothing but its own position, never on how much another stream drew. The
// ranges of one Purpose never meet (tests/generator/streams_test.cc). The
// keys are those the generator used before its streams had names, so a
// config and seed keep their bytes.
#pragma once

#include <cstdint>
#include <vector>

#include "util/random.h"

namespace occ {

enum class Stream {
  // The scene's objects: each group's count and each instance's model.
  // view 0, index 0.
  kSceneObjects,
  // Their placement on the layout. view: the layout attempt; index 0.
  kLayoutPlacement,
  // The trajectory's cameras (radius, elevation, start, jitter). view: the
  // layout attempt (per-view scenes: 0); index 0.
  kTrajectory,
  // Per-view scenes: a camera drawn afresh for the aimed fallback. view: the
  // view; index: the redraw - 1 (redraws 1, 2, ...).
  kAimedCamera,
  // Per-view scenes: a camera drawn afresh by visibility.camera_redraws.
  // view: the view; index: the redraw - 1.
  kRedrawnCamera,
  // Per-view scenes: one draw of the occluders' places from the view's own
  // camera. view: the view; index: the try (< visibility.max_tries).
  kOccluderDraw,
  // The same from a camera of kRedrawnCamera. view: the view; index:
  // redraw * max_tries + try (redraw >= 1).
  kRedrawnOccluderDraw,
  // The aimed fallback's occluder models drawn afresh with its camera.
  // view: the view; index: the redraw - 1.
  kAimedOccluderModels,
  // One aimed group of occluders (its distance, spacing and turns). view:
  // the view; index: camera * aimed tries + try (camera 0: the view's own).
  kAimedGroup,
  // A light and a background: per view in per-view scenes, one per scene
  // (view 0) in static ones. index 0.
  kLight,
  kBackground,
  // Appearances (generator/config.h AppearanceConfig): layout object i
  // (view 0, index i), the ground plane (view 0, index 0), per-view extra k
  // (view: the view's candidate, index k).
  kObjectAppearance,
  kPlaneAppearance,
  kExtraAppearance,
};

// A stream's keys: DeriveSeed(seed, scene, view, purpose, first + index)
// for index < count.
struct StreamKeys {
  Purpose purpose;
  uint64_t first = 0;
  uint64_t count = 1;
};

StreamKeys KeysOf(Stream stream);

// Every stream, in declaration order (for tests).
const std::vector<Stream>& AllStreams();

// The Rng of draw `index` of `stream`; index < KeysOf(stream).count.
Rng StreamRng(uint64_t seed, uint64_t scene, uint64_t view, Stream stream, uint64_t index = 0);

}  // namespace occ
