// Hostile JSON and files (issue 14): nesting 100,000 deep, duplicate keys,
// unbounded reads (/dev/zero, pipes, files past a kind's size limit), values
// of 50 MB echoed into messages. Each must be BadInput naming the file (and
// the field), never a crash, a hang or an allocation without bound.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <csignal>
#include <string>
#include <thread>

#include "dataset/atomic_io.h"
#include "dataset/json_util.h"
#include "dataset/strict_json.h"
#include "tests/common/temp_folder.h"
#include "util/error.h"

namespace occ {
namespace {

namespace fs = std::filesystem;

std::string Nested(int depth, char open, const std::string& inner) {
  std::string s;
  for (int i = 0; i < depth; ++i) s += open == '[' ? "[" : "{\"a\": ";
  s += inner;
  for (int i = 0; i < depth; ++i) s += open == '[' ? "]" : "}";
  return s;
}

// The BadInput that f throws (a failure of the test when it throws nothing
// or something else).
template <typename F>
Error BadInputOf(F f) {
  try {
    f();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kBadInput) << e.what();
    return e;
  }
  ADD_FAILURE() << "no error thrown";
  return Failure("none");
}

TEST(JsonDepth, HundredThousandDeepListsAndObjectsAreRefusedNamingTheFile) {
  for (char open : {'[', '{'}) {
    SCOPED_TRACE(open);
    const std::string text = Nested(100000, open, "1");
    const Error e = BadInputOf([&] { ParseJson(text, "deep.json"); });
    EXPECT_EQ(e.file(), "deep.json");
    EXPECT_NE(e.message().find("nesting depth limit"), std::string::npos) << e.what();
    EXPECT_NE(e.message().find(std::to_string(kMaxJsonDepth)), std::string::npos);
    EXPECT_LT(std::string(e.what()).size(), 400u);  // the path is cut too
  }
}

TEST(JsonDepth, TheLimitItselfIsAcceptedOneMoreIsNot) {
  EXPECT_NO_THROW(ParseJson(Nested(kMaxJsonDepth, '[', "1"), "ok.json"));
  EXPECT_NO_THROW(ParseJson(Nested(kMaxJsonDepth, '{', "1"), "ok.json"));
  BadInputOf([] { ParseJson(Nested(kMaxJsonDepth + 1, '[', "1"), "x.json"); });
  BadInputOf([] { ParseJson(Nested(kMaxJsonDepth + 1, '{', "1"), "x.json"); });
}

TEST(JsonDepth, LoadJsonFileRefusesADeepFile) {
  test::TempFolder dir;
  const fs::path p = dir.path() / "deep.json";
  WriteFile(p, "{\"preset\": \"tiny\", \"image\": " + Nested(100000, '{', "1") + "}");
  const Error e = BadInputOf([&] { LoadJsonFile(p); });
  EXPECT_EQ(e.file(), p.string());
}

TEST(JsonDuplicateKeys, AKeyGivenTwiceIsBadInputNamingItsPath) {
  const Error e = BadInputOf(
      [] { ParseJson(R"({"image": {"width": 10, "height": 5, "width": 20}})", "c.json"); });
  EXPECT_EQ(e.file(), "c.json");
  EXPECT_EQ(e.field(), "image.width");
  EXPECT_NE(e.message().find("duplicate key"), std::string::npos);
  const Error top = BadInputOf([] { ParseJson(R"({"a": 1, "a": 1})", "t.json"); });
  EXPECT_EQ(top.field(), "a");
  const Error in_list =
      BadInputOf([] { ParseJson(R"({"objects": [{"m": 1}, {"m": 2, "m": 3}]})", "l.json"); });
  EXPECT_EQ(in_list.field(), "objects[1].m");
}

TEST(JsonDuplicateKeys, TheSameKeyInSiblingObjectsIsFine) {
  const Json j =
      ParseJson(R"({"a": {"x": 1}, "b": {"x": 2}, "c": [{"x": 1}, {"x": 2}]})", "ok.json");
  EXPECT_EQ(j["b"]["x"], 2);
}

TEST(ReadLimits, DevZeroIsRefusedBeforeReading) {
  const Error e = BadInputOf([] { ReadFileBytes("/dev/zero", kMethodFileLimit); });
  EXPECT_EQ(e.file(), "/dev/zero");
  EXPECT_NE(e.message().find("character device"), std::string::npos) << e.what();
}

TEST(ReadLimits, AFolderIsRefused) {
  test::TempFolder dir;
  const Error e = BadInputOf([&] { ReadFileBytes(dir.path()); });
  EXPECT_NE(e.message().find("a folder"), std::string::npos) << e.what();
}

TEST(ReadLimits, ARegularFilePastTheLimitIsRefusedNamingTheKind) {
  test::TempFolder dir;
  const fs::path p = dir.path() / "big.json";
  WriteFile(p, std::string(2000, ' '));
  const ReadLimit small{1000, "a test file"};
  const Error e = BadInputOf([&] { ReadFileBytes(p, small); });
  EXPECT_EQ(e.file(), p.string());
  EXPECT_NE(e.message().find("a test file"), std::string::npos) << e.what();
  EXPECT_EQ(ReadFileBytes(p, ReadLimit{2000, "a test file"}).size(), 2000u);
}

TEST(ReadLimits, APipeIsReadUpToTheLimit) {
  test::TempFolder dir;
  const fs::path fifo = dir.path() / "fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::signal(SIGPIPE, SIG_IGN);  // the writer sees EPIPE once the reader stops
  for (const size_t bytes : {size_t{500}, size_t{1} << 20}) {
    SCOPED_TRACE(bytes);
    std::thread writer([&] {
      const int fd = ::open(fifo.c_str(), O_WRONLY);
      if (fd < 0) return;
      const std::string chunk(4096, 'x');
      size_t left = bytes;
      while (left > 0) {
        const ssize_t n = ::write(fd, chunk.data(), std::min(left, chunk.size()));
        if (n <= 0) break;  // the reader stopped (EPIPE)
        left -= static_cast<size_t>(n);
      }
      ::close(fd);
    });
    const ReadLimit limit{1000, "a test file"};
    if (bytes <= limit.max_bytes) {
      EXPECT_EQ(ReadFileBytes(fifo, limit), std::string(bytes, 'x'));
    } else {
      const Error e = BadInputOf([&] { ReadFileBytes(fifo, limit); });
      EXPECT_NE(e.message().find("larger than the limit"), std::string::npos) << e.what();
    }
    writer.join();
  }
}

TEST(ShortValue, KeepsShortValuesAndCutsLongOnesWithTheirSize) {
  EXPECT_EQ(ShortValue("train"), "train");
  const std::string exact(kMaxQuotedBytes, 'a');
  EXPECT_EQ(ShortValue(exact), exact);
  const std::string big(50'000'000, 'x');
  const std::string s = ShortValue(big);
  EXPECT_EQ(s, std::string(kMaxQuotedBytes, 'x') + "... (50000000 bytes)");
  // Never half a UTF-8 sequence: "é" is two bytes.
  std::string accents;
  while (accents.size() < 200) accents += "\xc3\xa9";
  const std::string cut = ShortValue(accents);
  EXPECT_TRUE(IsUtf8(cut)) << cut;
}

TEST(ShortValue, StrictReaderMessagesQuoteAtMostAShortValue) {
  const std::string big(50'000'000, 'q');
  const Json j = {{"kind", big}, {"n", big}};
  JsonReader r(j, "c.json");
  const Error choice = BadInputOf([&] { r.Choice("kind", "table", {"table", "pile"}); });
  EXPECT_LT(std::string(choice.what()).size(), 300u);
  EXPECT_NE(choice.message().find("(50000000 bytes)"), std::string::npos);
  const Error number = BadInputOf([&] { r.Number("n"); });
  EXPECT_LT(std::string(number.what()).size(), 300u);
  const Json unknown = {{big, 1}};
  JsonReader u(unknown, "c.json");
  const Error key = BadInputOf([&] { u.CheckNoUnknownKeys(); });
  EXPECT_LT(std::string(key.what()).size(), 300u);
}

TEST(Utf8, ValidAndInvalidSequences) {
  EXPECT_TRUE(IsUtf8(""));
  EXPECT_TRUE(IsUtf8("plain/path.json"));
  EXPECT_TRUE(IsUtf8("caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x98\x80"));
  EXPECT_FALSE(IsUtf8("\xff"));
  EXPECT_FALSE(IsUtf8("caf\xe9"));           // Latin-1
  EXPECT_FALSE(IsUtf8("\xc3"));              // cut short
  EXPECT_FALSE(IsUtf8("\xc0\xaf"));          // overlong '/'
  EXPECT_FALSE(IsUtf8("\xed\xa0\x80"));      // a surrogate
  EXPECT_FALSE(IsUtf8("\xf4\x90\x80\x80"));  // past U+10FFFF
}

}  // namespace
}  // namespace occ
