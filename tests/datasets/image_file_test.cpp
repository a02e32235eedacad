#include "datasets/image_file.h"

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <tuple>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "common/error.h"
#include "tests/datasets/input_error.h"
#include "tests/support/crafted_images.h"
#include "tests/support/shared_data.h"
#include "tests/support/temp_dir.h"

namespace ratvision::datasets {
namespace {
namespace fs = std::filesystem;
using ratvision::testing::claimedPng;
using ratvision::testing::has;
using ratvision::testing::inputError;
using ratvision::testing::pngChunk;
using ratvision::testing::stderrOf;
using ratvision::testing::tmpRoot;
using ratvision::testing::writeFile;

std::string encode(const cv::Mat& image, const std::string& ext) {
  std::vector<uchar> bytes;
  EXPECT_TRUE(cv::imencode(ext, image, bytes));
  return std::string(bytes.begin(), bytes.end());
}

// A small image with a different value in every pixel and channel.
cv::Mat pattern(int type) {
  cv::Mat image(12, 16, type);
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols * image.channels(); ++x) image.ptr<uint8_t>(y)[x] = static_cast<uint8_t>(7 * x + 13 * y);
  }
  return image;
}

TEST(ReadImage, ReadsEachFormatAs8BitBgrOrGrey) {
  const cv::Mat bgr = pattern(CV_8UC3), grey = pattern(CV_8UC1);
  for (const char* ext : {".png", ".bmp", ".ppm", ".tif"}) {
    const cv::Mat back = readImage(writeFile(std::string("bgr") + ext, encode(bgr, ext)));
    ASSERT_EQ(back.type(), CV_8UC3) << ext;
    EXPECT_EQ(cv::norm(back, bgr, cv::NORM_INF), 0.0) << ext;
  }
  for (const char* ext : {".png", ".pgm", ".bmp"}) {
    const cv::Mat back = readImage(writeFile(std::string("grey") + ext, encode(grey, ext)));
    ASSERT_EQ(back.type(), CV_8UC1) << ext;
    EXPECT_EQ(cv::norm(back, grey, cv::NORM_INF), 0.0) << ext;
  }
  const cv::Mat jpeg = readImage(writeFile("bgr.jpg", encode(bgr, ".jpg")));
  ASSERT_EQ(jpeg.type(), CV_8UC3);
  EXPECT_LT(cv::norm(jpeg, bgr, cv::NORM_L1) / static_cast<double>(bgr.total() * 3), 12.0);  // lossy
  // Progressive: several scans, with table segments between them.
  std::vector<uchar> progressive;
  ASSERT_TRUE(cv::imencode(".jpg", bgr, progressive, {cv::IMWRITE_JPEG_PROGRESSIVE, 1}));
  const cv::Mat back = readImage(writeFile("progressive.jpg", std::string(progressive.begin(), progressive.end())));
  EXPECT_LT(cv::norm(back, bgr, cv::NORM_L1) / static_cast<double>(bgr.total() * 3), 12.0);
}

TEST(ReadImage, DropsAlphaKeepingBgr) {
  const cv::Mat bgra(3, 5, CV_8UC4, cv::Scalar(10, 20, 30, 0));
  const cv::Mat back = readImage(writeFile("alpha.png", encode(bgra, ".png")));
  ASSERT_EQ(back.type(), CV_8UC3);
  EXPECT_EQ(back.at<cv::Vec3b>(2, 4), cv::Vec3b(10, 20, 30));
}

TEST(ReadImage, RefusesTruncatedPngAtEveryLength) {
  const std::string png = encode(pattern(CV_8UC3), ".png");
  for (size_t n : {size_t{8}, size_t{20}, size_t{33}, size_t{41}, png.size() / 2, png.size() - 12,
                   png.size() - 1}) {
    const fs::path p = writeFile("cut.png", png.substr(0, n));
    const std::string m = inputError([&] { readImage(p); });
    EXPECT_TRUE(has(m, p.string() + ": cannot decode image: PNG ")) << "length " << n;
  }
  EXPECT_TRUE(has(inputError([&] { readImage(writeFile("cut.png", png.substr(0, png.size() - 12))); }),
                  "no IEND chunk"));
  readImage(writeFile("whole.png", png));  // the uncut file is fine
}

