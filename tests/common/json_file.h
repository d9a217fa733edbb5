// JSON files as the CLI suites read and write them: a whole file parsed, a
// value written compact.
#pragma once

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/common/cli.h"

namespace occ::test {

inline nlohmann::json LoadJson(const std::filesystem::path& p) {
  return nlohmann::json::parse(ReadText(p));
}

inline void SaveJson(const std::filesystem::path& p, const nlohmann::json& j) {
  std::ofstream(p) << j.dump();
}

}  // namespace occ::test
