#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "common/error.h"
#include "datasets/sequence.h"
#include "tests/datasets/input_error.h"
#include "tests/support/temp_dir.h"

namespace ratvision::datasets {
namespace {
namespace fs = std::filesystem;

using ratvision::testing::has;
using ratvision::testing::inputError;
using ratvision::testing::slurp;
using ratvision::testing::stderrOf;

fs::path freshDir(const std::string& name) { return ratvision::testing::freshDir("seq_" + name); }

TEST(NaturalLess, OrdersDigitRunsByValue) {
  EXPECT_TRUE(naturalLess("img2.png", "img10.png"));
  EXPECT_FALSE(naturalLess("img10.png", "img2.png"));
  EXPECT_TRUE(naturalLess("a.png", "b.png"));
  EXPECT_TRUE(naturalLess("img9", "img09a"));
  EXPECT_TRUE(naturalLess("img2", "img02"));  // equal value: fewer zeros first
  EXPECT_FALSE(naturalLess("img2", "img2"));
  EXPECT_TRUE(naturalLess("img", "img1"));
}

// VPR-Bench orders a folder by int(name.split('.')[0]): for names whose stems
// are all integers, the natural order is that order (docs/ground-truth.md).
TEST(NaturalLess, IntegerStemsSortByValueAsVprBenchDoes) {
  std::mt19937 rng(6);
  std::vector<std::pair<long, std::string>> files;
  std::set<long> used;
  while (files.size() < 300) {
    const long v = static_cast<long>(rng() % 200000);
    if (!used.insert(v).second) continue;
    std::string stem = std::to_string(v);
    if (rng() % 3 == 0) stem = std::string(6 - std::min<size_t>(stem.size(), 6), '0') + stem;  // 000042
    files.push_back({v, stem + (rng() % 2 ? ".jpg" : ".png")});
  }
  std::vector<std::string> natural;
  for (const auto& f : files) natural.push_back(f.second);
  std::sort(natural.begin(), natural.end(), naturalLess);
  std::sort(files.begin(), files.end());
  for (size_t i = 0; i < files.size(); ++i) EXPECT_EQ(natural[i], files[i].second) << i;
  // Zero-padded names of one width (00001.png) sort the same as text.
  EXPECT_TRUE(naturalLess("00009.png", "00010.png"));
  EXPECT_TRUE(naturalLess("09999.png", "10000.png"));
}

TEST(ImageFolder, NumberedImagesAreReadInNumericOrderAndOtherNamesAfter) {
  fs::path d = freshDir("numeric");
  for (const char* name : {"10.png", "2.jpg", "1.png", "100.png", "9.png", "a.png", "b10.png", "b2.png"}) {
    cv::imwrite((d / name).string(), cv::Mat(2, 2, CV_8UC1, cv::Scalar(1)));
  }
  auto seq = openImageFolder(d);
  std::vector<std::string> names;
  for (size_t i = 0; i < seq->size(); ++i) names.push_back(seq->frameName(i));
  EXPECT_EQ(names, (std::vector<std::string>{"1.png", "2.jpg", "9.png", "10.png", "100.png", "a.png", "b2.png", "b10.png"}));
}

TEST(ImageFolder, ReadsImagesInNaturalOrderLazily) {
  fs::path d = freshDir("order");
  for (int i : {10, 2, 1}) {
    cv::Mat img(4, 6, CV_8UC3, cv::Scalar(i, i, i));
    cv::imwrite((d / ("img" + std::to_string(i) + ".png")).string(), img);
  }
  std::ofstream(d / "notes.txt") << "not an image";
  auto seq = openImageFolder(d);
  ASSERT_EQ(seq->size(), 3u);
  EXPECT_EQ(seq->frameName(0), "img1.png");
  EXPECT_EQ(seq->frameName(1), "img2.png");
  EXPECT_EQ(seq->frameName(2), "img10.png");
  EXPECT_EQ(seq->frame(2).at<cv::Vec3b>(0, 0)[0], 10);
  // Lazy: a file that breaks after opening is only noticed when decoded.
  std::ofstream(d / "img2.png", std::ios::trunc) << "garbage";
  EXPECT_EQ(seq->frame(0).at<cv::Vec3b>(0, 0)[0], 1);
  try {
    seq->frame(1);
    FAIL() << "expected a decode error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInput);
    EXPECT_NE(std::string(e.what()).find("img2.png: cannot decode image"), std::string::npos);
  }
}

TEST(ImageFolder, MissingOrEmptyFolderIsAnInputError) {
  fs::path d = freshDir("empty");
  try {
    openImageFolder(d);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInput);
    EXPECT_NE(std::string(e.what()).find("has no images"), std::string::npos);
  }
  EXPECT_THROW(openImageFolder(d / "nope"), Error);
}

TEST(Concatenate, PlaysFirstThenSecond) {
  fs::path a = freshDir("cat_a"), b = freshDir("cat_b");
  cv::imwrite((a / "0.png").string(), cv::Mat(2, 2, CV_8UC1, cv::Scalar(5)));
  cv::imwrite((b / "0.png").string(), cv::Mat(2, 2, CV_8UC1, cv::Scalar(7)));
  cv::imwrite((b / "1.png").string(), cv::Mat(2, 2, CV_8UC1, cv::Scalar(9)));
  auto seq = concatenate(openImageFolder(a), openImageFolder(b));
  ASSERT_EQ(seq->size(), 3u);
  EXPECT_EQ(seq->frame(0).at<uint8_t>(0, 0), 5);
  EXPECT_EQ(seq->frame(2).at<uint8_t>(0, 0), 9);
}

TEST(ImageFolder, AFrameRangeIsItsFramesFromBegin) {
  fs::path d = freshDir("range");
  for (int i = 0; i < 4; ++i) cv::imwrite((d / (std::to_string(i) + ".png")).string(), cv::Mat(2, 2, CV_8UC1, cv::Scalar(10 * i)));
  auto seq = frameRange(openImageFolder(d), 1, 3);
  ASSERT_EQ(seq->size(), 2u);
  EXPECT_EQ(seq->frame(0).at<uint8_t>(0, 0), 10);
  EXPECT_EQ(seq->frame(1).at<uint8_t>(0, 0), 20);
  EXPECT_EQ(seq->frameName(1), "2.png");
  EXPECT_EQ(seq->frameLocation(0), (d / "1.png").string());
  EXPECT_EQ(frameRange(openImageFolder(d), 3, 4)->size(), 1u);
  EXPECT_THROW(frameRange(openImageFolder(d), 2, 2), Error);
  EXPECT_THROW(frameRange(openImageFolder(d), 0, 5), Error);
}

}  // namespace
}  // namespace ratvision::datasets

