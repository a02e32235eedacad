#include "datasets/sequence.h"

#include <algorithm>
#include <cctype>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "common/error.h"

namespace ratvision::datasets {
namespace fs = std::filesystem;

bool naturalLess(const std::string& a, const std::string& b) {
  size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    bool da = std::isdigit(static_cast<unsigned char>(a[i]));
    bool db = std::isdigit(static_cast<unsigned char>(b[j]));
    if (da && db) {
      size_t ie = i, je = j;
      while (ie < a.size() && std::isdigit(static_cast<unsigned char>(a[ie]))) ++ie;
      while (je < b.size() && std::isdigit(static_cast<unsigned char>(b[je]))) ++je;
      // Compare digit runs by value: strip leading zeros, then length, then text.
      size_t za = i, zb = j;
      while (za + 1 < ie && a[za] == '0') ++za;
      while (zb + 1 < je && b[zb] == '0') ++zb;
      if (ie - za != je - zb) return ie - za < je - zb;
      int c = a.compare(za, ie - za, b, zb, je - zb);
      if (c != 0) return c < 0;
      if (ie - i != je - j) return ie - i < je - j;  // fewer leading zeros first
      i = ie;
      j = je;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i;
      ++j;
    }
  }
  return a.size() - i < b.size() - j;
}

namespace {

bool isImageFile(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  static const char* kExts[] = {".png", ".jpg", ".jpeg", ".pgm", ".ppm", ".bmp", ".tif", ".tiff"};
  return std::any_of(std::begin(kExts), std::end(kExts), [&](const char* e) { return ext == e; });
}

class ImageFolderSequence : public Sequence {
 public:
  ImageFolderSequence(fs::path dir, std::vector<fs::path> files)
      : dir_(std::move(dir)), files_(std::move(files)) {}
  size_t size() const override { return files_.size(); }
  cv::Mat frame(size_t i) override {
    cv::Mat image = cv::imread(files_.at(i).string(), cv::IMREAD_UNCHANGED);
    if (image.empty()) throwInput(files_[i].string() + ": cannot decode image");
    if (image.depth() != CV_8U) {
      throwInput(files_[i].string() + ": only 8-bit images are supported");
    }
    if (image.channels() == 4) dropAlpha(image);
    return image;
  }
  std::string frameName(size_t i) const override { return files_.at(i).filename().string(); }
  std::string source() const override { return dir_.string(); }

 private:
  static void dropAlpha(cv::Mat& image) {
    cv::Mat bgr(image.rows, image.cols, CV_8UC3);
    int from_to[] = {0, 0, 1, 1, 2, 2};
    cv::mixChannels(&image, 1, &bgr, 1, from_to, 3);
    image = bgr;
  }
  fs::path dir_;
  std::vector<fs::path> files_;
};

class VideoSequence : public Sequence {
 public:
  explicit VideoSequence(fs::path path) : path_(std::move(path)) {
    open();
    double n = capture_.get(cv::CAP_PROP_FRAME_COUNT);
    if (n <= 0) throwInput(path_.string() + ": video reports no frames");
    size_ = static_cast<size_t>(n);
  }
  size_t size() const override { return size_; }
  cv::Mat frame(size_t i) override {
    if (i >= size_) throwInput(path_.string() + ": frame " + std::to_string(i) + " is beyond the video");
    if (i != next_) {
      if (i < next_) open();
      while (next_ < i) {  // decode forward; seeking is not exact in all codecs
        if (!capture_.grab()) throwInput(path_.string() + ": cannot decode frame " + std::to_string(next_));
        ++next_;
      }
    }
    cv::Mat image;
    if (!capture_.read(image) || image.empty()) {
      throwInput(path_.string() + ": cannot decode frame " + std::to_string(i));
    }
    ++next_;
    return image;
  }
  std::string frameName(size_t i) const override { return "frame " + std::to_string(i); }
  std::string source() const override { return path_.string(); }

 private:
  void open() {
    capture_.release();
    if (!capture_.open(path_.string())) throwInput(path_.string() + ": cannot open video");
    next_ = 0;
  }
  fs::path path_;
  cv::VideoCapture capture_;
  size_t size_ = 0;
  size_t next_ = 0;
};

class ConcatSequence : public Sequence {
 public:
  ConcatSequence(std::unique_ptr<Sequence> a, std::unique_ptr<Sequence> b)
      : a_(std::move(a)), b_(std::move(b)) {}
  size_t size() const override { return a_->size() + b_->size(); }
  cv::Mat frame(size_t i) override {
    return i < a_->size() ? a_->frame(i) : b_->frame(i - a_->size());
  }
  std::string frameName(size_t i) const override {
    return i < a_->size() ? a_->frameName(i) : b_->frameName(i - a_->size());
  }
  std::string source() const override { return a_->source() + " + " + b_->source(); }

 private:
  std::unique_ptr<Sequence> a_, b_;
};

}  // namespace

std::unique_ptr<Sequence> openImageFolder(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throwInput(dir.string() + ": image folder does not exist");
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.is_regular_file() && isImageFile(entry.path())) files.push_back(entry.path());
  }
  if (files.empty()) throwInput(dir.string() + ": image folder has no images (png, jpg, pgm, bmp, ...)");
  std::sort(files.begin(), files.end(), [](const fs::path& a, const fs::path& b) {
    return naturalLess(a.filename().string(), b.filename().string());
  });
  return std::make_unique<ImageFolderSequence>(dir, std::move(files));
}

std::unique_ptr<Sequence> openVideo(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throwInput(path.string() + ": video file does not exist");
  return std::make_unique<VideoSequence>(path);
}

std::unique_ptr<Sequence> concatenate(std::unique_ptr<Sequence> first,
                                      std::unique_ptr<Sequence> second) {
  return std::make_unique<ConcatSequence>(std::move(first), std::move(second));
}

}  // namespace ratvision::datasets
