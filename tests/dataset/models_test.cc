// models_info.json, model PLY files (read back the way bop_toolkit's
// inout.load_ply reads them), dataset.json and the layout's paths.
#include "dataset/models.h"

#include <gtest/gtest.h>

#include <cstring>
#include <sstream>

#include "dataset/dataset_info.h"
#include "dataset/layout.h"
#include "util/error.h"

namespace occ {
namespace {

TEST(ModelsInfo, RoundTripAndBopKeys) {
  ModelsInfo models;
  ModelInfo m;
  m.category = "cup";
  m.diameter = 123.5;
  m.min = {-10, -20, 0};
  m.size = {20, 40, 35.25};
  m.mvee.center = {0, 0, 17};
  m.mvee.axes = {30, 25, 20};
  models[1] = m;
  models[12] = m;
  models[2] = m;
  const std::string text = EncodeModelsInfo(models);
  EXPECT_LT(text.find("\"2\":"), text.find("\"12\":"));
  EXPECT_NE(text.find("\"diameter\":123.5,\"min_x\":-10.0,\"min_y\":-20.0,"
                      "\"min_z\":0.0,\"mvee\":{\"R\":[1.0,0.0,0.0,0.0,1.0,0.0,"
                      "0.0,0.0,1.0],\"axes\":[30.0,25.0,20.0],\"center\":[0.0,"
                      "0.0,17.0]},\"size_x\":20.0,\"size_y\":40.0,"
                      "\"size_z\":35.25}"),
            std::string::npos)
      << text;
  const ModelsInfo back = DecodeModelsInfo(text, "models_info.json");
  ASSERT_EQ(back.size(), 3u);
  EXPECT_EQ(back.at(12).category, "cup");
  EXPECT_EQ(back.at(12).size, m.size);
  EXPECT_EQ(back.at(12).mvee.axes, m.mvee.axes);
  try {
    DecodeModelsInfo(
        "{\"1\": {\"category\": \"cup\", \"diameter\": 1, \"min_x\": 0, "
        "\"min_y\": 0, \"min_z\": 0, \"size_x\": 1, \"size_y\": 1, "
        "\"size_z\": 1}}",
        "models_info.json");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.field(), "1.mvee");
    EXPECT_EQ(e.file(), "models_info.json");
  }
}

TEST(ModelsInfo, CategoryRoundTripAndStrictReading) {
  ModelsInfo models;
  models[1].category = "duck";
  models[2].category = "cup";
  models[3].category = "cup";
  for (auto& [id, m] : models) {
    m.diameter = 10;
    m.mvee.axes = {3, 2, 1};
  }
  const std::string text = EncodeModelsInfo(models);
  EXPECT_NE(text.find("\"2\": {\"category\":\"cup\",\"diameter\""), std::string::npos) << text;
  const ModelsInfo back = DecodeModelsInfo(text, "m.json");
  EXPECT_EQ(back.at(1).category, "duck");
  EXPECT_EQ(back.at(3).category, "cup");
  const ModelCategories cats = CategoriesOf(back);
  EXPECT_EQ(cats, (ModelCategories{{1, "duck"}, {2, "cup"}, {3, "cup"}}));
  // A model without a category is not written.
  models[2].category.clear();
  EXPECT_THROW(EncodeModelsInfo(models), Error);
  // Reading: missing (a dataset from before categories) or empty.
  const std::string old_text =
      "{\"1\": {\"diameter\": 1, \"min_x\": 0, \"min_y\": 0, "
      "\"min_z\": 0, \"size_x\": 1, \"size_y\": 1, \"size_z\": 1, "
      "\"mvee\": {\"R\": [1, 0, 0, 0, 1, 0, 0, 0, 1], "
      "\"axes\": [1, 1, 1], \"center\": [0, 0, 0]}}}";
  try {
    DecodeModelsInfo(old_text, "models_info.json");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kBadInput);
    EXPECT_EQ(e.file(), "models_info.json");
    EXPECT_EQ(e.field(), "1.category");
    EXPECT_NE(e.message().find("regenerate"), std::string::npos) << e.message();
  }
  std::string empty = old_text;
  empty.insert(empty.find("\"diameter\""), "\"category\": \"\", ");
  try {
    DecodeModelsInfo(empty, "models_info.json");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.field(), "1.category");
  }
}

