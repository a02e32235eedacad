#include "descriptors/intensity_profile.h"

#include <opencv2/imgproc.hpp>

namespace ratvision::descriptors {

DenseDescriptor IntensityProfile::computeDense(const cv::Mat& image) const {
  const cv::Rect box = options_.cropBox(image.size(), name());
  DenseDescriptor d;
  d.rows = options_.template_y_size;
  d.cols = options_.template_x_size;
  d.values = blockMeans(image, box, d.cols, d.rows);
  options_.normalise(d);
  return d;
}

std::vector<Stage> IntensityProfile::stages(const cv::Mat& image) const {
  const cv::Rect box = options_.cropBox(image.size(), name());
  cv::Mat grey;
  if (image.channels() == 3) {
    // (R + G + B) / 3, as the descriptor sees it.
    cv::Mat sum;
    cv::transform(image(box), sum, cv::Matx13f(1.f / 3, 1.f / 3, 1.f / 3));
    grey = sum;
  } else {
    grey = image(box).clone();
  }
  const DenseDescriptor d = computeDense(image);
  return {{"cropped grey image", grey}, {"template", templateImage(d)}, {"column profile", profilePlot(d)}};
}

}  // namespace ratvision::descriptors