TEST(ReadImage, RefusesPngWithWrongCrcOrNoIhdrFirst) {
  std::string png = encode(pattern(CV_8UC3), ".png");
  const size_t idat = png.find("IDAT");
  ASSERT_NE(idat, std::string::npos);
  png[idat + 6] = static_cast<char>(png[idat + 6] ^ 0x10);  // a data byte; the CRC now disagrees
  EXPECT_TRUE(has(inputError([&] { readImage(writeFile("crc.png", png)); }),
                  "crc.png: cannot decode image: PNG chunk at byte " + std::to_string(idat - 4) + " has a wrong CRC"));
  const std::string no_ihdr = std::string("\x89PNG\r\n\x1a\n", 8) + pngChunk("IEND", "");
  EXPECT_TRUE(has(inputError([&] { readImage(writeFile("noihdr.png", no_ihdr)); }), "does not start with one IHDR"));
}

TEST(ReadImage, CraftedPngIsValidAtSmallSizeAndRefusedFastWhenHuge) {
  // The same crafting at 1x1 decodes, so the refusal below is the size check.
  EXPECT_EQ(readImage(writeFile("one.png", claimedPng(1, 1))).total(), 1u);
  const fs::path p = writeFile("huge.png", claimedPng(20000, 20000));
  const auto t0 = std::chrono::steady_clock::now();
  const std::string m = inputError([&] { readImage(p); });
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_TRUE(has(m, p.string() + ": image is 20000x20000 (400000000 pixels), more than the limit of 25000000 pixels"));
  EXPECT_LT(seconds, 0.2);
}

TEST(ReadImage, HugeHeadersOfEveryFormatAreRefusedBeforeDecoding) {
  // Each header patched to claim 20000x20000 over a tiny file: decoding it
  // would either fail or allocate 1.2 GB; the header check refuses it first.
  std::string bmp = encode(pattern(CV_8UC3), ".bmp");
  const std::string le20000("\x20\x4E\x00\x00", 4);
  bmp.replace(18, 4, le20000);
  bmp.replace(22, 4, le20000);
  std::string jpg = encode(pattern(CV_8UC3), ".jpg");
  const size_t sof = jpg.find("\xFF\xC0");
  ASSERT_NE(sof, std::string::npos);
  jpg.replace(sof + 5, 4, std::string("\x4E\x20\x4E\x20", 4));
  const std::string pgm = "P5\n20000 20000\n255\n" + std::string(100, '\x7f');
  for (const auto& [name, bytes] : {std::pair<std::string, std::string>{"huge.bmp", bmp}, {"huge.jpg", jpg},
                                    {"huge.pgm", pgm}}) {
    const auto t0 = std::chrono::steady_clock::now();
    EXPECT_TRUE(has(inputError([&] { readImage(writeFile(name, bytes)); }),
                    name + ": image is 20000x20000 (400000000 pixels), more than the limit"));
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 0.2) << name;
  }
}

TEST(ReadImage, MaxPixelsIsTheLimitForEveryFormat) {
  for (const char* ext : {".png", ".jpg", ".bmp", ".ppm", ".tif"}) {
    const fs::path p = writeFile(std::string("limit") + ext, encode(pattern(CV_8UC3), ext));
    EXPECT_TRUE(has(inputError([&] { readImage(p, 191); }),
                    p.string() + ": image is 16x12 (192 pixels), more than the limit of 191 pixels"))
        << ext;
    EXPECT_EQ(readImage(p, 192).total(), 192u) << ext;
  }
}

