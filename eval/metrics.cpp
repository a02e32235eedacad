#include "eval/metrics.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <unordered_map>

#include "common/error.h"

namespace ratvision::eval {
namespace {

using matching::LearningEvent;
using matching::QueryMatches;

std::string queryName(uint32_t query) { return "retrieval query " + std::to_string(query); }

// Rejects matches that would silently skew the counts.
void checkMatches(const std::vector<QueryMatches>& matches, const datasets::GroundTruth& gt) {
  std::vector<bool> seen(gt.numQueries(), false);
  for (const QueryMatches& qm : matches) {
    if (qm.query >= gt.numQueries()) {
      throwInput(queryName(qm.query) + ": beyond the ground truth's " +
                 std::to_string(gt.numQueries()) + " queries");
    }
    if (seen[qm.query]) throwInput(queryName(qm.query) + ": listed twice");
    seen[qm.query] = true;
    if (qm.ref_end > gt.numRefs()) {
      throwInput(queryName(qm.query) + ": ref_end " + std::to_string(qm.ref_end) +
                 " beyond the ground truth's " + std::to_string(gt.numRefs()) + " refs");
    }
    for (size_t i = 0; i < qm.best.size(); ++i) {
      const matching::Match& m = qm.best[i];
      if (m.id >= qm.ref_end) {
        throwInput(queryName(qm.query) + ": match ref " + std::to_string(m.id) +
                   " outside the eligible refs [0, " + std::to_string(qm.ref_end) + ")");
      }
      if (std::isnan(m.error)) {
        throwInput(queryName(qm.query) + ": NaN distance at rank " + std::to_string(i + 1));
      }
      if (i > 0 && m.error < qm.best[i - 1].error) {
        throwInput(queryName(qm.query) + ": matches not in ascending distance at rank " +
                   std::to_string(i + 1));
      }
    }
  }
}

bool reachable(const QueryMatches& qm, const datasets::GroundTruth& gt) {
  return gt.hasRefBefore(qm.query, qm.ref_end);
}

bool topKHasTrue(const QueryMatches& qm, const datasets::GroundTruth& gt, size_t k) {
  const size_t n = std::min(k, qm.best.size());
  for (size_t i = 0; i < n; ++i) {
    if (gt.contains(qm.query, qm.best[i].id)) return true;
  }
  return false;
}

double ratio(size_t num, size_t den) {
  return den == 0 ? 0.0 : static_cast<double>(num) / static_cast<double>(den);
}

double recallAtKChecked(const std::vector<QueryMatches>& matches,
                        const datasets::GroundTruth& gt, size_t k) {
  size_t with_gt = 0;
  size_t hits = 0;
  for (const QueryMatches& qm : matches) {
    if (!reachable(qm, gt)) continue;
    ++with_gt;
    if (topKHasTrue(qm, gt, k)) ++hits;
  }
  return ratio(hits, with_gt);
}

}  // namespace

double prAuc(const std::vector<PrPoint>& curve) {
  if (curve.empty()) return 0.0;
  double area = 0.0;
  double prev_recall = 0.0;
  double prev_precision = curve.front().precision;
  for (const PrPoint& p : curve) {
    area += (p.recall - prev_recall) * 0.5 * (p.precision + prev_precision);
    prev_recall = p.recall;
    prev_precision = p.precision;
  }
  return area;
}

double recallAtK(const std::vector<QueryMatches>& matches, const datasets::GroundTruth& gt,
                 size_t k) {
  checkMatches(matches, gt);
  return recallAtKChecked(matches, gt, k);
}

RetrievalMetrics evaluateRetrieval(const std::vector<QueryMatches>& matches,
                                   const datasets::GroundTruth& gt, double threshold) {
  if (std::isnan(threshold)) throwConfig("retrieval threshold: NaN");
  checkMatches(matches, gt);

  RetrievalMetrics r;
  r.threshold = threshold;

  // (best distance, best is a true pair) of every query with candidates.
  std::vector<std::pair<double, bool>> preds;
  for (const QueryMatches& qm : matches) {
    if (reachable(qm, gt)) ++r.queries_with_gt;
    if (qm.best.empty()) continue;
    preds.emplace_back(qm.best[0].error, gt.contains(qm.query, qm.best[0].id));
  }
  r.queries = preds.size();
  std::sort(preds.begin(), preds.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });

