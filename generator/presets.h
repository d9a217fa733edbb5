// The bundled presets, as config JSON embedded in the binary (README
// documents what each mimics).
#pragma once

#include <string>
#include <vector>

namespace occ {

struct PresetText {
  std::string name;
  std::string description;
  std::string json;
};

const std::vector<PresetText>& Presets();

}  // namespace occ
