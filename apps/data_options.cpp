#include "apps/data_options.h"

#include <cctype>
#include <cstdio>
#include <ctime>
#include <numbers>

#include <opencv2/core/version.hpp>

#include "apps/commands.h"
#include "apps/console.h"
#include "common/error.h"
#include "common/file_io.h"
#include "datasets/gt_formats.h"
#include "descriptors/descriptor.h"
#include "descriptors/presets.h"
#include "matching/sad_kernels.h"
#include "matching/sequence.h"

namespace ratvision::apps {
namespace {

double headingTolerance(double deg) { return deg < 0 ? -1.0 : deg * std::numbers::pi / 180.0; }

// A whole number of at most 9 digits, or nullopt.
std::optional<size_t> frameIndex(const std::string& text) {
  if (text.empty() || text.size() > 9 || text.find_first_not_of("0123456789") != std::string::npos) return std::nullopt;
  return std::stoul(text);
}

// --frames "A:B" or "A:" as [A, B) of a sequence of n frames (B = n when omitted).
std::pair<size_t, size_t> frameSpan(const DataArgs& a, size_t n) {
  const std::string flag = "--" + a.prefix + "frames '" + abbreviate(a.frames) + "'";
  const size_t colon = a.frames.find(':');
  const auto begin = frameIndex(a.frames.substr(0, colon));
  const std::string tail = colon == std::string::npos ? "" : a.frames.substr(colon + 1);
  const auto end = tail.empty() ? std::optional<size_t>(n) : frameIndex(tail);
  if (colon == std::string::npos || !begin || !end) throwConfig(flag + ": expected A:B (frames A to B - 1) or A: (A to the end)");
  if (*begin >= *end) throwConfig(flag + ": an empty range");
  if (*end > n) throwConfig(flag + ": the data has " + std::to_string(n) + " frames");
  return {*begin, *end};
}

// What --gt FILE is for two traversals, by its extension (docs/ground-truth.md).
enum class GtFormat { kMatchList, kNpz, kDbStruct };
GtFormat gtFormat(const std::string& file) {
  std::string ext = std::filesystem::path(file).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".npz") return GtFormat::kNpz;
  if (ext == ".mat" || ext == ".db") return GtFormat::kDbStruct;
  return GtFormat::kMatchList;
}

std::vector<std::string> locations(const datasets::Sequence& s) {
  std::vector<std::string> out(s.size());
  for (size_t i = 0; i < s.size(); ++i) out[i] = s.frameLocation(i);
  return out;
}
std::vector<std::string> names(const datasets::Sequence& s) {
  std::vector<std::string> out(s.size());
  for (size_t i = 0; i < s.size(); ++i) out[i] = s.frameName(i);
  return out;
}

// Pairs from positions; none is an input error naming where the positions came from.
datasets::GroundTruth nearPairs(const std::vector<Pose2>& queries, const std::vector<Pose2>& refs, double radius,
                                const std::string& from) {
  datasets::GroundTruth gt = datasets::pairsWithinRadius(queries, refs, radius);
  if (gt.numPairs() == 0) throwInput(from + ": no query is within " + std::to_string(radius) + " m of a reference");
  return gt;
}

// Two traversals' ground truth and its results.json description.
std::pair<datasets::GroundTruth, Json> traversalGroundTruth(const DataArgs& a, const datasets::Sequence& ref,
                                                            const datasets::Sequence& query) {
  const double radius = a.gt_radius < 0 ? datasets::kFieldRadius : a.gt_radius;
  if (!a.berton.empty()) {
    const auto refs = datasets::utmFromBertonNames(locations(ref));
    const auto queries = datasets::utmFromBertonNames(locations(query));
    return {nearPairs(queries, refs, radius, a.berton),
            {{"from", "berton_utm"}, {"dir", a.berton}, {"radius_m", radius}}};
  }
  if (!a.gt_positions_ref.empty()) {
    const auto t = datasets::loadTraversalPositions(a.gt_positions_ref, ref.size(), a.gt_positions_query, query.size());
    return {nearPairs(t.queries, t.refs, radius, a.gt_positions_ref + " and " + a.gt_positions_query),
            {{"from", "positions"},
             {"ref_file", a.gt_positions_ref},
             {"query_file", a.gt_positions_query},
             {"units", t.lat_lon ? "degrees" : "metres"},
             {"radius_m", radius}}};
  }
  switch (gtFormat(a.gt)) {
    case GtFormat::kNpz:
      return {datasets::loadVprTutorialNpz(a.gt, query.size(), ref.size()), {{"from", "vpr_tutorial_npz"}, {"file", a.gt}}};
    case GtFormat::kDbStruct: {
      datasets::DbStructInfo info;
      auto gt = datasets::loadDbStruct(a.gt, names(ref), names(query), a.gt_radius, &info);
      return {std::move(gt),
              {{"from", "matlab_dbstruct"}, {"file", a.gt}, {"radius_m", info.radius},
               {"images_matched_by", info.matched_by_name ? "name" : "order"}}};
    }
    case GtFormat::kMatchList: break;
  }
  return {datasets::loadMatchList(a.gt, query.size(), ref.size()), {{"from", "match_list"}, {"file", a.gt}}};
}

}  // namespace

