// SHA-256 against the FIPS 180-2 / NIST CAVP example vectors.
#include "dataset/sha256.h"

#include <gtest/gtest.h>

#include <string>

#include "dataset/atomic_io.h"
#include "tests/common/temp_folder.h"
#include "util/error.h"

namespace occ {
namespace {

TEST(Sha256, FipsVectors) {
  EXPECT_EQ(Sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(Sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(Sha256Hex("abcdefghbcdefghicdefghijdefghijkefghijklfghijklmghijklmn"
                      "hijklmnoijklmnopjklmnopqklmnopqrlmnopqrsmnopqrstnopqrstu"),
            "cf5b16a778af8380036ce59e7b0492370b249b11e8f07a51afac45037afee9d1");
  EXPECT_EQ(Sha256Hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256, StreamingEqualsOneShot) {
  const std::string msg(1000000, 'a');
  Sha256 h;
  // Uneven chunks that straddle the 64-byte block boundary.
  size_t pos = 0, step = 1;
  while (pos < msg.size()) {
    const size_t n = std::min(step, msg.size() - pos);
    h.Update(msg.data() + pos, n);
    pos += n;
    step = step * 3 + 1;
  }
  const auto d = h.Finish();
  EXPECT_EQ(ToHex(d.data(), d.size()),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256, FileHashEqualsBytesHash) {
  test::TempFolder dir;
  std::string bytes;
  for (int i = 0; i < 3000000; ++i) bytes.push_back(static_cast<char>(i * 7));
  WriteFile(dir.path() / "f.bin", bytes);
  EXPECT_EQ(Sha256FileHex(dir.path() / "f.bin"), Sha256Hex(bytes));
}

TEST(Sha256, MissingFileIsBadInputNamingIt) {
  test::TempFolder dir;
  try {
    Sha256FileHex(dir.path() / "nope.bin");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kBadInput);
    EXPECT_NE(std::string(e.what()).find("nope.bin"), std::string::npos);
  }
}

}  // namespace
}  // namespace occ
