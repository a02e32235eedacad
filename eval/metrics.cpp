#include "eval/metrics.h"

#include <algorithm>
#include <array>
#include <limits>
#include <random>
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

// Refs r < ref_end of a query's pairs: hard ones and soft-only ones.
struct Eligible {
  size_t hard = 0;
  size_t soft_only = 0;
};
Eligible eligiblePairs(const datasets::GroundTruth& gt, uint32_t query, uint32_t ref_end) {
  const auto before = [&](const std::vector<uint32_t>& refs) {
    return static_cast<size_t>(std::lower_bound(refs.begin(), refs.end(), ref_end) - refs.begin());
  };
  const size_t hard = before(gt.hardRefsOf(query));
  return {hard, before(gt.refsOf(query)) - hard};
}

double ratio(size_t num, size_t den) {
  return den == 0 ? 0.0 : static_cast<double>(num) / static_cast<double>(den);
}

// One query's ranking with its soft-only matches set aside.
struct QueryScore {
  bool reachable = false;  // a hard pair among the eligible refs
  bool has_best = false;
  double best_error = 0.0;
  bool best_true = false;
  size_t soft = 0;                              // soft-only matches set aside
  std::array<uint8_t, kMaxRankN> hits_within{};  // [N-1]: hard matches among the first N
};

QueryScore scoreQuery(const QueryMatches& qm, const datasets::GroundTruth& gt) {
  QueryScore s;
  s.reachable = gt.hasRefBefore(qm.query, qm.ref_end);
  size_t rank = 0;
  uint8_t hits = 0;
  for (const matching::Match& m : qm.best) {
    if (gt.isSoftOnly(qm.query, m.id)) {
      ++s.soft;
      continue;
    }
    const bool hard = gt.isHard(qm.query, m.id);
    if (rank == 0) {
      s.has_best = true;
      s.best_error = m.error;
      s.best_true = hard;
    }
    if (rank < kMaxRankN) {
      if (hard) ++hits;
      s.hits_within[rank] = hits;
    }
    ++rank;
  }
  for (; rank < kMaxRankN; ++rank) s.hits_within[rank] = hits;
  return s;
}

std::vector<QueryScore> scoreQueries(const std::vector<QueryMatches>& matches, const datasets::GroundTruth& gt) {
  std::vector<QueryScore> scores;
  scores.reserve(matches.size());
  for (const QueryMatches& qm : matches) scores.push_back(scoreQuery(qm, gt));
  return scores;
}

double recallWithin(const std::vector<QueryScore>& scores, size_t k) {
  size_t with_gt = 0;
  size_t hits = 0;
  for (const QueryScore& s : scores) {
    if (!s.reachable) continue;
    ++with_gt;
    if (s.hits_within[std::min(k, kMaxRankN) - 1] > 0) ++hits;
  }
  return ratio(hits, with_gt);
}

// The numbers of a PR curve made from (best distance, best is true) per query.
struct CurveSummary {
  std::vector<PrPoint> curve;
  double auc = 0.0;
  double r_at_100p = 0.0;
  double max_f1 = 0.0;
  double extended_precision = 0.0;
};