void addDataOptions(CLI::App* c, DataArgs& a, bool two_traversals) {
  const std::string p = "--" + a.prefix;
  if (two_traversals) {
    c->add_option(p + "ref", a.ref, "Reference traversal: image folder (needs --query and --gt)");
    c->add_option(p + "query", a.query, "Query traversal: image folder, matched against all references");
    c->add_option(p + "berton", a.berton, "Berton's layout: DIR/database and DIR/queries, @utm_east@utm_north@ names (sets the ground truth)");
  }
  c->add_option(p + "images", a.images, "One sequence: image folder, each frame matched against its past");
  c->add_option(p + "video", a.video, "One sequence from a video file");
  c->add_option(p + "gt", a.gt, two_traversals ? "Ground truth: match list CSV query,ref[,hard] (0-based), VPR_Tutorial .npz or dbStruct .mat"
                                               : "Ground-truth match list CSV later,earlier[,hard] (0-based)");
  c->add_option(p + "gt-positions", a.gt_positions, "Ground-truth positions CSV frame,x,y[,theta] (one sequence)");
  if (two_traversals) {
    c->add_option(p + "gt-positions-ref", a.gt_positions_ref, "Reference positions CSV frame,x,y (metres) or frame,lat,lon (degrees)");
    c->add_option(p + "gt-positions-query", a.gt_positions_query, "Query positions CSV, as --gt-positions-ref");
    c->add_option(p + "gt-ref-revisits", a.gt_ref_revisits,
                  "Revisits inside the reference traversal, CSV later,earlier[,hard]: learning mode scores its claims");
  }
  c->add_option(p + "gt-radius", a.gt_radius,
                "Radius of a true pair, metres (default 1.0 for one sequence, 25 for two traversals; synthetic 0.5)")
      ->check(positiveNumber(1e6));
  c->add_option(p + "gt-heading-deg", a.gt_heading_deg, "Revisit heading tolerance when theta is known, degrees (-1 = ignore)")
      ->capture_default_str()
      ->check(headingDegrees());
  c->add_option(p + "synth-config", a.synth_config, "Synthetic world options JSON (default data only)");
  c->add_option(p + "name", a.name, "The dataset's name in tables and reports (default: from its folders)");
  c->add_option(p + "min-gap", a.min_gap, "Frames: frame t is compared with frames before t - gap")
      ->capture_default_str()
      ->check(integerIn(0, kMaxFrames));
  c->add_option(p + "max-pixels", a.max_pixels, "Largest frame accepted, pixels (width x height)")
      ->capture_default_str()
      ->check(integerIn(1, kMaxPixelsLimit));
  c->add_flag(p + "skip-bad-frames", a.skip_bad_frames, "Skip undecodable frames (listed in results.json)");
  if (two_traversals) {
    c->add_option(p + "frames", a.frames, "A:B: only frames A to B-1 of each sequence (A: to the end); ground truth renumbered");
  }
}

std::vector<std::filesystem::path> inputPaths(const DataArgs& a) {
  std::vector<std::filesystem::path> out;
  for (const std::string* p : {&a.ref, &a.query, &a.images, &a.video, &a.gt, &a.gt_positions, &a.berton,
                               &a.gt_positions_ref, &a.gt_positions_query, &a.gt_ref_revisits, &a.synth_config})
    if (!p->empty()) out.emplace_back(*p);
  return out;
}

bool givesSource(const DataArgs& a) {
  return !a.ref.empty() || !a.query.empty() || !a.berton.empty() || !a.images.empty() || !a.video.empty() || !a.synth_config.empty();
}