// A reader written from bop_toolkit's inout.load_ply: header lines decide
// the property list; binary values are read in that order with the sizes of
// its formats table (float 4, double 8, int 4, uchar 1).
struct BopPly {
  std::vector<std::pair<std::string, std::string>> vertex_props;  // name, type
  std::vector<std::string> face_props;
  std::vector<std::vector<double>> vertices;
  std::vector<std::array<int, 3>> faces;
  std::string texture_file;
  bool binary = false;
};

BopPly ReadLikeBop(const std::string& bytes) {
  BopPly ply;
  std::istringstream in(bytes);
  std::string line;
  size_t n_pts = 0, n_faces = 0;
  int section = 0;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::vector<std::string> w;
    for (std::string t; ls >> t;) w.push_back(t);
    if (line.rfind("comment TextureFile", 0) == 0) {
      ply.texture_file = w.back();
    } else if (line.rfind("element vertex", 0) == 0) {
      n_pts = std::stoul(w.back());
      section = 1;
    } else if (line.rfind("element face", 0) == 0) {
      n_faces = std::stoul(w.back());
      section = 2;
    } else if (line.rfind("property list", 0) == 0 && section == 2) {
      EXPECT_EQ(w.back(), "vertex_indices");
      ply.face_props = {w[2], w[3]};
    } else if (line.rfind("property", 0) == 0 && section == 1) {
      ply.vertex_props.emplace_back(w.back(), w[w.size() - 2]);
    } else if (line.rfind("format", 0) == 0) {
      ply.binary = line.find("binary") != std::string::npos;
    } else if (line == "end_header") {
      break;
    }
  }
  auto read = [&](const std::string& type) -> double {
    if (type == "float") {
      float f;
      in.read(reinterpret_cast<char*>(&f), 4);
      return f;
    }
    if (type == "int") {
      int32_t i;
      in.read(reinterpret_cast<char*>(&i), 4);
      return i;
    }
    if (type == "uchar") {
      uint8_t u;
      in.read(reinterpret_cast<char*>(&u), 1);
      return u;
    }
    ADD_FAILURE() << "type bop_toolkit cannot read: " << type;
    return 0;
  };
  for (size_t i = 0; i < n_pts; ++i) {
    std::vector<double> v;
    for (const auto& p : ply.vertex_props) v.push_back(read(p.second));
    ply.vertices.push_back(v);
  }
  for (size_t i = 0; i < n_faces; ++i) {
    EXPECT_EQ(read(ply.face_props[0]), 3);
    std::array<int, 3> f;
    for (int k = 0; k < 3; ++k) f[k] = static_cast<int>(read(ply.face_props[1]));
    ply.faces.push_back(f);
  }
  EXPECT_TRUE(in.good());
  EXPECT_EQ(in.peek(), EOF);  // nothing left over
  return ply;
}

TEST(Ply, ReadableTheWayBopToolkitReadsIt) {
  PlyMesh mesh;
  mesh.positions = {{0, 0, 0}, {10.5, 0, 0}, {0, 20.25, 0}, {0, 0, -3}};
  mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
  mesh.normals = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}, {1, 0, 0}};
  mesh.colors = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0.5f, 0.5f, 0.5f}};
  mesh.uvs = {{0, 0}, {1, 0}, {0, 1}, {0.5f, 0.5f}};
  mesh.texture_file = "obj_000001.png";
  const BopPly ply = ReadLikeBop(EncodePly(mesh));
  EXPECT_TRUE(ply.binary);
  EXPECT_EQ(ply.texture_file, "obj_000001.png");
  std::vector<std::string> names;
  for (const auto& p : ply.vertex_props) names.push_back(p.first);
  EXPECT_EQ(names, (std::vector<std::string>{"x", "y", "z", "nx", "ny", "nz", "red", "green",
                                             "blue", "texture_u", "texture_v"}));
  ASSERT_EQ(ply.vertices.size(), 4u);
  EXPECT_EQ(ply.vertices[1][0], 10.5);
  EXPECT_EQ(ply.vertices[2][1], 20.25);
  EXPECT_EQ(ply.vertices[3][2], -3);
  EXPECT_EQ(ply.vertices[3][3], 1);    // nx
  EXPECT_EQ(ply.vertices[0][6], 255);  // red
  EXPECT_EQ(ply.vertices[3][8], 128);  // round(0.5 * 255)
  EXPECT_EQ(ply.vertices[3][10], 0.5);
  ASSERT_EQ(ply.faces.size(), 2u);
  EXPECT_EQ(ply.faces[1], (std::array<int, 3>{0, 2, 3}));
}

