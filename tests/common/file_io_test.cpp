#include <gtest/gtest.h>

#include <sys/stat.h>

#include <filesystem>
#include <fstream>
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
            big.string() + ": 1048577 bytes exceed the limit of 1048576 bytes");
}

TEST(ReadJsonFile, DevicesAndPipesAreRefusedBeforeAnyRead) {
  if (!std::filesystem::exists("/dev/zero")) GTEST_SKIP() << "no /dev/zero";
  EXPECT_EQ(jsonError("/dev/zero"), "/dev/zero: is not a regular file (a pipe or a device)");
  // A FIFO without a writer: opening it must not block.
  const std::filesystem::path fifo = freshDir("file_io_fifo") / "pipe.json";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_EQ(jsonError(fifo), fifo.string() + ": is not a regular file (a pipe or a device)");
  try {
    readTextFile(fifo);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInput);
  }
}

TEST(ReadJsonFile, DuplicateKeysAreRefusedAtAnyDepth) {
  EXPECT_EQ(jsonError(writeJson("dup.json", R"({"a": 1, "b": 2, "a": 3})")),
            writeJson("dup.json", R"({"a": 1, "b": 2, "a": 3})").string() + ": key 'a' given twice in one object");
  const auto inner = writeJson("dup2.json", R"({"a": {"x": 1}, "b": [{"x": 1, "y": 2}, {"y": 1, "y": 2}]})");
  EXPECT_EQ(jsonError(inner), inner.string() + ": key 'y' given twice in one object");
  // The same key in sibling and nested objects is not a duplicate.
  EXPECT_EQ(jsonError(writeJson("nodup.json", R"({"x": {"x": {"x": 1}}, "y": [{"x": 1}, {"x": 2}]})")), "");
}

TEST(ParseJson, NamesTheLineGiven) {
  try {
    parseJson(std::string(200000, '['), "log.jsonl:7", ErrorKind::kInput);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInput);
    EXPECT_EQ(std::string(e.what()), "log.jsonl:7: JSON nested deeper than 64 levels");
  }
}

TEST(WriteFileAtomic, NeverFollowsALinkAndLeavesNoTemporaryFile) {
  const std::filesystem::path dir = freshDir("file_io_atomic");
  const std::filesystem::path victim = dir / "victim.txt", out = dir / "out.txt";
  { std::ofstream(victim) << "SECRET\n"; }
  std::filesystem::create_symlink(victim, dir / "out.txt.tmp");  // the old fixed temporary name
  writeFileAtomic(out, "new\n");
  EXPECT_EQ(testing::slurp(victim), "SECRET\n");
  EXPECT_EQ(testing::slurp(out), "new\n");
  size_t entries = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) entries += e.path().filename().string().rfind(".ratvision-tmp-", 0) == 0;
  EXPECT_EQ(entries, 0u);
}

TEST(ReadJsonFile, DirectoryAndMissingFile) {
  const std::filesystem::path dir = freshDir("file_io_dir");
  EXPECT_EQ(jsonError(dir), dir.string() + ": is a directory");
  EXPECT_EQ(jsonError(dir / "none.json"), (dir / "none.json").string() + ": no such file");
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
