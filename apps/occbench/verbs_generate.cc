// generate: a dataset from a preset or a config file.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "apps/occbench/launcher_options.h"
#include "apps/occbench/verbs.h"
#include "generator/config.h"
#include "generator/generator.h"
#include "generator/presets.h"
#include "generator/progress.h"
#include "generator/shard.h"
#include "generator/slurm_generate.h"
#include "util/error.h"

namespace occ::app {
namespace {

struct GenerateArgs {
  std::string preset, config, out, visibility;
  unsigned long long seed = 0;
  bool seed_set = false;
  int threads = 0;
  bool force = false;
  std::string shard;  // "I/N"
  // Scale-out: --launcher slurm --shards N [--resume] and launcher_options.h.
  LauncherArgs launch;
  int shards = 0;
  bool resume = false;
};

int RunGenerate(const GenerateArgs& a) {
  if (a.preset.empty() == a.config.empty())
    throw BadInput("", "--preset/--config", "give exactly one of --preset NAME or --config FILE");
  ConfigOrigin origin(a.preset.empty() ? a.config : "preset:" + a.preset);
  const GeneratorConfig loaded =
      a.preset.empty() ? LoadGeneratorConfig(a.config) : LoadPreset(a.preset);
  // The options that change the config are checked with it, and name
  // themselves in errors (ApplyOverrides).
  std::vector<ConfigOverride> overrides;
  if (a.seed_set) overrides.push_back(SeedOverride(a.seed));
  if (!a.visibility.empty()) overrides.push_back(VisibilityOverride(a.visibility, loaded));
  const GeneratorConfig config = ApplyOverrides(loaded, overrides, &origin);
  if (!a.launch.launcher.empty()) {
    if (!a.shard.empty())
      throw BadInput("", "--shard", "not with --launcher (the launcher picks the shards)");
    if (a.shards < 1) throw BadInput("", "--shards", "--launcher slurm needs --shards N (N >= 1)");
    SlurmGenerateOptions so;
    so.out = a.out;
    so.shards = a.shards;
    so.force = a.force;
    so.resume = a.resume;
    so.slurm = LaunchSettings(a.launch, a.threads);
    return GenerateOnSlurm(config, so, std::cout);
  }
  cluster::CheckUnlaunched(a.launch.slurm, {{a.shards != 0, "--shards"}, {a.resume, "--resume"}});
  GenerateOptions o;
  if (!a.shard.empty()) o.shard = ParseShardSpec(a.shard);
  o.out = a.out;
  o.force = a.force;
  o.threads = a.threads;
  o.progress = ProgressWanted();
  o.origin = origin;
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
  AddLauncherOptions(gen, &g.launch, "an sbatch array job of --shards N shards, then merge");
  gen->add_option("--shards", g.shards, "Shards (array tasks) for --launcher")
      ->check(CLI::Range(1, 100000));
  gen->add_flag("--resume", g.resume,
                "Keep the complete shards in OUT.shards, resubmit the missing ones, merge");
  verbs[gen] = [] { return RunGenerate(g); };
}

}  // namespace occ::app
