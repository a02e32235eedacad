#include "odometry/visual_odometry.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>

#include "common/error.h"

namespace ratvision::odometry {
namespace {

// [x_min, x_max) x [y_min, y_max) of one crop, -1 for a max = the image edge.
cv::Rect resolveCrop(const char* prefix,
                     int x_min,
                     int x_max,
                     int y_min,
                     int y_max,
                     cv::Size size,
                     const std::string& where) {
  const std::string p = prefix;
  const std::string image = std::to_string(size.width) + "x" + std::to_string(size.height);
  auto fail = [&](const std::string& key, int value, const std::string& valid) {
    throwConfig(where + ": key '" + key + "' = " + std::to_string(value) +
                " lies outside the image (" + image + "; valid range " + valid + ")");
  };
  const int xmax = x_max < 0 ? size.width : x_max;
  const int ymax = y_max < 0 ? size.height : y_max;
  if (x_min >= size.width)
    fail(p + "_image_x_min", x_min, "[0, " + std::to_string(size.width - 1) + "]");
  if (y_min >= size.height)
    fail(p + "_image_y_min", y_min, "[0, " + std::to_string(size.height - 1) + "]");
  if (xmax > size.width || xmax <= x_min) {
    fail(p + "_image_x_max",
         xmax,
         "[" + std::to_string(x_min + 1) + ", " + std::to_string(size.width) + "] or -1");
  }
  if (ymax > size.height || ymax <= y_min) {
    fail(p + "_image_y_max",
         ymax,
         "[" + std::to_string(y_min + 1) + ", " + std::to_string(size.height) + "] or -1");
  }
  return {x_min, y_min, xmax - x_min, ymax - y_min};
}

void checkMax(const std::string& where, const char* key, int value) {
  if (value != -1 && value < 1) {
    throwConfig(where + ": key '" + key + "' = " + std::to_string(value) +
                " must be a right or bottom edge >= 1, or -1 for the image edge");
  }
}

}  // namespace

void VisualOdometryOptions::check(const std::string& where) const {
  constexpr int kBig = 1 << 20;
  checkRange(where, "vtrans_image_x_min", vtrans_image_x_min, 0, kBig);
  checkRange(where, "vtrans_image_y_min", vtrans_image_y_min, 0, kBig);
  checkRange(where, "vrot_image_x_min", vrot_image_x_min, 0, kBig);
  checkRange(where, "vrot_image_y_min", vrot_image_y_min, 0, kBig);
  checkMax(where, "vtrans_image_x_max", vtrans_image_x_max);
  checkMax(where, "vtrans_image_y_max", vtrans_image_y_max);
  checkMax(where, "vrot_image_x_max", vrot_image_x_max);
  checkMax(where, "vrot_image_y_max", vrot_image_y_max);
  auto ordered = [&](const char* min_key, int min, const char* max_key, int max) {
    if (max != -1 && max <= min) {
      throwConfig(where + ": key '" + max_key + "' = " + std::to_string(max) + " must exceed '" +
                  min_key + "' = " + std::to_string(min) + " (or be -1 for the image edge)");
    }
  };
  ordered("vtrans_image_x_min", vtrans_image_x_min, "vtrans_image_x_max", vtrans_image_x_max);
  ordered("vtrans_image_y_min", vtrans_image_y_min, "vtrans_image_y_max", vtrans_image_y_max);
  ordered("vrot_image_x_min", vrot_image_x_min, "vrot_image_x_max", vrot_image_x_max);
  ordered("vrot_image_y_min", vrot_image_y_min, "vrot_image_y_max", vrot_image_y_max);
  checkRange(where, "camera_fov_deg", camera_fov_deg, 1e-3, 360.0);
  checkRange(where, "camera_hz", camera_hz, 1e-3, 1e6);
  checkRange(where, "vtrans_scaling", vtrans_scaling, 0.0, 1e12);
  checkRange(where, "vtrans_max", vtrans_max, 0.0, 1e12);
  checkRange(where, "vrot_max_shift", vrot_max_shift, 1, kBig);
  checkRange(where, "vertical_search_px", vertical_search_px, 0, kBig);
  checkChoice(where, "vertical_reference", vertical_reference, {"aligned", "configured"});
  checkRange(where, "horizontal_deadband_px", horizontal_deadband_px, 0, kBig);
}

cv::Rect VisualOdometryOptions::vtransBox(cv::Size size, const std::string& where) const {
  cv::Rect box = resolveCrop("vtrans",
                             vtrans_image_x_min,
                             vtrans_image_x_max,
                             vtrans_image_y_min,
                             vtrans_image_y_max,
                             size,
                             where);
  if (box.width < vrot_max_shift) {
    throwConfig(
        where + ": the translation crop is " + std::to_string(box.width) +
        " columns wide, narrower than key 'vrot_max_shift' = " + std::to_string(vrot_max_shift) +
        " (image " + std::to_string(size.width) + "x" + std::to_string(size.height) + ")");
  }
  return box;
}

cv::Rect VisualOdometryOptions::vrotBox(cv::Size size, const std::string& where) const {
  cv::Rect box = resolveCrop(
      "vrot", vrot_image_x_min, vrot_image_x_max, vrot_image_y_min, vrot_image_y_max, size, where);
  if (box.width < vrot_max_shift) {
    throwConfig(
        where + ": the rotation crop is " + std::to_string(box.width) +
        " columns wide, narrower than key 'vrot_max_shift' = " + std::to_string(vrot_max_shift) +
        " (image " + std::to_string(size.width) + "x" + std::to_string(size.height) + ")");
  }
  return box;
}

ProfileShift bestShift(const std::vector<double>& cur,
                       const std::vector<double>& prev,
                       int max_shift) {
  const int n = static_cast<int>(cur.size());
  CV_Assert(prev.size() == cur.size() && max_shift >= 1 && max_shift <= n);
  // OpenRatSLAM's visual_odo, loop for loop: the sums run in the same order,
  // so the differences, and the ties among them, are the same to the bit.
  ProfileShift best{0, std::numeric_limits<double>::infinity()};
  for (int offset = 0; offset < max_shift; ++offset) {
    double cdiff = 0;
    for (int k = 0; k < n - offset; ++k) cdiff += std::fabs(cur[k] - prev[k + offset]);
    cdiff /= (1.0 * (n - offset));
    if (cdiff < best.difference) best = {-offset, cdiff};
  }
  for (int offset = 0; offset < max_shift; ++offset) {
    double cdiff = 0;
    for (int k = 0; k < n - offset; ++k) cdiff += std::fabs(cur[k + offset] - prev[k]);
    cdiff /= (1.0 * (n - offset));
    if (cdiff < best.difference) best = {offset, cdiff};
  }
  return best;
}

std::vector<double> columnProfile(const cv::Mat& image, const cv::Rect& box) {
  CV_Assert(image.depth() == CV_8U && (image.channels() == 1 || image.channels() == 3));
  CV_Assert((box & cv::Rect(0, 0, image.cols, image.rows)) == box && !box.empty());
  const int channels = image.channels();
  std::vector<uint32_t> sums(static_cast<size_t>(box.width), 0);
  for (int y = box.y; y < box.y + box.height; ++y) {
    const uint8_t* p = image.ptr<uint8_t>(y) + static_cast<size_t>(box.x) * channels;
    if (channels == 1) {
      for (int x = 0; x < box.width; ++x) sums[x] += p[x];
    } else {
      for (int x = 0; x < box.width; ++x) sums[x] += p[3 * x] + p[3 * x + 1] + p[3 * x + 2];
    }
  }
  // Integer sums are exact, so OpenRatSLAM's two divisions alone fix the value.
  std::vector<double> profile(sums.size());
  for (size_t x = 0; x < sums.size(); ++x) {
    double v = static_cast<double>(sums[x]);
    v /= 255.0 * channels;
    v /= box.height;
    profile[x] = v;
  }
  return profile;
}

std::vector<double> rowProfile(const cv::Mat& image, const cv::Rect& box) {
  CV_Assert(image.depth() == CV_8U && (image.channels() == 1 || image.channels() == 3));
  CV_Assert((box & cv::Rect(0, 0, image.cols, image.rows)) == box && !box.empty());
  const int channels = image.channels();
  const int n = box.width * channels;
  std::vector<double> profile(static_cast<size_t>(box.height));
  for (int y = 0; y < box.height; ++y) {
    const uint8_t* p = image.ptr<uint8_t>(box.y + y) + static_cast<size_t>(box.x) * channels;
    uint32_t s = 0;
    for (int i = 0; i < n; ++i) s += p[i];
    double v = static_cast<double>(s);
    v /= 255.0 * channels;
    v /= box.width;
    profile[static_cast<size_t>(y)] = v;
  }
  return profile;
}

VisualOdometry::VisualOdometry(const VisualOdometryOptions& options, std::string where)
    : options_(options), where_(std::move(where)) {
  options_.check(where_);
}

void VisualOdometry::checkImageSize(cv::Size size) const {
  options_.vtransBox(size, where_);
  options_.vrotBox(size, where_);
}

std::vector<double> VisualOdometry::profileOf(const cv::Mat& image,
                                              Crop& crop,
                                              int* vertical,
                                              std::vector<double>* reference) const {
  const cv::Rect& box = crop.box;
  *vertical = 0;
  if (!options_.vertical_align) {
    *reference = columnProfile(image, box);
    return *reference;
  }
  // Kyprou's vertical image shift: the row profile of a band R rows taller
  // each way (as far as the image goes), compared over the crop's full height
  // with the reference rows of the previous frame at each vertical shift v.
  const int r = options_.vertical_search_px;
  const int lo = std::max(0, box.y - r);
  const int hi = std::min(size_.height, box.y + box.height + r);
  const std::vector<double> rows = rowProfile(image, cv::Rect(box.x, lo, box.width, hi - lo));
  const size_t h = static_cast<size_t>(box.height);
  int v = 0;
  if (!crop.prev_rows.empty()) {
    double best = std::numeric_limits<double>::infinity();
    // 0, -1, +1, -2, +2, ...: with a strict '<' ties keep the smallest |v|.
    for (int i = 0; i <= 2 * r; ++i) {
      const int cand = (i % 2 == 1) ? -(i + 1) / 2 : i / 2;
      if (box.y + cand < lo || box.y + cand + box.height > hi) continue;
      const double* c = rows.data() + (box.y + cand - lo);
      double d = 0;
      for (size_t k = 0; k < h; ++k) d += std::fabs(c[k] - crop.prev_rows[k]);
      d /= static_cast<double>(h);
      if (d < best) {
        best = d;
        v = cand;
      }
    }
  }
  *vertical = v;
  std::vector<double> aligned =
      columnProfile(image, cv::Rect(box.x, box.y + v, box.width, box.height));
  // Kyprou: the aligned sub-image replaces the old one. "configured": the
  // next frame is aligned to this one's sub-image at the configured rows.
  const bool kyprou = options_.vertical_reference == "aligned";
  const auto first = rows.begin() + (box.y + (kyprou ? v : 0) - lo);
  crop.prev_rows.assign(first, first + static_cast<std::ptrdiff_t>(h));
  *reference = kyprou || v == 0 ? aligned : columnProfile(image, box);
  return aligned;
}

OdometryStep VisualOdometry::step(const cv::Mat& image) {
  if (image.empty() || image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3)) {
    throwInput(where_ + ": frame " + std::to_string(frames_) +
               ": expected a non-empty 8-bit grey or BGR image");
  }
  if (frames_ == 0) {
    vtrans_.box = options_.vtransBox(image.size(), where_);
    vrot_.box = options_.vrotBox(image.size(), where_);
    size_ = image.size();
    type_ = image.type();
  } else if (image.size() != size_ || image.type() != type_) {
    throwInput(where_ + ": frame " + std::to_string(frames_) + " is " + std::to_string(image.cols) +
               "x" + std::to_string(image.rows) + " with " + std::to_string(image.channels()) +
               " channel(s); the first frame was " + std::to_string(size_.width) + "x" +
               std::to_string(size_.height) + " with " + std::to_string(CV_MAT_CN(type_)) +
               " channel(s)");
  }
  VisualOdometryDetail d;
  std::vector<double> trans_next, rot_next;
  const std::vector<double> trans = profileOf(image, vtrans_, &d.vtrans_vertical, &trans_next);
  const std::vector<double> rot = profileOf(image, vrot_, &d.vrot_vertical, &rot_next);
  if (frames_ == 0) {  // the first frame is compared with itself
    vtrans_.prev_columns = trans;
    vrot_.prev_columns = rot;
  }
  const ProfileShift t = bestShift(trans, vtrans_.prev_columns, options_.vrot_max_shift);
  const ProfileShift r = bestShift(rot, vrot_.prev_columns, options_.vrot_max_shift);
  vtrans_.prev_columns = std::move(trans_next);
  vrot_.prev_columns = std::move(rot_next);
  ++frames_;
  d.vtrans_shift = t.shift;
  d.vtrans_difference = t.difference;
  d.vrot_shift = r.shift;
  d.vrot_difference = r.difference;
  detail_ = d;

  // Kyprou's eq. 3.21: a shift within the dead band is camera sway.
  const int shift = std::abs(r.shift) < options_.horizontal_deadband_px ? 0 : r.shift;
  OdometryStep out;
  // OpenRatSLAM's expression, in its order of operations.
  out.vrot =
      shift * options_.camera_fov_deg / size_.width * options_.camera_hz * std::numbers::pi / 180.0;
  out.vtrans = t.difference * options_.vtrans_scaling;
  if (out.vtrans > options_.vtrans_max) out.vtrans = options_.vtrans_max;
  return out;
}

}  // namespace ratvision::odometry
