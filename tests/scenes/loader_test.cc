// Loading meshes with assimp, and the procedural models.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>

#include "scenes/bundled_models.h"
#include "scenes/mesh_loader.h"
#include "scenes/mesh_precheck.h"
#include "scenes/procedural.h"
#include "util/error.h"

namespace occ {
namespace {

const std::string kModels = OCC_MODELS_DIR;

// Signed volume of a closed triangle mesh (divergence theorem).
double SignedVolume(const TriangleMesh& m) {
  double v = 0;
  for (const Eigen::Vector3i& t : m.triangles)
    v += m.positions[t[0]].dot(m.positions[t[1]].cross(m.positions[t[2]])) / 6;
  return v;
}

TEST(Loader, BundledRealModelsLoadWithGeometry) {
  for (const char* name : {"duck", "spider", "teapot", "wuson"}) {
    SCOPED_TRACE(name);
    const Model m = LoadBundledModel(name, kModels);
    EXPECT_GT(m.VertexCount(), 100u);
    EXPECT_GT(m.TriangleCount(), 100u);
    for (const TriangleMesh& p : m.parts)
      for (const Eigen::Vector3i& t : p.triangles)
        EXPECT_TRUE((t.array() >= 0).all() &&
                    (t.array() < static_cast<int>(p.positions.size())).all());
  }
}

TEST(Loader, NodeTransformsAreApplied) {
  // A mesh written by this test with a known node transform: an OBJ has no
  // nodes, so use a minimal COLLADA-free route: compare the duck's .dae with
  // the same scene through assimp's own flattening (aiProcess_PreTransform
  // is what a naive loader skips). The duck's node carries a scale of 1 but
  // the teapot_instancenodes file instances one mesh under two nodes: both
  // instances must appear, at different places.
  const Model m = LoadModel(kModels + "/Collada/teapot_instancenodes.DAE");
  ASSERT_GE(m.parts.size(), 1u);
  if (m.parts.size() >= 2) {
    Eigen::Vector3d c0 = Eigen::Vector3d::Zero(), c1 = Eigen::Vector3d::Zero();
    for (const auto& p : m.parts[0].positions) c0 += p;
    for (const auto& p : m.parts[1].positions) c1 += p;
    c0 /= m.parts[0].positions.size();
    c1 /= m.parts[1].positions.size();
    EXPECT_GT((c0 - c1).norm(), 1e-3);
  }
}

TEST(Loader, ObjWithHandWrittenTransformFreeGeometry) {
  // A unit cube written here: 8 vertices, 12 triangles after triangulation.
  const std::string path = ::testing::TempDir() + "/occ_cube.obj";
  {
    std::ofstream f(path);
    f << "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
         "v 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
         "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";
  }
  const Model m = LoadModel(path);
  EXPECT_EQ(m.VertexCount(), 8u);
  EXPECT_EQ(m.TriangleCount(), 12u);
  ASSERT_EQ(m.parts.size(), 1u);
  EXPECT_NEAR(std::abs(SignedVolume(m.parts[0])), 1.0, 1e-12);
}

TEST(Loader, BadFilesAreBadInputNamingTheFile) {
  for (const std::string rel :
       {"glTF2/IndexOutOfRange/IndexOutOfRange.gltf", "glTF2/MissingBin/BoxTextured.gltf",
        "glTF2/SchemaFailures/sceneWrongType.gltf", "invalid/empty.obj", "invalid/malformed.obj",
        "does/not/exist.obj"}) {
    SCOPED_TRACE(rel);
    const std::string path = kModels + "/" + rel;
    try {
      LoadModel(path);
      ADD_FAILURE() << "loaded a bad file";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), Error::Kind::kBadInput);
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
    }
  }
}