TEST(ReadImage, RefusesJpegWithoutEndOfImage) {
  const std::string jpg = encode(pattern(CV_8UC3), ".jpg");
  ASSERT_EQ(jpg.substr(jpg.size() - 2), "\xFF\xD9");
  // Without EOI, libjpeg decodes with a warning only; here it is refused.
  const fs::path p = writeFile("noeoi.jpg", jpg.substr(0, jpg.size() - 2));
  EXPECT_TRUE(has(inputError([&] { readImage(p); }),
                  p.string() + ": cannot decode image: JPEG is truncated (no end-of-image marker)"));
  for (size_t n : {size_t{3}, size_t{4}, size_t{25}, size_t{200}, jpg.size() / 2, jpg.size() - 1}) {
    EXPECT_TRUE(has(inputError([&] { readImage(writeFile("cut.jpg", jpg.substr(0, n))); }),
                    "cut.jpg: cannot decode image: JPEG "))
        << "length " << n;
  }
}

TEST(ReadImage, JpegSegmentsAreWalkedByLength) {
  // An application segment holding FF D9 must not pass for the end of the
  // image: a file cut inside its entropy-coded data is still refused.
  const std::string jpg = encode(pattern(CV_8UC3), ".jpg");
  const std::string app1("\xFF\xE1\x00\x08\xFF\xD9\xFF\xD9xy", 10);
  const std::string with_app = jpg.substr(0, 2) + app1 + jpg.substr(2);
  EXPECT_EQ(readImage(writeFile("app.jpg", with_app)).type(), CV_8UC3);
  EXPECT_TRUE(has(inputError([&] { readImage(writeFile("app_cut.jpg", with_app.substr(0, with_app.size() - 40))); }),
                  "no end-of-image marker"));
  std::string long_segment = with_app;
  long_segment[4] = '\x7f';  // APP1 length 0x7f08 now runs past the end
  EXPECT_TRUE(has(inputError([&] { readImage(writeFile("app_long.jpg", long_segment)); }),
                  "app_long.jpg: cannot decode image: JPEG segment at byte 2 runs past the end of the file"));
}

TEST(ReadImage, RefusesTruncatedBmpAndPgmBeforeTheDecoderSeesThem) {
  // OpenCV refuses these too, but prints its exception to stderr; the header
  // check refuses them first, silently.
  const std::string bmp = encode(pattern(CV_8UC3), ".bmp");  // 54-byte header, then rows
  const std::string pgm = encode(pattern(CV_8UC1), ".pgm");  // "P5\n16 12\n255\n", then bytes
  const std::string pgm_header = "P5\n16 12\n255\n";
  ASSERT_EQ(pgm.substr(0, pgm_header.size()), pgm_header);
  const std::vector<std::tuple<std::string, std::string, size_t, std::string>> cases = {
      {"cut.bmp", bmp, 10, "BMP header is truncated"},
      {"cut.bmp", bmp, 30, "BMP header is truncated"},
      {"cut.bmp", bmp, 60, "BMP pixel data is truncated"},
      {"cut.bmp", bmp, bmp.size() - 1, "BMP pixel data is truncated"},
      {"cut.pgm", pgm, 4, "PNM header is truncated or not valid at byte 4"},
      {"cut.pgm", pgm, pgm_header.size() - 1, "PNM header is truncated"},
      {"cut.pgm", pgm, pgm_header.size(), "PNM pixel data is truncated"},
      {"cut.pgm", pgm, pgm.size() - 1, "PNM pixel data is truncated"},
  };
  for (const auto& [name, bytes, n, why] : cases) {
    const fs::path p = writeFile(name, bytes.substr(0, n));
    std::string m;
    EXPECT_EQ(stderrOf([&] { m = inputError([&] { readImage(p); }); }), "") << name << " " << n;
    EXPECT_TRUE(has(m, p.string() + ": cannot decode image: " + why)) << "length " << n;
  }
}

