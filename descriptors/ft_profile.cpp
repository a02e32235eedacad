#include "descriptors/ft_profile.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "descriptors/factories.h"

namespace ratvision::descriptors {
namespace {

// Achanta's high cut: the 5-tap binomial [1 4 6 4 1] / 16 (variance 1).
void binomialSmooth(const cv::Mat& src, cv::Mat& dst) {
  static const cv::Mat kernel = (cv::Mat_<float>(5, 1) << 1.f / 16, 4.f / 16, 6.f / 16, 4.f / 16, 1.f / 16);
  cv::sepFilter2D(src, dst, CV_32F, kernel, kernel, cv::Point(-1, -1), 0, cv::BORDER_REFLECT_101);
}

void gaussianSmooth(const cv::Mat& src, cv::Mat& dst, double sigma) {
  cv::GaussianBlur(src, dst, cv::Size(0, 0), sigma, sigma, cv::BORDER_REFLECT_101);
}

cv::Mat3f bgrToLab(const cv::Mat3f& bgr) {
  cv::Mat3f lab;
  cv::cvtColor(bgr, lab, cv::COLOR_BGR2Lab);
  return lab;
}

// 8-bit grey or BGR -> BGR float in [0, 1].
cv::Mat3f bgrFloat(const cv::Mat& image) {
  cv::Mat bgr8 = image;
  if (image.channels() == 1) cv::cvtColor(image, bgr8, cv::COLOR_GRAY2BGR);
  cv::Mat3f f;
  bgr8.convertTo(f, CV_32F, 1.0 / 255.0);
  return f;
}

void checkImageType(const cv::Mat& image, const std::string& where) {
  if (image.empty() || image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3)) {
    throwInput(where + ": expected a non-empty 8-bit grey or BGR image, got type " +
               cv::typeToString(image.type()) + " of " + std::to_string(image.cols) + "x" +
               std::to_string(image.rows));
  }
}

}  // namespace

void FtProfileOptions::check(const std::string& where) const {
  profile.check(where);
  checkChoice(where, "saliency_band", saliency_band, {"mean", "dog"});
  checkChoice(where, "smooth_space", smooth_space, {"lab", "rgb"});
  checkChoice(where, "saliency_normalisation", saliency_normalisation, {"lab", "max"});
  constexpr double kMaxSigma = 1000.0;
  if (!(dog_sigma_1 > 0.0) || dog_sigma_1 >= kMaxSigma)
    throwConfig(where + ": key 'dog_sigma_1' = " + Json(dog_sigma_1).dump() +
                " is out of range (0, 1000) pixels");
  if (!(dog_sigma_2 > dog_sigma_1) || dog_sigma_2 > kMaxSigma)
    throwConfig(where + ": key 'dog_sigma_2' = " + Json(dog_sigma_2).dump() +
                " is out of range (dog_sigma_1 = " + Json(dog_sigma_1).dump() +
                ", 1000] pixels: the low cut must be wider than the high cut");
  if (!(saliency_scale > 0.0) || saliency_scale > 1.0)
    throwConfig(where + ": key 'saliency_scale' = " + Json(saliency_scale).dump() +
                " is out of range (0, 1]");
  if (saliency_max_width != 0) {
    checkRange(where, "saliency_max_width", saliency_max_width, profile.template_x_size, 1 << 20);
  }
  if (!(saliency_lab_scale > 0.0) || !std::isfinite(saliency_lab_scale))
    throwConfig(where + ": key 'saliency_lab_scale' = " + Json(saliency_lab_scale).dump() +
                " is out of range (0, inf) Lab units");
}

cv::Size FtProfileOptions::mapSize(cv::Size crop, const std::string& where) const {
  // The profile is tiny: a large frame's saliency costs time, not accuracy.
  double scale = saliency_scale;
  if (saliency_max_width > 0 && crop.width * scale > saliency_max_width) {
    scale = static_cast<double>(saliency_max_width) / crop.width;
  }
  if (scale >= 1.0) return crop;
  const cv::Size s(std::max(1, cvRound(crop.width * scale)), std::max(1, cvRound(crop.height * scale)));
  if (s.width < profile.template_x_size || s.height < profile.template_y_size) {
    throwConfig(where + ": key 'saliency_scale' = " + Json(saliency_scale).dump() + " gives a " +
                std::to_string(s.width) + "x" + std::to_string(s.height) +
                " saliency map, smaller than the " + std::to_string(profile.template_x_size) + "x" +
                std::to_string(profile.template_y_size) + " template grid");
  }
  return s;
}

cv::Mat3f labImage(const cv::Mat& image) {
  checkImageType(image, "labImage");
  return bgrToLab(bgrFloat(image));
}

cv::Vec3d meanLab(const cv::Mat3f& lab) {
  const cv::Scalar m = cv::mean(lab);
  return {m[0], m[1], m[2]};
}

