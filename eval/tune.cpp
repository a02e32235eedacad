#include "eval/tune.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <numeric>
#include <random>
#include <sstream>

#include "common/error.h"

namespace ratvision::eval {
namespace {

// A computed range value at 12 significant digits: 0.02 + 5 * 0.02 is 0.12,
// not 0.12000000000000001, in the log, the ranking and best.json.
double tidy(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.12g", v);
  return std::strtod(buf, nullptr);
}

constexpr size_t kMaxGrid = 10'000'000;

std::string validKeys(const Json& options) {
  std::string list;
  for (const auto& [k, unused] : options.items()) list += (list.empty() ? "" : ", ") + k;
  return list;
}

// A number of the search space as a value of the option: integers stay
// integers (a config error when not whole), doubles are doubles.
Json asOptionValue(double v, const Json& like, const std::string& where) {
  if (like.is_number_integer()) {
    if (std::abs(v - std::round(v)) > 1e-9) {
      throwConfig(where + ": " + detail::shortDump(Json(v)) + " is not a whole number (the option is an integer)");
    }
    return Json(static_cast<int64_t>(std::llround(v)));
  }
  return Json(v);
}

double numberField(const Json& range, const char* name, const std::string& where) {
  const auto it = range.find(name);
  if (it == range.end()) throwConfig(where + ": missing '" + name + "'");
  if (!it->is_number()) throwConfig(where + ": '" + name + "' must be a number, got " + detail::shortDump(*it));
  const double v = it->get<double>();
  if (!std::isfinite(v)) throwConfig(where + ": '" + name + "' is not finite");
  return v;
}

std::vector<Json> rangeValues(const Json& range, const Json& like, const std::string& where) {
  if (!like.is_number()) throwConfig(where + ": a range needs a numeric option, this one is " + detail::shortDump(like));
  for (const auto& [k, unused] : range.items()) {
    if (k != "min" && k != "max" && k != "step" && k != "log" && k != "count") {
      throwConfig(where + ": unknown range key '" + abbreviate(k) + "'; valid keys: min, max, step, log, count");
    }
  }
  const double lo = numberField(range, "min", where), hi = numberField(range, "max", where);
  if (lo > hi) throwConfig(where + ": empty range (min " + detail::shortDump(Json(lo)) + " > max " + detail::shortDump(Json(hi)) + ")");
  std::vector<Json> out;
  const bool log = range.contains("log");
  if (log) {
    if (!range["log"].is_boolean() || !range["log"].get<bool>()) throwConfig(where + ": 'log' must be true");
    if (range.contains("step")) throwConfig(where + ": give 'step' or 'log' with 'count', not both");
    const double c = numberField(range, "count", where);
    if (c < 1 || c != std::floor(c)) throwConfig(where + ": 'count' must be a whole number >= 1, got " + detail::shortDump(range["count"]));
    if (lo <= 0) throwConfig(where + ": a log range needs min > 0");
    const auto n = static_cast<size_t>(c);
    for (size_t i = 0; i < n; ++i) {
      const double v = n == 1 ? lo : std::exp(std::log(lo) + (std::log(hi) - std::log(lo)) * static_cast<double>(i) / static_cast<double>(n - 1));
      out.push_back(asOptionValue(i + 1 == n ? hi : tidy(v), like, where));
    }
  } else {
    if (range.contains("count")) throwConfig(where + ": 'count' goes with \"log\": true; use 'step'");
    const double step = numberField(range, "step", where);
    if (step == 0) throwConfig(where + ": 'step' is zero");
    if (step < 0) throwConfig(where + ": 'step' " + detail::shortDump(range["step"]) + " has the wrong sign (min <= max needs a positive step)");
    const double n = std::floor((hi - lo) / step + 1e-9) + 1;
    if (n > static_cast<double>(kMaxGrid)) throwConfig(where + ": more than 10 million values");
    for (size_t i = 0; i < static_cast<size_t>(n); ++i) {
      const double v = lo + static_cast<double>(i) * step;
      out.push_back(asOptionValue(std::abs(v - hi) <= 1e-9 * step ? hi : tidy(v), like, where));  // 0.1 + 2 * 0.1 is 0.3
    }
  }
  // Integer rounding of a log range can repeat a value: keep the first.
  std::vector<Json> unique;
  for (const Json& v : out)
    if (std::find(unique.begin(), unique.end(), v) == unique.end()) unique.push_back(v);
  return unique;
}

bool sameType(const Json& v, const Json& like) {
  if (like.is_boolean()) return v.is_boolean();
  if (like.is_string()) return v.is_string();
  if (like.is_number_integer()) return v.is_number_integer() || (v.is_number_float() && v.get<double>() == std::floor(v.get<double>()));
  if (like.is_number()) return v.is_number();
  return v.type() == like.type();
}

}  // namespace

std::vector<SearchDimension> parseSearchSpace(const Json& space, const Json& options, const std::string& where) {
  if (!space.is_object()) throwConfig(where + ": expected a JSON object of option: values, got " + detail::shortDump(space));
  if (space.empty()) throwConfig(where + ": the search space is empty");
  std::vector<SearchDimension> dims;
  for (const auto& [key, value] : space.items()) {
    const std::string at = where + ": '" + abbreviate(key) + "'";
    const auto like = options.find(key);
    if (like == options.end()) throwConfig(where + ": unknown option '" + abbreviate(key) + "'; valid options: " + validKeys(options));
    SearchDimension d{key, {}};
    if (value.is_array()) {
      if (value.empty()) throwConfig(at + ": empty list");
      for (const Json& v : value) {
        if (!sameType(v, *like)) throwConfig(at + ": " + detail::shortDump(v) + " is of the wrong type (the option is " + detail::shortDump(*like) + ")");
        Json typed = like->is_number_integer() ? Json(static_cast<int64_t>(v.get<double>())) : v;
        if (std::find(d.values.begin(), d.values.end(), typed) == d.values.end()) d.values.push_back(typed);
      }
    } else if (value.is_object()) {
      d.values = rangeValues(value, *like, at);
    } else {
      throwConfig(at + ": expected a list or a range object, got " + detail::shortDump(value));
    }
    dims.push_back(std::move(d));
  }
  gridSize(dims);  // refuses grids too large to list
  return dims;
}

size_t gridSize(const std::vector<SearchDimension>& dims) {
  size_t n = 1;
  for (const auto& d : dims) {
    if (d.values.empty()) return 0;
    if (n > kMaxGrid / d.values.size()) throwConfig("search space: more than 10 million trials");
    n *= d.values.size();
  }
  return n;
}

Trial gridTrial(const std::vector<SearchDimension>& dims, size_t index) {
  Trial t;
  t.index = index;
  for (size_t i = dims.size(); i-- > 0;) {
    const size_t n = dims[i].values.size();
    t.params[dims[i].key] = dims[i].values[index % n];
    index /= n;
  }
  return t;
}

std::vector<Trial> gridTrials(const std::vector<SearchDimension>& dims) {
  std::vector<Trial> out;
  const size_t n = gridSize(dims);
  for (size_t i = 0; i < n; ++i) out.push_back(gridTrial(dims, i));
  return out;
}

std::vector<Trial> randomTrials(const std::vector<SearchDimension>& dims, size_t count, uint64_t seed) {
  const size_t n = gridSize(dims);
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), size_t{0});
  std::mt19937_64 engine(seed);
  const size_t k = std::min(count, n);
  std::vector<Trial> out;
  for (size_t i = 0; i < k; ++i) {
    const size_t j = i + static_cast<size_t>(engine() % (n - i));
    std::swap(order[i], order[j]);
    out.push_back(gridTrial(dims, order[i]));
  }
  return out;
}

