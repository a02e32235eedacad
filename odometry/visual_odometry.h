#pragma once

// RatSLAM's scanline visual odometry (OpenRatSLAM's visual_odometry.cpp,
// Milford and Wyeth 2008), with Kyprou's (2009) extension for a hand-held
// camera: vertical alignment of the sub-images and a horizontal dead band.
// docs/odometry.md describes the algorithm and which defaults follow whom.

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "common/options.h"
#include "odometry/odometry.h"

namespace ratvision::odometry {

/// Keys and defaults as OpenRatSLAM's VisualOdometry constructor, except the
/// crops (whole image by default; OpenRatSLAM's default is an uninitialised
/// image size) and the Kyprou options, which are off by default.
struct VisualOdometryOptions {
  int vtrans_image_x_min = 0;     // translation crop left edge, px
  int vtrans_image_x_max = -1;    // translation crop right edge (exclusive), px; -1 = image width
  int vtrans_image_y_min = 0;     // translation crop top edge, px
  int vtrans_image_y_max = -1;    // translation crop bottom edge (exclusive), px; -1 = height
  int vrot_image_x_min = 0;       // rotation crop left edge, px
  int vrot_image_x_max = -1;      // rotation crop right edge (exclusive), px; -1 = image width
  int vrot_image_y_min = 0;       // rotation crop top edge, px
  int vrot_image_y_max = -1;      // rotation crop bottom edge (exclusive), px; -1 = height
  double camera_fov_deg = 50.0;   // horizontal field of view of the whole image, degrees
  double camera_hz = 10.0;        // frame rate, Hz (dt = 1 / camera_hz)
  double vtrans_scaling = 100.0;  // speed per unit of profile difference, m/s
  double vtrans_max = 20.0;       // speed cap, m/s
  int vrot_max_shift = 40;        // OpenRatSLAM's slen: column shifts |s| < this are searched
  bool vertical_align = false;    // Kyprou: align each crop vertically first
  int vertical_search_px = 10;    // vertical shifts |v| <= this are searched, px
  // What a crop is aligned to: "aligned", the previous frame's aligned
  // sub-image (Kyprou), or "configured", its sub-image at the configured rows.
  std::string vertical_reference = "aligned";
  int horizontal_deadband_px = 0;  // Kyprou's bs: rotation shifts |s| < this count as 0, px

  template <class V>
  void visit(V& v) {
    v("vtrans_image_x_min", vtrans_image_x_min, "translation crop left edge, px");
    v("vtrans_image_x_max", vtrans_image_x_max, "translation crop right edge, -1 = width");
    v("vtrans_image_y_min", vtrans_image_y_min, "translation crop top edge, px");
    v("vtrans_image_y_max", vtrans_image_y_max, "translation crop bottom edge, -1 = height");
    v("vrot_image_x_min", vrot_image_x_min, "rotation crop left edge, px");
    v("vrot_image_x_max", vrot_image_x_max, "rotation crop right edge, -1 = width");
    v("vrot_image_y_min", vrot_image_y_min, "rotation crop top edge, px");
    v("vrot_image_y_max", vrot_image_y_max, "rotation crop bottom edge, -1 = height");
    v("camera_fov_deg", camera_fov_deg, "horizontal field of view of the image, degrees");
    v("camera_hz", camera_hz, "frame rate, Hz");
    v("vtrans_scaling", vtrans_scaling, "speed per unit of profile difference, m/s");
    v("vtrans_max", vtrans_max, "speed cap, m/s");
    v("vrot_max_shift", vrot_max_shift, "column shifts |s| < this are searched");
    v("vertical_align", vertical_align, "align crops vertically first (Kyprou 2009)");
    v("vertical_search_px", vertical_search_px, "vertical shifts |v| <= this are searched");
    v("vertical_reference", vertical_reference, "\"aligned\" (Kyprou) or \"configured\"");
    v("horizontal_deadband_px", horizontal_deadband_px, "rotation shifts |s| < this count as 0");
  }
  void check(const std::string& where) const;

  /// The crops for images of this size; a config error naming the key and
  /// the image size when a crop lies outside the image or is empty, or is
  /// narrower than vrot_max_shift (the search needs an overlap).
  cv::Rect vtransBox(cv::Size size, const std::string& where) const;
  cv::Rect vrotBox(cv::Size size, const std::string& where) const;
};

/// The best shift between two equally long profiles and its mean absolute
/// difference, as OpenRatSLAM's visual_odo: for offsets o = 0 .. max_shift-1,
/// first s = -o comparing cur[k] with prev[k + o], then s = +o comparing
/// cur[k + o] with prev[k], k over the overlap n - o; a candidate replaces
/// the best only when strictly lower, so ties keep the earlier one (smaller
/// |s|, negative first). s > 0: the content moved right (a left turn).
/// Needs max_shift >= 1 and max_shift <= n.
struct ProfileShift {
  int shift = 0;
  double difference = 0.0;
};
ProfileShift bestShift(const std::vector<double>& cur,
                       const std::vector<double>& prev,
                       int max_shift);

/// Means of grey / 255 of each column of `box` (a colour pixel's grey value
/// is (R + G + B) / 3), divided as OpenRatSLAM divides: sum / (255 *
/// channels) / rows. 8-bit grey or BGR.
std::vector<double> columnProfile(const cv::Mat& image, const cv::Rect& box);
/// The same for each row of `box`: sum / (255 * channels) / columns.
std::vector<double> rowProfile(const cv::Mat& image, const cv::Rect& box);

/// What one step found, for tests and diagnostics.
struct VisualOdometryDetail {
  int vrot_shift = 0;            // best column shift of the rotation crop, before the dead band
  double vrot_difference = 0;    // its mean absolute difference
  int vtrans_shift = 0;          // best column shift of the translation crop
  double vtrans_difference = 0;  // its mean absolute difference (speed / vtrans_scaling, uncapped)
  int vrot_vertical = 0;         // rows the rotation crop was moved by the vertical alignment
  int vtrans_vertical = 0;       // the same for the translation crop
};

class VisualOdometry {
 public:
  /// Throws a config error naming `where` and the key when the options fail check().
  explicit VisualOdometry(const VisualOdometryOptions& options,
                          std::string where = "visual_odometry");

  /// Motion from the previous frame to this one (8-bit grey or BGR). The
  /// first frame is compared with itself, so it gives zero motion. The first
  /// frame fixes the image size: a config error when a crop does not fit it,
  /// an input error when a later frame has another size or type.
  OdometryStep step(const cv::Mat& image);
  /// The config error step() would throw for images of this size, up front.
  void checkImageSize(cv::Size size) const;
  const VisualOdometryDetail& lastDetail() const { return detail_; }
  const VisualOdometryOptions& options() const { return options_; }
  /// Frames seen so far.
  size_t frames() const { return frames_; }

 private:
  // One crop's state: its box and the previous frame's profiles.
  struct Crop {
    cv::Rect box;
    std::vector<double> prev_columns;
    std::vector<double>
        prev_rows;  // reference rows of the vertical alignment (vertical_align only)
  };
  // The crop's column profile for this frame, after the vertical alignment;
  // sets *vertical to the rows moved and *reference to the column profile
  // the next frame is compared with.
  std::vector<double> profileOf(const cv::Mat& image,
                                Crop& crop,
                                int* vertical,
                                std::vector<double>* reference) const;

  VisualOdometryOptions options_;
  std::string where_;
  cv::Size size_;
  int type_ = -1;
  Crop vtrans_, vrot_;
  size_t frames_ = 0;
  VisualOdometryDetail detail_;
};

}  // namespace ratvision::odometry