CurveSummary summarize(std::vector<std::pair<double, bool>> preds, size_t with_gt) {
  std::sort(preds.begin(), preds.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  CurveSummary c;
  size_t tp = 0;
  size_t fp = 0;
  for (size_t i = 0; i < preds.size();) {
    const double d = preds[i].first;
    for (; i < preds.size() && preds[i].first == d; ++i) (preds[i].second ? tp : fp)++;
    PrPoint p{d, ratio(tp, tp + fp), ratio(tp, with_gt)};
    c.curve.push_back(p);
    if (fp == 0) c.r_at_100p = std::max(c.r_at_100p, p.recall);
    if (p.precision + p.recall > 0.0) {
      c.max_f1 = std::max(c.max_f1, 2.0 * p.precision * p.recall / (p.precision + p.recall));
    }
  }
  c.auc = prAuc(c.curve);
  // VPR-Bench: the precision at the lowest recall, plus R@100P when that precision is 1.
  if (!c.curve.empty()) c.extended_precision = (c.curve.front().precision + c.r_at_100p) / 2.0;
  return c;
}

// A uniform double in [0, 1) from 53 bits of a 64-bit draw (the same on every platform).
double unitDraw(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

RetrievalChance retrievalChance(const std::vector<QueryMatches>& matches, const std::vector<QueryScore>& scores,
                                const datasets::GroundTruth& gt, size_t with_gt) {
  RetrievalChance c;
  c.recall_at_n.assign(kMaxRankN, 0.0);
  c.precision_at_n.assign(kMaxRankN, 0.0);
  std::vector<double> p_true;  // per query with a best: the chance that a random eligible ref is a hard pair
  for (size_t i = 0; i < matches.size(); ++i) {
    const Eligible e = eligiblePairs(gt, matches[i].query, matches[i].ref_end);
    const size_t n = matches[i].ref_end - e.soft_only;  // refs a random ranking draws from
    if (scores[i].has_best) p_true.push_back(ratio(e.hard, n));
    if (!scores[i].reachable) continue;
    // Recall@N of N refs drawn without replacement: 1 - C(n-h, N) / C(n, N).
    double miss = 1.0;
    for (size_t k = 0; k < kMaxRankN; ++k) {
      miss *= k < n ? static_cast<double>(n - e.hard - std::min(n - e.hard, k)) / static_cast<double>(n - k) : 0.0;
      c.recall_at_n[k] += 1.0 - miss;
      c.precision_at_n[k] += ratio(e.hard, n);
    }
  }
  for (size_t k = 0; k < kMaxRankN; ++k) {
    c.recall_at_n[k] = with_gt ? c.recall_at_n[k] / static_cast<double>(with_gt) : 0.0;
    c.precision_at_n[k] = with_gt ? c.precision_at_n[k] / static_cast<double>(with_gt) : 0.0;
  }
  c.recall_at_1 = c.recall_at_n[0];
  c.recall_at_5 = c.recall_at_n[4];
  c.recall_at_10 = c.recall_at_n[9];

  std::mt19937_64 rng(0x5eedc4a9ceULL);
  std::vector<std::pair<double, bool>> preds(p_true.size());
  for (size_t round = 0; round < kChanceRounds; ++round) {
    for (size_t i = 0; i < p_true.size(); ++i) {
      const double d = unitDraw(rng);
      preds[i] = {d, unitDraw(rng) < p_true[i]};
    }
    const CurveSummary s = summarize(preds, with_gt);
    c.auc += s.auc / kChanceRounds;
    c.r_at_100p += s.r_at_100p / kChanceRounds;
    c.max_f1 += s.max_f1 / kChanceRounds;
    c.extended_precision += s.extended_precision / kChanceRounds;
  }
  return c;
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

size_t maxSoftOnlyRefs(const datasets::GroundTruth& gt) {
  size_t most = 0;
  for (size_t q = 0; q < gt.numQueries(); ++q) {
    const auto query = static_cast<uint32_t>(q);
    most = std::max(most, gt.refsOf(query).size() - gt.hardRefsOf(query).size());
  }
  return most;
}

double recallAtK(const std::vector<QueryMatches>& matches, const datasets::GroundTruth& gt,
                 size_t k) {
  checkMatches(matches, gt);
  if (k == 0) return 0.0;
  if (k <= kMaxRankN) return recallWithin(scoreQueries(matches, gt), k);
  size_t with_gt = 0;
  size_t hits = 0;
  for (const QueryMatches& qm : matches) {
    if (!gt.hasRefBefore(qm.query, qm.ref_end)) continue;
    ++with_gt;
    size_t rank = 0;
    for (const matching::Match& m : qm.best) {
      if (gt.isSoftOnly(qm.query, m.id)) continue;
      if (rank++ == k) break;
      if (gt.isHard(qm.query, m.id)) {
        ++hits;
        break;
      }
    }
  }
  return ratio(hits, with_gt);
}

RetrievalMetrics evaluateRetrieval(const std::vector<QueryMatches>& matches,
                                   const datasets::GroundTruth& gt, double threshold, size_t ranks) {
  if (std::isnan(threshold)) throwConfig("retrieval threshold: NaN");
  checkMatches(matches, gt);
  const std::vector<QueryScore> scores = scoreQueries(matches, gt);

  RetrievalMetrics r;
  r.threshold = threshold;
  // (best distance, best is a hard pair) of every query with a candidate.
  std::vector<std::pair<double, bool>> preds;
  for (const QueryScore& s : scores) {
    if (s.reachable) ++r.queries_with_gt;
    r.soft_matches += s.soft;
    if (s.has_best) preds.emplace_back(s.best_error, s.best_true);
  }
  r.queries = preds.size();

  size_t tp_at = 0;
  size_t fp_at = 0;
  for (const auto& [d, correct] : preds) {
    if (d <= threshold) (correct ? tp_at : fp_at)++;
  }
  r.precision_at_threshold = ratio(tp_at, tp_at + fp_at);
  r.recall_at_threshold = ratio(tp_at, r.queries_with_gt);

  CurveSummary c = summarize(std::move(preds), r.queries_with_gt);
  r.curve = std::move(c.curve);
  r.auc = c.auc;
  r.r_at_100p = c.r_at_100p;
  r.max_f1 = c.max_f1;
  r.extended_precision = c.extended_precision;

  const double nan = std::numeric_limits<double>::quiet_NaN();
  r.recall_at_n.assign(kMaxRankN, nan);
  r.precision_at_n.assign(kMaxRankN, nan);
  for (size_t n = 1; n <= std::min(ranks, kMaxRankN); ++n) {
    r.recall_at_n[n - 1] = recallWithin(scores, n);
    double precision = 0.0;
    for (const QueryScore& s : scores) {
      if (s.reachable) precision += static_cast<double>(s.hits_within[n - 1]) / static_cast<double>(n);
    }
    r.precision_at_n[n - 1] = r.queries_with_gt ? precision / static_cast<double>(r.queries_with_gt) : 0.0;
  }
  r.recall_at_1 = r.recall_at_n[0];
  r.recall_at_5 = r.recall_at_n[4];
  r.recall_at_10 = r.recall_at_n[9];
  r.chance = retrievalChance(matches, scores, gt, r.queries_with_gt);
  return r;
}

LearningMetrics evaluateLearning(const std::vector<LearningEvent>& events,
                                 const datasets::GroundTruth& gt, size_t min_gap,
                                 std::vector<LoopClaim>* claims, size_t reference_frames) {
  // Frames ascend; a frame may be missing (skipped as undecodable), and a
  // missing frame is neither expected nor assigned to any template.
  size_t n = 0;  // frames 0..n-1 (the largest frame, even if out of order)
  for (const LearningEvent& e : events) n = std::max(n, e.frame + size_t{1});
  if (gt.numQueries() < n || gt.numRefs() < n) {
    throwInput("learning evaluation: " + std::to_string(n) +
               " frames but the ground truth covers " + std::to_string(gt.numQueries()) +
               " queries and " + std::to_string(gt.numRefs()) + " refs");
  }

  std::unordered_map<uint32_t, uint32_t> created;  // template id -> frame that created it
  LearningMetrics m;
  double chance_tp = 0.0;      // expected true claims if each claim named a random eligible frame's template
  double chance_scored = 0.0;  // expected claims not set aside as soft
  for (size_t i = 0; i < events.size(); ++i) {
    const LearningEvent& e = events[i];
    const std::string where = "learning event " + std::to_string(i);
    if (i > 0 && e.frame <= events[i - 1].frame) {
      throwInput(where + ": frame " + std::to_string(e.frame) + " does not follow frame " +
                 std::to_string(events[i - 1].frame));
    }
    const uint32_t t = e.frame;
    // Refs r < ref_end lie more than min_gap frames before t.
    const uint32_t ref_end = t > min_gap ? static_cast<uint32_t>(t - min_gap) : 0;
    const bool reference = t < reference_frames;
    if (!reference && gt.hasRefBefore(t, ref_end)) ++m.expected;
    if (e.blank()) continue;  // no visual input: never a claim, but a missed loop if one was due
    const auto it = created.find(e.template_id);
    if (e.is_new) {
      if (it != created.end()) {
        throwInput(where + ": new template " + std::to_string(e.template_id) +
                   " already created at frame " + std::to_string(it->second));
      }
      created.emplace(e.template_id, t);
      continue;
    }
    if (it == created.end()) throwInput(where + ": matches unknown template " + std::to_string(e.template_id));
    const uint32_t made_by = it->second;
    if (t - made_by <= min_gap) continue;  // within the gap: no claim

    ClaimVerdict verdict = ClaimVerdict::kFalse;
    if (reference) {
      verdict = ClaimVerdict::kReference;
      ++m.reference_claims;
    } else {
      if (gt.isHard(t, made_by)) {
        verdict = ClaimVerdict::kTrue;
        ++m.tp;
      } else if (gt.isSoftOnly(t, made_by)) {
        verdict = ClaimVerdict::kSoft;
        ++m.soft_claims;
      } else {
        ++m.fp;
      }
      const Eligible el = eligiblePairs(gt, t, ref_end);
      chance_tp += ratio(el.hard, ref_end);
      chance_scored += 1.0 - ratio(el.soft_only, ref_end);
    }
    if (claims) claims->push_back({t, e.template_id, made_by, verdict});
  }
  // A true claim always has a reachable hard pair, so it is one of the expected frames.
  m.fn = m.expected - m.tp;
  m.precision = ratio(m.tp, m.tp + m.fp);
  m.recall = ratio(m.tp, m.expected);
  m.chance_precision = chance_scored > 0.0 ? chance_tp / chance_scored : 0.0;
  m.chance_recall = m.expected ? chance_tp / static_cast<double>(m.expected) : 0.0;
  m.templates = created.size();
  return m;
}

}  // namespace ratvision::eval
