#include "descriptors/profile.h"

#include <algorithm>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "common/error.h"

namespace ratvision::descriptors {

void ProfileOptions::check(const std::string& where) const {
  constexpr int kBig = 1 << 20;
  checkRange(where, "image_crop_x_min", image_crop_x_min, 0, kBig);
  checkRange(where, "image_crop_x_max", image_crop_x_max, -1, kBig);
  checkRange(where, "image_crop_y_min", image_crop_y_min, 0, kBig);
  checkRange(where, "image_crop_y_max", image_crop_y_max, -1, kBig);
  if (image_crop_x_max >= 0 && image_crop_x_max <= image_crop_x_min)
    throwConfig(where + ": key 'image_crop_x_max' must exceed image_crop_x_min (or be -1)");
  if (image_crop_y_max >= 0 && image_crop_y_max <= image_crop_y_min)
    throwConfig(where + ": key 'image_crop_y_max' must exceed image_crop_y_min (or be -1)");
  checkRange(where, "template_x_size", template_x_size, 1, 4096);
  checkRange(where, "template_y_size", template_y_size, 1, 4096);
  checkRange(where, "vt_normalisation", vt_normalisation, 0.0, 1.0);
  if (vt_normalisation > 0 && profile_sum_normalisation)
    throwConfig(where + ": keys 'vt_normalisation' and 'profile_sum_normalisation' exclude each other");
  // A window wider than the grid both ways adds only more copies of the
  // clamped border cells, at a cost of (2p+1)^2 per cell.
  const int max_patch = (std::max(template_x_size, template_y_size) - 1) / 2;
  if (vt_patch_normalisation < 0 || vt_patch_normalisation > max_patch) {
    throwConfig(where + ": key 'vt_patch_normalisation' = " + std::to_string(vt_patch_normalisation) +
                " is out of range [0, " + std::to_string(max_patch) + "]: the window 2p+1 must not exceed the " +
                std::to_string(template_x_size) + "x" + std::to_string(template_y_size) + " template's larger side");
  }
  checkRange(where, "vt_min_patch_normalisation_std", vt_min_patch_normalisation_std, 0.0, 1.0);
  checkRange(where, "vt_step_match", vt_step_match, 1, 4096);
  if (vt_panoramic) {
    checkRange(where, "vt_shift_match", vt_shift_match, 0, 4096);
  } else {
    // The central X - 2s columns must remain (2s < X), as in OpenRatSLAM,
    // whose row loop then covers every row.
    checkRange(where, "vt_shift_match", vt_shift_match, 0, (template_x_size - 1) / 2);
  }
  checkRange(where, "vt_match_threshold", vt_match_threshold, 0.0,
             std::numeric_limits<double>::max());
  checkChoice(where, "vt_overlap", vt_overlap, {"central", "full"});
  if (vt_panoramic && vt_overlap == "full")
    throwConfig(where + ": key 'vt_overlap' = \"full\" has no meaning with vt_panoramic (every shift "
                "compares all columns)");
}

cv::Rect ProfileOptions::cropBox(cv::Size size, const std::string& where) const {
  cv::Rect box = crop().resolve(size, where);
  if (box.width < template_x_size)
    throwConfig(where + ": key 'template_x_size' = " + std::to_string(template_x_size) +
                " exceeds the crop width " + std::to_string(box.width));
  if (box.height < template_y_size)
    throwConfig(where + ": key 'template_y_size' = " + std::to_string(template_y_size) +
                " exceeds the crop height " + std::to_string(box.height));
  return box;
}

void ProfileOptions::normalise(DenseDescriptor& d) const {
  if (vt_normalisation > 0) globalNormalise(d.values, vt_normalisation);
  if (profile_sum_normalisation) sumNormalise(d.values);
  if (vt_patch_normalisation > 0) {
    patchNormalise(d.values, d.rows, d.cols, vt_patch_normalisation, vt_min_patch_normalisation_std);
  }
}

ShiftedSad ProfileOptions::comparison() const {
  ShiftedSad c;
  c.rows = template_y_size;
  c.cols = template_x_size;
  c.shift = vt_shift_match;
  c.step = vt_step_match;
  c.panoramic = vt_panoramic;
  c.full_overlap = vt_overlap == "full";
  // A sum-normalised profile has cells near 1/X; 8/X leaves headroom for
  // bright columns before the 8-bit quantisation saturates.
  c.value_max = profile_sum_normalisation ? std::min(1.0, 8.0 / template_x_size) : 1.0;
  return c;
}

cv::Mat templateImage(const DenseDescriptor& d, int cell_pixels) {
  cv::Mat1d m(d.rows, d.cols);
  for (int i = 0; i < d.rows * d.cols; ++i) m(i / d.cols, i % d.cols) = d.values[static_cast<size_t>(i)];
  double lo, hi;
  cv::minMaxLoc(m, &lo, &hi);
  cv::Mat u8;
  m.convertTo(u8, CV_8U, hi > lo ? 255.0 / (hi - lo) : 0.0, hi > lo ? -lo * 255.0 / (hi - lo) : 128.0);
  cv::Mat big;
  cv::resize(u8, big, cv::Size(d.cols * cell_pixels, d.rows * cell_pixels), 0, 0, cv::INTER_NEAREST);
  return big;
}

cv::Mat profilePlot(const DenseDescriptor& d, int width, int height) {
  std::vector<double> col(static_cast<size_t>(d.cols), 0.0);
  for (int y = 0; y < d.rows; ++y)
    for (int x = 0; x < d.cols; ++x) col[x] += d.values[static_cast<size_t>(y) * d.cols + x] / d.rows;
  const double hi = std::max(1e-12, *std::max_element(col.begin(), col.end()));
  cv::Mat3b img(height, width, cv::Vec3b(255, 255, 255));
  const double bar = static_cast<double>(width) / d.cols;
  for (int x = 0; x < d.cols; ++x) {
    const int top = height - 1 - static_cast<int>((height - 10) * col[x] / hi);
    cv::rectangle(img, cv::Point(static_cast<int>(x * bar), top),
                  cv::Point(static_cast<int>((x + 1) * bar) - 1, height - 1), cv::Scalar(180, 119, 31),
                  cv::FILLED);
  }
  return img;
}

}  // namespace ratvision::descriptors