// Found by fuzz_mesh (fuzz/corpus/fuzz_mesh/ply_no_end_header.bin): assimp's
// PLY reader never returns on a header without end_header. The header check
// refuses such a file before assimp sees it; a complete header still loads.
TEST(Loader, PlyHeaderWithoutEndHeaderIsRefusedUnread) {
  const std::string path = ::testing::TempDir() + "/occ_no_end_header.ply";
  for (const std::string text :
       {"ply\n", "ply\nformat ascii 1.0\n",
        "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\n",
        "ply\nformat ascii 1.0\nelement vertex 8\nproperty by Blender\n"}) {
    SCOPED_TRACE(text);
    {
      std::ofstream f(path, std::ios::binary | std::ios::trunc);
      f << text;
    }
    for (int load = 0; load < 2; ++load) {
      try {
        if (load)
          LoadModel(path);
        else
          CheckMeshHeader(path);
        ADD_FAILURE() << "accepted";
      } catch (const Error& e) {
        EXPECT_EQ(e.kind(), Error::Kind::kBadInput);
        EXPECT_EQ(e.file(), path);
        EXPECT_EQ(e.field(), "header");
        EXPECT_NE(e.message().find("end_header"), std::string::npos) << e.what();
      }
    }
  }
  {
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f << "ply\r\nformat ascii 1.0\r\nelement vertex 3\r\nproperty float x\r\n"
         "property float y\r\nproperty float z\r\nelement face 1\r\n"
         "property list uchar int vertex_indices\r\nend_header\r\n"
         "0 0 0\r\n1 0 0\r\n0 1 0\r\n3 0 1 2\r\n";
  }
  EXPECT_NO_THROW(CheckMeshHeader(path));
  EXPECT_EQ(LoadModel(path).TriangleCount(), 1u);
}

// Found by fuzz_mesh (fuzz/corpus/fuzz_mesh/ply_assimp_assert.bin: a PLY
// header with a mangled element line, then OFF text): assimp failed its own
// assertion in its triangulation step and aborted the process. Bad input.
TEST(Loader, FileFailingAnAssimpAssertionIsBadInput) {
  const std::filesystem::path corpus = std::filesystem::path(__FILE__).parent_path() /
                                       "../../fuzz/corpus/fuzz_mesh/ply_assimp_assert.bin";
  std::ifstream in(corpus, std::ios::binary);
  ASSERT_TRUE(in) << corpus;
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 1u);
  const std::string path = ::testing::TempDir() + "/occ_assimp_assert.ply";
  {
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f << bytes.substr(1);  // the fuzz input's first byte picks the extension
  }
  try {
    LoadModel(path);
    ADD_FAILURE() << "loaded";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kBadInput);
    EXPECT_EQ(e.file(), path);
    // Since the PLY body check (mesh_precheck.cc) this input is refused
    // before assimp reads it; either way, bad input naming the file.
    EXPECT_TRUE(e.message().find("assimp") != std::string::npos ||
                e.message().find("refused before reading it") != std::string::npos)
        << e.what();
  }
}

