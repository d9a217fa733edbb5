// Fuzz target: result files as `leaderboard` reads them: the input, split
// at lines "#---#" into up to four files, is written as a --results folder
// and read by CollectResults (ParseJson, DecodeResult and the leaderboard's
// field checks), then BuildLeaderboard renders the tables (markdown, CSV,
// HTML with plots).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "bench/leaderboard.h"
#include "fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> parts;
  const std::string sep = "\n#---#\n";
  size_t start = 0;
  while (parts.size() < 3) {
    const size_t at = text.find(sep, start);
    if (at == std::string::npos) break;
    parts.push_back(text.substr(start, at - start));
    start = at + sep.size();
  }
  parts.push_back(text.substr(start));

  const std::filesystem::path dir = occ::fuzz::ScratchDir() / "results";
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  std::filesystem::create_directories(dir);
  for (size_t i = 0; i < parts.size(); ++i) {
    occ::fuzz::WriteBytes(dir / ("r" + std::to_string(i) + ".json"),
                          reinterpret_cast<const uint8_t*>(parts[i].data()), parts[i].size());
  }
  occ::fuzz::RunGuarded([&] {
    const std::vector<occ::LeaderboardEntry> entries = occ::CollectResults(dir);
    const occ::LeaderboardTables t = occ::BuildLeaderboard(entries, "r/");
    occ::fuzz::Require(!t.html.empty(), "the leaderboard has a page");
  });
  return 0;
}
