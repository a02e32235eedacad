#include "odometry/odometry_sources.h"

#include <cmath>
#include <numbers>

#include "common/error.h"
#include "datasets/csv.h"

namespace ratvision::odometry {

std::vector<OdometryStep> loadOdometryCsv(const std::filesystem::path& path,
                                          size_t num_frames,
                                          double camera_hz) {
  using datasets::CsvRow;
  if (!(camera_hz > 0) || !std::isfinite(camera_hz)) {
    throwConfig(path.string() + ": camera_hz must be positive to read odometry, got " +
                std::to_string(camera_hz));
  }
  const std::vector<CsvRow> rows = datasets::readCsv(path);
  if (rows.empty()) throwInput(path.string() + ": no odometry rows");
  const size_t columns = rows.front().fields.size();
  if (columns != 3 && columns != 4) {
    throwInput(path.string() + ":" + std::to_string(rows.front().line) +
               ": expected 3 columns (frame,vtrans,vrot) or 4 (frame,x,y,theta), got " +
               std::to_string(columns));
  }
  const bool poses = columns == 4;
  const char* layout = poses ? "frame,x,y,theta" : "frame,vtrans,vrot";
  std::vector<OdometryStep> steps;
  std::vector<Pose2> track;
  for (size_t i = 0; i < rows.size(); ++i) {
    const CsvRow& row = rows[i];
    const std::string at = path.string() + ":" + std::to_string(row.line) + ": ";
    if (row.fields.size() != columns) {
      throwInput(at + "expected " + std::to_string(columns) + " columns (" + layout + ", as line " +
                 std::to_string(rows.front().line) + "), got " + std::to_string(row.fields.size()));
    }
    const size_t f = datasets::csvIndex(path, row, 0, num_frames, "frame");
    if (f != i) {
      if (f < i) {
        throwInput(at + "frame " + std::to_string(f) + " is given twice (lines " +
                   std::to_string(rows[f].line) + " and " + std::to_string(row.line) + ")");
      }
      throwInput(at + "frame " + std::to_string(f) + " where frame " + std::to_string(i) +
                 " was expected; give one row per frame 0.." + std::to_string(num_frames - 1) +
                 " in order");
    }
    if (poses) {
      track.push_back({datasets::csvNumber(path, row, 1),
                       datasets::csvNumber(path, row, 2),
                       datasets::csvNumber(path, row, 3)});
    } else {
      OdometryStep s{datasets::csvNumber(path, row, 1), datasets::csvNumber(path, row, 2)};
      steps.push_back(i == 0 ? OdometryStep{} : s);
    }
  }
  if (rows.size() < num_frames) {
    throwInput(path.string() + ": ends at line " + std::to_string(rows.back().line) +
               " after frame " + std::to_string(rows.size() - 1) + "; the sequence has " +
               std::to_string(num_frames) + " frames (one row per frame)");
  }
  if (!poses) return steps;
  steps = fromPoses(track, 1.0 / camera_hz);
  // Finite poses far apart (1e308 then -1e308) overflow when differentiated.
  for (size_t i = 1; i < steps.size(); ++i) {
    if (!std::isfinite(steps[i].vtrans) || !std::isfinite(steps[i].vrot)) {
      throwInput(path.string() + ":" + std::to_string(rows[i].line) + ": the motion from frame " +
                 std::to_string(i - 1) + " is not finite (vtrans " +
                 std::to_string(steps[i].vtrans) + " m/s, vrot " + std::to_string(steps[i].vrot) +
                 " rad/s)");
    }
  }
  return steps;
}

std::vector<OdometryStep> syntheticOdometry(const datasets::SyntheticWorld& world,
                                            double camera_hz) {
  if (!(camera_hz > 0) || !std::isfinite(camera_hz)) {
    throwConfig("synthetic odometry: camera_hz must be positive, got " + std::to_string(camera_hz));
  }
  return fromPoses(world.poses(), 1.0 / camera_hz);
}

void OdometryNoiseOptions::check(const std::string& where) const {
  checkRange(where, "vtrans_sigma", vtrans_sigma, 0.0, 1e6);
  checkRange(where, "vrot_sigma", vrot_sigma, 0.0, 1e6);
}

double NormalStream::next() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  constexpr double kScale = 1.0 / 9007199254740992.0;                     // 2^-53
  const double u1 = 1.0 - static_cast<double>(engine_() >> 11) * kScale;  // (0, 1]: log is finite
  const double u2 = static_cast<double>(engine_() >> 11) * kScale;        // [0, 1)
  const double r = std::sqrt(-2.0 * std::log(u1));
  const double a = 2.0 * std::numbers::pi * u2;
  spare_ = r * std::sin(a);
  has_spare_ = true;
  return r * std::cos(a);
}

std::vector<OdometryStep> addNoise(const std::vector<OdometryStep>& steps,
                                   const OdometryNoiseOptions& noise) {
  noise.check("odometry noise");
  std::vector<OdometryStep> out = steps;
  NormalStream normal(noise.seed);
  for (size_t i = 1; i < out.size(); ++i) {
    out[i].vtrans += noise.vtrans_sigma * normal.next();
    out[i].vrot += noise.vrot_sigma * normal.next();
  }
  return out;
}

}  // namespace ratvision::odometry
