#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "common/error.h"
#include "datasets/sequence.h"

namespace ratvision::datasets {
namespace {
namespace fs = std::filesystem;

fs::path freshDir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("ratvision_seq_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(NaturalLess, OrdersDigitRunsByValue) {
  EXPECT_TRUE(naturalLess("img2.png", "img10.png"));
  EXPECT_FALSE(naturalLess("img10.png", "img2.png"));
  EXPECT_TRUE(naturalLess("a.png", "b.png"));
  EXPECT_TRUE(naturalLess("img9", "img09a"));
  EXPECT_TRUE(naturalLess("img2", "img02"));  // equal value: fewer zeros first
  EXPECT_FALSE(naturalLess("img2", "img2"));
  EXPECT_TRUE(naturalLess("img", "img1"));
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

}  // namespace
}  // namespace ratvision::datasets
