#include "datasets/sequence.h"

#include <algorithm>
#include <cctype>

#include <opencv2/videoio.hpp>
#include <opencv2/videoio/registry.hpp>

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
  ImageFolderSequence(fs::path dir, std::vector<fs::path> files, size_t max_pixels)
      : dir_(std::move(dir)), files_(std::move(files)), max_pixels_(max_pixels) {}
  size_t size() const override { return files_.size(); }
  cv::Mat frame(size_t i) override { return readImage(files_.at(i), max_pixels_); }
  std::string frameName(size_t i) const override { return files_.at(i).filename().string(); }
  std::string frameLocation(size_t i) const override { return files_.at(i).string(); }
  std::string source() const override { return dir_.string(); }

 private:
  fs::path dir_;
  std::vector<fs::path> files_;
  size_t max_pixels_;
};

class VideoSequence : public Sequence {
 public:
  VideoSequence(fs::path path, size_t max_pixels) : path_(std::move(path)), max_pixels_(max_pixels) {
    open();
    const double n = capture_.get(cv::CAP_PROP_FRAME_COUNT);
    if (!(n > 0)) throwInput(path_.string() + ": video reports no frames");
    size_ = static_cast<size_t>(n);
    const double w = capture_.get(cv::CAP_PROP_FRAME_WIDTH);
    const double h = capture_.get(cv::CAP_PROP_FRAME_HEIGHT);
    if (w * h > static_cast<double>(max_pixels_)) {
      throwInput(path_.string() + ": video frames are " + std::to_string(static_cast<long long>(w)) + "x" +
                 std::to_string(static_cast<long long>(h)) + ", more than the limit of " +
                 std::to_string(max_pixels_) + " pixels");
    }
  }
  size_t size() const override { return size_; }
  cv::Mat frame(size_t i) override {
    if (i >= size_) throwInput(path_.string() + ": frame " + std::to_string(i) + " is beyond the video");
    if (i < next_) open();
    // Decode forward (seeking is not exact in all codecs). A frame that fails
    // here is not the one asked for; if the stream is broken, reading i fails.
    for (; next_ < i; ++next_) capture_.grab();
    cv::Mat image;
    const bool ok = capture_.read(image);
    ++next_;  // this attempt used up frame i, good or bad: the next call tries i + 1
    if (!ok || image.empty()) throwInput(path_.string() + ": cannot decode frame " + std::to_string(i));
    if (image.total() > max_pixels_) {
      throwInput(path_.string() + ": frame " + std::to_string(i) + " has more than " +
                 std::to_string(max_pixels_) + " pixels");
    }
    return image;
  }
  std::string frameName(size_t i) const override { return "frame " + std::to_string(i); }
  std::string frameLocation(size_t i) const override { return path_.string() + ": frame " + std::to_string(i); }
  std::string source() const override { return path_.string(); }

 private:
  void open() {
    capture_.release();
    // An explicit backend: with CAP_ANY, a file that is not a video makes
    // GStreamer and the image-sequence reader print their failures.
    const int api = cv::videoio_registry::hasBackend(cv::CAP_FFMPEG) ? cv::CAP_FFMPEG : cv::CAP_ANY;
    if (!capture_.open(path_.string(), api)) {
      throwInput(path_.string() + ": cannot open video (not a video file, or no decoder for it)");
    }
    next_ = 0;
  }
  fs::path path_;
  size_t max_pixels_;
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
  std::string frameLocation(size_t i) const override {
    return i < a_->size() ? a_->frameLocation(i) : b_->frameLocation(i - a_->size());
  }
  std::string source() const override { return a_->source() + " + " + b_->source(); }

 private:
  std::unique_ptr<Sequence> a_, b_;
};

class RangeSequence : public Sequence {
 public:
  RangeSequence(std::unique_ptr<Sequence> inner, size_t begin, size_t end)
      : inner_(std::move(inner)), begin_(begin), end_(end) {}
  size_t size() const override { return end_ - begin_; }
  cv::Mat frame(size_t i) override { return inner_->frame(begin_ + i); }
  std::string frameName(size_t i) const override { return inner_->frameName(begin_ + i); }
  std::string frameLocation(size_t i) const override { return inner_->frameLocation(begin_ + i); }
  std::string source() const override {
    return inner_->source() + " [" + std::to_string(begin_) + ":" + std::to_string(end_) + "]";
  }

 private:
  std::unique_ptr<Sequence> inner_;
  size_t begin_, end_;
};

}  // namespace

std::unique_ptr<Sequence> openImageFolder(const fs::path& dir, size_t max_pixels) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throwInput(dir.string() + ": image folder does not exist");
  std::vector<fs::path> files;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    if (!isImageFile(it->path())) continue;  // a dangling editor lock file is none of our business
    std::error_code status_ec;
    const bool regular = it->is_regular_file(status_ec);
    if (status_ec) {
      throwInput(it->path().string() + ": cannot read the file's status (" + status_ec.message() + ")");
    }
    if (regular) files.push_back(it->path());
  }
  if (ec) throwInput(dir.string() + ": cannot list image folder (" + ec.message() + ")");
  if (files.empty()) throwInput(dir.string() + ": image folder has no images (png, jpg, pgm, bmp, ...)");
  std::sort(files.begin(), files.end(), [](const fs::path& a, const fs::path& b) {
    return naturalLess(a.filename().string(), b.filename().string());
  });
  return std::make_unique<ImageFolderSequence>(dir, std::move(files), max_pixels);
}

std::unique_ptr<Sequence> openVideo(const fs::path& path, size_t max_pixels) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throwInput(path.string() + ": video file does not exist");
  return std::make_unique<VideoSequence>(path, max_pixels);
}

std::unique_ptr<Sequence> frameRange(std::unique_ptr<Sequence> inner, size_t begin, size_t end) {
  if (!(begin < end && end <= inner->size())) {
    throwConfig("frames " + std::to_string(begin) + ":" + std::to_string(end) + " of " + inner->source() + ": not a range of its " +
                std::to_string(inner->size()) + " frames");
  }
  return std::make_unique<RangeSequence>(std::move(inner), begin, end);
}

std::unique_ptr<Sequence> concatenate(std::unique_ptr<Sequence> first,
                                      std::unique_ptr<Sequence> second) {
  return std::make_unique<ConcatSequence>(std::move(first), std::move(second));
}

}  // namespace ratvision::datasets