  size_t tp = 0;
  size_t fp = 0;
  for (size_t i = 0; i < preds.size();) {
    const double d = preds[i].first;
    for (; i < preds.size() && preds[i].first == d; ++i) (preds[i].second ? tp : fp)++;
    PrPoint p{d, ratio(tp, tp + fp), ratio(tp, r.queries_with_gt)};
    r.curve.push_back(p);
    if (fp == 0) r.r_at_100p = std::max(r.r_at_100p, p.recall);
    if (p.precision + p.recall > 0.0) {
      r.max_f1 = std::max(r.max_f1, 2.0 * p.precision * p.recall / (p.precision + p.recall));
    }
  }
  r.auc = prAuc(r.curve);

  size_t tp_at = 0;
  size_t fp_at = 0;
  for (const auto& [d, correct] : preds) {
    if (d <= threshold) (correct ? tp_at : fp_at)++;
  }
  r.precision_at_threshold = ratio(tp_at, tp_at + fp_at);
  r.recall_at_threshold = ratio(tp_at, r.queries_with_gt);

  r.recall_at_1 = recallAtKChecked(matches, gt, 1);
  r.recall_at_5 = recallAtKChecked(matches, gt, 5);
  r.recall_at_10 = recallAtKChecked(matches, gt, 10);
  return r;
}

LearningMetrics evaluateLearning(const std::vector<LearningEvent>& events,
                                 const datasets::GroundTruth& gt, size_t min_gap,
                                 std::vector<LoopClaim>* claims) {
  // Frames ascend; a frame may be missing (skipped as undecodable), and a
  // missing frame is neither expected nor assigned to any template.
  size_t n = 0;  // frames 0..n-1 (the largest frame, even if out of order)
  for (const LearningEvent& e : events) n = std::max(n, e.frame + size_t{1});
  if (gt.numQueries() < n || gt.numRefs() < n) {
    throwInput("learning evaluation: " + std::to_string(n) +
               " frames but the ground truth covers " + std::to_string(gt.numQueries()) +
               " queries and " + std::to_string(gt.numRefs()) + " refs");
  }

  constexpr uint32_t kNone = UINT32_MAX;
  std::unordered_map<uint32_t, uint32_t> created;  // template id -> frame that created it
  std::vector<uint32_t> assigned(n, kNone);        // frame -> template id
  LearningMetrics m;
  for (size_t i = 0; i < events.size(); ++i) {
    const LearningEvent& e = events[i];
    const size_t t = e.frame;
    const std::string where = "learning event " + std::to_string(i);
    if (i > 0 && e.frame <= events[i - 1].frame) {
      throwInput(where + ": frame " + std::to_string(e.frame) + " does not follow frame " +
                 std::to_string(events[i - 1].frame));
    }
    // Refs r < ref_end lie more than min_gap frames before t.
    const uint32_t ref_end = t > min_gap ? static_cast<uint32_t>(t - min_gap) : 0;
    if (e.blank()) {  // no visual input: never a claim, but a missed loop if one was due
      if (gt.hasRefBefore(static_cast<uint32_t>(t), ref_end)) ++m.expected;
      continue;
    }
    assigned[t] = e.template_id;
    const auto it = created.find(e.template_id);
    if (e.is_new) {
      if (it != created.end()) {
        throwInput(where + ": new template " + std::to_string(e.template_id) +
                   " already created at frame " + std::to_string(it->second));
      }
      created.emplace(e.template_id, e.frame);
    } else if (it == created.end()) {
      throwInput(where + ": matches unknown template " + std::to_string(e.template_id));
    }

    const auto frame = static_cast<uint32_t>(t);
    if (gt.hasRefBefore(frame, ref_end)) ++m.expected;
    if (e.is_new || t - it->second <= min_gap) continue;  // no claim

    bool correct = false;
    for (uint32_t r : gt.refsOf(frame)) {
      if (r >= ref_end) break;
      if (assigned[r] == e.template_id) {
        correct = true;
        break;
      }
    }
    (correct ? m.tp : m.fp)++;
    if (claims) claims->push_back({frame, e.template_id, it->second, correct});
  }
  // A true claim always has a reachable pair, so it is one of the expected frames.
  m.fn = m.expected - m.tp;
  m.precision = ratio(m.tp, m.tp + m.fp);
  m.recall = ratio(m.tp, m.expected);
  m.templates = created.size();
  return m;
}

}  // namespace ratvision::eval
