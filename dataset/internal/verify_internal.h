// Shared by the parts of VerifyDataset (verify.cc, verify_bop.cc,
// verify_coco.cc): recording a problem, turning a reader's error into one,
// unknown JSON members, and numbers and boxes as messages show them.
#pragma once

#include <charconv>
#include <exception>
#include <filesystem>
#include <functional>
#include <set>
#include <string>
#include <system_error>
#include <vector>

#include "dataset/bop_scene.h"
#include "dataset/json_util.h"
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

// v as the shortest text that reads back as v ("0.1", "1e-05",
// "0.30000000000000004"): some checks tell values apart at 1e-12 relative,
// so a fixed 10 digits could print "expected 0.5, found 0.5"; 17 would
// print 0.1 as 0.10000000000000001.
inline std::string Num(double v) {
  char buf[32];
  const std::to_chars_result r = std::to_chars(buf, buf + sizeof buf, v);
  return r.ec == std::errc() ? std::string(buf, r.ptr) : std::string("?");
}

// A BOP box as "[x, y, w, h]".
inline std::string BoxText(const Box& b) {
  return "[" + std::to_string(b[0]) + ", " + std::to_string(b[1]) + ", " + std::to_string(b[2]) +
         ", " + std::to_string(b[3]) + "]";
}

// "a, b, c" (the set's order).
inline std::string Join(const std::set<std::string>& keys) {
  std::string out;
  for (const std::string& k : keys) out += (out.empty() ? "" : ", ") + k;
  return out;
}

// A problem for each member of `obj` that the format does not define, its
// field `path.member` (missing members are the readers' to report). Not an
// object: nothing (the reader reports it).
inline void CheckMembers(const Json& obj, const std::set<std::string>& allowed,
                         const std::filesystem::path& file, const std::string& path, Problems& p) {
  if (!obj.is_object()) return;
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    if (!allowed.count(it.key())) {
      Add(p, file, path.empty() ? it.key() : path + "." + it.key(),
          "unknown member; expected only " + Join(allowed));
    }
  }
}

}  // namespace verify_internal
}  // namespace occ
