#include "bench/result_file.h"

#include <cmath>

#include "dataset/atomic_io.h"
#include "dataset/method_file.h"
#include "dataset/strict_json.h"
#include "util/error.h"

namespace occ {
namespace {

// kFailure for any non-finite number under j (nlohmann would write null).
void CheckFinite(const Json& j, const std::string& path) {
  if (j.is_number_float() && !std::isfinite(j.get<double>())) {
    throw Error(Error::Kind::kFailure, "result file", path, "not a finite number");
  }
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) {
      CheckFinite(*it, path.empty() ? it.key() : path + "." + it.key());
    }
  } else if (j.is_array()) {
    for (size_t i = 0; i < j.size(); ++i) {
      CheckFinite(j[i], path + "[" + std::to_string(i) + "]");
    }
  }
}

Json ObjectMember(JsonReader& r, const char* key) {
  if (!r.Has(key)) return Json::object();
  const Json& v = r.json().at(key);
  if (!v.is_object()) throw r.Bad(key, "expected a JSON object");
  return v;
}

}  // namespace

std::string EncodeResult(const ResultFile& r) {
  Json j;
  j["format"] = kResultFormat;
  j["task"] = r.task;
  j["method"] = r.method;
  j["dataset"] = r.dataset;
  j["params"] = r.params;
  j["metrics"] = r.metrics;
  j["breakdowns"] = r.breakdowns;
  j["extra"] = r.extra;
  j["command"] = r.command;
  j["occbench_version"] = r.occbench_version;
  j["status"] = r.status;
  if (!r.error.empty()) j["error"] = r.error;
  j["timing"] = r.timing;
  CheckFinite(j, "");
  return j.dump(2) + "\n";
}

ResultFile DecodeResult(const std::string& text, const std::string& file) {
  const Json root = ParseJson(text, file);
  JsonReader r(root, file);
  CheckFormatTag(r, kResultFormat);
  ResultFile out;
  out.task = r.Choice("task", "", {"detection2d", "estimation3d"});
  out.method = r.String("method");
  out.dataset = r.String("dataset");
  out.params = ObjectMember(r, "params");
  out.metrics = ObjectMember(r, "metrics");
  out.breakdowns = ObjectMember(r, "breakdowns");
  out.extra = ObjectMember(r, "extra");
  out.command = r.String("command");
  out.occbench_version = r.String("occbench_version", "");
  out.status = r.Choice("status", "ok", {"ok", "failed"});
  out.error = r.String("error", "");
  out.timing = ObjectMember(r, "timing");
  r.CheckNoUnknownKeys();
  return out;
}

void WriteResult(const std::filesystem::path& path, const ResultFile& r) {
  WriteFileAtomic(path, EncodeResult(r));
}

ResultFile ReadResult(const std::filesystem::path& path) {
  return DecodeResult(ReadFileBytes(path, kResultFileLimit), path.string());
}

std::string ShellCommand(const std::vector<std::string>& argv) {
  static const std::string kSafe =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_./"
      ":=+,@%-";
  std::string out;
  for (const std::string& a : argv) {
    if (!out.empty()) out += ' ';
    if (!a.empty() && a.find_first_not_of(kSafe) == std::string::npos) {
      out += a;
      continue;
    }
    out += '\'';
    for (char c : a) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    out += '\'';
  }
  return out;
}

}  // namespace occ
