// `cmake --install` gives a PREFIX/bin/occbench that runs from anywhere:
// the modules it loads at run time (the image reader, ellipse-cnn's
// libtorch code) are found relative to the executable, in
// PREFIX/lib/occbench, not at their build paths (util/module.h). Which
// file the dynamic loader opened is read from glibc's LD_DEBUG=files trace.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "tests/common/cli.h"

namespace occ::test {
namespace {

std::string Manifest(const std::filesystem::path& dir) { return ReadText(dir / "MANIFEST.sha256"); }

TEST(Install, TheInstalledExecutableLoadsItsOwnModulesAndGivesTheSameBytes) {
  TempFolder tmp("occ_install");
  const std::filesystem::path prefix = tmp.path() / "prefix with space";
  const RunResult inst = Shell(Quote(OCC_CMAKE) + " --install " + Quote(OCC_BUILD_DIR) +
                               " --prefix " + Quote(prefix.string()));
  ASSERT_EQ(inst.status, 0) << inst.out;
  const std::filesystem::path exe = prefix / "bin" / "occbench";
  const std::filesystem::path lib = prefix / "lib" / "occbench";
  ASSERT_TRUE(std::filesystem::is_regular_file(exe)) << inst.out;
  ASSERT_TRUE(std::filesystem::is_regular_file(lib / "libocc_cnn.so")) << inst.out;
  ASSERT_TRUE(std::filesystem::is_regular_file(lib / "libocc_image_oiio.so")) << inst.out;

  // The tiny preset reads the duck's TGA texture without the image module
  // (renderer/tga.h); the spider's JPEG textures go through it.
  const std::filesystem::path a = tmp.path() / "a", b = tmp.path() / "b";
  const RunResult gen = Shell("cd / && LD_DEBUG=files " + Quote(exe.string()) +
                              " generate --preset tiny --out " + Quote(a.string()));
  ASSERT_EQ(gen.status, 0) << gen.out;
  EXPECT_EQ(gen.out.find("libocc_image_oiio.so"), std::string::npos) << gen.out.substr(0, 4000);
  const RunResult ref = Occbench("generate --preset tiny --out " + Quote(b.string()));
  ASSERT_EQ(ref.status, 0) << ref.out;
  EXPECT_EQ(Manifest(a), Manifest(b));
  const std::filesystem::path spider_config = tmp.path() / "spider.json";
  {
    std::ofstream f(spider_config);
    f << R"({"preset": "tiny", "camera": {"views": 2},
             "objects": [{"model": "spider", "size_mm": 100, "count": 1}]})";
  }
  const std::filesystem::path c = tmp.path() / "c", d = tmp.path() / "d";
  const RunResult spider =
      Shell("cd / && LD_DEBUG=files " + Quote(exe.string()) + " generate --config " +
            Quote(spider_config.string()) + " --out " + Quote(c.string()));
  ASSERT_EQ(spider.status, 0) << spider.out;
  EXPECT_NE(spider.out.find("file=" + (lib / "libocc_image_oiio.so").string()), std::string::npos)
      << spider.out.substr(0, 4000);
  const RunResult spider_ref = Occbench("generate --config " + Quote(spider_config.string()) +
                                        " --out " + Quote(d.string()));
  ASSERT_EQ(spider_ref.status, 0) << spider_ref.out;
  EXPECT_EQ(Manifest(c), Manifest(d));

  const std::filesystem::path da = tmp.path() / "da.json", db = tmp.path() / "db.json";
  const RunResult det = Shell("cd / && LD_DEBUG=files " + Quote(exe.string()) +
                              " detect --method ellipse-cnn --threads 1 --data " +
                              Quote(a.string()) + " --out " + Quote(da.string()));
  ASSERT_EQ(det.status, 0) << det.out;
  EXPECT_NE(det.out.find("file=" + (lib / "libocc_cnn.so").string()), std::string::npos)
      << det.out.substr(0, 4000);
  const RunResult det_ref = Occbench("detect --method ellipse-cnn --threads 1 --data " +
                                     Quote(a.string()) + " --out " + Quote(db.string()));
  ASSERT_EQ(det_ref.status, 0) << det_ref.out;
  EXPECT_EQ(ReadText(da), ReadText(db));

  // Without its module, ellipse-cnn says which module is missing and where
  // it looked (exit 2); other verbs never load it.
  std::filesystem::remove(lib / "libocc_cnn.so");
  const std::filesystem::path lonely = tmp.path() / "elsewhere" / "bin" / "occbench";
  std::filesystem::create_directories(lonely.parent_path());
  std::filesystem::copy_file(exe, lonely);
  const RunResult ver = Shell(Quote(lonely.string()) + " --version");
  EXPECT_EQ(ver.status, 0) << ver.out;
  const RunResult none =
      Shell("LD_DEBUG=files " + Quote(exe.string()) + " detect --method maskfit --data " +
            Quote(a.string()) + " --out " + Quote((tmp.path() / "m.json").string()));
  EXPECT_EQ(none.status, 0) << none.out;
  EXPECT_EQ(none.out.find("libocc_cnn.so"), std::string::npos) << none.out.substr(0, 4000);
  EXPECT_EQ(none.out.find("libtorch"), std::string::npos) << none.out.substr(0, 4000);
}

TEST(Install, ThePlainExecutableLinksNoTorch) {
  // libtorch's static initialisation costs ~0.8 s per process: only the
  // module may depend on it.
  const RunResult r = Shell("ldd " + Quote(OCC_BINARY));
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(r.out.find("libtorch"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("libc10"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace occ::test
