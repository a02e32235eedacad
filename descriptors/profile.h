#pragma once

// What the profile descriptors (intensity and FT saliency) share: the crop,
// the template grid, its normalisations and the shifted-SAD comparison.

#include <string>

#include "descriptors/descriptor.h"
#include "descriptors/preprocess.h"

namespace ratvision::descriptors {

/// Template grid options, named as OpenRatSLAM names them. Defaults: the
/// OpenRatSLAM St Lucia values, with the crop set to the whole frame.
struct ProfileOptions {
  int image_crop_x_min = 0;   // crop box left edge, pixels
  int image_crop_x_max = -1;  // crop box right edge (exclusive), pixels; -1 = image width
  int image_crop_y_min = 0;   // crop box top edge, pixels
  int image_crop_y_max = -1;  // crop box bottom edge (exclusive), pixels; -1 = image height
  int template_x_size = 60;   // template columns, cells
  int template_y_size = 10;   // template rows, cells
  double vt_normalisation = 0.4;  // global normalisation: target template mean; 0 = off
  bool profile_sum_normalisation = false;  // scale the template to sum to one
  int vt_patch_normalisation = 0;  // patch normalisation radius p, cells; 0 = off
  double vt_min_patch_normalisation_std = 0.0;  // below this window std a cell becomes 0.5
  int vt_shift_match = 5;     // columns shifted each way when comparing
  int vt_step_match = 1;      // shift step, columns
  bool vt_panoramic = false;  // compare at every circular shift (360 degree images)
  double vt_match_threshold = 0.085;  // match when the mean abs difference is <= this
  std::string vt_overlap = "central";  // columns compared at each shift (non-panoramic): "central"
                                       // X - 2s (OpenRatSLAM), "full" X - |shift| (Yu et al. eq. 3)

  template <class V>
  void visit(V& v) {
    v("image_crop_x_min", image_crop_x_min, "crop box left edge, pixels");
    v("image_crop_x_max", image_crop_x_max, "crop box right edge (exclusive), -1 = width");
    v("image_crop_y_min", image_crop_y_min, "crop box top edge, pixels");
    v("image_crop_y_max", image_crop_y_max, "crop box bottom edge (exclusive), -1 = height");
    v("template_x_size", template_x_size, "template columns");
    v("template_y_size", template_y_size, "template rows");
    v("vt_normalisation", vt_normalisation, "global normalisation target mean, 0 = off");
    v("profile_sum_normalisation", profile_sum_normalisation, "scale to sum one");
    v("vt_patch_normalisation", vt_patch_normalisation, "patch normalisation radius, 0 = off");
    v("vt_min_patch_normalisation_std", vt_min_patch_normalisation_std, "minimum window std");
    v("vt_shift_match", vt_shift_match, "columns shifted each way");
    v("vt_step_match", vt_step_match, "shift step, columns");
    v("vt_panoramic", vt_panoramic, "compare at every circular shift");
    v("vt_match_threshold", vt_match_threshold, "match threshold, mean abs difference");
    v("vt_overlap", vt_overlap, "\"central\" (X - 2s columns) or \"full\" (the whole overlap)");
  }
  void check(const std::string& where) const;
  /// The keys of comparison() and the threshold (Descriptor::matchingKeys).
  static std::vector<std::string> matchingKeys() {
    return {"vt_shift_match", "vt_step_match", "vt_panoramic", "vt_match_threshold", "vt_overlap"};
  }
  Crop crop() const { return {image_crop_x_min, image_crop_x_max, image_crop_y_min, image_crop_y_max}; }

  /// The crop box for images of this size; throws a config error naming the
  /// key when the crop or the template grid does not fit.
  cv::Rect cropBox(cv::Size size, const std::string& where) const;
  /// Applies the enabled normalisations (global or sum, then patch).
  void normalise(DenseDescriptor& d) const;
  ShiftedSad comparison() const;
};

/// A template drawn as an image, one block of pixels per cell, for display.
cv::Mat templateImage(const DenseDescriptor& d, int cell_pixels = 8);

/// A 1-D profile (the column means of a template) drawn as a bar chart.
cv::Mat profilePlot(const DenseDescriptor& d, int width = 480, int height = 160);

}  // namespace ratvision::descriptors
