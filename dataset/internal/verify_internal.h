// Shared by the parts of VerifyDataset (verify.cc, verify_bop.cc,
// verify_coco.cc): recording a problem, and turning a reader's error into one.
#pragma once

#include <exception>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "dataset/verify.h"
#include "util/error.h"

namespace occ {
namespace verify_internal {

using Problems = std::vector<VerifyProblem>;

inline void Add(Problems& p, const std::filesystem::path& file, const std::string& field,
                const std::string& message) {
  p.push_back({file.string(), field, message});
}

// Runs f; an occ::Error becomes a problem with the reader's file and field
// (this file where it names none), any other exception one with its text.
// False then.
inline bool Try(Problems& p, const std::filesystem::path& file, const std::function<void()>& f) {
  try {
    f();
    return true;
  } catch (const Error& e) {
    p.push_back({e.file().empty() ? file.string() : e.file(), e.field(), e.message()});
  } catch (const std::exception& e) {
    Add(p, file, "", e.what());
  }
  return false;
}

}  // namespace verify_internal
}  // namespace occ
