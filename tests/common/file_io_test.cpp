#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "common/error.h"
#include "common/file_io.h"
#include "tests/support/temp_dir.h"

namespace ratvision {
namespace {

using Json = nlohmann::json;
using ratvision::testing::freshDir;

// Writes `text` to the file `name` in the folder of these tests; returns its path.
std::filesystem::path writeJson(const std::string& name, const std::string& text) {
  return ratvision::testing::writeFile("file_io/" + name, text);
}

// The config error readJsonFile throws for `path`, or "" when it succeeds.
std::string jsonError(const std::filesystem::path& path) {
  try {
    readJsonFile(path);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kConfig);
    return e.what();
  }
  return "";
}

std::string nestedArrays(int depth) { return std::string(depth, '[') + "1" + std::string(depth, ']'); }

std::string nestedObjects(int depth) {
  std::string s;
  for (int i = 0; i < depth; ++i) s += "{\"a\":";
  return s + "1" + std::string(depth, '}');
}

TEST(ReadJsonFile, ParsesAFile) {
  const Json j = readJsonFile(writeJson("ok.json", R"({"a": [1, 2.5, "x"], "b": true})"));
  EXPECT_EQ(j["a"][1], 2.5);
  EXPECT_EQ(j["b"], true);
}

TEST(ReadJsonFile, NestingDepth64AcceptedAnd65Refused) {
  Json j = readJsonFile(writeJson("a64.json", nestedArrays(64)));
  for (int i = 0; i < 64; ++i) {
    ASSERT_TRUE(j.is_array()) << i;
    j = Json(j[0]);
  }
  EXPECT_EQ(j, 1);
  EXPECT_EQ(readJsonFile(writeJson("o64.json", nestedObjects(64))).size(), 1u);

  for (const auto& [name, text] : {std::pair{"a65.json", nestedArrays(65)},
                                   std::pair{"o65.json", nestedObjects(65)},
                                   std::pair{"deep.json", std::string(100000, '[')}}) {
    const std::filesystem::path path = writeJson(name, text);
    EXPECT_EQ(jsonError(path), path.string() + ": JSON nested deeper than 64 levels") << name;
  }
}

TEST(ReadJsonFile, FilesOver1MBAreRefused) {
  const size_t mb = 1 << 20;
  // A JSON string of exactly 1 MB, quotes included, then one byte more.
  std::string exact(mb, 'a');
  exact.front() = exact.back() = '"';
  EXPECT_EQ(readJsonFile(writeJson("exact.json", exact)).get<std::string>().size(), mb - 2);
  const auto big = writeJson("big.json", exact + " ");
  EXPECT_EQ(jsonError(big),
            big.string() + ": 1048577 bytes exceed the 1048576 bytes (1 MB) limit of config files");
}

TEST(ReadJsonFile, EndlessDeviceIsCutAt1MB) {
  if (!std::filesystem::exists("/dev/zero")) GTEST_SKIP() << "no /dev/zero";
  EXPECT_EQ(jsonError("/dev/zero"), "/dev/zero: file exceeds the 1048576 bytes (1 MB) limit of config files");
}

TEST(ReadJsonFile, DirectoryAndMissingFile) {
  const std::filesystem::path dir = freshDir("file_io_dir");
  EXPECT_EQ(jsonError(dir), dir.string() + ": is a directory");
  EXPECT_EQ(jsonError(dir / "none.json"), (dir / "none.json").string() + ": cannot open file");
  try {
    readTextFile(dir);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInput);
    EXPECT_EQ(std::string(e.what()), dir.string() + ": is a directory");
  }
}

TEST(ReadJsonFile, NumberOverflowIsAConfigError) {
  for (const char* text : {"1e999", R"({"options": {"vt_match_threshold": -1e999}})"}) {
    const auto path = writeJson("huge.json", text);
    const std::string m = jsonError(path);
    EXPECT_EQ(m.rfind(path.string() + ": invalid JSON: ", 0), 0u) << m;
    EXPECT_NE(m.find("1e999"), std::string::npos) << m;
  }
}

TEST(ReadJsonFile, ParseErrorsAreOneShortLine) {
  std::string long_string(10001, 'x');
  long_string.front() = '"';  // unterminated: the token is 10,001 bytes
  for (const std::string& text : {std::string("{"), std::string("tru"), std::string("[1,]"),
                                 std::string("{\"a\":\n\n  nul}"), std::string("\"\xff\""),
                                 std::string("\"a\nb\""), std::string(""), long_string}) {
    const auto path = writeJson("bad.json", text);
    const std::string m = jsonError(path);
    EXPECT_EQ(m.rfind(path.string() + ": invalid JSON: ", 0), 0u) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    EXPECT_LT(m.size(), path.string().size() + 260) << m;
  }
  EXPECT_NE(jsonError(writeJson("line.json", "{\"a\":\n\n  nul}")).find("line 3"), std::string::npos);
}

}  // namespace
}  // namespace ratvision
