#include "descriptors/intensity_profile.h"

#include <limits>

#include "common/error.h"

namespace ratvision::descriptors {

void IntensityProfileOptions::check(const std::string& where) const {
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
  checkRange(where, "vt_patch_normalisation", vt_patch_normalisation, 0, 1024);
  checkRange(where, "vt_min_patch_normalisation_std", vt_min_patch_normalisation_std, 0.0, 1.0);
  checkRange(where, "vt_step_match", vt_step_match, 1, 4096);
  if (vt_panoramic) {
    checkRange(where, "vt_shift_match", vt_shift_match, 0, 4096);
  } else {
    // The central X - 2s columns must remain, and OpenRatSLAM's row loop
    // covers every row only while 3s < X.
    checkRange(where, "vt_shift_match", vt_shift_match, 0, (template_x_size - 1) / 3);
  }
  checkRange(where, "vt_match_threshold", vt_match_threshold, 0.0,
             std::numeric_limits<double>::max());
}

void IntensityProfile::checkImageSize(cv::Size size) const {
  const std::string where = "intensity_profile";
  cv::Rect box = options_.crop().resolve(size, where);
  if (box.width < options_.template_x_size)
    throwConfig(where + ": key 'template_x_size' = " + std::to_string(options_.template_x_size) +
                " exceeds the crop width " + std::to_string(box.width));
  if (box.height < options_.template_y_size)
    throwConfig(where + ": key 'template_y_size' = " + std::to_string(options_.template_y_size) +
                " exceeds the crop height " + std::to_string(box.height));
}

DenseDescriptor IntensityProfile::compute(const cv::Mat& image) const {
  checkImageSize(image.size());
  const cv::Rect box = options_.crop().resolve(image.size(), "intensity_profile");
  DenseDescriptor d;
  d.rows = options_.template_y_size;
  d.cols = options_.template_x_size;
  d.values = blockMeans(image, box, d.cols, d.rows);
  if (options_.vt_normalisation > 0) globalNormalise(d.values, options_.vt_normalisation);
  if (options_.profile_sum_normalisation) sumNormalise(d.values);
  if (options_.vt_patch_normalisation > 0) {
    patchNormalise(d.values, d.rows, d.cols, options_.vt_patch_normalisation,
                   options_.vt_min_patch_normalisation_std);
  }
  return d;
}

ShiftedSad IntensityProfile::comparison() const {
  ShiftedSad c;
  c.shift = options_.vt_shift_match;
  c.step = options_.vt_step_match;
  c.panoramic = options_.vt_panoramic;
  // A sum-normalised profile has cells near 1/X; 8/X leaves headroom for
  // bright columns before the 8-bit quantisation saturates.
  c.value_max = options_.profile_sum_normalisation ? std::min(1.0, 8.0 / options_.template_x_size) : 1.0;
  return c;
}

}  // namespace ratvision::descriptors