namespace ratvision::datasets {
namespace {

TEST(Video, ReadsFramesInOrderAndSeeksBack) {
  fs::path d = freshDir("video");
  const fs::path file = d / "clip.avi";
  cv::VideoWriter writer(file.string(), cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10,
                         cv::Size(32, 16));
  ASSERT_TRUE(writer.isOpened());
  for (int i = 0; i < 5; ++i) writer.write(cv::Mat(16, 32, CV_8UC3, cv::Scalar::all(40 * i + 20)));
  writer.release();
  auto seq = openVideo(file);
  ASSERT_EQ(seq->size(), 5u);
  EXPECT_NEAR(seq->frame(3).at<cv::Vec3b>(8, 16)[0], 140, 6);  // JPEG is lossy
  EXPECT_NEAR(seq->frame(1).at<cv::Vec3b>(8, 16)[0], 60, 6);   // backwards: reopens
  EXPECT_THROW(seq->frame(5), Error);
  EXPECT_THROW(openVideo(d / "missing.avi"), Error);
}

// A 5-frame MJPEG AVI of 32x16 frames with grey levels 20, 60, ..., 180.
fs::path writeClip(const fs::path& file) {
  cv::VideoWriter writer(file.string(), cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10,
                         cv::Size(32, 16));
  EXPECT_TRUE(writer.isOpened());
  for (int i = 0; i < 5; ++i) writer.write(cv::Mat(16, 32, CV_8UC3, cv::Scalar::all(40 * i + 20)));
  writer.release();
  return file;
}

TEST(Video, EachBadFrameIsReportedWithItsOwnNumber) {
  // The file cut inside frame 2: its header still promises 5 frames. A caller
  // that skips bad frames asks for 2, 3 and 4 in turn.
  fs::path d = freshDir("video_cut");
  const std::string bytes = slurp(writeClip(d / "clip.avi"));
  const size_t frame2 = bytes.find("00dc", bytes.find("00dc", bytes.find("00dc") + 4) + 4);
  ASSERT_NE(frame2, std::string::npos);
  std::ofstream(d / "cut.avi", std::ios::binary) << bytes.substr(0, frame2 + 28);
  auto seq = openVideo(d / "cut.avi");
  ASSERT_EQ(seq->size(), 5u);
  EXPECT_NEAR(seq->frame(0).at<cv::Vec3b>(8, 16)[0], 20, 6);
  EXPECT_NEAR(seq->frame(1).at<cv::Vec3b>(8, 16)[0], 60, 6);
  for (size_t i = 2; i < 5; ++i) {
    EXPECT_TRUE(has(inputError([&] { seq->frame(i); }), "cut.avi: cannot decode frame " + std::to_string(i)));
  }
  EXPECT_NEAR(seq->frame(1).at<cv::Vec3b>(8, 16)[0], 60, 6);  // reopened after the bad ones
  EXPECT_EQ(seq->frameLocation(3), (d / "cut.avi").string() + ": frame 3");
}

TEST(Video, FileThatIsNotAVideoIsOneInputError) {
  fs::path d = freshDir("video_bad");
  std::ofstream(d / "notes.txt") << "frame,x,y\n0,0,0\n";
  std::ofstream(d / "noise.avi") << std::string(5000, '\x55');
  for (const char* name : {"notes.txt", "noise.avi"}) {
    std::string m;
    // With CAP_ANY, GStreamer and the image-sequence backend print their failures.
    EXPECT_EQ(stderrOf([&] { m = inputError([&] { openVideo(d / name); }); }), "") << name;
    EXPECT_TRUE(has(m, (d / name).string() + ": cannot open video")) << name;
  }
}

TEST(Video, FrameSizeIsCheckedAgainstTheLimitAtOpen) {
  fs::path d = freshDir("video_limit");
  const fs::path clip = writeClip(d / "clip.avi");
  EXPECT_TRUE(has(inputError([&] { openVideo(clip, 511); }),
                  clip.string() + ": video frames are 32x16, more than the limit of 511 pixels"));
  EXPECT_EQ(openVideo(clip, 512)->size(), 5u);
}

TEST(ImageFolder, SymlinkLoopIsAnInputErrorNamingTheEntry) {
  fs::path d = freshDir("loop");
  cv::imwrite((d / "a.png").string(), cv::Mat(2, 2, CV_8UC1, cv::Scalar(5)));
  fs::create_symlink(d / "loop.png", d / "loop.png");  // points at itself
  EXPECT_TRUE(has(inputError([&] { openImageFolder(d); }), (d / "loop.png").string() + ": cannot read the file's status"));
  fs::remove(d / "loop.png");
  fs::create_symlink("b.png", d / "c.png");  // a two-step loop of images
  fs::create_symlink("c.png", d / "b.png");
  const std::string m = inputError([&] { openImageFolder(d); });
  EXPECT_TRUE(has(m, d.string() + "/b.png") || has(m, d.string() + "/c.png")) << m;
  EXPECT_TRUE(has(m, "cannot read the file's status"));
  fs::remove(d / "b.png");
  EXPECT_TRUE(has(inputError([&] { openImageFolder(d); }), (d / "c.png").string()));  // dangling: a missing image
  fs::remove(d / "c.png");
  // Entries not named like images are not looked at: a loop, an editor's dangling lock file.
  fs::create_symlink("loop_b", d / "loop_a");
  fs::create_symlink("loop_a", d / "loop_b");
  fs::create_symlink("nobody@host.1234", d / ".#notes.txt");
  EXPECT_EQ(openImageFolder(d)->size(), 1u);
}

TEST(ImageFolder, FolderThatCannotBeListedIsAnInputError) {
  if (::geteuid() == 0) GTEST_SKIP() << "running as root: a folder without read permission can still be listed";
  fs::path d = freshDir("locked");
  cv::imwrite((d / "a.png").string(), cv::Mat(2, 2, CV_8UC1, cv::Scalar(5)));
  fs::permissions(d, fs::perms::owner_exec);
  const std::string m = inputError([&] { openImageFolder(d); });
  fs::permissions(d, fs::perms::owner_all);
  EXPECT_TRUE(has(m, d.string() + ": cannot list image folder"));
}

TEST(ImageFolder, FrameLocationNamesTheFolder) {
  fs::path a = freshDir("where_ref"), b = freshDir("where_query");
  cv::imwrite((a / "0.png").string(), cv::Mat(2, 2, CV_8UC1, cv::Scalar(5)));
  cv::imwrite((b / "0.png").string(), cv::Mat(2, 2, CV_8UC1, cv::Scalar(7)));
  auto seq = concatenate(openImageFolder(a), openImageFolder(b));
  EXPECT_EQ(seq->frameName(1), "0.png");
  EXPECT_EQ(seq->frameLocation(0), (a / "0.png").string());
  EXPECT_EQ(seq->frameLocation(1), (b / "0.png").string());
}

TEST(ImageFolder, FramesFollowTheImageReaderRules) {
  fs::path d = freshDir("rules");
  cv::imwrite((d / "0.png").string(), cv::Mat(4, 5, CV_8UC4, cv::Scalar(1, 2, 3, 4)));
  cv::imwrite((d / "1.png").string(), cv::Mat(4, 5, CV_16UC1, cv::Scalar(1000)));
  auto seq = openImageFolder(d);
  EXPECT_EQ(seq->frame(0).type(), CV_8UC3);  // alpha dropped
  EXPECT_TRUE(has(inputError([&] { seq->frame(1); }), (d / "1.png").string() + ": only 8-bit images"));
  EXPECT_TRUE(has(inputError([&] { openImageFolder(d, 19)->frame(0); }), "more than the limit of 19 pixels"));
}

}  // namespace
}  // namespace ratvision::datasets
