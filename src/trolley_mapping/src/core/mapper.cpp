#include "trolley_mapping/mapper.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <unordered_set>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

namespace trolley_mapping
{
namespace
{
void positive(double v, const char* key)
{
  if (!std::isfinite(v) || v <= 0.0)
    throw std::invalid_argument(std::string("mapping parameter '") + key + "' must be > 0, got " + std::to_string(v));
}
void inUnit(double v, const char* key)
{
  if (!std::isfinite(v) || v < 0.0 || v > 1.0)
    throw std::invalid_argument(std::string("mapping parameter '") + key + "' must be in [0, 1], got " +
                                std::to_string(v));
}
void atLeast(int v, int lo, const char* key)
{
  if (v < lo)
    throw std::invalid_argument(std::string("mapping parameter '") + key + "' must be >= " + std::to_string(lo) +
                                ", got " + std::to_string(v));
}
Eigen::Matrix3d diagInformation(double sxy, double syaw)
{
  return Eigen::Vector3d(1.0 / (sxy * sxy), 1.0 / (sxy * sxy), 1.0 / (syaw * syaw)).asDiagonal();
}
/// Information of a covariance plus an independent floor (sxy, syaw).
Eigen::Matrix3d withFloor(const Eigen::Matrix3d& cov, double sxy, double syaw)
{
  Eigen::Matrix3d c = 0.5 * (cov + cov.transpose());
  c += Eigen::Vector3d(sxy * sxy, sxy * sxy, syaw * syaw).asDiagonal();
  return c.inverse();
}
}  // namespace

const char* toString(ScanOutcome o)
{
  switch (o)
  {
    case ScanOutcome::kFirstKeyScan:
      return "first key scan";
    case ScanOutcome::kKeyScanMatched:
      return "key scan (matched)";
    case ScanOutcome::kKeyScanOdometry:
      return "key scan (odometry only)";
    case ScanOutcome::kNotKey:
      return "not a key scan";
    case ScanOutcome::kEmpty:
      return "empty scan";
    case ScanOutcome::kBadOdometry:
      return "bad odometry";
  }
  return "?";
}

void MapperParams::validate() const
{
  if (!std::isfinite(resolution) || resolution < 0.02 || resolution > 0.2)
    throw std::invalid_argument("mapping parameter 'resolution' must be in [0.02, 0.2] m, got " +
                                std::to_string(resolution));
  if (!initial_pose.finite())
    throw std::invalid_argument("mapping parameter 'initial_pose' is not finite");
  positive(key_distance, "key_distance");
  positive(key_angle, "key_angle");
  positive(scan_voxel, "scan_voxel");
  positive(min_scan_points, "min_scan_points");
  positive(match_voxel, "match_voxel");
  positive(match_max_range, "match_max_range");
  positive(match_resolution, "match_resolution");
  positive(match_sigma, "match_sigma");
  atLeast(submap_scans, 1, "submap_scans");
  atLeast(submap_rebuild_every, 1, "submap_rebuild_every");
  positive(field_max_distance, "field_max_distance");
  positive(point_sigma, "point_sigma");
  inUnit(front_min_inliers, "front_min_inliers");
  positive(front_linear_window, "front_linear_window");
  positive(front_angular_window, "front_angular_window");
  inUnit(front_min_score, "front_min_score");
  positive(match_sigma_xy, "match_sigma_xy");
  positive(match_sigma_yaw, "match_sigma_yaw");
  positive(odom_sigma_xy_per_m, "odom_sigma_xy_per_m");
  positive(odom_sigma_yaw_per_rad, "odom_sigma_yaw_per_rad");
  positive(odom_sigma_yaw_per_m, "odom_sigma_yaw_per_m");
  atLeast(loop_every, 1, "loop_every");
  atLeast(loop_cooldown, 0, "loop_cooldown");
  atLeast(loop_min_gap, 1, "loop_min_gap");
  if (!std::isfinite(loop_min_travel) || loop_min_travel < 0.0)
    throw std::invalid_argument("mapping parameter 'loop_min_travel' must be >= 0, got " +
                                std::to_string(loop_min_travel));
  positive(loop_search_radius, "loop_search_radius");
  atLeast(loop_submap_half, 1, "loop_submap_half");
  positive(loop_linear_window, "loop_linear_window");
  positive(loop_angular_window, "loop_angular_window");
  atLeast(loop_depth, 1, "loop_depth");
  if (loop_depth > 10)
    throw std::invalid_argument("mapping parameter 'loop_depth' must be <= 10, got " + std::to_string(loop_depth));
  inUnit(loop_min_score, "loop_min_score");
  inUnit(loop_max_ambiguity, "loop_max_ambiguity");
  positive(loop_exclusion_radius, "loop_exclusion_radius");
  inUnit(loop_min_inliers, "loop_min_inliers");
  positive(loop_max_sigma_xy, "loop_max_sigma_xy");
  positive(loop_max_sigma_yaw, "loop_max_sigma_yaw");
  positive(loop_sigma_xy, "loop_sigma_xy");
  positive(loop_sigma_yaw, "loop_sigma_yaw");
  if (!std::isfinite(loop_near_radius) || loop_near_radius < 0.0)
    throw std::invalid_argument("mapping parameter 'loop_near_radius' must be >= 0, got " +
                                std::to_string(loop_near_radius));
  positive(loop_near_min_travel, "loop_near_min_travel");
  atLeast(loop_near_every, 1, "loop_near_every");
  atLeast(loop_near_submap_half, 1, "loop_near_submap_half");
  positive(loop_near_drift_per_m, "loop_near_drift_per_m");
  positive(loop_near_drift_yaw_per_m, "loop_near_drift_yaw_per_m");
  positive(loop_near_min_window, "loop_near_min_window");
  positive(loop_near_min_angular_window, "loop_near_min_angular_window");
  inUnit(loop_near_min_overlap, "loop_near_min_overlap");
  matcher.validate();
  graph.validate();
  grid.validate();
}

Mapper::Mapper(const MapperParams& params) : params_(params), graph_(params.graph), matcher_(params.matcher)
{
  params_.validate();
}

Points2 Mapper::thin(const Points2& points, double voxel, double max_range) const
{
  Points2 out;
  std::unordered_set<long long> seen;
  seen.reserve(points.size());
  for (const Eigen::Vector2d& p : points)
  {
    if (!p.allFinite() || p.norm() > max_range)
      continue;
    const long long ix = static_cast<long long>(std::floor(p.x() / voxel)) + (1LL << 30);
    const long long iy = static_cast<long long>(std::floor(p.y() / voxel)) + (1LL << 30);
    if (seen.insert((ix << 31) ^ iy).second)
      out.push_back(p);
  }
  return out;
}

Eigen::Matrix3d Mapper::odometryInformation(const Pose2& d) const
{
  const double dist = std::hypot(d.x, d.y), turn = std::fabs(d.yaw);
  const double sxy = std::max(0.005, params_.odom_sigma_xy_per_m * dist);
  const double syaw = std::max(0.002, params_.odom_sigma_yaw_per_rad * turn + params_.odom_sigma_yaw_per_m * dist);
  return diagInformation(sxy, syaw);
}

ScanOutcome Mapper::addScan(double time, const Pose2& odom, const Points2& points, const Eigen::Vector2d& sensor)
{
  ++stats_.scans;
  if (!odom.finite() || !std::isfinite(time))
  {
    ++stats_.bad_odometry;
    return ScanOutcome::kBadOdometry;
  }
  const double max_range = params_.grid.max_range;
  if (!wouldBeKey(odom))
    return ScanOutcome::kNotKey;
  KeyScan key;
  key.time = time;
  key.odom = odom;
  key.sensor = sensor;
  key.points = thin(points, params_.scan_voxel, max_range);
  if (static_cast<double>(key.points.size()) < params_.min_scan_points)
  {
    ++stats_.empty_scans;
    return ScanOutcome::kEmpty;
  }
  key.match_points = thin(key.points, params_.match_voxel, params_.match_max_range);

  if (keys_.empty())
  {
    graph_.addNode(params_.initial_pose);
    keys_.push_back(std::move(key));
    ++stats_.key_scans;
    return ScanOutcome::kFirstKeyScan;
  }

  const int prev = graph_.size() - 1;
  const KeyScan& last = keys_.back();
  const Pose2 delta = between(last.odom, odom);
  key.travelled = last.travelled + std::hypot(delta.x, delta.y);
  const Pose2 prior = graph_.node(prev) * delta;

  PoseEdge edge;
  edge.from = prev;
  edge.to = prev + 1;
  Pose2 estimate = prior;
  Eigen::Matrix3d covariance;
  const bool matched = matchToSubmap(key, prev, prior, odometryInformation(delta), estimate, covariance);
  graph_.addNode(estimate);
  const ScanOutcome outcome = matched ? ScanOutcome::kKeyScanMatched : ScanOutcome::kKeyScanOdometry;
  if (matched)
  {
    // The matcher's covariance is of the map-frame pose; the edge is in the previous node's frame.
    edge.type = EdgeType::kMatch;
    edge.measurement = between(graph_.node(prev), estimate);
    Eigen::Matrix3d rot = Eigen::Matrix3d::Identity();
    const double c = std::cos(graph_.node(prev).yaw), s = std::sin(graph_.node(prev).yaw);
    rot.topLeftCorner<2, 2>() << c, s, -s, c;
    edge.information = withFloor(rot * covariance * rot.transpose(), params_.match_sigma_xy, params_.match_sigma_yaw);
  }
  else
  {
    ++stats_.match_failures;
    edge.type = EdgeType::kOdometry;
    edge.measurement = delta;
    edge.information = odometryInformation(delta);
  }
  graph_.addEdge(edge);
  keys_.push_back(std::move(key));
  ++stats_.key_scans;
  const int node = graph_.size() - 1;
  if (node % params_.loop_every == 0 && node - last_closure_ > params_.loop_cooldown)
    tryLoopClosure(node);
  return outcome;
}

bool Mapper::wouldBeKey(const Pose2& odom) const
{
  if (keys_.empty())
    return true;
  const Pose2 d = between(keys_.back().odom, odom);
  return std::hypot(d.x, d.y) >= params_.key_distance || std::fabs(d.yaw) >= params_.key_angle;
}

bool Mapper::matchToSubmap(const KeyScan& key, int prev, const Pose2& prior, const Eigen::Matrix3d& prior_info,
                           Pose2& estimate, Eigen::Matrix3d& covariance)
{
  // The submap: the last key scans' points near the prior, in the map frame (kept for a few key
  // scans: building the distance field is the front end's main cost).
  if (front_built_at_ < 0 || prev - front_built_at_ >= params_.submap_rebuild_every)
  {
    front_points_.clear();
    const double reach = params_.match_max_range + params_.submap_rebuild_every * params_.key_distance + 1.0;
    std::vector<SubmapScan> scans;
    for (int i = std::max(0, prev - params_.submap_scans + 1); i <= prev; ++i)
    {
      const KeyScan& k = keys_[static_cast<std::size_t>(i)];
      const Pose2& pose = graph_.node(i);
      Points2 w;
      for (const Eigen::Vector2d& q : k.points)
        if ((pose.apply(q) - prior.translation()).norm() <= reach)
          w.push_back(pose.apply(q));
      front_points_.insert(front_points_.end(), w.begin(), w.end());
      scans.emplace_back(pose.apply(k.sensor), std::move(w));
    }
    // The submap as an occupancy grid (makeOccupancySubmap: no creep).
    front_submap_ = makeOccupancySubmap(scans, params_.match_resolution, params_.field_max_distance);
    front_built_at_ = prev;
  }
  if (front_submap_.empty())
    return false;
  const Points2& submap = front_points_;
  const Submap& field = front_submap_;
  const loc::Scan2D scan = toScan2D(key.match_points);
  const auto good = [&](const loc::MatchResult& r) {
    return r.usable() && r.inlier_ratio >= params_.front_min_inliers && r.pose.finite();
  };
  const Eigen::Matrix3d weighted_prior = prior_info * (params_.point_sigma * params_.point_sigma);
  loc::MatchResult r = matcher_.match(*field.field, scan, toLoc(prior), &weighted_prior);
  if (!good(r))
  {
    // The odometry prior is too far off (slip, a bump): search a window for a new start.
    ++stats_.front_fallbacks;
    const CorrelativeMatcher csm(
        LikelihoodGrid::fromPoints(submap, params_.resolution, params_.match_sigma, params_.front_linear_window + 0.5),
        4);
    CorrelativeSearch search;
    search.linear_window = params_.front_linear_window;
    search.angular_window = params_.front_angular_window;
    search.find_second = false;
    const CorrelativeResult c = csm.match(key.match_points, prior, search);
    if (!c.found || c.score < params_.front_min_score)
      return false;
    r = matcher_.match(*field.field, scan, toLoc(c.pose), nullptr);
    if (!good(r))
      return false;
  }
  estimate = fromLoc(r.pose);
  covariance = r.covariance;
  return true;
}

void Mapper::tryLoopClosure(int node)
{
  const KeyScan& key = keys_[static_cast<std::size_t>(node)];
  const Pose2& here = graph_.node(node);
  // A revisit: the nearest old node within loop_search_radius. Else, now and then, an intermediate
  // closure: the nearest node driven loop_near_min_travel ago within loop_near_radius.
  int best = -1, near = -1;
  double best_d = params_.loop_search_radius, near_d = params_.loop_near_radius;
  for (int i = 0; i + params_.loop_min_gap <= node; ++i)
  {
    const double travel = key.travelled - keys_[static_cast<std::size_t>(i)].travelled;
    if (travel < params_.loop_min_travel)
      continue;
    const double d = distance(graph_.node(i), here);
    if (d <= best_d)
    {
      best_d = d;
      best = i;
    }
    if (travel >= params_.loop_near_min_travel && d <= near_d)
    {
      near_d = d;
      near = i;
    }
  }
  if (best >= 0)
    closeLoop(node, best, false);
  else if (near >= 0 && params_.loop_near_radius > 0.0 && node - last_near_attempt_ >= params_.loop_near_every)
  {
    last_near_attempt_ = node;
    closeLoop(node, near, true);
  }
}

void Mapper::closeLoop(int node, int best, bool intermediate)
{
  const KeyScan& key = keys_[static_cast<std::size_t>(node)];
  const Pose2& here = graph_.node(node);
  ++stats_.loop_attempts;
  const Pose2 prior = between(graph_.node(best), here);  // the key scan in the candidate's frame
  double linear = params_.loop_linear_window, angular = params_.loop_angular_window;
  int half = params_.loop_submap_half;
  if (intermediate)
  {
    // The window: 3 sigma of the relative pose, which grows with the driving between the nodes.
    ++stats_.loop_near_attempts;
    const double travel = key.travelled - keys_[static_cast<std::size_t>(best)].travelled;
    linear = std::min(linear, std::max(params_.loop_near_min_window, 3.0 * params_.loop_near_drift_per_m * travel));
    angular = std::min(
        angular, std::max(params_.loop_near_min_angular_window, 3.0 * params_.loop_near_drift_yaw_per_m * travel));
    half = params_.loop_near_submap_half;
  }
  // The candidate's submap, in its frame: its neighbours that are old enough (an intermediate
  // closure's: only their points the key scan can reach).
  const Pose2 anchor_inv = graph_.node(best).inverse();
  const double reach = params_.match_max_range + linear + 1.0;
  Points2 submap;
  std::vector<SubmapScan> scans;
  const int last = std::min(node - params_.loop_min_gap, best + half);
  for (int i = std::max(0, best - half); i <= last; ++i)
  {
    const KeyScan& k = keys_[static_cast<std::size_t>(i)];
    const Pose2 rel = anchor_inv * graph_.node(i);
    Points2 pts = transformPoints(rel, k.points);
    if (intermediate)
      pts.erase(std::remove_if(pts.begin(), pts.end(),
                               [&](const Eigen::Vector2d& q) { return (q - prior.translation()).norm() > reach; }),
                pts.end());
    submap.insert(submap.end(), pts.begin(), pts.end());
    scans.emplace_back(rel.apply(k.sensor), std::move(pts));
  }
  // The points searched: an intermediate closure's key scan sees much the candidate never saw.
  Points2 searched = key.match_points;
  if (intermediate)
  {
    searched = overlappingPoints(key.match_points, prior, submap, linear + 2.0 * params_.match_sigma);
    if (static_cast<double>(searched.size()) < params_.loop_near_min_overlap * key.match_points.size() ||
        static_cast<int>(searched.size()) < params_.matcher.min_points)
    {
      ++stats_.loop_low_overlap;
      return;
    }
  }
  LoopAttempt attempt;
  attempt.from = best;
  attempt.to = node;
  attempt.intermediate = intermediate;
  if (!submap.empty())
  {
    const CorrelativeMatcher matcher(
        LikelihoodGrid::fromPoints(submap, params_.resolution, params_.match_sigma, linear + 1.0), params_.loop_depth);
    CorrelativeSearch search;
    search.linear_window = linear;
    search.angular_window = angular;
    search.exclusion_radius = std::min(params_.loop_exclusion_radius, 0.5 * linear);
    search.exclusion_angle = 0.5 * angular;
    search.find_second = true;
    attempt.result = matcher.match(searched, prior, search);
  }
  const CorrelativeResult& r = attempt.result;
  if (!r.found || r.score < params_.loop_min_score)
    ++stats_.loop_low_score;
  else if (r.ambiguity() > params_.loop_max_ambiguity)
    ++stats_.loop_ambiguous;
  else
  {
    const Submap field = makeOccupancySubmap(scans, params_.match_resolution, params_.field_max_distance);
    const loc::MatchResult m = matcher_.match(*field.field, toScan2D(searched), toLoc(r.pose), nullptr);
    attempt.refined = fromLoc(m.pose);
    attempt.covariance = m.covariance;
    attempt.inlier_ratio = m.inlier_ratio;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(m.covariance.topLeftCorner<2, 2>());
    const double sigma_xy = std::sqrt(std::max(0.0, eig.eigenvalues().maxCoeff()));
    const double sigma_yaw = std::sqrt(std::max(0.0, m.covariance(2, 2)));
    // Consistency: the refined match stays at the search's and, for an intermediate closure, within
    // the uncertainty window of the current estimate.
    const Pose2 correction = between(prior, attempt.refined);
    const bool consistent = distance(attempt.refined, r.pose) <= 2.0 * params_.resolution &&
                            (!intermediate || (std::hypot(correction.x, correction.y) <= linear * std::sqrt(2.0) &&
                                               std::fabs(correction.yaw) <= angular));
    if (m.usable() && m.pose.finite() && m.inlier_ratio >= params_.loop_min_inliers &&
        sigma_xy <= params_.loop_max_sigma_xy && sigma_yaw <= params_.loop_max_sigma_yaw && consistent)
      attempt.accepted = true;
    else
      ++stats_.loop_uncertain;
  }
  loops_.push_back(attempt);
  if (!attempt.accepted)
    return;
  PoseEdge edge;
  edge.from = best;
  edge.to = node;
  edge.type = EdgeType::kLoop;
  edge.measurement = attempt.refined;
  edge.information = withFloor(attempt.covariance, params_.loop_sigma_xy, params_.loop_sigma_yaw);
  graph_.addEdge(edge);
  ++stats_.loop_closures;
  stats_.loop_near_closures += intermediate ? 1 : 0;
  optimize();
  front_built_at_ = -1;  // the submap's poses moved
  last_closure_ = node;
}

OptimizationSummary Mapper::optimize()
{
  stats_.last_optimization = graph_.optimize();
  ++stats_.optimizations;
  return stats_.last_optimization;
}

Pose2 Mapper::pose(const Pose2& odom) const
{
  if (keys_.empty())
    return params_.initial_pose;
  return graph_.nodes().back() * between(keys_.back().odom, odom);
}

std::vector<Pose2> Mapper::odometryTrajectory() const
{
  std::vector<Pose2> out;
  out.reserve(keys_.size());
  for (const KeyScan& k : keys_)
    out.push_back(params_.initial_pose * between(keys_.front().odom, k.odom));
  return out;
}

trolley::Grid Mapper::render() const
{
  if (keys_.empty())
    return trolley::Grid();
  Eigen::Vector2d lo = graph_.node(0).translation(), hi = lo;
  std::vector<Points2> world(keys_.size());
  for (std::size_t i = 0; i < keys_.size(); ++i)
  {
    world[i] = transformPoints(graph_.node(static_cast<int>(i)), keys_[i].points);
    for (const Eigen::Vector2d& p : world[i])
    {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  }
  LogOddsGrid grid = LogOddsGrid::covering(lo, hi, 2.0 * params_.resolution, params_.resolution, params_.grid);
  for (std::size_t i = 0; i < keys_.size(); ++i)
    grid.insertScan(graph_.node(static_cast<int>(i)).apply(keys_[i].sensor), world[i]);
  return grid.toGrid();
}

}  // namespace trolley_mapping
