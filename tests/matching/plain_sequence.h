#pragma once

// The sequence stage written plainly from OpenSeqSLAM's and OpenSeqSLAM2.0's
// rules (docs/sequence.md): the whole matrices, explicit bounds on every
// cell, the shift applied to every cell, no speed tricks. The reference of
// tests/matching/sequence_test.cpp and bench/bench_sequence.cpp.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <set>
#include <utility>
#include <vector>

#include "matching/sequence.h"

namespace ratvision::matching::testing {

using Columns = std::vector<std::vector<double>>;  // [query][reference], valid references only

struct PlainResult {
  std::vector<std::vector<std::pair<uint32_t, double>>> ranked;  // per query: (reference, error)
  std::vector<std::vector<int64_t>> trajectory;
};

inline std::vector<double> matlabColon(double a, double step, double b) {
  std::vector<double> v;
  for (int i = 0; a + i * step <= b + 1e-10 * step; ++i) v.push_back(a + i * step);
  return v;
}

// One trajectory: (query column offset, reference offset) per point, from the anchor.
using Path = std::vector<std::pair<int, int>>;

inline std::vector<Path> plainPaths(const SequenceOptions& o, bool one) {
  std::vector<Path> paths;
  if (o.method == "openseqslam") {
    // Columns start .. start + ds; the match is start + ds/2 (online: + ds).
    const int a = one ? o.ds : o.ds / 2;
    for (double move : matlabColon(o.vmin * o.ds, 1.0, o.vmax * o.ds)) {
      Path p;
      for (int k = 0; k <= o.ds; ++k) p.push_back({k - a, static_cast<int>(std::floor(k * (move / o.ds))) - a});
      paths.push_back(p);
    }
    return paths;
  }
  const int a = one ? o.ds - 1 : o.ds / 2;
  std::vector<double> unique;
  for (int st = static_cast<int>(std::round(-a * o.vmin)); st >= static_cast<int>(std::round(-a * o.vmax)); --st)
    unique.push_back(-static_cast<double>(st) / a);
  std::set<double> chosen;
  if (o.method == "traj") {
    for (double v : matlabColon(o.vmin, o.v_step, o.vmax)) {
      double best = unique[0];
      for (double u : unique)
        if (std::abs(u - v) < std::abs(best - v)) best = u;
      chosen.insert(best);
    }
  } else {
    chosen.insert(unique.begin(), unique.end());
  }
  for (double v : chosen) {
    Path p;
    for (int k = 0; k < o.ds; ++k) p.push_back({k - a, static_cast<int>(std::round((k - a) * v))});
    paths.push_back(p);
  }
  return paths;
}

inline PlainResult plainSequence(const SequenceOptions& o, const SequencePosing& pos, const Columns& d, size_t k) {
  const double inf = std::numeric_limits<double>::infinity();
  const size_t m = d.size();
  // Enhancement, cell by cell.
  Columns e(m);
  for (size_t j = 0; j < m; ++j) {
    const auto n = static_cast<long>(d[j].size());
    e[j].resize(d[j].size());
    for (long i = 0; i < n; ++i) {
      if (o.contrast_window == 0) {
        e[j][i] = d[j][i];
        continue;
      }
      const long a = std::max(0L, i - o.contrast_window / 2), b = std::min(n - 1, i + o.contrast_window / 2);
      double mean = 0.0;
      bool flat = true;  // all cells of the window equal: no contrast
      for (long t = a; t <= b; ++t) {
        mean += d[j][t];
        flat = flat && d[j][t] == d[j][a];
      }
      mean /= static_cast<double>(b - a + 1);
      double var = 0.0;
      for (long t = a; t <= b; ++t) var += (d[j][t] - mean) * (d[j][t] - mean);
      const double sd = b > a ? std::sqrt(var / static_cast<double>(b - a)) : 0.0;
      e[j][i] = !flat && sd > 0 ? (d[j][i] - mean) / sd : 0.0;
    }
  }
  const std::vector<Path> paths = plainPaths(o, pos.one_sequence);
  std::vector<double> min_upto(m, inf);  // the minimum of columns 0..j
  for (size_t j = 0; j < m; ++j) {
    min_upto[j] = j > 0 ? min_upto[j - 1] : inf;
    for (double x : e[j]) min_upto[j] = std::min(min_upto[j], x);
  }
  PlainResult out;
  out.ranked.resize(m);
  out.trajectory.resize(m);
  for (size_t q = 0; q < m; ++q) {
    // Every column of the trajectories inside the query columns?
    bool whole = true;
    for (const auto& [dc, dr] : paths[0]) whole = whole && static_cast<long>(q) + dc >= 0 && static_cast<long>(q) + dc < static_cast<long>(m);
    if (!whole) continue;
    // The shift: the minimum of the matrix (online: of the columns up to q).
    const double c = pos.one_sequence ? min_upto[q] : min_upto[m - 1];
    std::vector<long> best_raw;  // per trajectory point: its column's best reference by raw distance
    for (const auto& [dc, dr] : paths[0]) {
      const auto& col = d[q + dc];
      long b = -1;
      for (size_t i = 0; i < col.size(); ++i)
        if (b < 0 || col[i] < col[b]) b = static_cast<long>(i);
      bool flat = true;  // a column of equal distances has no best
      for (double x : col) flat = flat && x == col[0];
      best_raw.push_back(flat ? -1 : b);
    }
    const size_t n = d[q].size();
    std::vector<double> score(n, inf);
    std::vector<int> chosen(n, -1);
    for (size_t r = 0; r < n; ++r) {
      std::vector<int> in;  // trajectories inside the data
      for (size_t p = 0; p < paths.size(); ++p) {
        bool ok = true;
        for (const auto& [dc, dr] : paths[p]) {
          const long row = static_cast<long>(r) + dr;
          ok = ok && row >= 0 && row < static_cast<long>(d[q + dc].size());
        }
        if (ok) in.push_back(static_cast<int>(p));
      }
      if (o.method == "cone") {
        if (in.empty()) continue;
        int hits = 0;
        for (size_t t = 0; t < paths[0].size(); ++t) {
          bool hit = false;
          for (int p : in) hit = hit || static_cast<long>(r) + paths[p][t].second == best_raw[t];
          hits += hit;
        }
        score[r] = 1.0 - static_cast<double>(hits) / o.ds;
        chosen[r] = in[(in.size() + 1) / 2 - 1];
        continue;
      }
      for (int p : in) {
        if (o.method == "hybrid") {
          bool through = false;
          for (const auto& [dc, dr] : paths[p])
            for (long b : best_raw) through = through || static_cast<long>(r) + dr == b;
          if (!through) continue;
        }
        double sum = 0.0;
        for (const auto& [dc, dr] : paths[p]) sum += e[q + dc][r + dr] - c;
        if (sum < score[r]) {
          score[r] = sum;
          chosen[r] = p;
        }
      }
    }
    std::vector<uint32_t> order;
    for (size_t r = 0; r < n; ++r)
      if (std::isfinite(score[r])) order.push_back(static_cast<uint32_t>(r));
    if (order.empty()) continue;
    std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return score[a] < score[b]; });
    const uint32_t best = order[0];
    double rival = inf;
    for (size_t r = 0; r < n; ++r)
      if (std::abs(static_cast<long>(r) - static_cast<long>(best)) > o.uniqueness_window / 2) rival = std::min(rival, score[r]);
    for (size_t i = 0; i < std::min(k, order.size()); ++i) {
      const double err = std::isfinite(rival) && rival > 0 ? score[order[i]] / rival : 1.0;
      out.ranked[q].push_back({order[i], err});
    }
    for (const auto& [dc, dr] : paths[chosen[best]]) out.trajectory[q].push_back(static_cast<long>(best) + dr);
  }
  return out;
}

}  // namespace ratvision::matching::testing
