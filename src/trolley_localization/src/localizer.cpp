#include "trolley_localization/localizer.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <cmath>
#include <stdexcept>
#include <string>

namespace trolley
{
namespace localization
{

const char* toString(LocalizerState s)
{
  switch (s)
  {
    case LocalizerState::kNoMap:
      return "no map";
    case LocalizerState::kUninitialised:
      return "no initial pose";
    case LocalizerState::kSearching:
      return "not converged";
    case LocalizerState::kTracking:
      return "tracking";
  }
  return "?";
}

const char* toString(UpdateOutcome o)
{
  switch (o)
  {
    case UpdateOutcome::kUpdated:
      return "updated";
    case UpdateOutcome::kSkipped:
      return "skipped";
    case UpdateOutcome::kNoMap:
      return "no map";
    case UpdateOutcome::kNotInitialised:
      return "no initial pose";
    case UpdateOutcome::kOdometryJump:
      return "odometry jump";
    case UpdateOutcome::kBadInput:
      return "bad input";
    case UpdateOutcome::kSearchInProgress:
      return "global search in progress";
  }
  return "?";
}

void LocalizerParams::validate() const
{
  auto req = [](bool ok, const char* key, const std::string& what) {
    if (!ok)
      throw std::invalid_argument(std::string("localization parameter '") + key + "' " + what);
  };
  auto nonneg = [&](double v, const char* key) { req(std::isfinite(v) && v >= 0.0, key, "must be >= 0"); };
  auto pos = [&](double v, const char* key) { req(std::isfinite(v) && v > 0.0, key, "must be > 0"); };
  field.validate();
  filter.validate();
  matcher.validate();
  scan.validate();
  nonneg(update_min_d, "update_min_d");
  nonneg(update_min_a, "update_min_a");
  nonneg(update_min_rate, "update_min_rate");
  req(std::isfinite(refine_min_inlier_ratio) && refine_min_inlier_ratio >= 0.0 && refine_min_inlier_ratio <= 1.0,
      "refine_min_inlier_ratio", "must be in [0, 1]");
  pos(refine_max_correction, "refine_max_correction");
  pos(refine_max_correction_yaw, "refine_max_correction_yaw");
  pos(prior_min_std_xy, "prior_min_std_xy");
  pos(prior_min_std_yaw, "prior_min_std_yaw");
  pos(odom_jump_distance, "odom_jump_distance");
  pos(odom_jump_angle, "odom_jump_angle");
  nonneg(covariance_growth_xy, "covariance_growth_xy");
  nonneg(covariance_growth_yaw, "covariance_growth_yaw");
  pos(initial_std_xy, "initial_std_xy");
  pos(initial_std_yaw, "initial_std_yaw");
}

Localizer::Localizer(const LocalizerParams& params)
  : p_(params)
  , filter_((params.validate(), params.filter))
  , matcher_(params.matcher)
{
}

void Localizer::setMap(const Grid& grid)
{
  auto f = std::make_unique<DistanceField>(grid, p_.field);  // throws: the old map stays
  field_ = std::move(f);
  const bool global = filter_.searching() == SearchKind::kGlobal;
  filter_.setMap(field_.get());  // drops a running search (its candidates are of the old map)
  if (global && pending_ == Pending::kNone)
    pending_ = Pending::kGlobal;  // restarted on the new map
  if (state_ == LocalizerState::kNoMap)
    state_ = LocalizerState::kUninitialised;
}

void Localizer::setPose(const Pose2& pose, const Eigen::Matrix3d& cov)
{
  pending_ = Pending::kPose;
  pending_pose_ = pose;
  Eigen::Matrix3d c = cov;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(0.5 * (c + c.transpose()));
  if (!c.allFinite() || es.eigenvalues().minCoeff() <= 0.0)
  {
    c.setZero();
    c.diagonal() << p_.initial_std_xy * p_.initial_std_xy, p_.initial_std_xy * p_.initial_std_xy,
        p_.initial_std_yaw * p_.initial_std_yaw;
  }
  pending_cov_ = c;
}

bool Localizer::startGlobal()
{
  if (!field_)
    return false;
  pending_ = Pending::kGlobal;
  use_reference_ = false;  // the user says the last pose is wrong
  return true;
}

void Localizer::applyPending(const Pose2& odom)
{
  if (pending_ == Pending::kPose)
  {
    filter_.initialise(pending_pose_, pending_cov_);
    map_to_odom_ = compose(pending_pose_, inverse(odom));
    good_cov_ = pending_cov_;
    has_pose_ = true;
    use_reference_ = true;
    state_ = LocalizerState::kSearching;
  }
  pending_ = Pending::kNone;
  update_stamp_ = -1e300;  // update on this scan
}

LocalizerOutput Localizer::carried(double stamp, UpdateOutcome why) const
{
  LocalizerOutput o;
  o.outcome = why;
  o.state = state_;
  o.particles = static_cast<int>(filter_.particles().size());
  o.has_pose = has_pose_;
  o.map_to_odom = map_to_odom_;
  o.pose = compose(map_to_odom_, last_odom_);
  o.since_good = std::max(0.0, stamp - good_stamp_);
  o.covariance = good_cov_;
  o.covariance(0, 0) += p_.covariance_growth_xy * p_.covariance_growth_xy * o.since_good;
  o.covariance(1, 1) += p_.covariance_growth_xy * p_.covariance_growth_xy * o.since_good;
  o.covariance(2, 2) += p_.covariance_growth_yaw * p_.covariance_growth_yaw * o.since_good;
  o.search = filter_.searching();
  o.search_progress = filter_.searchProgress();
  return o;
}

LocalizerOutput Localizer::carry(double stamp, const Pose2* odom, UpdateOutcome why)
{
  if (odom && odom->finite() && has_odom_)
  {
    const Pose2 d = between(last_odom_, *odom);
    if (std::hypot(d.x, d.y) <= p_.odom_jump_distance && std::fabs(d.yaw) <= p_.odom_jump_angle)
      filter_.predict(last_odom_, *odom);
    last_odom_ = *odom;
  }
  return carried(stamp, why);
}

LocalizerOutput Localizer::process(double stamp, const Pose2& odom, const Scan2D& scan)
{
  if (!odom.finite() || !std::isfinite(stamp))
    return carried(stamp, UpdateOutcome::kBadInput);
  if (!field_)
    return carry(stamp, &odom, UpdateOutcome::kNoMap);
  // 1. odometry
  bool jumped = false;
  if (has_odom_)
  {
    const Pose2 d = between(last_odom_, odom);
    if (std::hypot(d.x, d.y) > p_.odom_jump_distance || std::fabs(d.yaw) > p_.odom_jump_angle)
    {
      jumped = true;
      // keep the map pose of the base: map->odom absorbs the jump
      map_to_odom_ = compose(compose(map_to_odom_, last_odom_), inverse(odom));
      update_odom_ = odom;
    }
    else
      filter_.predict(last_odom_, odom);
  }
  last_odom_ = odom;
  has_odom_ = true;
  if (jumped)
    return carried(stamp, UpdateOutcome::kOdometryJump);
  if (pending_ != Pending::kNone)
  {
    if (pending_ == Pending::kGlobal)
    {
      if (scan.validCount() < 3)
        return carried(stamp, UpdateOutcome::kBadInput);
      if (!filter_.startGlobalSearch(scan))
        filter_.initialiseGlobal(nullptr);  // too few beams for a search: uniform
      state_ = LocalizerState::kSearching;
    }
    applyPending(odom);
  }
  // a bounded share of a running candidate search (all of it with search_budget 0)
  const SearchStep search = filter_.advanceSearch(p_.filter.search_budget);
  if (search.finished)
    update_stamp_ = -1e300;  // weigh its particles on this scan
  auto without = [&](UpdateOutcome why) {
    LocalizerOutput c = carried(stamp, why);
    c.search_work = search.work;
    return c;
  };
  if (filter_.searching() == SearchKind::kGlobal)
    return without(UpdateOutcome::kSearchInProgress);
  if (!filter_.initialised())
    return without(UpdateOutcome::kNotInitialised);
  if (scan.validCount() < 3)
    return without(UpdateOutcome::kBadInput);
  // 2. trigger
  const Pose2 moved = between(update_odom_, odom);
  const bool due = std::hypot(moved.x, moved.y) >= p_.update_min_d || std::fabs(moved.yaw) >= p_.update_min_a ||
                   (p_.update_min_rate > 0.0 && stamp - update_stamp_ >= 1.0 / p_.update_min_rate);
  if (!due)
    return without(UpdateOutcome::kSkipped);
  // 3. update
  update_odom_ = odom;
  update_stamp_ = stamp;
  LocalizerOutput o;
  const Pose2 reference = compose(map_to_odom_, odom);  // the last good pose carried by odometry
  filter_.setSearchCentre(has_pose_ ? &reference : nullptr);
  o.filter = filter_.update(scan);
  o.filter.injected += search.injected;
  // after a collapse (kidnap), no refinement until the filter has re-converged by itself: the
  // refinement's feedback would hold the particles on the old, locally fitting pose
  if (o.filter.recovering)
    recovering_ = true;
  ParticleEstimate e = filter_.estimate(has_pose_ && use_reference_ ? &reference : nullptr);
  const bool injected = o.filter.injected > 0;
  if (injected)
    e.converged = false;  // the injected particles carry no weight yet: the next update decides
  Pose2 pose = e.pose;
  Eigen::Matrix3d cov = e.covariance;
  bool refined = false;
  if (e.converged && p_.refine && !o.filter.recovering && !recovering_)
  {
    Eigen::Matrix3d prior_cov = e.covariance;
    prior_cov(0, 0) = std::max(prior_cov(0, 0), p_.prior_min_std_xy * p_.prior_min_std_xy);
    prior_cov(1, 1) = std::max(prior_cov(1, 1), p_.prior_min_std_xy * p_.prior_min_std_xy);
    prior_cov(2, 2) = std::max(prior_cov(2, 2), p_.prior_min_std_yaw * p_.prior_min_std_yaw);
    const Eigen::Matrix3d prior = prior_cov.inverse();
    o.match = matcher_.match(*field_, scan, e.pose, prior.allFinite() ? &prior : nullptr);
    const Pose2 corr = between(e.pose, o.match.pose);
    if (o.match.usable() && o.match.inlier_ratio >= p_.refine_min_inlier_ratio &&
        std::hypot(corr.x, corr.y) <= p_.refine_max_correction && std::fabs(corr.yaw) <= p_.refine_max_correction_yaw)
    {
      pose = o.match.pose;
      cov = o.match.covariance;
      refined = true;
      if (p_.refine_feedback)
        filter_.shift(e.pose, pose);
    }
  }
  if (recovering_ && e.converged && !o.filter.recovering && e.modes <= 1)
    recovering_ = false;
  if (e.converged && state_ != LocalizerState::kTracking)
    filter_.resetAverages();  // w_slow from the tracked likelihood, not from the spread-out start
  if (!injected)
    state_ = e.converged ? LocalizerState::kTracking : LocalizerState::kSearching;
  if (e.converged)
  {
    map_to_odom_ = compose(pose, inverse(odom));
    good_cov_ = cov;
    good_stamp_ = stamp;
    has_pose_ = true;
    use_reference_ = true;
  }
  const LocalizerOutput c = carried(stamp, UpdateOutcome::kUpdated);
  o.outcome = UpdateOutcome::kUpdated;
  o.state = state_;
  o.has_pose = has_pose_;
  o.pose = c.pose;
  o.covariance = e.converged ? cov : c.covariance;
  o.map_to_odom = map_to_odom_;
  o.refined = refined;
  o.particles = static_cast<int>(filter_.particles().size());
  o.since_good = c.since_good;
  o.search = c.search;
  o.search_progress = c.search_progress;
  o.search_work = search.work;
  return o;
}

}  // namespace localization
}  // namespace trolley
