#include "slam/experience_map.h"

#include <cmath>
#include <limits>
#include <numbers>

#include "common/error.h"

namespace ratvision::slam {

constexpr double kPi = std::numbers::pi;

std::string toString(MapAction action) {
  switch (action) {
    case MapAction::kNone: return "none";
    case MapAction::kCreate: return "create";
    case MapAction::kLink: return "link";
  }
  return "unknown";
}

void ExperienceMapOptions::check(const std::string& where) const {
  checkRange(where, "exp_delta_pc_threshold", exp_delta_pc_threshold, std::numeric_limits<double>::min(), 1e9);
  if (!(exp_correction > 0.0 && exp_correction <= 1.0)) {
    throwConfig(where + ": key 'exp_correction' = " + detail::shortDump(Json(exp_correction)) +
                " is out of range (0, 1]");
  }
  checkRange(where, "exp_loops", exp_loops, 0, 1000);
  checkRange(where, "exp_initial_em_deg", exp_initial_em_deg, -360.0, 360.0);
}

ExperienceMap::ExperienceMap(const ExperienceMapOptions& options, size_t min_gap)
    : options_(options), min_gap_(min_gap), accum_facing_(options.exp_initial_em_deg * kPi / 180.0) {
  options_.check("experience map");
}

void ExperienceMap::create(const FrameInput& in, const Pose2& backend_pose) {
  Experience e;
  e.id = static_cast<uint32_t>(experiences_.size());
  e.frame = in.frame;
  e.template_id = in.template_id;
  e.backend_pose = backend_pose;
  const Pose2 base = current_ < 0 ? Pose2{} : experiences_[static_cast<size_t>(current_)].map;
  e.map = {base.x + accum_x_, base.y + accum_y_, wrapAngle(accum_facing_)};
  experiences_.push_back(e);
  if (by_template_.size() <= in.template_id) by_template_.resize(size_t{in.template_id} + 1);
  by_template_[in.template_id].push_back(e.id);
  if (current_ >= 0) link(static_cast<uint32_t>(current_), e.id, in.frame, false);
  setCurrent(e.id);
}

bool ExperienceMap::link(uint32_t from, uint32_t to, uint32_t frame, bool loop_closure) {
  for (uint32_t l : experiences_[from].links_from)
    if (links_[l].to == to) return false;
  for (uint32_t l : experiences_[to].links_from)
    if (links_[l].to == from) return false;
  const Experience& f = experiences_[from];
  Link k;
  k.from = from;
  k.to = to;
  k.frame = frame;
  k.d = std::hypot(accum_x_, accum_y_);
  k.heading = angleDelta(f.map.theta, std::atan2(accum_y_, accum_x_));
  k.facing = angleDelta(f.map.theta, wrapAngle(accum_facing_));
  k.delta_time_s = accum_time_s_;
  k.loop_closure = loop_closure;
  const auto id = static_cast<uint32_t>(links_.size());
  links_.push_back(k);
  experiences_[from].links_from.push_back(id);
  experiences_[to].links_to.push_back(id);
  return true;
}

void ExperienceMap::setCurrent(uint32_t id) {
  current_ = id;
  accum_x_ = accum_y_ = accum_time_s_ = 0.0;
  accum_facing_ = experiences_[id].map.theta;
}

MapStep ExperienceMap::step(const FrameInput& in, const Backend& backend) {
  // The odometry since the previous frame: heading first, then the move
  // along the new heading (OpenRatSLAM's experience map on_odo).
  accum_facing_ = wrapAngle(accum_facing_ + in.odo.vrot * in.dt);
  accum_x_ += in.odo.vtrans * in.dt * std::cos(accum_facing_);
  accum_y_ += in.odo.vtrans * in.dt * std::sin(accum_facing_);
  accum_time_s_ += in.dt;

  MapStep out;
  if (in.template_id != matching::kBlankTemplate) {
    const Pose2 pose = backend.pose();
    const uint32_t vt = in.template_id;
    const bool has_experiences = vt < by_template_.size() && !by_template_[vt].empty();
    if (current_ < 0 || !has_experiences) {
      create(in, pose);
      out.action = MapAction::kCreate;
    } else {
      const Experience& cur = experiences_[static_cast<size_t>(current_)];
      if (backend.distance(pose, cur.backend_pose) > options_.exp_delta_pc_threshold ||
          static_cast<int64_t>(vt) != previous_template_) {
        // The closest other experience of this view, if within the threshold.
        int64_t best = -1;
        double best_d = std::numeric_limits<double>::max();
        for (uint32_t id : by_template_[vt]) {
          if (id == current_) continue;
          const double d = backend.distance(pose, experiences_[id].backend_pose);
          if (d < best_d) {
            best_d = d;
            best = id;
          }
        }
        if (best >= 0 && best_d < options_.exp_delta_pc_threshold) {
          const auto to = static_cast<uint32_t>(best);
          out.loop_closure = in.frame > experiences_[to].frame &&
                             in.frame - experiences_[to].frame > min_gap_;
          link(static_cast<uint32_t>(current_), to, in.frame, out.loop_closure);
          setCurrent(to);
          out.action = MapAction::kLink;
        } else {
          create(in, pose);
          out.action = MapAction::kCreate;
        }
      }
    }
    previous_template_ = vt;
  }
  relax(options_.exp_loops);
  out.experience = current_;
  if (current_ >= 0) {
    const Pose2& m = experiences_[static_cast<size_t>(current_)].map;
    out.map_pose = {m.x + accum_x_, m.y + accum_y_, wrapAngle(accum_facing_)};
  }
  return out;
}

// Each link moves its two ends by exp_correction of the disagreement
// between where `from` places `to` and where `to` is, in position and
// heading (OpenRatSLAM's iterate).
void ExperienceMap::relax(int passes) {
  const double c = options_.exp_correction;
  for (int pass = 0; pass < passes; ++pass) {
    for (Experience& from : experiences_) {
      for (uint32_t l : from.links_from) {
        const Link& k = links_[l];
        Experience& to = experiences_[k.to];
        const double lx = from.map.x + k.d * std::cos(from.map.theta + k.heading);
        const double ly = from.map.y + k.d * std::sin(from.map.theta + k.heading);
        from.map.x += (to.map.x - lx) * c;
        from.map.y += (to.map.y - ly) * c;
        to.map.x -= (to.map.x - lx) * c;
        to.map.y -= (to.map.y - ly) * c;
        const double df = angleDelta(from.map.theta + k.facing, to.map.theta);
        from.map.theta = wrapAngle(from.map.theta + df * c);
        to.map.theta = wrapAngle(to.map.theta - df * c);
      }
    }
  }
}

}  // namespace ratvision::slam
