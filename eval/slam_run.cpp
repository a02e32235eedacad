#include "eval/slam_run.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "common/error.h"
#include "common/file_io.h"
#include "eval/trajectory.h"
#include "slam/backend.h"

namespace ratvision::eval {

// Generated at build time from config/slam/*.json (cmake/EmbedPresets.cmake).
extern const char* const kPresetNames[];
extern const char* const kPresetTexts[];
extern const size_t kNumPresets;

namespace {

using Clock = std::chrono::steady_clock;

const Json& section(const Json& json, const char* key, const std::string& where) {
  static const Json kEmpty = Json::object();
  const auto it = json.find(key);
  if (it == json.end()) return kEmpty;
  if (!it->is_object()) throwConfig(where + ": key '" + key + "' must be a JSON object, got " + detail::shortDump(*it));
  return *it;
}

}  // namespace

const Json& SlamSettings::backendOptions(const std::string& backend) const {
  if (backend == "posecells") return posecells;
  if (backend == "cuf") return cuf;
  throwConfig(where + ": no options for back end '" + abbreviate(backend) + "'");
}

SlamSettings parseSlamSettings(const Json& json, const std::string& name, const std::string& where) {
  if (!json.is_object()) throwConfig(where + ": expected a JSON object, got " + detail::shortDump(json));
  static const char* kKeys[] = {"source", "odometry", "odometry_noise", "posecells", "cuf", "experience_map"};
  for (const auto& [key, unused] : json.items()) {
    if (std::find(std::begin(kKeys), std::end(kKeys), key) == std::end(kKeys)) {
      throwConfig(where + ": unknown key '" + abbreviate(key) +
                  "'; valid keys: source, odometry, odometry_noise, posecells, cuf, experience_map");
    }
  }
  SlamSettings s;
  s.name = name;
  s.where = where;
  if (const auto it = json.find("source"); it != json.end()) {
    if (!it->is_string()) throwConfig(where + ": key 'source' must be a string");
    s.source = it->get<std::string>();
  }
  s.odometry = optionsFromJson<odometry::VisualOdometryOptions>(section(json, "odometry", where), where + ": odometry");
  s.odometry_noise = optionsFromJson<odometry::OdometryNoiseOptions>(section(json, "odometry_noise", where),
                                                                     where + ": odometry_noise");
  s.posecells = section(json, "posecells", where);
  s.cuf = section(json, "cuf", where);
  s.experience_map =
      optionsFromJson<slam::ExperienceMapOptions>(section(json, "experience_map", where), where + ": experience_map");
  for (const auto& backend : slam::backendNames()) {
    slam::Backend::create(backend, s.backendOptions(backend), where + ": " + backend);
  }
  return s;
}

Json SlamSettings::toJson() const {
  return {{"name", name},
          {"source", source},
          {"odometry", optionsToJson(odometry)},
          {"odometry_noise", optionsToJson(odometry_noise)},
          {"posecells", posecells},
          {"cuf", cuf},
          {"experience_map", optionsToJson(experience_map)}};
}

SlamSettings loadSlamSettings(const std::filesystem::path& path) {
  return parseSlamSettings(readJsonFile(path), path.stem().string(), path.string());
}

const std::vector<SlamSettings>& builtinSlamPresets() {
  static const std::vector<SlamSettings> presets = [] {
    std::vector<SlamSettings> out;
    for (size_t i = 0; i < kNumPresets; ++i) {
      const std::string where = std::string("config/slam/") + kPresetNames[i] + ".json";
      out.push_back(parseSlamSettings(Json::parse(kPresetTexts[i]), kPresetNames[i], where));
    }
    std::sort(out.begin(), out.end(), [](const SlamSettings& a, const SlamSettings& b) { return a.name < b.name; });
    return out;
  }();
  return presets;
}

const SlamSettings& findSlamPreset(const std::string& name) {
  for (const auto& p : builtinSlamPresets())
    if (p.name == name) return p;
  std::string list;
  for (const auto& p : builtinSlamPresets()) list += (list.empty() ? "" : ", ") + p.name;
  throwConfig("unknown back-end preset '" + abbreviate(name) + "'; presets: " + list);
}

std::vector<ReplayRow> replayRows(const std::vector<matching::LearningEvent>& events,
                                  const std::vector<odometry::OdometryStep>& odometry) {
  std::vector<ReplayRow> rows(odometry.size());
  for (size_t f = 0; f < rows.size(); ++f) {
    rows[f].frame = static_cast<uint32_t>(f);
    rows[f].odo = odometry[f];
  }
  for (const auto& e : events) {
    if (e.frame >= rows.size()) throwInput("replay: event of frame " + std::to_string(e.frame) + " beyond the odometry");
    rows[e.frame].template_id = e.template_id;
  }
  return rows;
}

slam::FrameInput frameInputOf(const ReplayRow& row, double dt, int64_t& largest) {
  slam::FrameInput in;
  in.frame = row.frame;
  in.template_id = row.template_id;
  in.new_template = row.template_id != matching::kBlankTemplate && static_cast<int64_t>(row.template_id) > largest;
  if (in.new_template) largest = row.template_id;
  in.odo = row.odo;
  in.dt = dt;
  return in;
}

SlamRun runBackend(const std::vector<ReplayRow>& input, const std::string& backend_name,
                   const SlamSettings& settings, double dt, size_t min_gap, const std::string& replay_file) {
  SlamRun run;
  run.backend = backend_name;
  run.input = input;
  std::unique_ptr<slam::Backend> backend =
      slam::Backend::create(backend_name, settings.backendOptions(backend_name), settings.where + ": " + backend_name);
  run.backend_options = backend->resolvedOptions();
  slam::ExperienceMap map(settings.experience_map, min_gap);
  int64_t largest = -1;
  double backend_ms = 0.0, map_ms = 0.0;
  run.frames.reserve(input.size());
  for (const ReplayRow& row : input) {
    const slam::FrameInput in = frameInputOf(row, dt, largest);
    FrameRecord rec;
    rec.frame = row.frame;
    rec.template_id = row.template_id;
    rec.new_template = in.new_template;
    Clock::time_point t0, t1, t2;
    try {
      t0 = Clock::now();
      backend->step(in);
      t1 = Clock::now();
      rec.backend_pose = backend->pose();
      rec.map = map.step(in, *backend);
      t2 = Clock::now();
    } catch (const Error& e) {
      if (replay_file.empty()) throw;
      throw Error(e.kind(), replay_file + ":" + std::to_string(size_t{row.frame} + 2) + ": frame " +
                                std::to_string(row.frame) + ": " + e.what());
    }
    backend_ms += std::chrono::duration<double, std::milli>(t1 - t0).count();
    map_ms += std::chrono::duration<double, std::milli>(t2 - t1).count();
    run.frames.push_back(rec);
  }
  run.experiences = map.experiences();
  run.links = map.links();
  run.belief = backend->image();
  if (!input.empty()) {
    run.backend_ms_per_frame = backend_ms / static_cast<double>(input.size());
    run.map_ms_per_frame = map_ms / static_cast<double>(input.size());
  }
  return run;
}

MapMetrics evaluateMap(const SlamRun& run, const datasets::GroundTruth& gt, size_t min_gap,
                       const std::vector<Pose2>* positions) {
  // Experiences in place of templates: frame t "matches" the experience the
  // map is at after it, and "creates" the experiences it makes.
  std::vector<matching::LearningEvent> events;
  events.reserve(run.frames.size());
  for (const FrameRecord& r : run.frames) {
    matching::LearningEvent e;
    e.frame = r.frame;
    if (r.map.experience < 0) {
      e.template_id = matching::kBlankTemplate;
    } else {
      e.template_id = static_cast<uint32_t>(r.map.experience);
      e.is_new = r.map.action == slam::MapAction::kCreate;
    }
    events.push_back(e);
  }
  std::vector<LoopClaim> claims;
  const LearningMetrics lm = evaluateLearning(events, gt, min_gap, &claims);
  MapMetrics m;
  for (const LoopClaim& c : claims) {
    MapClaim mc{c, std::nullopt};
    if (positions && std::max(c.frame, c.template_frame) < positions->size()) {
      const Pose2& a = (*positions)[c.frame];
      const Pose2& b = (*positions)[c.template_frame];
      mc.distance_m = std::hypot(a.x - b.x, a.y - b.y);
    }
    m.claims.push_back(mc);
  }
  m.lc = lm;
  m.loop_closures = claims.size();
  m.loop_closure_links = static_cast<size_t>(
      std::count_if(run.frames.begin(), run.frames.end(), [](const FrameRecord& r) { return r.map.loop_closure; }));
  m.experiences = run.experiences.size();
  m.links = run.links.size();
  if (positions && run.experiences.size() >= 2) {
    std::vector<Pose2> estimate, truth;
    for (const auto& e : run.experiences) {
      if (e.frame >= positions->size()) throwInput("map: experience of frame " + std::to_string(e.frame) + " beyond the positions");
      estimate.push_back(e.map);
      truth.push_back((*positions)[e.frame]);
    }
    const TrajectoryError te = absoluteTrajectoryError(estimate, truth);
    m.ate_rmse_m = te.rmse;
    m.ate_max_m = te.max;
  }
  return m;
}

}  // namespace ratvision::eval