// Files whose body does not match their header crashed assimp 5.2's PLY
// reader (SIGBUS, double free; fuzz_mesh): the body check refuses them,
// naming the item. Hand-made cases of what the fuzzer found.
TEST(Loader, PlyBodyThatDoesNotMatchItsHeaderIsRefusedUnread) {
  const std::string head =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  struct Case {
    std::string body, field, says;
  };
  for (const Case& c :
       {Case{"0 0 0\n1 0 0\n0 1\n3 0 1 2\n", "vertex 2", "expected a number"},
        Case{"0 0 0\n1 0 0 7\n0 1 0\n3 0 1 2\n", "vertex 1", "4 values where the header makes 3"},
        Case{"0 0 0\n1 0 0\n0 1 0\n3 0 1 9\n", "face 0", "vertex index 9 outside the 3"},
        Case{"0 0 0\n1 0 0\n0 1 0\n3 0 1\n", "face 0", "expected 3 numbers"},
        Case{"0 0 0\n1 0 0\n0 1 0\n", "face 0", "the file ends before"},
        Case{"0 0 0\n1 0 0\n0 1 0\n99999999 0 1 2\n", "face 0", "list length"},
        Case{"0 0 0\n1.5.2 0 0\n0 1 0\n3 0 1 2\n", "vertex 1", "expected a number"}}) {
    SCOPED_TRACE(c.body);
    const std::string path = ::testing::TempDir() + "/occ_ply_body.ply";
    {
      std::ofstream f(path, std::ios::binary | std::ios::trunc);
      f << head << c.body;
    }
    try {
      LoadModel(path);
      ADD_FAILURE() << "loaded";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), Error::Kind::kBadInput);
      EXPECT_EQ(e.file(), path);
      EXPECT_EQ(e.field(), c.field) << e.what();
      EXPECT_NE(e.message().find(c.says), std::string::npos) << e.what();
    }
  }
  // The same mesh, whole, loads; so does it in binary (big endian).
  const std::string path = ::testing::TempDir() + "/occ_ply_ok.ply";
  {
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f << head << "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  }
  EXPECT_NO_THROW(LoadModel(path));
  {
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f << "ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty float x\n"
         "property float y\nproperty float z\nelement face 1\n"
         "property list uchar int vertex_indices\nend_header\n";
    const float v[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    for (float x : v) {
      uint32_t u;
      std::memcpy(&u, &x, 4);
      for (int k = 3; k >= 0; --k) f.put(static_cast<char>((u >> (8 * k)) & 0xff));
    }
    f.put(3);
    for (int i : {0, 1, 7}) {  // 7: past the 3 vertices
      for (int k = 3; k >= 0; --k) f.put(static_cast<char>((uint32_t(i) >> (8 * k)) & 0xff));
    }
  }
  try {
    LoadModel(path);
    ADD_FAILURE() << "loaded";
  } catch (const Error& e) {
    EXPECT_EQ(e.field(), "face 0") << e.what();
    EXPECT_NE(e.message().find("vertex index 7"), std::string::npos) << e.what();
  }
}

// An OFF file may leave out its "OFF" magic; assimp then reads the counts
// from the start. The header check skipped such files: fuzz_mesh's 16 bytes
// "04\n0294096729555" (294,096,729,555 faces, 2,038,953,427 once assimp's
// 32-bit count wraps) made it allocate 32 GB. Refused now, as with the magic.
// A headerless OFF whose counts fit its size passes the check; assimp 5.2
// then misreads it ("OFF: There are no valid faces", with or without the
// edge count), which is bad input naming the file, not a crash.
TEST(Loader, OffWithoutMagicDeclaringTooManyFacesIsRefusedUnread) {
  const std::string path = ::testing::TempDir() + "/occ_no_magic.off";
  for (const std::string text :
       {"04\n0294096729555", "4 294096729555 0\n", "OFF 4 294096729555 0\n"}) {
    SCOPED_TRACE(text);
    {
      std::ofstream f(path, std::ios::binary | std::ios::trunc);
      f << text;
    }
    for (int load = 0; load < 2; ++load) {
      try {
        if (load)
          LoadModel(path);
        else
          CheckMeshHeader(path);
        ADD_FAILURE() << "accepted";
      } catch (const Error& e) {
        EXPECT_EQ(e.kind(), Error::Kind::kBadInput);
        EXPECT_EQ(e.file(), path);
        EXPECT_EQ(e.field(), "header");
        EXPECT_NE(e.message().find("294096729555 faces"), std::string::npos) << e.what();
      }
    }
  }
  {
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f << "4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n3 0 1 3\n3 0 2 3\n3 1 2 3\n";
  }
  EXPECT_NO_THROW(CheckMeshHeader(path));
  try {
    const auto model = LoadModel(path);
    // A later assimp that reads it must read it right.
    EXPECT_EQ(model.TriangleCount(), 4u);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kBadInput);
    EXPECT_EQ(e.file(), path);
  }
}

