#include "generator/merge.h"

#include <algorithm>
#include <chrono>
#include <map>
#include <set>

#include "dataset/atomic_io.h"
#include "dataset/dataset_writer.h"
#include "dataset/layout.h"
#include "dataset/manifest.h"
#include "util/error.h"

namespace occ {
namespace fs = std::filesystem;

namespace {

struct Shard {
  fs::path dir;
  ShardCheck check;
  std::optional<ShardSpec> named;  // from the folder name
};

std::string Label(const Shard& s) {
  std::optional<ShardSpec> spec = s.named;
  if (s.check.has_record) spec = s.check.record.shard;
  if (!spec) return "shard " + s.dir.string();
  return "shard " + std::to_string(spec->index) + "/" + std::to_string(spec->count) + " (" +
         s.dir.string() + ")";
}

// The value most shards hold (ties: the one of the lowest index).
template <typename F>
std::string Majority(const std::vector<const Shard*>& shards, F key) {
  std::map<std::string, std::pair<int, int>> votes;  // key -> (count, -lowest index)
  for (const Shard* s : shards) {
    auto& v = votes[key(*s)];
    if (v.first == 0) v.second = -s->check.record.shard.index;
    v.second = std::max(v.second, -s->check.record.shard.index);
    ++v.first;
  }
  std::string best;
  std::pair<int, int> best_vote{-1, 0};
  for (const auto& [k, v] : votes)
    if (v > best_vote) best_vote = v, best = k;
  return best;
}

bool IsSceneFile(const std::string& path, const std::string& split) {
  return path.compare(0, split.size() + 1, split + "/") == 0;
}

// Why the given folders cannot be merged, one line each, with the folder
// each line is about (the first names the error).
struct Problems {
  std::vector<std::string> text;
  std::vector<fs::path> dirs;
  void Add(const fs::path& dir, const std::string& line) {
    text.push_back(line);
    dirs.push_back(dir);
  }
};

// Folders holding shard-I-of-N folders stand for them.
std::vector<fs::path> ExpandShardDirs(const std::vector<fs::path>& given) {
  std::vector<fs::path> dirs;
  for (const fs::path& p : given) {
    std::error_code ec;
    if (fs::is_directory(p, ec) && !fs::exists(p / kShardRecordName, ec) &&
        !ParseShardDirName(p.filename().string())) {
      std::vector<fs::path> inside;
      for (fs::directory_iterator it(p, ec), end; !ec && it != end; it.increment(ec))
        if (it->is_directory() && ParseShardDirName(it->path().filename().string()))
          inside.push_back(it->path());
      if (!inside.empty()) {
        std::sort(inside.begin(), inside.end());
        dirs.insert(dirs.end(), inside.begin(), inside.end());
        continue;
      }
    }
    dirs.push_back(p);
  }
  return dirs;
}

// The shards of the majority's shard count (*count), the others reported.
std::vector<const Shard*> OfOneCount(const std::vector<const Shard*>& good, Problems& problems,
                                     int* count) {
  *count = std::stoi(
      Majority(good, [](const Shard& s) { return std::to_string(s.check.record.shard.count); }));
  std::vector<const Shard*> usable;
  for (const Shard* s : good) {
    if (s->check.record.shard.count != *count)
      problems.Add(s->dir, Label(*s) + ": one of " + std::to_string(s->check.record.shard.count) +
                               " shards, the others are of " + std::to_string(*count));
    else
      usable.push_back(s);
  }
  return usable;
}

// The shards of the majority's seed, config and occbench version, the
// others reported.
std::vector<const Shard*> OfOneRun(std::vector<const Shard*> usable, Problems& problems) {
  struct Key {
    const char* what;
    std::string (*get)(const Shard&);
  };
  const Key keys[] = {
      {"seed", [](const Shard& s) { return std::to_string(s.check.record.seed); }},
      {"config", [](const Shard& s) { return s.check.record.config.dump(); }},
      {"occbench version", [](const Shard& s) { return s.check.record.occbench_version; }},
  };
  for (const Key& key : keys) {
    if (usable.empty()) break;
    const std::string want = Majority(usable, key.get);
    const Shard* ref = nullptr;
    for (const Shard* s : usable)
      if (key.get(*s) == want) {
        ref = s;
        break;
      }
    std::vector<const Shard*> keep;
    for (const Shard* s : usable) {
      if (key.get(*s) == want) {
        keep.push_back(s);
        continue;
      }
      std::string detail;
      if (std::string(key.what) == "seed")
        detail = " " + key.get(*s) + ", the others (" + Label(*ref) + ") with seed " + want;
      else if (std::string(key.what) == "occbench version")
        detail = " " + key.get(*s) + ", the others (" + Label(*ref) + ") with " + want;
      else
        detail = " than the others (" + Label(*ref) + ")";
      problems.Add(s->dir, Label(*s) + ": made with another " + key.what + ":" + detail);
    }
    usable = keep;
  }
  return usable;
}

// Every index 0..count-1 once: indices given twice, and those no folder
// holds, reported (an index a rejected folder holds is reported there).
void CheckIndices(const std::vector<const Shard*>& usable, const std::vector<Shard>& shards,
                  int count, const ShardExpectation& expect, Problems& problems) {
  std::map<int, const Shard*> by_index;
  for (const Shard* s : usable) {
    auto [it, fresh] = by_index.emplace(s->check.record.shard.index, s);
    if (!fresh)
      problems.Add(s->dir, Label(*s) + ": given twice (also " + it->second->dir.string() + ")");
  }
  std::set<int> claimed;
  for (const Shard& s : shards) {
    if (s.check.has_record && s.check.record.shard.count == count)
      claimed.insert(s.check.record.shard.index);
    else if (s.named && s.named->count == count)
      claimed.insert(s.named->index);
  }
  for (int i = 0; i < count; ++i) {
    if (by_index.count(i) || claimed.count(i)) continue;
    const ShardSpec spec{i, count};
    std::string where;
    fs::path guess = ShardDirName(spec);
    // Beside shards named shard-I-of-N: say what is (not) there.
    for (const Shard* s : usable)
      if (s->named) {
        guess = s->dir.parent_path() / ShardDirName(spec);
        const ShardCheck there = CheckShard(guess, expect);
        where = " (" + guess.string() + ": " +
                (there.ok ? std::string("complete, but not given") : there.problem) + ")";
        break;
      }
    problems.Add(guess, "shard " + std::to_string(i) + "/" + std::to_string(count) +
                            ": missing: none of the given folders holds it" + where);
  }
}

// The usable shards in index order, or BadInput listing every problem.
std::vector<const Shard*> MergeableShards(const std::vector<Shard>& shards,
                                          const ShardExpectation& expect) {
  Problems problems;
  for (const Shard& s : shards)
    if (!s.check.ok) problems.Add(s.dir, Label(s) + ": " + s.check.problem);
  std::vector<const Shard*> good;
  for (const Shard& s : shards)
    if (s.check.ok) good.push_back(&s);
  std::sort(good.begin(), good.end(), [](const Shard* a, const Shard* b) {
    return a->check.record.shard.index < b->check.record.shard.index;
  });
  std::vector<const Shard*> usable;
  if (!good.empty()) {
    int count = 0;
    usable = OfOneRun(OfOneCount(good, problems, &count), problems);
    CheckIndices(usable, shards, count, expect, problems);
  }
  if (good.empty() && problems.text.empty()) problems.Add(shards.front().dir, "no shard to merge");
  if (!problems.text.empty()) {
    std::string text = "cannot merge " + std::to_string(shards.size()) + " shard folder" +
                       (shards.size() == 1 ? "" : "s") + ":";
    for (const std::string& p : problems.text) text += "\n  " + p;
    throw BadInput(problems.dirs.front().string(), "", text);
  }
  std::sort(usable.begin(), usable.end(), [](const Shard* a, const Shard* b) {
    return a->check.record.shard.index < b->check.record.shard.index;
  });
  return usable;
}

// Files the writer rebuilds from the merged scenes rather than taking from
// one shard: the scenes' own, the COCO export and the test targets.
bool PerShard(const std::string& path, const std::string& split) {
  return IsSceneFile(path, split) || path == CocoInstancesPath("", split).generic_string() ||
         path == kTestTargetsName;
}

// The files every shard holds (dataset.json, camera.json, models,
// models_eval) as the first shard's manifest lists them; BadInput when
// another shard's differ.
std::vector<ManifestEntry> SharedFiles(const std::vector<const Shard*>& usable,
                                       const std::string& split) {
  const Shard& ref = *usable.front();
  std::vector<ManifestEntry> shared;
  for (const ManifestEntry& e : ref.check.manifest)
    if (!PerShard(e.path, split)) shared.push_back(e);
  for (const Shard* s : usable) {
    std::vector<ManifestEntry> mine;
    for (const ManifestEntry& e : s->check.manifest)
      if (!PerShard(e.path, split)) mine.push_back(e);
    const bool same = mine.size() == shared.size() &&
                      std::equal(mine.begin(), mine.end(), shared.begin(),
                                 [](const ManifestEntry& a, const ManifestEntry& b) {
                                   return a.path == b.path && a.sha256 == b.sha256;
                                 });
    if (!same)
      throw BadInput(s->dir.string(), "",
                     "cannot merge: " + Label(*s) +
                         ": its dataset.json, camera.json or models differ from " + Label(ref) +
                         "'s");
  }
  return shared;
}

// A shard's COCO export split by scene (each annotation goes with the scene
// of the image it names), and its categories and info.
struct ShardCoco {
  Json categories, info;
  std::map<int, std::pair<std::vector<Json>, std::vector<Json>>> scenes;
};

ShardCoco ReadShardCoco(const fs::path& path) {
  const Json coco = LoadJsonFile(path);
  ShardCoco out;
  try {
    out.categories = coco.at("categories");
    out.info = coco.at("info");
    std::map<int64_t, int> scene_of_image;
    for (const Json& im : coco.at("images")) {
      const int scene = im.at("scene_id").get<int>();
      scene_of_image[im.at("id").get<int64_t>()] = scene;
      out.scenes[scene].first.push_back(im);
    }
    for (const Json& a : coco.at("annotations")) {
      const auto it = scene_of_image.find(a.at("image_id").get<int64_t>());
      if (it == scene_of_image.end())
        throw BadInput(path.string(), "annotations",
                       "not a COCO export: an annotation of image " + a.at("image_id").dump() +
                           ", which \"images\" does not list");
      out.scenes[it->second].second.push_back(a);
    }
  } catch (const Json::exception& e) {
    throw BadInput(path.string(), "", std::string("not a COCO export: ") + e.what());
  }
  return out;
}

}  // namespace

MergeSummary MergeShards(const std::vector<fs::path>& given, const MergeOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  if (given.empty()) throw BadInput("", "SHARD_DIR", "give the shard folders to merge");
  const std::vector<fs::path> dirs = ExpandShardDirs(given);
  ShardExpectation expect = options.expect;
  expect.shard.reset();
  std::vector<Shard> shards(dirs.size());
  for (size_t k = 0; k < dirs.size(); ++k) {
    shards[k].dir = dirs[k];
    shards[k].named = ParseShardDirName(dirs[k].filename().string());
    shards[k].check = CheckShard(dirs[k], expect);
  }
  const std::vector<const Shard*> usable = MergeableShards(shards, expect);
  const Shard& ref = *usable.front();
  const std::string split = ref.check.record.split;
  const std::vector<ManifestEntry> shared = SharedFiles(usable, split);

  DatasetWriter writer(options.out, options.force, split);
  for (const ManifestEntry& e : shared) writer.PlaceFile(ref.dir / e.path, e.path, e.sha256);
  MergeSummary summary;
  Json categories, info;  // the first shard's, which every other must hold
  const fs::path coco_rel = CocoInstancesPath("", split);
  for (const Shard* s : usable) {
    for (const ManifestEntry& e : s->check.manifest)
      if (IsSceneFile(e.path, split)) writer.PlaceFile(s->dir / e.path, e.path, e.sha256);
    ShardCoco coco = ReadShardCoco(s->dir / coco_rel);
    if (s == &ref) {
      categories = coco.categories;
      info = coco.info;
      writer.SetCocoHeader(categories, info);
    } else if (coco.categories != categories || coco.info != info) {
      throw BadInput((s->dir / coco_rel).string(), "categories",
                     "cannot merge: differs from " + Label(ref) + "'s");
    }
    for (const int scene : s->check.record.scenes) {
      auto& part = coco.scenes[scene];
      writer.AddPlacedScene(scene, std::move(part.first), std::move(part.second));
    }
    summary.scenes += static_cast<int>(s->check.record.scenes.size());
  }
  summary.dataset_hash = writer.Finish();
  summary.images = writer.images();
  summary.annotations = writer.coco_annotations();
  summary.shards = static_cast<int>(usable.size());
  writer.Commit();
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return summary;
}

}  // namespace occ
