#pragma once

// PNG plots drawn with OpenCV alone: precision/recall curves, view-cell
// activity (template against frame) and distance matrices.

#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "descriptors/descriptor.h"
#include "eval/metrics.h"
#include "eval/tune.h"
#include "matching/match.h"
#include "slam/experience_map.h"

namespace ratvision::eval {

/// One descriptor run's precision/recall curve.
struct Curve {
  std::string label;
  std::vector<PrPoint> points;  // ascending threshold (hence ascending recall)
  double auc = 0.0;
};

struct PlotSize {
  int width = 800;   // pixels, at least 200
  int height = 600;  // pixels, at least 150
};

/// All curves in one plot, recall against precision on [0, 1] axes, with a
/// legend of label and AUC. Each curve starts at (0, its first precision).
cv::Mat3b renderPrCurves(const std::vector<Curve>& curves, const PlotSize& size = {});

/// One run's recall@N, N = 1..kMaxRankN (NaN where not computed), and a
/// random ranking's on the same queries.
struct RecallCurve {
  std::string label;
  std::vector<double> recall;
  std::vector<double> chance;
};

/// recall@N against N for all runs in one plot, with the first run's chance
/// curve in grey; each curve stops at its first NaN.
cv::Mat3b renderRecallAtN(const std::vector<RecallCurve>& curves, const PlotSize& size = {});

/// Template id against frame, one dot per frame; new templates and matches in
/// two colours.
cv::Mat3b renderTemplates(const std::vector<matching::LearningEvent>& events,
                          const PlotSize& size = {});

/// Minimum over each block x block tile (the last tiles may be smaller),
/// skipping NaN; a tile of NaN only stays NaN.
cv::Mat1f blockMin(const cv::Mat1f& m, int block);

/// Where renderDistanceMatrix puts the matrix inside its image: larger sides
/// than max_side are block-min downsampled, small matrices are enlarged by an
/// integer factor.
cv::Rect distanceMatrixRect(int rows, int cols, int max_side = 2000);

/// Distances (rows queries, columns refs) colour-mapped from their finite
/// minimum (dark) to maximum (bright; +inf too), NaN (not eligible) grey,
/// with a colour bar.
cv::Mat3b renderDistanceMatrix(const cv::Mat1f& distances, int max_side = 2000);

/// The intermediate stages of a descriptor side by side, two per row, each
/// scaled to fit a 400 x 300 box (small images enlarged without smoothing)
/// under its name.
cv::Mat3b renderStages(const std::vector<descriptors::Stage>& stages);

/// The experience map: links as lines (loop-closure links in another
/// colour), experiences as dots, over `truth` (the ground-truth path already
/// aligned to the map, may be empty), x and y in metres at one scale.
cv::Mat3b renderExperienceMap(const std::vector<slam::Experience>& experiences, const std::vector<slam::Link>& links,
                              const std::vector<cv::Point2d>& truth, const PlotSize& size = {});

/// The best (highest) metric of the trials at each value of dimension `d`,
/// NaN where no trial at that value has one. `trials` are trial-log lines
/// {"params", "metrics"}; a trial whose value is not in the dimension is
/// left out.
std::vector<double> bestPerValue(const std::vector<SearchDimension>& dims, const std::vector<Json>& trials,
                                 const std::string& metric, size_t d);

/// Where renderTunePlot draws cell (r, c) of a rows x cols heat map.
cv::Rect tuneHeatMapCell(const PlotSize& size, int rows, int cols, int r, int c);

/// tune.png. Two dimensions: a heat map of the metric, rows the first
/// dimension's values (top down), columns the second's, colour-mapped from
/// the lowest (dark) to the highest metric (bright), grey where no trial
/// has one, the best cell framed in red. Otherwise one panel per dimension
/// (stacked, each of `size`): every trial a grey dot at its value, the best
/// per value joined by a line. Values are evenly spaced in the order of the
/// space, labelled with their values.
cv::Mat3b renderTunePlot(const std::vector<SearchDimension>& dims, const std::vector<Json>& trials,
                         const std::string& metric, const PlotSize& size = {});

/// Writes an image as PNG; throws an output error naming the file.
void writePng(const cv::Mat& image, const std::filesystem::path& path);

}  // namespace ratvision::eval
