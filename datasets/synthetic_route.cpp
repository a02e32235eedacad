// The route's centreline: straights joined by circular arcs.

#include <algorithm>
#include <cmath>

#include "datasets/synthetic_internal.h"

namespace ratvision::datasets::synth_detail {

namespace {

struct Point {
  double x, y;
};

// A closed polygon of waypoints turned into straights and arcs of radius r.
Route roundedPolygon(const std::vector<Point>& points, double r) {
  const size_t n = points.size();
  std::vector<double> dir_x(n), dir_y(n), seg_len(n), turn(n), cut(n);
  for (size_t i = 0; i < n; ++i) {
    const Point& a = points[i];
    const Point& b = points[(i + 1) % n];
    seg_len[i] = std::hypot(b.x - a.x, b.y - a.y);
    dir_x[i] = (b.x - a.x) / seg_len[i];
    dir_y[i] = (b.y - a.y) / seg_len[i];
  }
  for (size_t i = 0; i < n; ++i) {
    size_t prev = (i + n - 1) % n;
    double cross = dir_x[prev] * dir_y[i] - dir_y[prev] * dir_x[i];
    double dot = dir_x[prev] * dir_x[i] + dir_y[prev] * dir_y[i];
    turn[i] = std::atan2(cross, dot);
    cut[i] = r * std::tan(std::abs(turn[i]) / 2.0);
  }
  Route route;
  double s = 0.0;
  for (size_t i = 0; i < n; ++i) {
    size_t next = (i + 1) % n;
    Piece line;
    line.x = points[i].x + dir_x[i] * cut[i];
    line.y = points[i].y + dir_y[i] * cut[i];
    line.heading = std::atan2(dir_y[i], dir_x[i]);
    line.length = seg_len[i] - cut[i] - cut[next];
    line.start_s = s;
    s += line.length;
    route.pieces.push_back(line);
    if (std::abs(turn[next]) > 1e-9) {
      Piece arc;
      arc.x = points[next].x - dir_x[i] * cut[next];
      arc.y = points[next].y - dir_y[i] * cut[next];
      arc.heading = line.heading;
      arc.curvature = (turn[next] > 0 ? 1.0 : -1.0) / r;
      arc.length = r * std::abs(turn[next]);
      arc.start_s = s;
      s += arc.length;
      route.pieces.push_back(arc);
    }
  }
  route.length = s;
  return route;
}

}  // namespace

CentrePoint Route::at(double s) const {
  s = std::clamp(s, 0.0, length);
  auto it = std::upper_bound(pieces.begin(), pieces.end(), s, [](double value, const Piece& p) {
    return value < p.start_s;
  });
  const Piece& p = *(it == pieces.begin() ? it : it - 1);
  double t = s - p.start_s;
  CentrePoint out;
  out.curvature = p.curvature;
  if (p.curvature == 0.0) {
    out.x = p.x + t * std::cos(p.heading);
    out.y = p.y + t * std::sin(p.heading);
    out.heading = p.heading;
  } else {
    double h = p.heading + p.curvature * t;
    out.x = p.x + (std::sin(h) - std::sin(p.heading)) / p.curvature;
    out.y = p.y - (std::cos(h) - std::cos(p.heading)) / p.curvature;
    out.heading = h;
  }
  return out;
}

Route buildRoute(const SynthOptions& options, const GridMap& /*map*/) {
  const double w = gridLoopWidth(options), h = gridLoopHeight(options);
  if (options.layout == "loop") {  // the outer ring, counter-clockwise
    return roundedPolygon({{w / 2, -h}, {w, -h}, {w, h}, {0, h}, {0, -h}}, options.turn_radius);
  }
  // Figure of eight: along the middle corridor, the upper loop
  // counter-clockwise, the middle corridor again, the lower loop clockwise.
  return roundedPolygon(
      {{w / 2, 0}, {w, 0}, {w, h}, {0, h}, {0, 0}, {w, 0}, {w, -h}, {0, -h}, {0, 0}},
      options.turn_radius);
}

}  // namespace ratvision::datasets::synth_detail
