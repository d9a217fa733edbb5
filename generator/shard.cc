#include "generator/shard.h"

#include <algorithm>
#include <map>
#include <set>

#include "dataset/atomic_io.h"
#include "dataset/layout.h"
#include "util/error.h"

namespace occ {
namespace fs = std::filesystem;

namespace {

// A decimal integer in [lo, hi] filling the whole text.
std::optional<long long> ParseInt(const std::string& text, long long lo, long long hi) {
  if (text.empty() || text.size() > 12) return std::nullopt;
  long long v = 0;
  for (char c : text) {
    if (c < '0' || c > '9') return std::nullopt;
    v = v * 10 + (c - '0');
  }
  if (v < lo || v > hi) return std::nullopt;
  return v;
}

std::string SceneList(const std::vector<int>& scenes) {
  std::string out;
  for (size_t i = 0; i < scenes.size() && i < 8; ++i)
    out += (i ? ", " : "") + std::to_string(scenes[i]);
  if (scenes.size() > 8) out += ", ... (" + std::to_string(scenes.size()) + " in all)";
  return out;
}

}  // namespace

ShardSpec ParseShardSpec(const std::string& text, const std::string& field) {
  const size_t slash = text.find('/');
  std::optional<long long> i, n;
  if (slash != std::string::npos) {
    i = ParseInt(text.substr(0, slash), 0, 99999);
    n = ParseInt(text.substr(slash + 1), 1, 100000);
  }
  if (!i || !n || *i >= *n)
    throw BadInput("", field,
                   "expected I/N with 0 <= I < N <= 100000 (shard I of N), got '" + text + "'");
  return {static_cast<int>(*i), static_cast<int>(*n)};
}

std::vector<int> ShardScenes(const ShardSpec& shard, int scenes) {
  std::vector<int> out;
  for (int s = shard.index; s < scenes; s += shard.count) out.push_back(s);
  return out;
}

std::string ShardDirName(const ShardSpec& shard) {
  return "shard-" + std::to_string(shard.index) + "-of-" + std::to_string(shard.count);
}

std::optional<ShardSpec> ParseShardDirName(const std::string& name) {
  const std::string prefix = "shard-", mid = "-of-";
  if (name.compare(0, prefix.size(), prefix) != 0) return std::nullopt;
  const size_t m = name.find(mid, prefix.size());
  if (m == std::string::npos) return std::nullopt;
  const auto i = ParseInt(name.substr(prefix.size(), m - prefix.size()), 0, 99999);
  const auto n = ParseInt(name.substr(m + mid.size()), 1, 100000);
  if (!i || !n || *i >= *n) return std::nullopt;
  return ShardSpec{static_cast<int>(*i), static_cast<int>(*n)};
}

std::string EncodeShardRecord(const ShardRecord& r) {
  Json j;
  j["format"] = kShardFormat;
  j["index"] = r.shard.index;
  j["count"] = r.shard.count;
  j["seed"] = r.seed;
  j["occbench_version"] = r.occbench_version;
  j["config"] = r.config;
  j["split"] = r.split;
  j["scenes"] = r.scenes;
  j["manifest_sha256"] = r.manifest_sha256;
  return j.dump(2) + "\n";
}

ShardRecord DecodeShardRecord(const std::string& text, const std::string& file) {
  const Json root = ParseJson(text, file);
  const JsonField f(root, file);
  const JsonField format = f["format"];
  if (format.String() != kShardFormat)
    throw BadInput(file, format.path(),
                   std::string("expected \"") + kShardFormat + "\", found " + format.json().dump());
  ShardRecord r;
  r.shard.count = f["count"].Int(1, 100000);
  r.shard.index = f["index"].Int(0, r.shard.count - 1);
  r.seed = f["seed"].Uint64();
  r.occbench_version = f["occbench_version"].String();
  const JsonField config = f["config"];
  if (!config.json().is_object()) config.Fail("an object");
  r.config = config.json();
  r.split = f["split"].String();
  const JsonField scenes = f["scenes"];
  for (size_t k = 0; k < scenes.Size(); ++k) r.scenes.push_back(scenes.At(k).Int(0));
  r.manifest_sha256 = f["manifest_sha256"].String();
  return r;
}

ShardCheck CheckShard(const fs::path& dir, const ShardExpectation& expect) {
  ShardCheck c;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    c.problem = "missing: no such folder";
    // A staging folder left by a killed task.
    const fs::path parent = dir.parent_path().empty() ? fs::path(".") : dir.parent_path();
    const std::string prefix = dir.filename().string() + ".tmp-";
    for (fs::directory_iterator it(parent, ec), end; !ec && it != end; it.increment(ec)) {
      if (it->path().filename().string().compare(0, prefix.size(), prefix) == 0) {
        c.problem += " (" + it->path().filename().string() +
                     " is there: the task was killed or is still running)";
        break;
      }
    }
    return c;
  }
  const fs::path record_path = dir / kShardRecordName;
  if (!fs::is_regular_file(record_path, ec)) {
    c.problem = std::string("incomplete: no completion marker ") + kShardRecordName +
                (fs::exists(dir / kDatasetJsonName, ec) && !fs::exists(dir / kShardRecordName, ec)
                     ? " (a whole dataset, or a shard whose task did not finish?)"
                     : "");
    return c;
  }
  try {
    c.record = DecodeShardRecord(ReadFileBytes(record_path), record_path.string());
    c.has_record = true;
  } catch (const Error& e) {
    c.problem = std::string("unreadable ") + kShardRecordName + ": " + e.what();
    return c;
  }
  const ShardRecord& r = c.record;
  const std::string what =
      "shard " + std::to_string(r.shard.index) + "/" + std::to_string(r.shard.count);
  if (expect.shard &&
      (expect.shard->index != r.shard.index || expect.shard->count != r.shard.count)) {
    c.problem = "is " + what + ", expected shard " + std::to_string(expect.shard->index) + "/" +
                std::to_string(expect.shard->count);
    return c;
  }
  if (expect.seed && *expect.seed != r.seed) {
    c.problem = "made with seed " + std::to_string(r.seed) + ", expected seed " +
                std::to_string(*expect.seed);
    return c;
  }
  if (expect.config && *expect.config != r.config) {
    c.problem = "made with another config than expected";
    return c;
  }
  if (!expect.occbench_version.empty() && expect.occbench_version != r.occbench_version) {
    c.problem =
        "made with occbench " + r.occbench_version + ", expected " + expect.occbench_version;
    return c;
  }
  // The scenes its index and its config call for.
  int scenes = -1;
  if (r.config.contains("scenes") && r.config["scenes"].is_number_integer())
    scenes = r.config["scenes"].get<int>();
  if (scenes < 0) {
    c.problem = std::string(kShardRecordName) + ": config has no scene count";
    return c;
  }
  const std::vector<int> want = ShardScenes(r.shard, scenes);
  if (r.scenes != want) {
    std::vector<int> missing;
    std::set_difference(want.begin(), want.end(), r.scenes.begin(), r.scenes.end(),
                        std::back_inserter(missing));
    c.problem = "incomplete: " + what + " of " + std::to_string(scenes) +
                " scenes must hold scenes " + SceneList(want) + "; " + kShardRecordName +
                " lists " + SceneList(r.scenes) +
                (missing.empty() ? "" : " (missing " + SceneList(missing) + ")");
    return c;
  }
  // Every file as the shard's own manifest says, and every scene present.
  try {
    if (DatasetHash(dir) != r.manifest_sha256) {
      c.problem = std::string("incomplete or altered: MANIFEST.sha256 is not the one ") +
                  kShardRecordName + " names";
      return c;
    }
    ManifestCheck m = VerifyManifest(dir);
    m.extra.erase(std::remove(m.extra.begin(), m.extra.end(), std::string(kShardRecordName)),
                  m.extra.end());
    if (!m.ok()) {
      std::string summary;
      for (const auto& [what, list] :
           {std::pair<const char*, const std::vector<std::string>*>{"missing", &m.missing},
            {"different", &m.mismatched},
            {"not listed", &m.extra}}) {
        if (list->empty()) continue;
        summary += (summary.empty() ? "" : "; ") + std::to_string(list->size()) + " " + what +
                   " (" + list->front() + (list->size() > 1 ? ", ..." : "") + ")";
      }
      c.problem = "incomplete or altered: files do not match its MANIFEST.sha256: " + summary;
      return c;
    }
    c.manifest = ParseManifest(ReadFileBytes(dir / kManifestName), (dir / kManifestName).string());
  } catch (const Error& e) {
    c.problem = std::string("incomplete: ") + e.what();
    return c;
  }
  std::set<std::string> listed;
  for (const ManifestEntry& e : c.manifest) listed.insert(e.path);
  for (int s : want) {
    const std::string gt = (SceneDir("", r.split, s) / kSceneGtEllipsoidName).generic_string();
    if (!listed.count(gt)) {
      c.problem = "incomplete: scene " + std::to_string(s) + " missing (" + gt + ")";
      c.manifest.clear();
      return c;
    }
  }
  if (!listed.count(kDatasetJsonName)) {
    c.problem = std::string("incomplete: no ") + kDatasetJsonName;
    c.manifest.clear();
    return c;
  }
  c.ok = true;
  return c;
}

}  // namespace occ