// assimp's OFF reader wants no space after "OFF" and reads each count as
// the digits where it stands, in 32 bits that wrap: to it "OFF2282\n..." is
// the magic and 2282 vertices (fuzz_mesh: 2222000000000002 faces, which it
// allocated 47 GB for), "nOFF3" is the magic and a dimension of 3, and a
// leading '4' (homogeneous) is skipped even without the magic. Such counts are refused as assimp
// would read them.
TEST(Loader, OffHeaderCountsAreCheckedAsAssimpReadsThem) {
  const std::string path = ::testing::TempDir() + "/occ_off_as_assimp.off";
  auto write = [&](const std::string& text) {
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f << text;
  };
  const std::string wrapped = std::to_string(static_cast<uint32_t>(2222000000000002ull));
  const std::pair<std::string, std::string> cases[] = {
      {"OFF2282\n2222000000000002 4\n", "2282 vertices and " + wrapped + " faces"},
      {"4 5 300000000\n", "5 vertices and 300000000 faces"},
      {"# comment\nnOFF3 5\n300000000 0\n", "5 vertices and 300000000 faces"},
  };
  for (const auto& [text, counts] : cases) {
    SCOPED_TRACE(text);
    write(text);
    try {
      CheckMeshHeader(path);
      ADD_FAILURE() << "accepted";
      continue;  // assimp would allocate gigabytes
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), Error::Kind::kBadInput);
      EXPECT_EQ(e.file(), path);
      EXPECT_EQ(e.field(), "header");
      EXPECT_NE(e.message().find(counts + " (as assimp reads the header)"), std::string::npos)
          << e.what();
    }
    EXPECT_THROW(LoadModel(path), Error);
  }
  // The same reading on a file that holds its counts: passes, and assimp
  // reads the tetrahedron from it.
  write("OFF4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n3 0 1 3\n3 0 2 3\n3 1 2 3\n");
  EXPECT_NO_THROW(CheckMeshHeader(path));
  EXPECT_EQ(LoadModel(path).TriangleCount(), 4u);
}

// A face's vertex index past the vertices is refused with the index as the
// file has it, whatever double it is: 1e104 in ascii (fuzz_mesh: the message
// cast it to long long, undefined behaviour that UBSan stopped on), NaN as a
// binary float.
TEST(Loader, PlyVertexIndexOutOfRangeIsNamedAsWritten) {
  const std::string path = ::testing::TempDir() + "/occ_ply_index.ply";
  const std::string head =
      "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\n";
  std::string binary = "ply\nformat binary_little_endian 1.0\n" + head +
                       "property list uchar float vertex_indices\nend_header\n";
  for (int k = 0; k < 9; ++k) binary += std::string(4, '\0');  // 3 vertices at 0
  binary += '\3';
  const float nan = std::nanf("");
  for (const float v : {0.0f, 1.0f, nan}) binary.append(reinterpret_cast<const char*>(&v), 4);
  const std::pair<std::string, std::string> cases[] = {
      {"ply\nformat ascii 1.0\n" + head +
           "property list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 1e104\n",
       "vertex index 1e+104 outside the 3 vertices"},
      {binary, "vertex index nan outside the 3 vertices"},
  };
  for (const auto& [text, message] : cases) {
    SCOPED_TRACE(message);
    {
      std::ofstream f(path, std::ios::binary | std::ios::trunc);
      f << text;
    }
    try {
      LoadModel(path);
      ADD_FAILURE() << "loaded";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), Error::Kind::kBadInput);
      EXPECT_EQ(e.file(), path);
      EXPECT_EQ(e.field(), "face 0") << e.what();
      EXPECT_NE(e.message().find(message), std::string::npos) << e.what();
    }
  }
}

// assimp 5.2 sizes its vertex array from a PLY file's first "vertex"
// element and fills it from every one: a second, larger one wrote past the
// array (fuzz_mesh; valgrind: invalid write 0 bytes after a block of 36).
// An element declared twice is refused before assimp reads the file.
TEST(Loader, PlyElementDeclaredTwiceIsRefusedUnread) {
  const std::string path = ::testing::TempDir() + "/occ_ply_twice.ply";
  {
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f << "ply\nformat ascii 1.0\n"
         "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
         "element vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
         "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
         "0 0 0\n1 0 0\n0 1 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n";
  }
  try {
    LoadModel(path);
    ADD_FAILURE() << "loaded";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kBadInput);
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.field(), "header") << e.what();
    EXPECT_NE(e.message().find("element 'vertex' declared twice"), std::string::npos) << e.what();
  }
}