datasets::SynthOptions checkDataArgs(const DataArgs& a) {
  // Messages name the flags as given: "--" + prefix + name.
  auto f = [&](const char* name) { return "--" + a.prefix + name; };
  const bool berton = !a.berton.empty();
  const bool two = !a.ref.empty() || !a.query.empty() || berton;
  const bool one = !a.images.empty() || !a.video.empty();
  const bool two_positions = !a.gt_positions_ref.empty() || !a.gt_positions_query.empty();
  if (berton && (!a.ref.empty() || !a.query.empty()))
    throwConfig(f("berton") + " sets the reference and query folders (DIR/database, DIR/queries); leave out " + f("ref") + "/" + f("query"));
  if (berton && (!a.gt.empty() || two_positions || !a.gt_positions.empty()))
    throwConfig(f("berton") + " reads the ground truth from the file names; leave out " + f("gt") + " and " + f("gt-positions") + "*");
  if (two && !berton && (a.ref.empty() || a.query.empty())) throwConfig(f("ref") + " and " + f("query") + " go together");
  if (two_positions && (a.gt_positions_ref.empty() || a.gt_positions_query.empty()))
    throwConfig(f("gt-positions-ref") + " and " + f("gt-positions-query") + " go together");
  if (two_positions && !two)
    throwConfig(f("gt-positions-ref") + "/" + f("gt-positions-query") + " are for two traversals (" + f("ref") + "/" + f("query") +
                "); use " + f("gt-positions") + " for one sequence");
  if (two_positions && !a.gt.empty()) throwConfig("give " + f("gt") + " or " + f("gt-positions-ref") + "/" + f("gt-positions-query") + ", not both");
  if (two && !a.gt.empty() && a.gt_radius >= 0 && gtFormat(a.gt) != GtFormat::kDbStruct)
    throwConfig(f("gt-radius") + " applies to positions, dbStruct (.mat) and " + f("berton") + "; " + f("gt") + " '" + abbreviate(a.gt) +
                "' lists the pairs");
  if (one && !a.gt.empty() && gtFormat(a.gt) != GtFormat::kMatchList)
    throwConfig(f("gt") + " '" + abbreviate(a.gt) + "': .npz and .mat ground truth are for two traversals (" + f("ref") + "/" + f("query") + ")");
  if (!two && !a.gt_ref_revisits.empty())
    throwConfig(f("gt-ref-revisits") + " is for two traversals (" + f("ref") + "/" + f("query") + ")");
  if (two && one) throwConfig("give either " + f("ref") + "/" + f("query") + " or " + f("images") + "/" + f("video") + ", not both");
  if (!a.images.empty() && !a.video.empty()) throwConfig("give " + f("images") + " or " + f("video") + ", not both");
  const bool synthetic = !two && !one;
  if (!synthetic && !berton && a.gt.empty() && a.gt_positions.empty() && !two_positions)
    throwConfig("real data needs ground truth: " + f("gt") + " FILE or " + f("gt-positions") + " FILE" +
                (two ? " (two traversals: " + f("gt-positions-ref") + " and " + f("gt-positions-query") + ")" : ""));
  if (!a.gt.empty() && !a.gt_positions.empty()) throwConfig("give " + f("gt") + " or " + f("gt-positions") + ", not both");
  if (two && !a.gt_positions.empty())
    throwConfig(f("gt-positions") + " works for one sequence; use " + f("gt") + " or " + f("gt-positions-ref") + "/" + f("gt-positions-query") +
                " for two traversals");
  if (synthetic && (!a.gt.empty() || !a.gt_positions.empty()))
    throwConfig(f("gt") + " needs data: " + f("ref") + "/" + f("query") + ", " + f("images") + " or " + f("video"));
  if (!synthetic && !a.synth_config.empty()) throwConfig(f("synth-config") + " applies to the built-in synthetic data only");
  datasets::SynthOptions so;
  if (!a.synth_config.empty()) so = optionsFromJson<datasets::SynthOptions>(readJsonFile(a.synth_config), a.synth_config);
  return so;
}