Shard parseShard(const std::string& text) {
  const auto bad = [&] { throwConfig("--shard '" + abbreviate(text) + "': expected i/N with 1 <= i <= N (the i-th of N slices)"); };
  const size_t slash = text.find('/');
  if (slash == std::string::npos || slash == 0 || slash + 1 == text.size()) bad();
  const std::string a = text.substr(0, slash), b = text.substr(slash + 1);
  const auto digits = [](const std::string& s) {
    return s.size() <= 9 && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
  };
  if (!digits(a) || !digits(b)) bad();
  Shard s{std::stoul(a), std::stoul(b)};
  if (s.count == 0 || s.index == 0 || s.index > s.count) bad();
  return s;
}

std::vector<Trial> shardOf(const std::vector<Trial>& trials, const Shard& shard) {
  std::vector<Trial> out;
  for (size_t p = 0; p < trials.size(); ++p)
    if (p % shard.count == shard.index - 1) out.push_back(trials[p]);
  return out;
}

const std::vector<std::string>& tuneMetricNames() {
  static const std::vector<std::string> kNames = {"auc", "r_at_100p", "recall_at_1", "max_f1", "f1", "precision", "recall"};
  return kNames;
}

bool isLearningMetric(const std::string& metric) {
  return metric == "f1" || metric == "precision" || metric == "recall";
}

Json trialMetrics(const DescriptorResult& run, bool retrieval) {
  const LearningMetrics& l = run.learning;
  const double f1 = l.precision + l.recall > 0 ? 2 * l.precision * l.recall / (l.precision + l.recall) : 0.0;
  Json m = {{"f1", f1}, {"precision", l.precision}, {"recall", l.recall},
            {"tp", l.tp},  {"fp", l.fp},               {"fn", l.fn}, {"templates", l.templates}};
  const RetrievalMetrics& r = run.retrieval;
  m["auc"] = retrieval ? Json(r.auc) : Json(nullptr);
  m["r_at_100p"] = retrieval ? Json(r.r_at_100p) : Json(nullptr);
  m["recall_at_1"] = retrieval ? Json(r.recall_at_1) : Json(nullptr);
  m["max_f1"] = retrieval ? Json(r.max_f1) : Json(nullptr);
  return m;
}

TrialLog readTrialLog(const std::filesystem::path& path) {
  TrialLog log;
  std::ifstream in(path, std::ios::binary);
  if (!in) return log;
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  size_t pos = 0, line_no = 0;
  while (pos < text.size()) {
    ++line_no;
    const size_t nl = text.find('\n', pos);
    const std::string where = path.string() + ":" + std::to_string(line_no);
    if (nl == std::string::npos) {  // cut short: written up to a kill
      log.dropped_partial = true;
      break;
    }
    const std::string line = text.substr(pos, nl - pos);
    Json j;
    try {
      j = Json::parse(line);
    } catch (const Json::exception&) {
      throwInput(where + ": not a JSON line");
    }
    if (line_no == 1) {
      if (!j.is_object() || !j.contains("sweep")) throwInput(where + ": the first line must be the sweep {\"sweep\": ...}");
      log.sweep = j["sweep"];
    } else {
      if (!j.is_object() || !j.contains("trial") || !j["trial"].is_number_unsigned() || !j.contains("params") ||
          !j.contains("metrics")) {
        throwInput(where + ": not a trial line {\"trial\", \"params\", \"metrics\", \"seconds\"}");
      }
      log.trials.push_back(j);
    }
    pos = nl + 1;
    log.valid_bytes = pos;
  }
  return log;
}

std::string trialLine(const Trial& trial, const Json& metrics, double seconds) {
  return Json{{"trial", trial.index}, {"params", trial.params}, {"metrics", metrics}, {"seconds", seconds}}.dump();
}

}  // namespace ratvision::eval