TEST(ReadImage, RefusesCutPngAndJpegSilently) {
  const std::string png = encode(pattern(CV_8UC3), ".png");
  const std::string jpg = encode(pattern(CV_8UC3), ".jpg");
  for (const auto& [name, bytes] : {std::pair<std::string, std::string>{"quiet.png", png.substr(0, png.size() / 2)},
                                    {"quiet.jpg", jpg.substr(0, jpg.size() - 2)},
                                    {"quiet2.jpg", jpg.substr(0, jpg.size() / 2)}}) {
    std::string m;
    EXPECT_EQ(stderrOf([&] { m = inputError([&] { readImage(writeFile(name, bytes)); }); }), "") << name;
    EXPECT_TRUE(has(m, name + ": cannot decode image: ")) << name;
  }
}

TEST(ReadImage, RefusesTruncatedOrNonDigitAsciiPgm) {
  std::vector<uchar> ascii;
  ASSERT_TRUE(cv::imencode(".pgm", pattern(CV_8UC1), ascii, {cv::IMWRITE_PXM_BINARY, 0}));
  const std::string pgm(ascii.begin(), ascii.end());
  ASSERT_EQ(pgm.substr(0, 3), "P2\n");
  EXPECT_EQ(cv::norm(readImage(writeFile("ascii.pgm", pgm)), pattern(CV_8UC1), cv::NORM_INF), 0.0);
  EXPECT_TRUE(has(inputError([&] { readImage(writeFile("ascii_cut.pgm", pgm.substr(0, pgm.size() - 20))); }),
                  "ascii_cut.pgm: cannot decode image: PNM pixel data is truncated"));
  std::string binary = pgm;
  binary[pgm.size() - 5] = '\x80';
  EXPECT_TRUE(has(inputError([&] { readImage(writeFile("ascii_bin.pgm", binary)); }),
                  "ascii_bin.pgm: cannot decode image: PNM sample data has a byte that is not a digit"));
}

TEST(ReadImage, RefusesImagesThatAreNot8Bit) {
  const cv::Mat deep(4, 6, CV_16UC1, cv::Scalar(1000));
  for (const char* ext : {".png", ".pgm", ".tif"}) {
    const fs::path p = writeFile(std::string("deep") + ext, encode(deep, ext));
    EXPECT_TRUE(has(inputError([&] { readImage(p); }),
                    p.string() + ": only 8-bit images are supported, this one has 16-bit samples"))
        << ext;
  }
  const fs::path f = writeFile("float.tif", encode(cv::Mat(4, 6, CV_32FC1, cv::Scalar(0.5)), ".tif"));
  EXPECT_TRUE(has(inputError([&] { readImage(f); }), "float.tif: only 8-bit images are supported"));
}

TEST(ReadImage, RefusesMissingEmptyAndUnknownFiles) {
  EXPECT_TRUE(has(inputError([&] { readImage(writeFile("text.png", "not an image")); }),
                  "text.png: cannot decode image: not a PNG, JPEG, BMP, PGM/PPM or TIFF file"));
  EXPECT_TRUE(has(inputError([&] { readImage(writeFile("empty.png", "")); }),
                  "empty.png: cannot decode image: the file is empty"));
  EXPECT_TRUE(has(inputError([&] { readImage("/nonexistent/a.png"); }), "/nonexistent/a.png: cannot read image"));
  EXPECT_TRUE(has(inputError([&] { readImage(tmpRoot()); }), tmpRoot().string()));
}

TEST(ReadImage, AcceptsEveryImageOfTheRealDatasets) {
  // Real camera JPEGs and PNGs written by other tools must pass the checks.
  const fs::path root = testing::sharedData();
  RATVISION_REQUIRE_SHARED_DATA(root);
  size_t n = 0;
  for (const char* folder : {"corridor-160x120/ref", "corridor-160x120/query", "nordland-64x32/summer",
                             "nordland-64x32/winter"}) {
    RATVISION_REQUIRE_SHARED_DATA(root / folder);
    for (const auto& entry : fs::directory_iterator(root / folder)) {
      const cv::Mat image = readImage(entry.path());
      EXPECT_EQ(image.depth(), CV_8U) << entry.path();
      ++n;
    }
  }
  EXPECT_GT(n, 0u) << "no images under " << root;
}

}  // namespace
}  // namespace ratvision::datasets
