// Ground truth from positions of two traversals: Berton's UTM file names and
// positions CSVs (metres or degrees).

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <sstream>
#include <numbers>
#include <unordered_map>

#include "common/error.h"
#include "common/file_io.h"
#include "datasets/csv.h"
#include "datasets/gt_formats.h"

namespace ratvision::datasets {
namespace {

constexpr double kEarthRadius = 6371008.8;  // metres, the mean radius (IUGG)

bool number(const std::string& s, double& out) {
  if (s.empty()) return false;
  auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && ptr == s.data() + s.size() && std::isfinite(out);
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// Clamped so that a far-off position (1e300 m) stays a valid integer; such cells only share a cell.
int64_t cellOf(double v, double size) { return static_cast<int64_t>(std::clamp(std::floor(v / size), -1e12, 1e12)); }
uint64_t key(int64_t cx, int64_t cy) { return (static_cast<uint64_t>(cx) << 32) ^ static_cast<uint64_t>(cy & 0xFFFFFFFF); }

}  // namespace

std::vector<Pose2> utmFromBertonNames(const std::vector<std::string>& files) {
  std::vector<Pose2> out(files.size());
  for (size_t i = 0; i < files.size(); ++i) {
    const std::string name = std::filesystem::path(files[i]).filename().string();
    // "@east@north@zone@letter@lat@lon@...@.jpg": fields 1 and 2 of the '@' split.
    const size_t a = name.find('@');
    const size_t b = a == std::string::npos ? a : name.find('@', a + 1);
    const size_t c = b == std::string::npos ? b : name.find('@', b + 1);
    if (a != 0 || c == std::string::npos || !number(name.substr(a + 1, b - a - 1), out[i].x) ||
        !number(name.substr(b + 1, c - b - 1), out[i].y)) {
      throwInput(abbreviate(files[i], 200) +
                 ": the file name has no UTM position (Berton's layout: @utm_east@utm_north@...@.jpg)");
    }
  }
  return out;
}

GroundTruth pairsWithinRadius(const std::vector<Pose2>& queries, const std::vector<Pose2>& refs, double radius) {
  GroundTruth gt(queries.size(), refs.size());
  // Refs in square cells of the radius: a query's pairs lie in its cell's 3 x 3 neighbourhood.
  std::unordered_map<uint64_t, std::vector<uint32_t>> grid;
  for (size_t r = 0; r < refs.size(); ++r) {
    grid[key(cellOf(refs[r].x, radius), cellOf(refs[r].y, radius))].push_back(static_cast<uint32_t>(r));
  }
  const double r2 = radius * radius;
  for (size_t q = 0; q < queries.size(); ++q) {
    const int64_t cx = cellOf(queries[q].x, radius), cy = cellOf(queries[q].y, radius);
    for (int64_t dx = -1; dx <= 1; ++dx) {
      for (int64_t dy = -1; dy <= 1; ++dy) {
        const auto it = grid.find(key(cx + dx, cy + dy));
        if (it == grid.end()) continue;
        for (uint32_t r : it->second) {
          const double ex = queries[q].x - refs[r].x, ey = queries[q].y - refs[r].y;
          if (ex * ex + ey * ey <= r2) gt.add(static_cast<uint32_t>(q), r);
        }
      }
    }
  }
  return gt;
}

bool hasLatLonHeader(const std::filesystem::path& path) {
  std::istringstream in(readTextFile(path));
  std::string line;
  while (std::getline(in, line)) {
    if (line.starts_with("\xEF\xBB\xBF")) line.erase(0, 3);
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    bool lat = false, lon = false;
    size_t start = 0;
    while (true) {
      const size_t comma = line.find(',', start);
      std::string f = line.substr(start, comma - start);
      f.erase(0, f.find_first_not_of(" \t\r"));
      f.erase(f.find_last_not_of(" \t\r") + 1);
      f = lower(f);
      lat = lat || f == "lat" || f == "latitude";
      lon = lon || f == "lon" || f == "lng" || f == "longitude";
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    return lat && lon;
  }
  return false;
}

TraversalPositions loadTraversalPositions(const std::filesystem::path& ref_file, size_t num_refs,
                                          const std::filesystem::path& query_file, size_t num_queries) {
  TraversalPositions t;
  t.refs = loadPositions(ref_file, num_refs);
  t.queries = loadPositions(query_file, num_queries);
  t.lat_lon = hasLatLonHeader(ref_file);
  if (t.lat_lon != hasLatLonHeader(query_file)) {
    const auto& deg = t.lat_lon ? ref_file : query_file;
    const auto& m = t.lat_lon ? query_file : ref_file;
    throwInput(m.string() + ": header does not name lat,lon but " + deg.string() +
               "'s does; give both traversals in degrees or both in metres");
  }
  if (!t.lat_lon) return t;
  double sum_lat = 0;
  auto check = [&](const std::vector<Pose2>& p, const std::filesystem::path& file) {
    for (size_t f = 0; f < p.size(); ++f) {
      // loadPositions put lat in x and lon in y.
      if (std::abs(p[f].x) > 90 || std::abs(p[f].y) > 180) {
        throwInput(file.string() + ": frame " + std::to_string(f) + ": lat " + std::to_string(p[f].x) + ", lon " +
                   std::to_string(p[f].y) + " is not a position in degrees (|lat| <= 90, |lon| <= 180)");
      }
      sum_lat += p[f].x;
    }
  };
  check(t.refs, ref_file);
  check(t.queries, query_file);
  const double lat0 = sum_lat / static_cast<double>(num_refs + num_queries) * std::numbers::pi / 180;
  const double k = kEarthRadius * std::numbers::pi / 180;
  auto project = [&](std::vector<Pose2>& p) {
    for (Pose2& v : p) v = {k * v.y * std::cos(lat0), k * v.x, 0.0};  // x east, y north
  };
  project(t.refs);
  project(t.queries);
  return t;
}

}  // namespace ratvision::datasets