cv::Mat1f labDistance(const cv::Mat3f& lab, const cv::Vec3d& ref) {
  cv::Mat1f out(lab.size());
  const float r0 = static_cast<float>(ref[0]), r1 = static_cast<float>(ref[1]), r2 = static_cast<float>(ref[2]);
  for (int y = 0; y < lab.rows; ++y) {
    const float* p = lab.ptr<float>(y);
    float* o = out.ptr<float>(y);
    for (int x = 0; x < lab.cols; ++x) {
      const float d0 = p[3 * x] - r0, d1 = p[3 * x + 1] - r1, d2 = p[3 * x + 2] - r2;
      o[x] = std::sqrt(d0 * d0 + d1 * d1 + d2 * d2);
    }
  }
  return out;
}

cv::Mat1f labDistance(const cv::Mat3f& a, const cv::Mat3f& b) {
  CV_Assert(a.size() == b.size());
  cv::Mat1f out(a.size());
  for (int y = 0; y < a.rows; ++y) {
    const float* p = a.ptr<float>(y);
    const float* q = b.ptr<float>(y);
    float* o = out.ptr<float>(y);
    for (int x = 0; x < a.cols; ++x) {
      const float d0 = p[3 * x] - q[3 * x], d1 = p[3 * x + 1] - q[3 * x + 1], d2 = p[3 * x + 2] - q[3 * x + 2];
      o[x] = std::sqrt(d0 * d0 + d1 * d1 + d2 * d2);
    }
  }
  return out;
}

cv::Mat1f ftSaliency(const cv::Mat& image, const FtProfileOptions& o, const std::string& where) {
  checkImageType(image, where);
  const cv::Size size = o.mapSize(image.size(), where);
  cv::Mat small = image;
  if (size != image.size()) cv::resize(image, small, size, 0, 0, cv::INTER_AREA);
  const cv::Mat3f bgr = bgrFloat(small);
  const bool in_lab = o.smooth_space == "lab";
  const bool dog = o.saliency_band == "dog";
  // The unsmoothed Lab image is needed for smoothing in Lab or for the mean.
  const cv::Mat3f lab = in_lab || !dog ? bgrToLab(bgr) : cv::Mat3f();
  // Sigmas are in input pixels, so a reduced map keeps the same band.
  const double s1 = o.dog_sigma_1 * size.width / image.cols;
  const double s2 = o.dog_sigma_2 * size.width / image.cols;
  // Linear smoothing in Lab, or in sRGB followed by a conversion.
  auto smoothed = [&](auto&& smooth) {
    cv::Mat s;
    smooth(in_lab ? lab : bgr, s);
    return in_lab ? cv::Mat3f(s) : bgrToLab(cv::Mat3f(s));
  };
  if (dog) {
    const cv::Mat3f high = smoothed([&](const cv::Mat& a, cv::Mat& b) { gaussianSmooth(a, b, s1); });
    const cv::Mat3f low = smoothed([&](const cv::Mat& a, cv::Mat& b) { gaussianSmooth(a, b, s2); });
    return labDistance(high, low);
  }
  // The mean is taken over the unsmoothed image (Achanta 2009, eq. 2).
  return labDistance(smoothed(binomialSmooth), meanLab(lab));
}

void FtProfile::checkImageSize(cv::Size size) const {
  options_.mapSize(options_.profile.cropBox(size, name()).size(), name());
}

cv::Mat1f FtProfile::saliencyMap(const cv::Mat& image) const {
  checkImageType(image, name());
  const cv::Rect box = options_.profile.cropBox(image.size(), name());
  return ftSaliency(image(box), options_, name());
}

DenseDescriptor FtProfile::cells(const cv::Mat1f& map) const {
  DenseDescriptor d;
  d.rows = options_.profile.template_y_size;
  d.cols = options_.profile.template_x_size;
  d.values = areaMeans(map, d.cols, d.rows);
  if (options_.saliency_normalisation == "max") {
    double hi = 0;
    cv::minMaxLoc(map, nullptr, &hi);
    for (double& v : d.values) v = hi > 0 ? v / hi : 0.0;
  } else {
    for (double& v : d.values) v = std::min(1.0, v / options_.saliency_lab_scale);
  }
  options_.profile.normalise(d);
  return d;
}

DenseDescriptor FtProfile::computeDense(const cv::Mat& image) const { return cells(saliencyMap(image)); }

std::vector<Stage> FtProfile::stages(const cv::Mat& image) const {
  const cv::Mat1f map = saliencyMap(image);
  double hi = 0;
  cv::minMaxLoc(map, nullptr, &hi);
  cv::Mat shown;
  map.convertTo(shown, CV_8U, hi > 0 ? 255.0 / hi : 0.0);
  const DenseDescriptor d = cells(map);
  return {{"saliency map (scaled to its maximum)", shown},
          {"template", templateImage(d)},
          {"column profile", profilePlot(d)}};
}

std::unique_ptr<Descriptor> createFtProfile(const Json& options, const std::string& where) {
  return std::make_unique<FtProfile>(optionsFromJson<FtProfileOptions>(options, where));
}

}  // namespace ratvision::descriptors