TEST(Ply, PositionsOnlyAndInvalidMeshes) {
  PlyMesh mesh;
  mesh.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  mesh.triangles = {{0, 1, 2}};
  const BopPly ply = ReadLikeBop(EncodePly(mesh));
  EXPECT_EQ(ply.vertex_props.size(), 3u);
  mesh.triangles = {{0, 1, 3}};
  EXPECT_THROW(EncodePly(mesh), Error);
  mesh.triangles = {{0, 1, 2}};
  mesh.normals = {{0, 0, 1}};
  EXPECT_THROW(EncodePly(mesh), Error);
}

TEST(DatasetInfo, RoundTripAndValidation) {
  DatasetInfo info;
  info.config = Json::parse(R"({"preset": "tiny", "views": 8, "b": [1, 2]})");
  info.seed = 18446744073709551615ull;  // every 64-bit seed survives
  info.occbench_version = "0.1.0+abc";
  const std::string text = EncodeDatasetInfo(info);
  EXPECT_EQ(text, EncodeDatasetInfo(info));
  const DatasetInfo back = DecodeDatasetInfo(text, "dataset.json");
  EXPECT_EQ(back.config, info.config);
  EXPECT_EQ(back.seed, info.seed);
  EXPECT_EQ(back.occbench_version, info.occbench_version);
  try {
    DecodeDatasetInfo(R"({"format": "occbench-dataset/9", "config": {},
                          "seed": 1, "occbench_version": "x"})",
                      "d/dataset.json");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kBadInput);
    EXPECT_EQ(e.field(), "format");
    EXPECT_EQ(e.file(), "d/dataset.json");
  }
  EXPECT_THROW(DecodeDatasetInfo(R"({"format": "occbench-dataset/1",
      "config": {}, "seed": -1, "occbench_version": "x"})",
                                 "d"),
               Error);
}

TEST(Layout, BopPaths) {
  const std::filesystem::path root = "/data/ds";
  const auto scene = SceneDir(root, "train", 3);
  EXPECT_EQ(scene.generic_string(), "/data/ds/train/000003");
  EXPECT_EQ(RgbPath(scene, 12).generic_string(), "/data/ds/train/000003/rgb/000012.png");
  EXPECT_EQ(DepthPath(scene, 0).generic_string(), "/data/ds/train/000003/depth/000000.png");
  EXPECT_EQ(MaskPath(scene, 12, 4).generic_string(),
            "/data/ds/train/000003/mask/000012_000004.png");
  EXPECT_EQ(MaskVisibPath(scene, 12, 4).generic_string(),
            "/data/ds/train/000003/mask_visib/000012_000004.png");
  EXPECT_EQ(ModelPlyPath(root, 7).generic_string(), "/data/ds/models/obj_000007.ply");
  EXPECT_EQ(ModelsInfoPath(root).generic_string(), "/data/ds/models/models_info.json");
  EXPECT_EQ(CocoInstancesPath(root, "test").generic_string(), "/data/ds/coco/instances_test.json");
  EXPECT_EQ(RgbPath(SceneDir("", "test", 1), 2).generic_string(), "test/000001/rgb/000002.png");
  EXPECT_EQ(Pad6(1234567), "1234567");
}

}  // namespace
}  // namespace occ
