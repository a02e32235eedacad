#include "eval/tune.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <numeric>
#include <random>
#include <set>
#include <unordered_map>

#include "common/error.h"
#include "common/file_io.h"

namespace ratvision::eval {
namespace {

// A computed range value at 12 significant digits: 0.02 + 5 * 0.02 is 0.12,
// not 0.12000000000000001, in the log, the ranking and best.json.
double tidy(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.12g", v);
  return std::strtod(buf, nullptr);
}

// A count as a message shows it: 1000000000000, not 1e+12; 1e+300 beyond 10^15.
std::string countText(long double n) {
  char buf[64];
  std::snprintf(buf, sizeof buf, n < 1e15L ? "%.0Lf" : "%.3Lg", n);
  return buf;
}

[[noreturn]] void tooMany(const std::string& where, long double n, const char* what) {
  throwConfig(where + ": " + countText(n) + " " + what + ", more than the limit of " + std::to_string(kMaxGrid) +
              " (a search space describes at most that many trials)");
}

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
  // Each branch counts its values from the description first: a count of
  // 1e12 is refused before a single value is made.
  if (log) {
    if (!range["log"].is_boolean() || !range["log"].get<bool>()) throwConfig(where + ": 'log' must be true");
    if (range.contains("step")) throwConfig(where + ": give 'step' or 'log' with 'count', not both");
    const double c = numberField(range, "count", where);
    if (c < 1 || c != std::floor(c)) throwConfig(where + ": 'count' must be a whole number >= 1, got " + detail::shortDump(range["count"]));
    if (c > static_cast<double>(kMaxGrid)) tooMany(where, c, "values");
    if (lo <= 0) throwConfig(where + ": a log range needs min > 0");
    const auto n = static_cast<size_t>(c);
    out.reserve(n);
    for (size_t i = 0; i < n; ++i) {
      const double v = n == 1 ? lo : std::exp(std::log(lo) + (std::log(hi) - std::log(lo)) * static_cast<double>(i) / static_cast<double>(n - 1));
      out.push_back(asOptionValue(i + 1 == n ? hi : tidy(v), like, where));
    }
  } else {
    if (range.contains("count")) throwConfig(where + ": 'count' goes with \"log\": true; use 'step'");
    const double step = numberField(range, "step", where);
    if (step == 0) throwConfig(where + ": 'step' is zero");
    if (step < 0) throwConfig(where + ": 'step' " + detail::shortDump(range["step"]) + " has the wrong sign (min <= max needs a positive step)");
    const long double n = std::floor(static_cast<long double>(hi - lo) / step + 1e-9L) + 1;  // inf for a tiny step: refused
    if (!(n <= static_cast<long double>(kMaxGrid))) tooMany(where, n, "values");
    out.reserve(static_cast<size_t>(n));
    for (size_t i = 0; i < static_cast<size_t>(n); ++i) {
      const double v = lo + static_cast<double>(i) * step;
      out.push_back(asOptionValue(std::abs(v - hi) <= 1e-9 * step ? hi : tidy(v), like, where));  // 0.1 + 2 * 0.1 is 0.3
    }
  }
  // Integer rounding of a log range can repeat a value: keep the first (a
  // set of the values seen, so a million values take a second, not hours).
  std::set<Json> seen;
  std::vector<Json> unique;
  for (Json& v : out)
    if (seen.insert(v).second) unique.push_back(std::move(v));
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
      std::set<Json> seen;
      for (const Json& v : value) {
        if (!sameType(v, *like)) throwConfig(at + ": " + detail::shortDump(v) + " is of the wrong type (the option is " + detail::shortDump(*like) + ")");
        Json typed = like->is_number_integer() ? Json(static_cast<int64_t>(v.get<double>())) : v;
        if (seen.insert(typed).second) d.values.push_back(typed);
      }
    } else if (value.is_object()) {
      d.values = rangeValues(value, *like, at);
    } else {
      throwConfig(at + ": expected a list or a range object, got " + detail::shortDump(value));
    }
    dims.push_back(std::move(d));
  }
  try {
    gridSize(dims);  // refuses grids too large to list
  } catch (const Error& e) {
    throwConfig(where + ": " + e.what());
  }
  return dims;
}

