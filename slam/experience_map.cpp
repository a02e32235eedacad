#include "slam/experience_map.h"

#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <numbers>

#include "common/error.h"

namespace ratvision::slam {

constexpr double kPi = std::numbers::pi;

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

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
  if (!std::isfinite(e.map.x) || !std::isfinite(e.map.y)) {
    throwInput("experience map: a new experience at frame " + std::to_string(in.frame) + " lies beyond the finite (" +
               number(e.map.x) + ", " + number(e.map.y) + ")");
  }
  experiences_.push_back(e);
  moves_.push_back(0);
  from_dirty_.resize((experiences_.size() + 63) / 64, 0);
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
  seen_.push_back({~uint64_t{0}, ~uint64_t{0}});  // never evaluated: dirty
  from_dirty_[from / 64] |= uint64_t{1} << (from % 64);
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
  if (!std::isfinite(accum_x_) || !std::isfinite(accum_y_) || !std::isfinite(accum_facing_) ||
      !std::isfinite(accum_time_s_)) {
    throwInput("experience map: the odometry integrated since the last experience is not finite (vtrans " +
               number(in.odo.vtrans) + ", vrot " + number(in.odo.vrot) + ", dt " + number(in.dt) + ")");
  }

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

void ExperienceMap::moved(uint32_t e) {
  ++moves_[e];
  const Experience& x = experiences_[e];
  if (!x.links_from.empty()) from_dirty_[e / 64] |= uint64_t{1} << (e % 64);
  for (uint32_t l : x.links_to) {
    const uint32_t f = links_[l].from;
    from_dirty_[f / 64] |= uint64_t{1} << (f % 64);
  }
}

int64_t ExperienceMap::nextDirty(size_t from) const {
  size_t w = from / 64;
  if (w >= from_dirty_.size()) return -1;
  uint64_t bits = from_dirty_[w] & (~uint64_t{0} << (from % 64));
  while (bits == 0) {
    if (++w == from_dirty_.size()) return -1;
    bits = from_dirty_[w];
  }
  return static_cast<int64_t>(w * 64 + static_cast<size_t>(std::countr_zero(bits)));
}

namespace {

bool sameBits(const Pose2& a, const Pose2& b) {
  return std::memcmp(&a.x, &b.x, sizeof(double)) == 0 && std::memcmp(&a.y, &b.y, sizeof(double)) == 0 &&
         std::memcmp(&a.theta, &b.theta, sizeof(double)) == 0;
}

}  // namespace

// Each link moves its two ends by exp_correction of the disagreement
// between where `from` places `to` and where `to` is, in position and
// heading (OpenRatSLAM's iterate), in a fixed order: experiences by id, the
// links from each in the order they were made (Gauss-Seidel: every link
// sees the moves of the links before it).
//
// Skipping is exact: a link's evaluation is a function of its two ends'
// (x, y, theta) bits and its own constants, so a link whose last
// evaluation left both ends unchanged, and whose ends have not changed
// since, would change nothing again. Every link starts dirty; an
// evaluation that changes an end's bits counts a move of that end, which
// dirties every link at it (itself included, as its view of the counts is
// taken before the move). A dirtied link later in the order is evaluated
// in this pass, one earlier in the next, as the plain loop would; a pass
// with no dirty link ends the passes, as the rest would change nothing.
void ExperienceMap::relax(int passes) {
  const double c = options_.exp_correction;
  for (int pass = 0; pass < passes; ++pass) {
    int64_t next = nextDirty(0);
    if (next < 0) return;
    for (; next >= 0; next = nextDirty(static_cast<size_t>(next) + 1)) {
      const auto f = static_cast<uint32_t>(next);
      from_dirty_[f / 64] &= ~(uint64_t{1} << (f % 64));
      Experience& from = experiences_[f];
      for (uint32_t l : from.links_from) {
        const Link& k = links_[l];
        std::array<uint64_t, 2>& seen = seen_[l];
        if (seen[0] == moves_[f] && seen[1] == moves_[k.to]) continue;
        seen = {moves_[f], moves_[k.to]};
        ++link_evaluations_;
        Experience& to = experiences_[k.to];
        const Pose2 from_was = from.map, to_was = to.map;
        const double lx = from.map.x + k.d * std::cos(from.map.theta + k.heading);
        const double ly = from.map.y + k.d * std::sin(from.map.theta + k.heading);
        from.map.x += (to.map.x - lx) * c;
        from.map.y += (to.map.y - ly) * c;
        to.map.x -= (to.map.x - lx) * c;
        to.map.y -= (to.map.y - ly) * c;
        const double df = angleDelta(from.map.theta + k.facing, to.map.theta);
        from.map.theta = wrapAngle(from.map.theta + df * c);
        to.map.theta = wrapAngle(to.map.theta - df * c);
        if (!sameBits(from.map, from_was)) moved(f);
        if (!sameBits(to.map, to_was)) moved(k.to);
      }
    }
  }
}

}  // namespace ratvision::slam
