// generate: a dataset from a preset or a config file.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>

#include "apps/occbench/verbs.h"
#include "geometry/error.h"
#include "generator/config.h"
#include "generator/generator.h"
#include "generator/progress.h"
#include "generator/presets.h"
#include "generator/shard.h"
#include "generator/slurm_generate.h"

namespace occ::app {
namespace {

struct GenerateArgs {
  std::string preset, config, out, visibility;
  unsigned long long seed = 0;
  bool seed_set = false;
  int threads = 0;
  bool force = false;
  std::string shard;  // "I/N"
  // Scale-out: --launcher slurm --shards N [--partition P] [--time T].
  std::string launcher, partition, time_limit;
  int shards = 0;
  bool dry_run = false, resume = false;
  double poll = 2;
};

// "MIN:MAX" with 0 <= MIN <= MAX <= 1.
std::pair<double, double> ParseVisibility(const std::string& text) {
  const size_t colon = text.find(':');
  double lo = 0, hi = 0;
  try {
    if (colon == std::string::npos) throw std::invalid_argument("no colon");
    size_t used = 0;
    lo = std::stod(text.substr(0, colon), &used);
    if (used != colon) throw std::invalid_argument("trailing");
    const std::string rest = text.substr(colon + 1);
    hi = std::stod(rest, &used);
    if (used != rest.size()) throw std::invalid_argument("trailing");
  } catch (const std::exception&) {
    throw BadInput("", "--visibility", "expected MIN:MAX, got '" + text + "'");
  }
  if (!(lo >= 0 && lo <= hi && hi <= 1))
    throw BadInput("", "--visibility", "expected 0 <= MIN <= MAX <= 1, got '" + text + "'");
  return {lo, hi};
}

int RunGenerate(const GenerateArgs& a) {
  if (a.preset.empty() == a.config.empty())
    throw BadInput("", "--preset/--config", "give exactly one of --preset NAME or --config FILE");
  GeneratorConfig config = a.preset.empty() ? LoadGeneratorConfig(a.config) : LoadPreset(a.preset);
  if (a.seed_set) config.seed = a.seed;
  if (!a.visibility.empty()) {
    const auto r = ParseVisibility(a.visibility);
    config.visibility.min = r.first;
    config.visibility.max = r.second;
    if (config.visibility.mode == VisibilityMode::kNone)
      config.visibility.mode = VisibilityMode::kSequence;
  }
  if (!a.launcher.empty()) {
    if (!a.shard.empty())
      throw BadInput("", "--shard", "not with --launcher (the launcher picks the shards)");
    if (a.shards < 1) throw BadInput("", "--shards", "--launcher slurm needs --shards N (N >= 1)");
    SlurmGenerateOptions so;
    so.out = a.out;
    so.shards = a.shards;
    so.force = a.force;
    so.resume = a.resume;
    so.dry_run = a.dry_run;
    so.partition = a.partition;
    so.time_limit = a.time_limit;
    so.threads = a.threads;
    so.poll_seconds = a.poll;
    so.progress = ProgressWanted();
    std::error_code ec;
    const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (ec) throw Failure("cannot find the occbench executable (/proc/self/exe): " + ec.message());
    so.executable = self.string();
    if (!a.preset.empty()) {
      so.generate_args = {"--preset", a.preset};
    } else {
      so.generate_args = {"--config", std::filesystem::absolute(a.config).lexically_normal().string()};
    }
    if (a.seed_set) {
      so.generate_args.push_back("--seed");
      so.generate_args.push_back(std::to_string(a.seed));
    }
    if (!a.visibility.empty()) {
      so.generate_args.push_back("--visibility");
      so.generate_args.push_back(a.visibility);
    }
    return GenerateOnSlurm(config, so, std::cout);
  }
  for (const auto& [given, name] :
       {std::pair<bool, const char*>{a.shards != 0, "--shards"}, {!a.partition.empty(), "--partition"},
        {!a.time_limit.empty(), "--time"}, {a.dry_run, "--dry-run"}, {a.resume, "--resume"}})
    if (given) throw BadInput("", name, "only with --launcher slurm");
  GenerateOptions o;
  if (!a.shard.empty()) o.shard = ParseShardSpec(a.shard);
  o.out = a.out;
  o.force = a.force;
  o.threads = a.threads;
  o.progress = ProgressWanted();
  o.source = a.preset.empty() ? a.config : "preset:" + a.preset;
  const GenerateSummary s = Generate(config, o);
  std::printf("wrote %s: %d scenes, %d images, %d annotations in %.2f s (%.1f img/s)\n",
              a.out.c_str(), s.scenes, s.images, s.annotations, s.seconds,
              s.seconds > 0 ? s.images / s.seconds : 0.0);
  std::printf("dataset: %s\n", s.dataset_hash.c_str());
  return 0;
}

}  // namespace

void AddGenerateVerbs(CLI::App& app, VerbTable& verbs) {
  static GenerateArgs g;
  std::string presets;
  for (const PresetText& p : Presets()) presets += "\n  " + p.name + ": " + p.description;
  CLI::App* gen = app.add_subcommand(
      "generate", "Write a dataset (BOP layout) from a preset or a config.\nPresets:" + presets);
  gen->add_option("--preset", g.preset, "Preset name");
  gen->add_option("--config", g.config, "Scene config JSON");
  gen->add_option("--out", g.out, "Output dataset folder")->required();
  gen->add_option("--seed", g.seed, "64-bit seed (overrides the config's)")
      ->check(SeedValidator())
      ->each([](const std::string&) { g.seed_set = true; });
  gen->add_option("--threads", g.threads, "Worker threads (0: all cores)")
      ->check(CLI::Range(0, 1024));
  gen->add_option("--visibility", g.visibility, "Target visibility range MIN:MAX");
  gen->add_flag("--force", g.force, "Replace an existing output dataset");
  gen->add_option("--shard", g.shard,
                  "I/N: write only shard I of N (scenes I, I+N, ...) with a shard record, for "
                  "`occbench merge`");
  gen->add_option("--launcher", g.launcher,
                  "Run as shards on a cluster: 'slurm' (an sbatch array job, then merge)")
      ->check(CLI::IsMember({"slurm"}));
  gen->add_option("--shards", g.shards, "Shards (array tasks) for --launcher")
      ->check(CLI::Range(1, 100000));
  gen->add_option("--partition", g.partition, "Slurm partition (default: the cluster's)");
  gen->add_option("--time", g.time_limit, "Slurm time limit per task, e.g. 30 or 2:00:00");
  gen->add_flag("--dry-run", g.dry_run, "Print the sbatch script instead of submitting it");
  gen->add_flag("--resume", g.resume,
                "Keep the complete shards in OUT.shards, resubmit the missing ones, merge");
  gen->add_option("--poll", g.poll, "Seconds between squeue polls")->check(CLI::Range(0.05, 600.0));
  verbs[gen] = [] { return RunGenerate(g); };
}

}  // namespace occ::app
