#include "trolley_obstacle_detect/tracker.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <tuple>

namespace trolley_obstacle_detect
{
namespace
{
bool hasExtent(const Detection& z)
{
  return std::isfinite(z.min_x) && std::isfinite(z.min_y) && std::isfinite(z.max_x) && std::isfinite(z.max_y);
}

/// The detection's extent (its centroid when it has none): min x, y, max x, y [m].
void extentOf(const Detection& z, double (&e)[4])
{
  const bool have = hasExtent(z);
  e[0] = have ? z.min_x : z.x;
  e[1] = have ? z.min_y : z.y;
  e[2] = have ? z.max_x : z.x;
  e[3] = have ? z.max_y : z.y;
}

/// box := the detection's extent (reset) or the union of both; with_extent: every detection had one.
void extend(double (&box)[4], bool& with_extent, const Detection& z, bool reset)
{
  double e[4];
  extentOf(z, e);
  with_extent = hasExtent(z) && (reset || with_extent);
  for (int k = 0; k < 2; ++k)
  {
    box[k] = reset ? e[k] : std::min(box[k], e[k]);
    box[k + 2] = reset ? e[k + 2] : std::max(box[k + 2], e[k + 2]);
  }
}
}  // namespace

Tracker::Tracker(const TrackerParams& params)
{
  setParams(params);
}

void Tracker::setParams(const TrackerParams& params)
{
  params.validate();
  params_ = params;
}

void Tracker::reset()
{
  filters_.clear();
  ghosts_.clear();
  have_stamp_ = false;
}

void Tracker::update(double stamp, const std::vector<Detection>& detections)
{
  const TrackerParams& p = params_;
  if (have_stamp_ && (stamp < last_stamp_ || stamp - last_stamp_ > p.max_dt))
  {
    filters_.clear();  // time went back (simulation restart) or a long gap: start over
    ghosts_.clear();
  }
  const double dt = have_stamp_ && !filters_.empty() ? std::max(0.0, stamp - last_stamp_) : 0.0;
  last_stamp_ = stamp;
  have_stamp_ = true;

  // ---- predict (constant velocity) ----
  Eigen::Matrix4d F = Eigen::Matrix4d::Identity();
  F(0, 2) = F(1, 3) = dt;
  const double q = p.sigma_accel * p.sigma_accel;
  Eigen::Matrix4d Q = Eigen::Matrix4d::Zero();
  Q(0, 0) = Q(1, 1) = q * dt * dt * dt / 3.0;
  Q(0, 2) = Q(2, 0) = Q(1, 3) = Q(3, 1) = q * dt * dt / 2.0;
  Q(2, 2) = Q(3, 3) = q * dt;
  for (Filter& f : filters_)
  {
    f.s = F * f.s;
    f.P = F * f.P * F.transpose() + Q;
  }

  // ---- associate: greedy global nearest neighbour inside the gate ----
  // A static object does not move: a detection that does not join its box (farther than static_join,
  // or the union too large) is something else, even inside the gate (a cluster beside it, the
  // object merged with another one); it gets a track of its own and the static one coasts.
  std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;  // distance, track, detection
  for (std::size_t i = 0; i < filters_.size(); ++i)
  {
    const Filter& f = filters_[i];
    const bool is_static = f.t.person_score < 0.5 && stamp - f.still_since > p.static_time;
    for (std::size_t j = 0; j < detections.size(); ++j)
    {
      const double d = std::hypot(detections[j].x - f.s(0), detections[j].y - f.s(1));
      if (d <= p.gate && (!is_static || joins(f, detections[j])))
        pairs.emplace_back(d, i, j);
    }
  }
  std::sort(pairs.begin(), pairs.end());
  std::vector<int> track_of(detections.size(), -1);
  std::vector<bool> matched(filters_.size(), false);
  for (const auto& [d, i, j] : pairs)
  {
    (void)d;
    if (matched[i] || track_of[j] >= 0)
      continue;
    matched[i] = true;
    track_of[j] = static_cast<int>(i);
  }

  // ---- update matched tracks ----
  const double r = p.sigma_meas * p.sigma_meas;
  for (std::size_t j = 0; j < detections.size(); ++j)
  {
    if (track_of[j] < 0)
      continue;
    Filter& f = filters_[static_cast<std::size_t>(track_of[j])];
    const Detection& z = detections[j];
    const Eigen::Vector2d innovation(z.x - f.s(0), z.y - f.s(1));
    const Eigen::Matrix2d S = f.P.topLeftCorner<2, 2>() + r * Eigen::Matrix2d::Identity();
    const Eigen::Matrix<double, 4, 2> K = f.P.leftCols<2>() * S.inverse();
    f.s += K * innovation;
    f.P = (Eigen::Matrix4d::Identity() - K * Eigen::Matrix<double, 2, 4>::Identity()) * f.P;
    f.P = 0.5 * (f.P + f.P.transpose());
    f.t.hits += 1;
    f.t.misses = 0;
    f.t.radius += p.class_smoothing * (z.radius - f.t.radius);
    f.t.person_score += p.class_smoothing * ((z.person_like ? 1.0 : 0.0) - f.t.person_score);
    if (f.inherited && z.person_like)
    {
      f.inherited = false;  // maybe a person where the object was: its own still time only
      f.still_since = stamp;
      extend(f.box, f.box_extent, z, true);
    }
    if (f.t.hits >= p.confirm_hits)
      f.t.confirmed = true;
    // Person-like: still while slow and within still_radius. An object: within still_radius grown by
    // still_size_factor x its radius, whatever its instantaneous speed: the visible part of a large
    // object, hence its centroid, jumps with the view (one LiDAR or both, a face, the top's ring arcs;
    // a parked cart's Kalman speed reached 1 m/s). Static after static_time within that circle
    // bounds its mean speed by the circle's radius / static_time.
    const bool object = f.t.person_score < 0.5;
    const bool slow = object || std::hypot(f.s(2), f.s(3)) <= p.still_speed;
    const double still_r = p.still_radius + (object ? p.still_size_factor * f.t.radius : 0.0);
    const bool left = !slow || std::hypot(f.s(0) - f.rest_x, f.s(1) - f.rest_y) > still_r;
    if (!object)
    {
      if (left)
        restartStill(f, z, stamp, slow);
      else
        extend(f.box, f.box_extent, z, false);
    }
    else if (!joins(f, z))
    {
      // (Not static yet.) Not plausibly the same object (far from the box, or the union too large):
      // the box does not take it; an object that also left its circle starts over.
      if (left)
        restartStill(f, z, stamp, slow);
    }
    else
    {
      // A new face of a static object moves its centroid out of the circle: its points adjacent to the
      // box, it is the same object; the resting place moves with the centroid, the still time stays.
      if (left && stamp - f.still_since > p.static_time)
      {
        f.rest_x = f.s(0);
        f.rest_y = f.s(1);
      }
      else if (left)
      {
        restartStill(f, z, stamp, slow);
        continue;
      }
      extend(f.box, f.box_extent, z, false);
    }
  }

  // ---- misses and deaths ----
  for (std::size_t i = 0; i < filters_.size(); ++i)
    if (!matched[i])
      filters_[i].t.misses += 1;
  ghosts_.erase(
      std::remove_if(ghosts_.begin(), ghosts_.end(), [&](const Ghost& g) { return stamp - g.died > p.inherit_time; }),
      ghosts_.end());
  filters_.erase(std::remove_if(filters_.begin(), filters_.end(),
                                [&](const Filter& f) {
                                  // tentative tracks die at the first miss, confirmed ones after max_misses
                                  const bool dies = f.t.misses > 0 && (!f.t.confirmed || f.t.misses > p.max_misses);
                                  if (dies)
                                    remember(f, stamp);
                                  return dies;
                                }),
                 filters_.end());

  // ---- births ----
  for (std::size_t j = 0; j < detections.size(); ++j)
  {
    if (track_of[j] >= 0)
      continue;
    const Detection& z = detections[j];
    if (!std::isfinite(z.x) || !std::isfinite(z.y))
      continue;
    Filter f;
    f.s << z.x, z.y, 0.0, 0.0;
    f.P = Eigen::Matrix4d::Zero();
    f.P(0, 0) = f.P(1, 1) = r;
    f.P(2, 2) = f.P(3, 3) = p.initial_speed_sigma * p.initial_speed_sigma;
    f.t.id = next_id_++;
    if (next_id_ == 0)  // wrapped: 0 is never used
      next_id_ = 1;
    f.t.hits = 1;
    f.t.radius = z.radius;
    f.t.person_score = z.person_like ? 1.0 : 0.0;
    f.t.confirmed = p.confirm_hits <= 1;
    f.rest_x = z.x;
    f.rest_y = z.y;
    f.still_since = stamp;
    extend(f.box, f.box_extent, z, true);
    inherit(f, z, stamp);
    filters_.push_back(f);
  }
}

void Tracker::restartStill(Filter& f, const Detection& z, double stamp, bool slow)
{
  f.rest_x = slow ? f.s(0) : z.x;
  f.rest_y = slow ? f.s(1) : z.y;
  f.still_since = stamp;
  extend(f.box, f.box_extent, z, true);
}

bool Tracker::joins(const Filter& f, const Detection& z) const
{
  double e[4];
  extentOf(z, e);
  if (!hasExtent(z) && std::isfinite(z.radius) && z.radius > 0.0)
  {
    // A centroid only (its box grows by the centroid): the cluster's disc says how far it reaches.
    e[0] -= z.radius;
    e[1] -= z.radius;
    e[2] += z.radius;
    e[3] += z.radius;
  }
  const double gap_x = std::max({ 0.0, e[0] - f.box[2], f.box[0] - e[2] });
  const double gap_y = std::max({ 0.0, e[1] - f.box[3], f.box[1] - e[3] });
  const double size_x = std::max(f.box[2], e[2]) - std::min(f.box[0], e[0]);
  const double size_y = std::max(f.box[3], e[3]) - std::min(f.box[1], e[1]);
  return std::hypot(gap_x, gap_y) <= params_.static_join && size_x <= params_.max_static_size &&
         size_y <= params_.max_static_size;
}

void Tracker::remember(const Filter& f, double stamp)
{
  // A confirmed track of an object (not a person) that had come to rest; the place it rests at.
  if (params_.inherit_time <= 0.0 || !f.t.confirmed || f.t.person_score >= 0.5)
    return;
  if (f.still_since >= last_stamp_)
    return;
  ghosts_.push_back({ f.rest_x,
                      f.rest_y,
                      f.t.radius,
                      f.still_since,
                      stamp,
                      { f.box[0], f.box[1], f.box[2], f.box[3] },
                      f.box_extent });
}

void Tracker::inherit(Filter& f, const Detection& z, double stamp)
{
  if (z.person_like || ghosts_.empty())
    return;
  auto best = ghosts_.end();
  double best_d = params_.still_radius;
  for (auto g = ghosts_.begin(); g != ghosts_.end(); ++g)
  {
    const double d = std::hypot(z.x - g->x, z.y - g->y);
    if (d <= best_d && std::fabs(z.radius - g->radius) <= params_.still_radius &&
        stamp - g->died <= params_.inherit_time)
    {
      best_d = d;
      best = g;
    }
  }
  if (best == ghosts_.end())
    return;
  f.still_since = best->still_since;
  f.rest_x = best->x;
  f.rest_y = best->y;
  f.inherited = true;
  f.box_extent = f.box_extent && best->box_extent;
  for (int k = 0; k < 2; ++k)
  {
    f.box[k] = std::min(f.box[k], best->box[k]);
    f.box[k + 2] = std::max(f.box[k + 2], best->box[k + 2]);
  }  // the ghost stays until inherit_time: a tentative heir may die at its first miss
}

Track Tracker::snapshot(const Filter& f) const
{
  Track t = f.t;
  t.x = f.s(0);
  t.y = f.s(1);
  t.vx = f.s(2);
  t.vy = f.s(3);
  const double maturity = std::min(1.0, static_cast<double>(t.hits) / (params_.confirm_hits + 3));
  t.confidence = maturity * (1.0 - static_cast<double>(t.misses) / (params_.max_misses + 1));
  t.still_time = std::max(0.0, last_stamp_ - f.still_since);
  t.is_static = t.person_score < 0.5 && t.still_time > params_.static_time;
  if (t.is_static)  // the box of everything seen of it since it came to rest
  {
    const double w = f.box[2] - f.box[0], h = f.box[3] - f.box[1];
    t.x = 0.5 * (f.box[0] + f.box[2]);
    t.y = 0.5 * (f.box[1] + f.box[3]);
    // The cluster radius is about the centroid, not the box centre: with extents the box covers it.
    const double half = 0.5 * std::hypot(w, h);
    t.radius = f.box_extent ? half : std::max(t.radius, half);
    if (clearance_)  // the object is not where the assembly is
    {
      const double room = clearance_(t.x, t.y) - params_.static_clearance;
      if (std::isfinite(room) && room < t.radius)
        t.radius = std::max({ 0.0, room, f.box_extent ? 0.5 * std::min(w, h) : 0.0 });
    }
  }
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 2; ++c)
    {
      t.position_covariance[2 * r + c] = f.P(r, c);
      t.velocity_covariance[2 * r + c] = f.P(2 + r, 2 + c);
    }
  return t;
}

TrackClass classify(const Track& t)
{
  if (t.person_score >= 0.5)
    return TrackClass::kPerson;
  return t.is_static ? TrackClass::kStatic : TrackClass::kUnknown;
}

std::vector<Track> Tracker::reported() const
{
  std::vector<Track> out;
  for (const Filter& f : filters_)
    if (f.t.confirmed && f.t.misses <= params_.publish_max_misses)
      out.push_back(snapshot(f));
  return out;
}

std::vector<Track> Tracker::all() const
{
  std::vector<Track> out;
  out.reserve(filters_.size());
  for (const Filter& f : filters_)
    out.push_back(snapshot(f));
  return out;
}

}  // namespace trolley_obstacle_detect