FileGroundTruth fileGroundTruth(const DataArgs& a, size_t num_frames, bool quiet, const char* command) {
  FileGroundTruth g;
  if (!a.gt.empty()) {
    size_t ignored = 0;
    g.gt = datasets::loadRevisitList(a.gt, num_frames, a.min_gap, &ignored);
    g.description = {{"from", "match_list"}, {"file", a.gt}, {"dropped_by_gap", ignored}};
    if (ignored > 0 && !quiet) {
      std::fprintf(userErr(), "ratvision %s: warning: %zu rows of %s are within the min gap of %zu frames and were ignored\n",
                   command, ignored, a.gt.c_str(), a.min_gap);
    }
  } else {
    bool has_theta = false;
    g.poses = datasets::loadPositions(a.gt_positions, num_frames, &has_theta);
    const double radius = a.gt_radius < 0 ? 1.0 : a.gt_radius;
    g.gt = datasets::revisitsFromPoses(*g.poses, radius, a.min_gap, has_theta ? headingTolerance(a.gt_heading_deg) : -1.0);
    g.description = {{"from", "positions"}, {"file", a.gt_positions}, {"radius_m", radius},
                     {"heading_deg", has_theta ? Json(a.gt_heading_deg) : Json(nullptr)}};
  }
  return g;
}

LoadedData loadData(const DataArgs& a, const datasets::SynthOptions& so, bool quiet, const char* command) {
  LoadedData d;
  const bool two = !a.ref.empty() || !a.berton.empty();
  d.synthetic = !two && a.images.empty() && a.video.empty();
  Json& dataset = d.dataset;
  if (d.synthetic) {
    datasets::SyntheticWorld world(so);
    const double radius = a.gt_radius < 0 ? 0.5 : a.gt_radius;
    d.gt = datasets::revisitsFromPoses(world.poses(), radius, a.min_gap, headingTolerance(a.gt_heading_deg));
    d.poses = world.poses();
    d.ref = datasets::openSynthetic(std::move(world));
    dataset = {{"posing", "one_sequence"},
               {"source", "synthetic"},
               {"synthetic", optionsToJson(so)},
               {"ground_truth", {{"from", "poses"}, {"radius_m", radius}, {"heading_deg", a.gt_heading_deg}}}};
  } else if (two) {
    const std::string ref = a.berton.empty() ? a.ref : (std::filesystem::path(a.berton) / "database").string();
    const std::string query = a.berton.empty() ? a.query : (std::filesystem::path(a.berton) / "queries").string();
    d.ref = datasets::openImageFolder(ref, a.max_pixels);
    d.query = datasets::openImageFolder(query, a.max_pixels);
    auto [gt, description] = traversalGroundTruth(a, *d.ref, *d.query);
    d.gt = std::move(gt);
    dataset = {{"posing", "two_traversals"}, {"ref", ref}, {"query", query}, {"ground_truth", description}};
    if (!a.gt_ref_revisits.empty()) {
      d.ref_revisits = datasets::loadRevisitList(a.gt_ref_revisits, d.ref->size(), a.min_gap);
      dataset["ground_truth"]["ref_revisits"] = a.gt_ref_revisits;
    }
  } else {
    d.ref = a.images.empty() ? datasets::openVideo(a.video, a.max_pixels)
                             : datasets::openImageFolder(a.images, a.max_pixels);
    FileGroundTruth g = fileGroundTruth(a, d.ref->size(), quiet, command);
    d.gt = std::move(g.gt);
    d.poses = std::move(g.poses);
    dataset["ground_truth"] = g.description;
    dataset["posing"] = "one_sequence";
    dataset["source"] = d.ref->source();
  }
  const size_t n = two ? std::min(d.ref->size(), d.query->size()) : d.ref->size();
  const auto [begin, end] = a.frames.empty() ? std::pair<size_t, size_t>(0, n) : frameSpan(a, n);
  // All frames of every sequence is no range: the same data as without the flag.
  if (begin != 0 || end != d.ref->size() || (two && end != d.query->size())) {
    d.ref = datasets::frameRange(std::move(d.ref), begin, end);
    if (two) d.query = datasets::frameRange(std::move(d.query), begin, end);
    d.gt = d.gt.restricted(begin, end, begin, end);
    if (d.ref_revisits) d.ref_revisits = d.ref_revisits->restricted(begin, end, begin, end);
    if (d.poses) d.poses = std::vector<Pose2>(d.poses->begin() + begin, d.poses->begin() + end);
    dataset["frames"] = {begin, end};
  }
  dataset["ground_truth"]["pairs"] = d.gt.numPairs();
  dataset["ground_truth"]["hard_pairs"] = d.gt.numHardPairs();
  if (!a.name.empty()) dataset["name"] = a.name;
  if (!two) {
    const std::string from = !a.gt.empty() ? a.gt : !a.gt_positions.empty() ? a.gt_positions : "synthetic poses";
    datasets::requireReachablePairs(d.gt, a.min_gap, from);
  }
  return d;
}

