// The library layering of README's layout section, read off the source tree:
// a module includes only itself and the modules below it (the libraries it
// links, directly or through another), and a module's private headers
// (M/internal/) only from M itself and from its tests (tests/M/).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

// What each module may include besides itself, transitively closed: the
// target_link_libraries of its CMakeLists.txt. "occbench" is the generated
// version header (occbench/version.h), which any module may read.
const std::map<std::string, std::set<std::string>>& Allowed() {
  static const std::map<std::string, std::set<std::string>> allowed = {
      {"util", {}},
      {"geometry", {"util"}},
      {"scenes", {"geometry", "util"}},
      {"dataset", {"geometry", "util"}},
      {"cluster", {"dataset", "geometry", "util"}},
      {"detector", {"dataset", "geometry", "util"}},
      {"estimator", {"dataset", "geometry", "util"}},
      {"bench", {"cluster", "dataset", "geometry", "util"}},
      {"renderer", {"scenes", "geometry", "util"}},
      {"generator", {"renderer", "scenes", "cluster", "dataset", "geometry", "util"}},
      {"perf",
       {"generator", "renderer", "scenes", "estimator", "detector", "cluster", "dataset",
        "geometry", "util"}},
  };
  return allowed;
}

struct Include {
  std::string file;  // relative to the source root
  int line;
  std::string target;  // as written: "dataset/internal/verify_internal.h"
};

std::vector<Include> IncludesUnder(const fs::path& root, const std::string& folder) {
  std::vector<Include> out;
  const std::regex include_line("^\\s*#\\s*include\\s*\"([^\"]+)\"");
  for (const auto& entry : fs::recursive_directory_iterator(root / folder)) {
    if (!entry.is_regular_file()) continue;
    const std::string ext = entry.path().extension().string();
    if (ext != ".h" && ext != ".cc") continue;
    std::ifstream in(entry.path());
    std::string text;
    int n = 0;
    while (std::getline(in, text)) {
      ++n;
      std::smatch m;
      if (std::regex_search(text, m, include_line))
        out.push_back({fs::relative(entry.path(), root).string(), n, m[1]});
    }
  }
  return out;
}

std::string FirstComponent(const std::string& path) {
  const size_t slash = path.find('/');
  return slash == std::string::npos ? std::string() : path.substr(0, slash);
}

bool IsInternal(const std::string& target) {
  return target.find("/internal/") != std::string::npos;
}

TEST(Layering, ModulesIncludeOnlyWhatTheyLink) {
  const fs::path root = OCC_SOURCE_DIR;
  size_t checked = 0;
  for (const auto& [module, allowed] : Allowed()) {
    for (const Include& inc : IncludesUnder(root, module)) {
      const std::string to = FirstComponent(inc.target);
      if (to.empty() || to == module || to == "occbench") continue;
      ++checked;
      if (Allowed().count(to) == 0 && to != "apps" && to != "tests" && to != "fuzz")
        continue;  // a third-party header written with quotes
      EXPECT_TRUE(allowed.count(to)) << inc.file << ":" << inc.line << " includes " << inc.target
                                     << ": " << module << " does not link " << to;
    }
  }
  EXPECT_GT(checked, 100u);  // the tree was read
}

TEST(Layering, PrivateHeadersStayInTheirModule) {
  const fs::path root = OCC_SOURCE_DIR;
  size_t internal = 0;
  for (const std::string folder :
       {"util", "geometry", "scenes", "dataset", "cluster", "detector", "estimator", "bench",
        "renderer", "generator", "perf", "apps", "fuzz", "tests"}) {
    for (const Include& inc : IncludesUnder(root, folder)) {
      if (!IsInternal(inc.target)) continue;
      ++internal;
      const std::string owner = FirstComponent(inc.target);
      // The module itself, or its own tests (tests/<owner>/).
      const bool own =
          FirstComponent(inc.file) == owner || inc.file.rfind("tests/" + owner + "/", 0) == 0;
      EXPECT_TRUE(own) << inc.file << ":" << inc.line << " includes " << inc.target
                       << ", private to " << owner << "/";
    }
  }
  EXPECT_GT(internal, 0u);
  // No header named *_internal.h outside an internal/ folder.
  for (const std::string folder : {"util", "geometry", "scenes", "dataset", "cluster", "detector",
                                   "estimator", "bench", "renderer", "generator", "perf", "apps"}) {
    for (const auto& entry : fs::recursive_directory_iterator(root / folder)) {
      const std::string rel = fs::relative(entry.path(), root).string();
      const std::string name = entry.path().filename().string();
      if (name.size() > 11 && name.compare(name.size() - 11, 11, "_internal.h") == 0) {
        EXPECT_TRUE(IsInternal(rel)) << rel << " is a private header outside internal/";
      }
    }
  }
}

}  // namespace
