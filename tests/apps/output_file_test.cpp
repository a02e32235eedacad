// The promises for user-named output files (`table --out F`, `report --out
// F`) and for inputs (docs/reliability.md): a temporary name nobody can
// predict or plant, --force only over a file RatVision wrote, never over an
// input or a device, exclusive creation, and nothing left after a failure.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "tests/apps/cli_support.h"

namespace {
namespace fs = std::filesystem;
using namespace ratvision::testing;

// A folder for one test's files, made empty.
fs::path dirOf(const std::string& name) {
  const fs::path d = fresh(name);
  fs::create_directories(d);
  return d;
}

TEST(OutputFile, APlantedTemporaryNameIsNeitherFollowedNorDestroyed) {
  const fs::path bench = smallRun("bench");
  const fs::path dir = dirOf("planted");
  const fs::path victim = dir / "victim.txt";
  std::ofstream(victim) << "SECRET\n";
  fs::create_symlink(victim, dir / "page.html.tmp");  // the old fixed temporary name
  std::ofstream(dir / "table.md.tmp") << "a user's notes\n";
  ASSERT_EQ(run("report --quiet --out " + (dir / "page.html").string() + " " + bench.string()).status, 0);
  ASSERT_EQ(run("table --quiet --out " + (dir / "table.md").string() + " " + bench.string()).status, 0);
  EXPECT_EQ(slurp(victim), "SECRET\n");
  EXPECT_TRUE(fs::is_symlink(dir / "page.html.tmp"));
  EXPECT_EQ(slurp(dir / "table.md.tmp"), "a user's notes\n");
  EXPECT_TRUE(has(slurp(dir / "page.html"), "<!DOCTYPE html>"));
  EXPECT_EQ(leftovers(dir), "");
}

TEST(OutputFile, ForceReplacesOnlyOurUnchangedFileNeverAnInputADeviceOrALink) {
  const fs::path bench = smallRun("bench");
  const std::string marker = slurp(bench / ".ratvision-run"), results = slurp(bench / "results.json");
  struct Case {
    std::string out, names;
  };
  const fs::path dir = dirOf("force_cases");
  const fs::path fifo = dir / "pipe.md";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const fs::path user = dir / "users.md";
  std::ofstream(user) << "mine\n";
  fs::create_symlink(user, dir / "link.md");
  for (const Case& c : {Case{(bench / ".ratvision-run").string(), "lies inside an input folder of this run"},
                        Case{(bench / "results.json").string(), "lies inside an input folder of this run"},
                        Case{bench.string(), "is an input of this run"},
                        Case{"/dev/full", "/dev/full: is not a regular file"},
                        Case{fifo.string(), "pipe.md: is not a regular file"},
                        Case{(dir / "link.md").string(), "link.md: is a symbolic link"},
                        Case{user.string(), "users.md: was not written by RatVision"}}) {
    for (const std::string command : {"table", "report"}) {
      const Result r = run(command + " --force --out " + c.out + " " + bench.string());
      EXPECT_EQ(r.status, 5) << command << " " << c.out << ": " << r.err;
      EXPECT_EQ(lines(r.err), 1u) << r.err;
      EXPECT_TRUE(has(r.err, c.names)) << r.err;
    }
  }
  EXPECT_EQ(slurp(bench / ".ratvision-run"), marker);
  EXPECT_EQ(slurp(bench / "results.json"), results);
  EXPECT_EQ(slurp(user), "mine\n");
  EXPECT_TRUE(fs::is_character_file("/dev/full"));
  struct stat st {};
  ASSERT_EQ(::lstat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
  EXPECT_EQ(leftovers(dir), "");
  EXPECT_EQ(leftovers(bench), "");
}

TEST(OutputFile, NoCommandWritesOverOrIntoItsInputs) {
  const fs::path d = fresh("synth_input");
  ASSERT_EQ(run("synth --quiet --out " + d.string() + " --config " + config("input_world.json", "{}").string()).status, 0);
  const std::string gt = slurp(d / "ground_truth.csv");
  const size_t files = std::distance(fs::directory_iterator(d), fs::directory_iterator());
  const std::string data = " --images " + d.string() + " --gt " + (d / "ground_truth.csv").string();
  for (const std::string& args : {"bench --quiet" + data + " --out " + d.string() + " --force",
                                  "bench --quiet" + data + " --out " + (d / "run").string(),
                                  "bench --quiet --images " + d.string() + " --gt " + (d / "ground_truth.csv").string() +
                                      " --out " + d.parent_path().string() + "/./" + d.filename().string() + "/",
                                  "slam --quiet" + data + " --out " + d.string() + " --force",
                                  "tune --quiet" + data + " --space " + config("space_ip.json", R"({"vt_shift_match": [2]})").string() +
                                      " --out " + (d / "tune").string()}) {
    const Result r = run(args);
    EXPECT_EQ(r.status, 5) << args << ": " << r.err;
    EXPECT_EQ(lines(r.err), 1u) << r.err;
    EXPECT_TRUE(has(r.err, "input")) << r.err;
  }
  // A symbolic link to the input folder is the input folder.
  const fs::path link = tmpRoot() / "synth_link";
  fs::remove(link);
  fs::create_symlink(d, link);
  const Result r = run("bench --quiet --images " + link.string() + " --gt " + (link / "ground_truth.csv").string() +
                       " --out " + d.string() + " --force");
  EXPECT_EQ(r.status, 5) << r.err;
  EXPECT_EQ(slurp(d / "ground_truth.csv"), gt);
  EXPECT_EQ(static_cast<size_t>(std::distance(fs::directory_iterator(d), fs::directory_iterator())), files);
}

TEST(OutputFile, OfTwoRunsToOneNewFileExactlyOneSucceeds) {
  const fs::path bench = smallRun("bench");
  const fs::path dir = dirOf("two_writers");
  for (int round = 0; round < 5; ++round) {
    const fs::path out = dir / ("page" + std::to_string(round) + ".html");
    const std::string one = std::string(RATVISION_EXE) + " report --quiet --out " + out.string() + " " + bench.string();
    const std::string both = "(" + one + " 2>/dev/null; echo $? >" + (dir / "a").string() + ") & (" + one +
                             " 2>/dev/null; echo $? >" + (dir / "b").string() + ") & wait";
    ASSERT_EQ(std::system(both.c_str()), 0);
    const std::string a = slurp(dir / "a"), b = slurp(dir / "b");
    EXPECT_TRUE((a == "0\n" && b == "5\n") || (a == "5\n" && b == "0\n")) << "round " << round << ": " << a << b;
  }
  fs::remove(dir / "a");
  fs::remove(dir / "b");
  EXPECT_EQ(leftovers(dir), "");
}

TEST(OutputFile, AFailedWriteLeavesNothingBehind) {
  const fs::path bench = smallRun("bench");
  const fs::path dir = dirOf("full_disk");
  // A file size limit stands in for a full disk: writes past it fail (EFBIG).
  for (const std::string command : {"table", "report"}) {
    const fs::path out = dir / (command + ".out");
    const Result r = run(command + " --out " + out.string() + " " + bench.string(), "trap '' XFSZ; ulimit -f 1;");
    if (command == "report") {  // the page is larger than 512 bytes; the table is not
      EXPECT_EQ(r.status, 5) << r.err;
      EXPECT_EQ(lines(r.err), 1u) << r.err;
      EXPECT_TRUE(has(r.err, out.string() + ": write failed")) << r.err;
      EXPECT_FALSE(fs::exists(out));
    }
  }
  EXPECT_EQ(leftovers(dir), "");
  // An empty name is a usage error, before anything is written.
  const Result r = run("table --out \"\" " + bench.string(), "cd " + dir.string() + " &&");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(has(r.err, "--out: the value is empty")) << r.err;
  std::string names;
  for (const auto& e : fs::directory_iterator(dir)) names += e.path().filename().string() + " ";
  EXPECT_EQ(names.size(), std::string("table.out .table.out.ratvision ").size()) << names;  // no ./.tmp
}

}  // namespace
