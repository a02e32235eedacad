// Every bad input of docs/reliability.md, run through the `ratvision`
// binary: the exit status, exactly one line on stderr naming the culprit,
// and nothing left on disk.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "tests/apps/cli_support.h"
#include "tests/support/crafted_images.h"

namespace {
namespace fs = std::filesystem;
using namespace ratvision::testing;

fs::path put(const std::string& name, const std::string& bytes) { return writeFile("in/" + name, bytes); }

// The inputs: a tiny synthetic world on disk (about 90 frames of 160x120)
// and broken variants of its files.
struct Inputs {
  fs::path world, frames_dir;
  std::string frame0_png;
  Inputs() {
    world = tmpRoot() / "in" / "world";
    const fs::path cfg = put("tiny.json", R"({"width": 160, "height": 120, "speed": 0.6})");
    Result r = run("synth --out " + world.string() + " --config " + cfg.string());
    EXPECT_EQ(r.status, 0) << r.err;
    frame0_png = slurp(world / "frame_000000.png");
  }
  // A copy of the world's frames with `change` applied.
  fs::path framesWith(const std::string& name, const std::function<void(const fs::path&)>& change) const {
    const fs::path d = tmpRoot() / "in" / name;
    fs::create_directories(d);
    for (const auto& e : fs::directory_iterator(world)) {
      if (e.path().extension() == ".png") fs::copy_file(e.path(), d / e.path().filename());
    }
    change(d);
    return d;
  }
};

const Inputs& inputs() {
  static const Inputs in;
  return in;
}

struct Case {
  std::string name;  // what is wrong
  std::string args;  // OUT stands for the output folder
  int status;
  std::string culprit;  // must appear in the one line on stderr
};

std::string jpegOf(const fs::path& png) {
  std::vector<uchar> bytes;
  EXPECT_TRUE(cv::imencode(".jpg", cv::imread(png.string()), bytes));
  return std::string(bytes.begin(), bytes.end());
}

std::vector<Case> cases() {
  const Inputs& in = inputs();
  const std::string world = in.world.string();
  const std::string images = "bench --quiet --images " + world + " ";
  const std::string gt = put("gt.csv", "80,5\n").string();
  const std::string frame = (in.world / "frame_000000.png").string();
  const std::string describe = "describe " + frame + " --descriptor intensity_profile ";

  const fs::path jpg_frames = in.framesWith("jpg_frames", [](const fs::path& d) {
    for (const auto& e : fs::directory_iterator(d)) {
      const std::string jpg = jpegOf(e.path());
      std::ofstream(fs::path(e.path()).replace_extension(".jpg"), std::ios::binary) << jpg;
      fs::remove(e.path());
    }
    const fs::path victim = d / "frame_000040.jpg";
    const std::string bytes = slurp(victim);
    std::ofstream(victim, std::ios::binary | std::ios::trunc) << bytes.substr(0, bytes.size() / 2);
  });
  const fs::path cut_png = in.framesWith("cut_png", [](const fs::path& d) {
    const std::string bytes = slurp(d / "frame_000040.png");
    std::ofstream(d / "frame_000040.png", std::ios::binary | std::ios::trunc) << bytes.substr(0, bytes.size() - 20);
  });
  const fs::path loop = in.framesWith("loop", [](const fs::path& d) { fs::create_symlink("loop.png", d / "loop.png"); });
  const fs::path other_size = in.framesWith("other_size", [](const fs::path& d) {
    cv::imwrite((d / "frame_000030.png").string(), cv::Mat(60, 80, CV_8UC1, cv::Scalar(9)));
  });
  const fs::path huge = in.framesWith("huge", [](const fs::path& d) {
    std::ofstream(d / "frame_000030.png", std::ios::binary | std::ios::trunc) << claimedPng(20000, 20000);
  });
  const std::string huge_png = put("huge.png", claimedPng(20000, 20000)).string();
  const std::string png16 = put("16bit.png", "").string();
  cv::imwrite(png16, cv::Mat(32, 64, CV_16UC1, cv::Scalar(40000)));
  const std::string cut_jpg = put("cut.jpg", jpegOf(frame).substr(0, 400)).string();

  const std::string poses = slurp(in.world / "poses.csv");  // a header, then frame,x,y,theta
  const std::string dup_poses = put("dup_poses.csv", poses + "3,0,0,0\n").string();
  // Line 5 (frame 3) loses its theta.
  size_t begin = 0;
  for (int line = 1; line < 5; ++line) begin = poses.find('\n', begin) + 1;
  const size_t end = poses.find('\n', begin);
  const std::string no_theta = poses.substr(0, poses.rfind(',', end)) + poses.substr(end);

  const std::string cfg = " --config ";
  auto config = [](const std::string& name, const std::string& options) {
    return put(name, R"({"descriptor": "intensity_profile", "options": )" + options + "}").string();
  };
  const std::string deep = put("deep.json", std::string(100000, '[')).string();
  const std::string big = put("big.json", "{\"descriptor\": \"intensity_profile\", \"source\": \"" +
                                              std::string(1 << 20, 'x') + "\"}").string();
  const std::string wrap = config("wrap.json", R"({"template_x_size": 4294967356})");
  const std::string max64 = config("max64.json", R"({"template_x_size": 18446744073709551615})");
  const std::string inf = config("inf.json", R"({"vt_match_threshold": 1e999})");
  const std::string patch = config("patch.json", R"({"vt_patch_normalisation": 1024})");
  const std::string shift = config("shift.json", R"({"vt_shift_match": -1})");
  const std::string long_value = put("long.json", R"({"descriptor": ")" + std::string(100000, 'q') + R"("})").string();
  const std::string text_video = put("video.txt", "this is not a video\n").string();
  const fs::path a_dir = tmpRoot() / "in" / "a_dir";
  fs::create_directories(a_dir);
  const std::string dup_key = put("dup_key.json", R"({"descriptor": "intensity_profile", "options": {"vt_shift_match": 2, "vt_shift_match": 4}})").string();
  const fs::path fifo = tmpRoot() / "in" / "pipe.csv";
  fs::remove(fifo);
  ::mkfifo(fifo.c_str(), 0600);

  return {
      // Crashes and resource exhaustion.
      {"deeply nested config", images + "--gt " + gt + cfg + deep, 3, deep + ": JSON nested deeper than 64 levels"},
      {"deeply nested config in describe", describe.substr(0, describe.find(" --descriptor")) + cfg + deep, 3,
       deep + ": JSON nested deeper than 64 levels"},
      {"config over 1 MB", images + "--gt " + gt + cfg + big, 3, big + ": "},
      {"20000x20000 frame", images.substr(0, images.find("--images")) + "--images " + huge.string() + " --gt " + gt, 4,
       (huge / "frame_000030.png").string() + ": "},
      {"20000x20000 image in describe", "describe " + huge_png + " --descriptor ft_profile", 4, huge_png + ": "},
      {"frames above --max-pixels", images + "--gt " + gt + " --max-pixels 1000", 4, "frame_000000.png"},
      {"patch normalisation beyond the template", images + "--gt " + gt + cfg + patch, 3,
       patch + ": intensity_profile: key 'vt_patch_normalisation' = 1024"},
      // Garbage accepted silently before.
      {"truncated JPEG frame", "bench --quiet --images " + jpg_frames.string() + " --gt " + gt, 4,
       (jpg_frames / "frame_000040.jpg").string() + ": cannot decode image"},
      {"truncated PNG frame", "bench --quiet --images " + cut_png.string() + " --gt " + gt, 4,
       (cut_png / "frame_000040.png").string() + ": cannot decode image"},
      {"truncated JPEG in describe", "describe " + cut_jpg + " --descriptor intensity_profile", 4,
       cut_jpg + ": cannot decode image"},
      {"16-bit image in describe", "describe " + png16 + " --descriptor intensity_profile", 4, png16 + ": "},
      {"integer option that wraps", images + "--gt " + gt + cfg + wrap, 3,
       wrap + ": intensity_profile: key 'template_x_size' = 4294967356"},
      {"integer option 2^64-1", images + "--gt " + gt + cfg + max64, 3, "key 'template_x_size' = 18446744073709551615"},
      {"number overflow in a config", images + "--gt " + gt + cfg + inf, 3, inf + ": invalid JSON"},
      {"negative --threads", images + "--gt " + gt + " --threads -1", 2, "--threads: '-1'"},
      {"negative --min-gap", images + "--gt " + gt + " --min-gap -1", 2, "--min-gap: '-1'"},
      {"--min-gap beyond 64 bits", images + "--gt " + gt + " --min-gap 18446744073709551616", 2,
       "--min-gap: '18446744073709551616'"},
      {"synth --min-gap -1", "synth --min-gap -1", 2, "--min-gap: '-1'"},
      {"--k 0", images + "--gt " + gt + " --k 0", 2, "--k: '0' is not an integer in [1, 1000]"},
      {"--gt-radius nan", "bench --quiet --gt-radius nan", 2, "--gt-radius: 'nan'"},
      {"--gt-radius inf", "bench --quiet --gt-radius inf", 2, "--gt-radius: 'inf'"},
      {"--gt-radius 1e400", "bench --quiet --gt-radius 1e400", 2, "--gt-radius: '1e400'"},
      {"negative --gt-radius", "bench --quiet --gt-radius -1", 2, "--gt-radius: '-1'"},
      {"--gt-radius 0", "bench --quiet --gt-radius 0", 2, "--gt-radius: '0'"},
      {"tiny radius: no pair", "bench --quiet --gt-radius 1e-9", 4, "no ground-truth pair is reachable"},
      {"--gt-heading-deg 200", "bench --quiet --gt-heading-deg 200", 2, "--gt-heading-deg: '200'"},
      {"symlink loop in a frame folder", "bench --quiet --images " + loop.string() + " --gt " + gt, 4,
       (loop / "loop.png").string()},
      {"ref after query", images + "--gt " + put("after.csv", "80,5\n3,4\n").string(), 4, "after.csv:2: ref 4 is after query 3"},
      {"ref equals query", images + "--gt " + put("equal.csv", "80,5\n7,7\n").string(), 4, "equal.csv:2: ref equals query"},
      {"gap longer than the sequence", images + "--gt " + gt + " --min-gap 500", 4, gt + ": no ground-truth pair is reachable"},
      {"extra CSV column", images + "--gt " + put("extra.csv", "80,5,1,9\n").string(), 4, "extra.csv:1: "},
      {"frame given twice in positions", images + "--gt-positions " + dup_poses, 4, dup_poses + ":"},
      {"theta on some rows only", images + "--gt-positions " + put("no_theta.csv", no_theta).string(), 4,
       "no_theta.csv:5: "},
      // One line that names the culprit.
      {"option error names its config file", images + "--gt " + gt + cfg + shift, 3,
       shift + ": intensity_profile: key 'vt_shift_match' = -1"},
      {"a long value is cut", images + "--gt " + gt + cfg + long_value, 3, std::string(80, 'q') + "..."},
      {"frame of another size names its folder", "bench --quiet --images " + other_size.string() + " --gt " + gt, 4,
       (other_size / "frame_000030.png").string() + ": image is 80x60"},
      {"unknown command", "bnech --quiet", 2, "unknown command 'bnech'"},
      {"no command", "", 2, "a command is required"},
      {"unknown flag", "bench --no-such-flag", 2, "--no-such-flag"},
      {"directory as --gt", images + "--gt " + a_dir.string(), 4, a_dir.string() + ": is a directory"},
      {"directory as --config", images + "--gt " + gt + cfg + a_dir.string(), 3, a_dir.string() + ": is a directory"},
      {"text file as --video", "bench --quiet --video " + text_video + " --gt " + gt, 4, text_video + ": "},
      {"missing image folder", "bench --quiet --images /nonexistent/frames --gt " + gt, 4, "/nonexistent/frames"},
      {"empty image folder", "bench --quiet --images " + a_dir.string() + " --gt " + gt, 4, a_dir.string()},
      // Issue 20: values and files that hung, wrapped or were half-read.
      {"empty --frames", images + "--gt " + gt + " --frames \"\"", 2, "--frames: the value is empty"},
      {"empty --config", images + "--gt " + gt + " --config \"\"", 2, "--config: the value is empty"},
      {"a key twice in a config", images + "--gt " + gt + cfg + dup_key, 3, dup_key + ": key 'vt_shift_match' given twice"},
      {"a FIFO as --gt", images + "--gt " + fifo.string(), 4, fifo.string() + ": is not a regular file"},
      {"a FIFO as --config", images + "--gt " + gt + cfg + fifo.string(), 3, fifo.string() + ": is not a regular file"},
      {"/dev/zero as --gt", images + "--gt /dev/zero", 4, "/dev/zero: is not a regular file"},
  };
}

TEST(BadInput, EveryCaseFailsWithOneLineNamingTheCulpritAndLeavesNothing) {
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.name);
    const fs::path parent = fresh("out_parent");
    fs::create_directories(parent);
    const fs::path out = parent / "run";
    std::string args = c.args;
    // Commands that write get --out; usage errors may come before it matters.
    if (args.rfind("bench", 0) == 0 || args.rfind("describe", 0) == 0 || args.rfind("synth", 0) == 0) {
      args += " --out " + out.string();
    }
    const Result r = run(args, "cd " + parent.string() + " &&");
    EXPECT_EQ(r.status, c.status) << r.err;
    EXPECT_EQ(lines(r.err), 1u) << r.err;
    EXPECT_EQ(r.err.rfind("ratvision: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(c.culprit), std::string::npos) << r.err;
    EXPECT_LT(r.err.size(), 600u);
    EXPECT_TRUE(fs::is_empty(parent)) << "left behind: " << fs::directory_iterator(parent)->path();
  }
}

TEST(BadInput, SkippedBadFramesAreListedByNumber) {
  const fs::path frames = inputs().framesWith("skip_jpg", [](const fs::path& d) {
    const std::string bytes = slurp(d / "frame_000040.png");
    std::ofstream(d / "frame_000040.png", std::ios::binary | std::ios::trunc) << bytes.substr(0, bytes.size() / 2);
  });
  for (const std::string command : {"bench", "slam --backend cuf --preset yu2020_ft_profile"}) {
    const fs::path out = fresh("skip_out");
    const Result r = run(command + " --quiet --skip-bad-frames --images " + frames.string() + " --gt " +
                         put("gt.csv", "80,5\n").string() + " --out " + out.string());
    ASSERT_EQ(r.status, 0) << command << ": " << r.err;
    const std::string results = slurp(out / "results.json");
    EXPECT_NE(results.find("\"frame\": 40"), std::string::npos) << command;
    EXPECT_NE(results.find("frame_000040.png: cannot decode image"), std::string::npos) << command;
    if (command != "bench") {
      // The back end gets the skipped frame without a view and without
      // visual odometry (the next frame's is measured from frame 39).
      const std::string replay = slurp(out / "yu2020_ft_profile-cuf" / "replay.csv");
      EXPECT_NE(replay.find("\n40,blank,0,0\n"), std::string::npos);
      EXPECT_EQ(replay.find("\n41,blank"), std::string::npos);
    }
  }
}

}  // namespace

namespace {

TEST(BadInput, WhatLibrariesPrintStaysOffStderr) {
  // A JPEG with its structure whole but 300 bytes cut from the middle of its
  // compressed data: libjpeg decodes it with concealment and prints warnings.
  std::string jpg = jpegOf(inputs().world / "frame_000001.png");
  const size_t scan = jpg.find("\xff\xda");
  ASSERT_NE(scan, std::string::npos);
  const size_t mid = (scan + jpg.size()) / 2;
  jpg.erase(mid, 300);
  const std::string file = put("corrupt_data.jpg", jpg).string();
  const std::string args = "describe " + file + " --descriptor intensity_profile --out ";
  // The premise: with library output kept, libjpeg does print.
  Result r = run(args + fresh("noisy").string(), "RATVISION_LIBRARY_STDERR=1");
  ASSERT_NE(r.err.find("JPEG"), std::string::npos) << r.err;
  // By default nothing of it reaches stderr.
  r = run(args + fresh("quiet").string());
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");
}

}  // namespace