size_t gridSize(const std::vector<SearchDimension>& dims) {
  long double n = 1;
  std::string sizes;
  for (const auto& d : dims) {
    if (d.values.empty()) return 0;
    n *= static_cast<long double>(d.values.size());
    sizes += (sizes.empty() ? "" : " x ") + std::to_string(d.values.size()) + " " + abbreviate(d.key);
  }
  if (n > static_cast<long double>(kMaxGrid)) tooMany("search space: " + sizes, n, "trials");
  return static_cast<size_t>(n);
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

std::vector<size_t> randomIndices(const std::vector<SearchDimension>& dims, size_t count, uint64_t seed) {
  const size_t n = gridSize(dims);
  const size_t k = std::min(count, n);
  // The partial Fisher-Yates shuffle of 0..n-1 with the displaced positions
  // kept in a map: the same draw as over a list of n, in memory of k.
  std::unordered_map<size_t, size_t> moved;
  const auto at = [&](size_t p) {
    const auto it = moved.find(p);
    return it == moved.end() ? p : it->second;
  };
  std::mt19937_64 engine(seed);
  std::vector<size_t> out;
  out.reserve(k);
  for (size_t i = 0; i < k; ++i) {
    const size_t j = i + static_cast<size_t>(engine() % (n - i));
    const size_t vi = at(i), vj = at(j);
    moved[j] = vi;
    moved.erase(i);  // never read again
    out.push_back(vj);
  }
  return out;
}

std::vector<Trial> randomTrials(const std::vector<SearchDimension>& dims, size_t count, uint64_t seed) {
  std::vector<Trial> out;
  for (size_t i : randomIndices(dims, count, seed)) out.push_back(gridTrial(dims, i));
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

std::vector<size_t> shardOf(const std::vector<size_t>& indices, const Shard& shard) {
  std::vector<size_t> out;
  for (size_t p = shard.index - 1; p < indices.size(); p += shard.count) out.push_back(indices[p]);
  return out;
}

std::string shardText(const Shard& shard) { return std::to_string(shard.index) + "/" + std::to_string(shard.count); }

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

namespace {

// The checks of one trial log, each error naming "FILE:LINE".
class TrialLogReader {
 public:
  explicit TrialLogReader(const std::filesystem::path& path) : file_(path.string()) {}

  // The first line: {"shard": "i/N", "sweep": {...}}, "shard" optional.
  void readSweep(const Json& j, TrialLog& log) {
    if (!j.is_object() || !j.contains("sweep")) fail("the first line must be the sweep {\"sweep\": {...}}");
    for (const auto& [k, unused] : j.items())
      if (k != "sweep" && k != "shard") fail("unknown field '" + abbreviate(k) + "' in the sweep line (valid: shard, sweep)");
    if (const auto sh = j.find("shard"); sh != j.end()) {
      if (!sh->is_string()) fail("'shard' must be a string \"i/N\", got " + detail::shortDump(*sh));
      try {
        log.shard = shardText(parseShard(sh->get<std::string>()));
      } catch (const Error&) {
        fail("'shard' must be \"i/N\" with 1 <= i <= N, got " + detail::shortDump(*sh));
      }
    }
    const Json& s = j["sweep"];
    if (!s.is_object()) fail("'sweep' must be an object, got " + detail::shortDump(s));
    field(s, "descriptor", "a string", [](const Json& v) { return v.is_string(); });
    for (const char* k : {"base_options", "dataset"}) field(s, k, "an object", [](const Json& v) { return v.is_object(); });
    const auto& names = tuneMetricNames();
    field(s, "metric", "one of auc, r_at_100p, recall_at_1, max_f1, f1, precision, recall", [&](const Json& v) {
      return v.is_string() && std::find(names.begin(), names.end(), v.get<std::string>()) != names.end();
    });
    field(s, "mode", "\"retrieval\" or \"learning\"", [](const Json& v) { return v == "retrieval" || v == "learning"; });
    field(s, "strategy", "\"grid\" or \"random\"", [](const Json& v) { return v == "grid" || v == "random"; });
    // Written by every tune run; absent in hand-made logs.
    const auto optional = [&](const char* k, const char* want, bool (*ok)(const Json&)) {
      if (s.contains(k) && !s[k].is_null() && !ok(s[k])) fail("sweep field '" + std::string(k) + "' must be " + want + ", got " + detail::shortDump(s[k]));
    };
    optional("seed", "an unsigned integer or null", [](const Json& v) { return v.is_number_unsigned(); });
    optional("trials", "an unsigned integer or null", [](const Json& v) { return v.is_number_unsigned(); });
    optional("min_gap", "an integer or null", [](const Json& v) { return v.is_number_integer(); });
    optional("store", "a string or null", [](const Json& v) { return v.is_string(); });
    field(s, "space", "an object of option: [values]", [](const Json& v) { return v.is_object() && !v.empty(); });
    for (const auto& [key, values] : s["space"].items()) {
      const std::string at = "sweep space '" + abbreviate(key) + "'";
      if (!values.is_array() || values.empty()) fail(at + " must be a non-empty list of values, got " + detail::shortDump(values));
      for (const Json& v : values)
        if (!v.is_primitive() || v.is_null()) fail(at + ": " + detail::shortDump(v) + " is not an option value");
      if (!s["base_options"].contains(key)) fail(at + " is not an option of the sweep's base_options");
      log.dims.push_back({key, values.get<std::vector<Json>>()});
    }
    try {
      grid_ = gridSize(log.dims);
    } catch (const Error& e) {
      fail(std::string("the sweep's space: ") + e.what());
    }
    log.sweep = s;
  }

  // A trial line: {"trial": i, "params": grid point i, "metrics": {name: number or null}, "seconds": s}.
  void readTrial(const Json& j, const TrialLog& log) {
    if (!j.is_object()) fail("not a trial line {\"trial\", \"params\", \"metrics\", \"seconds\"}, got " + detail::shortDump(j));
    for (const auto& [k, unused] : j.items())
      if (k != "trial" && k != "params" && k != "metrics" && k != "seconds")
        fail("unknown field '" + abbreviate(k) + "' (a trial line has trial, params, metrics, seconds)");
    field(j, "trial", "an unsigned integer", [](const Json& v) { return v.is_number_unsigned(); });
    field(j, "params", "an object", [](const Json& v) { return v.is_object(); });
    field(j, "metrics", "an object", [](const Json& v) { return v.is_object(); });
    field(j, "seconds", "a number", [](const Json& v) { return v.is_number(); });
    const size_t index = j["trial"].get<size_t>();
    if (index >= grid_) fail("trial " + std::to_string(index) + " is outside the sweep's grid of " + std::to_string(grid_) + " points");
    const Json& params = j["params"];
    for (const auto& [k, unused] : params.items())
      if (!log.sweep["space"].contains(k)) fail("params '" + abbreviate(k) + "' is not a key of the sweep's space");
    const Trial point = gridTrial(log.dims, index);
    for (const auto& [k, want] : point.params.items()) {
      const auto got = params.find(k);
      if (got == params.end()) fail("params lack '" + abbreviate(k) + "' of the sweep's space");
      if (*got != want)
        fail("params are not grid point " + std::to_string(index) + " of the sweep's space: '" + abbreviate(k) + "' is " +
             detail::shortDump(*got) + ", the grid has " + detail::shortDump(want));
    }
    for (const auto& [k, v] : j["metrics"].items())
      if (!v.is_number() && !v.is_null()) fail("metrics '" + abbreviate(k) + "' must be a number or null, got " + detail::shortDump(v));
    const auto [it, added] = lines_.emplace(index, line_);
    if (!added) fail("trial " + std::to_string(index) + " is given twice (lines " + std::to_string(it->second) + " and " + std::to_string(line_) + ")");
  }

  std::string where() const { return file_ + ":" + std::to_string(line_); }
  void setLine(size_t line) { line_ = line; }
  [[noreturn]] void fail(const std::string& what) const { throwInput(where() + ": " + what); }

 private:
  template <class Ok>
  void field(const Json& j, const char* key, const std::string& want, Ok ok) const {
    const auto it = j.find(key);
    const std::string prefix = line_ == 1 ? "sweep field '" : "'";
    if (it == j.end()) fail("missing " + prefix + key + "'");
    if (!ok(*it)) fail(prefix + key + "' must be " + want + ", got " + detail::shortDump(*it));
  }

  std::string file_;
  size_t line_ = 0;
  size_t grid_ = 0;
  std::map<size_t, size_t> lines_;  // trial -> its line
};

}  // namespace

TrialLog readTrialLog(const std::filesystem::path& path) {
  TrialLog log;
  const std::string text = readTextFile(path);  // refuses folders, pipes and devices before reading
  if (text.empty()) throwInput(path.string() + ": empty (not even the sweep line; not a log `ratvision tune` wrote)");
  TrialLogReader reader(path);
  size_t pos = 0, line_no = 0;
  while (pos < text.size()) {
    reader.setLine(++line_no);
    const size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) {  // cut short: written up to a kill
      if (line_no == 1) reader.fail("the sweep line is cut short");
      log.dropped_partial = true;
      break;
    }
    const Json j = parseJson(text.substr(pos, nl - pos), reader.where(), ErrorKind::kInput);
    if (line_no == 1) {
      reader.readSweep(j, log);
    } else {
      reader.readTrial(j, log);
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