eval::Posing posingOf(const LoadedData& d, size_t min_gap) {
  eval::Posing posing;
  posing.ref = d.ref.get();
  posing.query = d.query.get();
  posing.gt = &d.gt;
  posing.ref_revisits = d.ref_revisits ? &*d.ref_revisits : nullptr;
  posing.min_gap = min_gap;
  posing.dropped_by_gap = d.dataset["ground_truth"].value("dropped_by_gap", size_t{0});
  return posing;
}

eval::DescriptorSpec specOf(const descriptors::Preset& p) {
  return {p.name, p.name, p.source, p.descriptor, p.options, false, p.where, p.sequence, ""};
}

std::vector<eval::DescriptorSpec> namedSpecs(const std::vector<std::string>& presets, const std::string& config) {
  std::vector<eval::DescriptorSpec> specs;
  for (const auto& name : presets) specs.push_back(specOf(descriptors::findPreset(name)));
  if (!config.empty()) specs.push_back(specOf(descriptors::loadConfigFile(config)));
  for (const auto& spec : specs) descriptors::Descriptor::create(spec.descriptor, spec.options, spec.where);
  return specs;
}

std::vector<NamedSequence> namedSequences(const std::vector<std::string>& values) {
  std::vector<NamedSequence> out;
  for (const std::string& v : values) {
    NamedSequence s;
    const auto& presets = descriptors::builtinPresets();
    const auto p = std::find_if(presets.begin(), presets.end(), [&](const auto& x) { return x.name == v; });
    if (p != presets.end()) {
      if (p->sequence.is_null()) throwConfig("--sequence " + v + ": the preset has no sequence stage");
      s = {p->name, p->where + ": sequence", p->sequence, false};
    } else {
      const std::filesystem::path path(v);
      s = {path.stem().string(), v, readJsonFile(path), true};
    }
    optionsFromJson<matching::SequenceOptions>(s.options, s.where);  // checked now, before anything runs
    for (const NamedSequence& t : out)
      if (t.name == s.name) throwConfig("--sequence " + v + ": a sequence stage named '" + s.name + "' is given twice");
    out.push_back(std::move(s));
  }
  return out;
}

std::vector<eval::DescriptorSpec> withSequences(const std::vector<eval::DescriptorSpec>& specs,
                                                const std::vector<NamedSequence>& sequences) {
  std::vector<eval::DescriptorSpec> out;
  for (const eval::DescriptorSpec& spec : specs) {
    out.push_back(spec);
    if (!spec.sequence.is_null()) continue;
    const auto d = descriptors::Descriptor::create(spec.descriptor, spec.options, spec.where);
    if (!std::holds_alternative<descriptors::ShiftedSad>(d->comparison())) continue;  // sequences need dense values
    for (const NamedSequence& s : sequences) {
      eval::DescriptorSpec v = spec;
      v.label = spec.label + "+" + s.name;
      v.sequence = s.options;
      v.sequence_where = s.where;
      out.push_back(std::move(v));
    }
  }
  return out;
}

std::vector<eval::DescriptorSpec> defaultSpecs() {
  std::vector<eval::DescriptorSpec> specs;
  for (const auto& name : descriptors::Descriptor::names()) specs.push_back({name, "", "defaults", name, Json::object(), true, "", nullptr, ""});
  return specs;
}

std::string timestamp(const char* format) {
  std::time_t t = std::time(nullptr);
  std::tm tm{};
  localtime_r(&t, &tm);
  char buf[64];
  std::strftime(buf, sizeof buf, format, &tm);
  return buf;
}

Json softwareJson() {
  return {{"ratvision", RATVISION_VERSION},
          {"opencv", CV_VERSION},
          {"nlohmann_json", std::to_string(NLOHMANN_JSON_VERSION_MAJOR) + "." +
                                std::to_string(NLOHMANN_JSON_VERSION_MINOR) + "." +
                                std::to_string(NLOHMANN_JSON_VERSION_PATCH)},
          {"compiler", __VERSION__},
          {"sad_kernel", matching::toString(matching::fastestSadKernel())}};
}

}  // namespace ratvision::apps
