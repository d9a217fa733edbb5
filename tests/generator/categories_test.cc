// Every model of a generated dataset has its group's category in
// models_info.json, and the COCO export lists it as the supercategory of the
// model's own category (category_id = obj_id, name the model's name).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <map>
#include <set>
#include <string>

#include "dataset/json_util.h"
#include "dataset/layout.h"
#include "dataset/models.h"
#include "dataset/verify.h"
#include "generator/config.h"
#include "generator/generator.h"

namespace occ {
namespace {

namespace fs = std::filesystem;

fs::path Generated(GeneratorConfig c, const std::string& tag) {
  const fs::path dir =
      fs::path(::testing::TempDir()) / ("occ_categories_" + tag + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  c.scenes = 1;
  c.camera.views = 2;
  c.width = 96;
  c.height = 72;
  c.rgb_samples = 1;
  GenerateOptions o;
  o.out = dir.string();
  o.threads = 2;
  Generate(c, o);
  return dir;
}

// obj_id -> supercategory of the COCO export, and the obj_ids listed.
std::map<int, std::string> CocoSupercategories(const fs::path& dir) {
  const Json coco = LoadJsonFile(CocoInstancesPath(dir, "test"));
  std::map<int, std::string> out;
  for (const Json& c : coco.at("categories")) {
    out[c.at("id").get<int>()] = c.at("supercategory").get<std::string>();
  }
  return out;
}

TEST(GeneratedCategories, CupVariantsHaveTheirOwnObjIdsAndOneCategory) {
  const fs::path dir = Generated(LoadPreset("cups"), "cups");
  const ModelsInfo info = ReadModelsInfo(ModelsInfoPath(dir));
  // The cups preset draws every cup from 4 shape variants, 16 to 19 cups:
  // several variants are in the dataset, each its own obj_id.
  EXPECT_GE(info.size(), 2u);
  for (const auto& [obj_id, m] : info) EXPECT_EQ(m.category, "cup") << obj_id;
  const std::map<int, std::string> coco = CocoSupercategories(dir);
  EXPECT_EQ(coco.size(), info.size());
  for (const auto& [obj_id, super] : coco) EXPECT_EQ(super, "cup") << obj_id;
  const VerifyReport r = VerifyDataset(dir, 2);
  EXPECT_TRUE(r.problems.empty()) << r.problems.front().field << ": " << r.problems.front().message;
  fs::remove_all(dir);
}

TEST(GeneratedCategories, ModelsOfOneGroupKeepTheirOwnCategories) {
  // tiny: the duck, and distractors drawn from cup, fruit (both procedural,
  // shape variants) and teapot.
  const fs::path dir = Generated(LoadPreset("tiny"), "tiny");
  const ModelsInfo info = ReadModelsInfo(ModelsInfoPath(dir));
  const Json coco = LoadJsonFile(CocoInstancesPath(dir, "test"));
  std::set<std::string> seen;
  for (const Json& c : coco.at("categories")) {
    const int obj_id = c.at("id").get<int>();
    const std::string name = c.at("name").get<std::string>();
    const std::string& category = info.at(obj_id).category;
    seen.insert(category);
    // The model's name is its source, "-vN" for a shape variant.
    EXPECT_EQ(name.substr(0, name.find("-v")), category) << name;
    EXPECT_EQ(c.at("supercategory").get<std::string>(), category);
  }
  EXPECT_TRUE(seen.count("duck"));
  for (const std::string& c : seen) {
    EXPECT_TRUE(c == "duck" || c == "cup" || c == "fruit" || c == "teapot") << c;
  }
  fs::remove_all(dir);
}

TEST(GeneratedCategories, AMeshFileIsCategorisedByItsLowerCaseStem) {
  GeneratorConfig c = LoadPreset("tiny");
  c.objects.resize(1);
  c.objects[0].models = {std::string(OCC_MODELS_DIR) + "/OBJ/WusonOBJ.obj"};
  const fs::path dir = Generated(c, "file");
  const ModelsInfo info = ReadModelsInfo(ModelsInfoPath(dir));
  ASSERT_EQ(info.size(), 1u);
  EXPECT_EQ(info.at(1).category, "wusonobj");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace occ