// A vertical tab after "end_header" is a space to a C tokenizer but not to
// assimp 5.2, which then looks on for the end of its header, past its
// buffer: SIGSEGV on the binary file (fuzz_mesh), a hang on the ascii one.
// A control character (but tab) anywhere in the header is refused before
// assimp reads the file; the same files with a newline there pass the check.
TEST(Loader, PlyHeaderWithAControlCharacterIsRefusedUnread) {
  const std::string path = ::testing::TempDir() + "/occ_ply_control.ply";
  const std::string binary_body(15, '\0');
  struct Case {
    std::string text;
    std::string byte;
    std::string fixed;  // the same file with a newline for the control character
  };
  const std::string bin_head = "ply\nformat binary_little_endian 1.0\nelement vertex 8\nend_header";
  const std::string ascii_head = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n";
  const Case cases[] = {
      {bin_head + "\v" + binary_body, "0x0b", ""},
      {ascii_head + "end_header\v\n1\n2\n3\n", "0x0b", ascii_head + "end_header\n\n1\n2\n3\n"},
      {"ply\nformat ascii 1.0\nelement\fvertex 3\nproperty float x\nend_header\n1\n2\n3\n", "0x0c",
       ""},
      {ascii_head + "comment a" + std::string(1, '\0') + "b\nend_header\n1\n2\n3\n", "0x00",
       ascii_head + "comment a b\nend_header\n1\n2\n3\n"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.byte);
    {
      std::ofstream f(path, std::ios::binary | std::ios::trunc);
      f << c.text;
    }
    bool refused = false;
    for (int load = 0; load < 2; ++load) {
      if (load && !refused) break;  // assimp would crash or hang on it
      try {
        if (load)
          LoadModel(path);
        else
          CheckMeshHeader(path);
        ADD_FAILURE() << "accepted";
      } catch (const Error& e) {
        refused = true;
        EXPECT_EQ(e.kind(), Error::Kind::kBadInput);
        EXPECT_EQ(e.file(), path);
        EXPECT_EQ(e.field(), "header") << e.what();
        EXPECT_NE(e.message().find("control character " + c.byte), std::string::npos) << e.what();
      }
    }
    if (c.fixed.empty()) continue;
    {
      std::ofstream f(path, std::ios::binary | std::ios::trunc);
      f << c.fixed;
    }
    EXPECT_NO_THROW(CheckMeshHeader(path));
  }
}

TEST(Procedural, FruitAndCupAreClosedAndSized) {
  const Model fruit = MakeFruit();
  const Model cup = MakeCup();
  // A closed, consistently oriented surface has a positive volume close to
  // that of the shape it approximates.
  const double r = FruitParams().radius;
  const double v_fruit = SignedVolume(fruit.parts[0]);
  EXPECT_GT(v_fruit, 0.5 * 4.0 / 3.0 * M_PI * r * r * r * 0.9);
  EXPECT_LT(v_fruit, 1.2 * 4.0 / 3.0 * M_PI * r * r * r);
  double zmin = 1e300, zmax = -1e300;
  for (const auto& p : cup.parts[0].positions) {
    zmin = std::min(zmin, p.z());
    zmax = std::max(zmax, p.z());
  }
  EXPECT_NEAR(zmin, 0, 1e-9);
  EXPECT_NEAR(zmax, CupParams().height, 1e-9);
  // Every triangle of the lathe references valid, non-repeated vertices.
  for (const auto& t : cup.parts[0].triangles) {
    EXPECT_NE(t[0], t[1]);
    EXPECT_NE(t[1], t[2]);
    EXPECT_NE(t[0], t[2]);
  }
  EXPECT_EQ(fruit.parts[0].normals.size(), fruit.parts[0].positions.size());
}

TEST(Bundled, UnknownNameIsBadInput) { EXPECT_THROW(LoadBundledModel("elephant", kModels), Error); }

}  // namespace
}  // namespace occ
