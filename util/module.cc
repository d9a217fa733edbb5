#include "util/module.h"

#include <dlfcn.h>

#include <system_error>

namespace occ {

std::vector<std::filesystem::path> ModuleCandidates(const std::string& file_name,
                                                    const std::string& build_path) {
  std::vector<std::filesystem::path> out;
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec && exe.has_parent_path()) {
    const std::filesystem::path dir = exe.parent_path();
    out.push_back(dir.parent_path() / "lib" / "occbench" / file_name);
    out.push_back(dir / file_name);
  }
  if (!build_path.empty()) out.emplace_back(build_path);
  return out;
}

void* OpenModule(const std::string& file_name, const std::string& build_path, std::string* error) {
  std::string tried;
  for (const std::filesystem::path& p : ModuleCandidates(file_name, build_path)) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(p, ec)) {
      tried += (tried.empty() ? "" : ", ") + p.string();
      continue;
    }
    dlerror();
    if (void* handle = dlopen(p.c_str(), RTLD_NOW | RTLD_LOCAL)) return handle;
    const char* e = dlerror();
    *error = "cannot load the module " + p.string() + ": " + (e ? e : "dlopen failed");
    return nullptr;
  }
  *error = "the module " + file_name + " is missing (looked for " + tried + ")";
  return nullptr;
}

}  // namespace occ
