#include "trolley_localization/particle_filter.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace trolley
{
namespace localization
{

namespace
{
void require(bool ok, const std::string& key, const std::string& what)
{
  if (!ok)
    throw std::invalid_argument("particle filter parameter '" + key + "' " + what);
}
bool finitePositive(double v)
{
  return std::isfinite(v) && v > 0.0;
}

uint64_t binKey(const Pose2& p, double bin_xy, double bin_yaw)
{
  const auto bx = static_cast<int64_t>(std::floor(p.x / bin_xy));
  const auto by = static_cast<int64_t>(std::floor(p.y / bin_xy));
  const auto bt = static_cast<int64_t>(std::floor((p.yaw + M_PI) / bin_yaw));
  return (static_cast<uint64_t>(bx & 0x1fffff) << 42) | (static_cast<uint64_t>(by & 0x1fffff) << 21) |
         static_cast<uint64_t>(bt & 0x1fffff);
}
}  // namespace

void LikelihoodFieldParams::validate() const
{
  require(std::isfinite(z_hit) && z_hit >= 0.0, "sensor/z_hit", "must be >= 0");
  require(std::isfinite(z_rand) && z_rand > 0.0, "sensor/z_rand", "must be > 0 (a return off the map is possible)");
  require(finitePositive(sigma_hit), "sensor/sigma_hit", "must be > 0");
  require(max_beams >= 1, "sensor/max_beams", "must be >= 1");
  require(finitePositive(independent_beams), "sensor/independent_beams", "must be > 0");
}

void ParticleFilterParams::validate() const
{
  require(min_particles >= 1, "min_particles", "must be >= 1, got " + std::to_string(min_particles));
  require(max_particles >= min_particles, "max_particles",
          "must be >= min_particles, got " + std::to_string(max_particles));
  require(finitePositive(kld_err), "kld_err", "must be > 0");
  require(finitePositive(kld_z), "kld_z", "must be > 0");
  require(finitePositive(bin_xy), "bin_xy", "must be > 0");
  require(finitePositive(bin_yaw), "bin_yaw", "must be > 0");
  require(std::isfinite(resample_ess_ratio) && resample_ess_ratio > 0.0 && resample_ess_ratio <= 1.0,
          "resample_ess_ratio", "must be in (0, 1]");
  require(std::isfinite(alpha_slow) && alpha_slow > 0.0 && alpha_slow < 1.0, "alpha_slow", "must be in (0, 1)");
  require(std::isfinite(alpha_fast) && alpha_fast > alpha_slow && alpha_fast <= 1.0, "alpha_fast",
          "must be in (alpha_slow, 1]");
  require(std::isfinite(injection_threshold) && injection_threshold >= 0.0 && injection_threshold < 1.0,
          "injection_threshold", "must be in [0, 1)");
  require(finitePositive(candidate_density), "candidate_density", "must be > 0");
  require(min_candidates >= 1, "min_candidates", "must be >= 1");
  require(max_candidates >= min_candidates, "max_candidates", "must be >= min_candidates");
  require(candidate_yaws >= 1, "candidate_yaws", "must be >= 1");
  require(candidate_beams >= 3, "candidate_beams", "must be >= 3");
  require(polish >= 1, "polish", "must be >= 1");
  require(finitePositive(candidate_truncation), "candidate_truncation", "must be > 0");
  require(reset_modes >= 1, "reset_modes", "must be >= 1");
  require(std::isfinite(local_radius) && local_radius >= 0.0, "local_radius", "must be >= 0");
  require(finitePositive(local_step), "local_step", "must be > 0");
  require(std::isfinite(local_yaw) && local_yaw >= 0.0, "local_yaw", "must be >= 0");
  require(std::isfinite(injection_global_share) && injection_global_share >= 0.0 && injection_global_share <= 1.0,
          "injection_global_share", "must be in [0, 1]");
  require(std::isfinite(local_share) && local_share >= 0.0 && local_share <= 1.0, "local_share", "must be in [0, 1]");
  require(std::isfinite(free_clearance) && free_clearance >= 0.0, "free_clearance", "must be >= 0");
  require(finitePositive(cluster_radius), "cluster_radius", "must be > 0");
  require(finitePositive(converged_std_xy), "converged_std_xy", "must be > 0");
  require(finitePositive(converged_std_yaw), "converged_std_yaw", "must be > 0");
  require(std::isfinite(converged_weight) && converged_weight > 0.0 && converged_weight <= 1.0, "converged_weight",
          "must be in (0, 1]");
  require(std::isfinite(mode_weight) && mode_weight > 0.0 && mode_weight <= converged_weight, "mode_weight",
          "must be in (0, converged_weight]");
  require(max_modes >= 1, "max_modes", "must be >= 1");
  require(seed >= 0, "seed", "must be >= 0");
  require(search_budget >= 0, "search_budget", "must be >= 0 (0: a search at once)");
  motion.validate();
  sensor.validate();
}

int kldBound(int k, double err, double z)
{
  if (k <= 1)
    return 1;
  const double a = 2.0 / (9.0 * (k - 1));
  const double b = 1.0 - a + std::sqrt(a) * z;
  return static_cast<int>(std::ceil((k - 1) / (2.0 * err) * b * b * b));
}

ParticleFilter::ParticleFilter(const ParticleFilterParams& params)
  : p_(params)
  , rng_(static_cast<uint64_t>(params.seed))
{
  p_.validate();
  ScanMatcherParams mp;
  mp.max_iterations = 10;
  mp.loss_scale = 0.1;
  polisher_ = ScanMatcher(mp);
}

void ParticleFilter::setMap(const DistanceField* field)
{
  field_ = field;
  cancelSearch();  // its candidates are of the old map
  free_.clear();
  blocks_.clear();
  if (!field_ || field_->empty())
    return;
  const Grid& g = field_->grid();
  for (int cy = 0; cy < g.height; ++cy)
    for (int cx = 0; cx < g.width; ++cx)
    {
      const int8_t v = g.at(cx, cy);
      if (v >= 0 && v < 20 && field_->cell(cx, cy) >= p_.free_clearance)
        free_.push_back(cy * g.width + cx);
    }
  // the global candidates' lattice: blocks of side h with h^2 = free area / positions
  const double area = static_cast<double>(free_.size()) * g.resolution * g.resolution;
  const int positions = std::clamp(static_cast<int>(std::ceil(area * p_.candidate_density)), p_.min_candidates,
                                   p_.max_candidates);
  const int hc = std::max(1, static_cast<int>(std::lround(std::sqrt(area / positions) / g.resolution)));
  std::unordered_map<int64_t, std::size_t> block_of;
  blocks_.clear();
  for (int idx : free_)
  {
    const int64_t key = static_cast<int64_t>((idx / g.width) / hc) * (g.width / hc + 1) + (idx % g.width) / hc;
    auto it = block_of.find(key);
    if (it == block_of.end())
    {
      it = block_of.emplace(key, blocks_.size()).first;
      blocks_.emplace_back();
    }
    blocks_[it->second].push_back(idx);
  }
}

void ParticleFilter::initialise(const Pose2& pose, const Eigen::Matrix3d& cov)
{
  Eigen::Matrix3d c = 0.5 * (cov + cov.transpose());
  c.diagonal().array() += 1e-9;
  Eigen::LLT<Eigen::Matrix3d> llt(c);
  const Eigen::Matrix3d L = llt.info() == Eigen::Success ? Eigen::Matrix3d(llt.matrixL()) : Eigen::Matrix3d::Zero();
  std::normal_distribution<double> n01(0.0, 1.0);
  const int n = std::max(p_.min_particles, std::min(p_.max_particles, 500));
  cancelSearch();  // a given pose overrides a search
  particles_.assign(static_cast<std::size_t>(n), Particle());
  for (Particle& q : particles_)
  {
    const Eigen::Vector3d e = L * Eigen::Vector3d(n01(rng_), n01(rng_), n01(rng_));
    q.pose = { pose.x + e.x(), pose.y + e.y(), wrapAngle(pose.yaw + e.z()) };
    q.weight = 1.0 / n;
  }
  w_slow_ = w_fast_ = 0.0;
}

Pose2 ParticleFilter::randomFreePose()
{
  const Grid& g = field_->grid();
  std::uniform_int_distribution<std::size_t> pick(0, free_.size() - 1);
  std::uniform_real_distribution<double> u(0.0, 1.0), yaw(-M_PI, M_PI);
  const int idx = free_[pick(rng_)];
  double x, y;
  g.cellToWorld(idx % g.width, idx / g.width, x, y);
  const double j = g.resolution * (u(rng_) - 0.5), k = g.resolution * (u(rng_) - 0.5);
  return { x + j, y + k, yaw(rng_) };
}

void ParticleFilter::selectBeams(const Scan2D& scan, int max_beams, std::vector<Point2>& out) const
{
  out.clear();
  const std::size_t n = scan.validCount();
  if (n == 0)
    return;
  const double step = std::max(1.0, static_cast<double>(n) / max_beams);
  double next = 0.0;
  std::size_t k = 0;
  for (std::size_t i = 0; i < scan.size(); ++i)
  {
    if (!scan.valid[i])
      continue;
    if (static_cast<double>(k++) >= next)
    {
      out.push_back(scan.points[i]);
      next += step;
    }
  }
}

double ParticleFilter::beamLikelihood(const Pose2& pose, const std::vector<Point2>& beams) const
{
  if (beams.empty() || !field_)
    return 0.0;
  const LikelihoodFieldParams& s = p_.sensor;
  const double c = std::cos(pose.yaw), sn = std::sin(pose.yaw), k = -0.5 / (s.sigma_hit * s.sigma_hit);
  double sum = 0.0;
  for (const Point2& b : beams)
  {
    const double d = field_->nearestDistance(pose.x + c * b.x - sn * b.y, pose.y + sn * b.x + c * b.y);
    sum += std::log(s.z_hit * std::exp(k * d * d) + s.z_rand);
  }
  return std::exp(sum / beams.size());
}

bool ParticleFilter::initialiseGlobal(const Scan2D* scan)
{
  if (!field_ || free_.empty())
    return false;
  if (scan && startGlobalSearch(*scan))
  {
    advanceSearch(0);
    return true;
  }
  const std::vector<Pose2> poses = uniformPoses(p_.max_particles);
  particles_.resize(poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i)
    particles_[i] = { poses[i], 1.0 / poses.size() };
  w_slow_ = w_fast_ = 0.0;
  return true;
}

void ParticleFilter::predict(const Pose2& u0, const Pose2& u1)
{
  if (search_.kind != SearchKind::kNone)
    search_.moved = compose(search_.moved, between(u0, u1));
  const OdometryStep st = decompose(u0, u1);
  if (st.trans == 0.0 && st.rot1 == 0.0 && st.rot2 == 0.0)
    return;
  for (Particle& q : particles_)
    q.pose = sampleMotion(q.pose, st, p_.motion, rng_);
}

void ParticleFilter::shift(const Pose2& from, const Pose2& to)
{
  const Pose2 d = compose(to, inverse(from));  // to = d * from
  for (Particle& q : particles_)
    q.pose = compose(d, q.pose);
}

ParticleUpdate ParticleFilter::update(const Scan2D& scan)
{
  ParticleUpdate u;
  if (!field_ || particles_.empty())
    return u;
  selectBeams(scan, p_.sensor.max_beams, beams_);
  u.beams = static_cast<int>(beams_.size());
  if (beams_.empty())
    return u;
  const double scale = p_.sensor.independent_beams;
  std::vector<double> logw(particles_.size());
  double w_avg = 0.0;
  for (std::size_t j = 0; j < particles_.size(); ++j)
  {
    const double m = beamLikelihood(particles_[j].pose, beams_);
    w_avg += particles_[j].weight * m;
    logw[j] = std::log(std::max(particles_[j].weight, 1e-300)) + scale * std::log(std::max(m, 1e-300));
  }
  const double mx = *std::max_element(logw.begin(), logw.end());
  double sum = 0.0;
  for (std::size_t j = 0; j < particles_.size(); ++j)
    sum += (particles_[j].weight = std::exp(logw[j] - mx));
  double sum2 = 0.0;
  for (Particle& q : particles_)
  {
    q.weight /= sum;
    sum2 += q.weight * q.weight;
  }
  u.ess = 1.0 / sum2;
  u.w_avg = w_avg;
  if (w_slow_ <= 0.0)
    w_slow_ = w_fast_ = w_avg;
  else
  {
    w_slow_ += p_.alpha_slow * (w_avg - w_slow_);
    w_fast_ += p_.alpha_fast * (w_avg - w_fast_);
  }
  u.w_slow = w_slow_;
  u.w_fast = w_fast_;
  const double p_inject = std::max(0.0, 1.0 - w_fast_ / w_slow_);
  const bool inject = p_inject > p_.injection_threshold;
  u.recovering = inject;
  if (inject && search_.kind == SearchKind::kNone)
  {
    // the injected poses come from a candidate search over a few updates (advanceSearch())
    const int n_inject = std::min(p_.max_particles, static_cast<int>(std::lround(p_inject * p_.max_particles)));
    w_fast_ = w_slow_;  // the injected hypotheses get a fresh chance before the next injection
    if (!startSearch(SearchKind::kInjection, scan, has_centre_ ? &centre_ : nullptr, n_inject))
    {
      resample(uniformPoses(n_inject));  // too few beams for a search
      u.resampled = true;
      u.injected = n_inject;
    }
    else if (p_.search_budget == 0)
    {
      const SearchStep st = advanceSearch(0);
      u.resampled = true;
      u.injected = st.injected;
    }
  }
  if (!u.resampled && u.ess < p_.resample_ess_ratio * particles_.size())
  {
    resample({});
    u.resampled = true;
  }
  return u;
}

void ParticleFilter::resample(const std::vector<Pose2>& injected)
{
  const int nmax = p_.max_particles;
  // low-variance (systematic) draw of nmax samples, then shuffled: any prefix is unbiased
  std::vector<Pose2> draw;
  draw.reserve(static_cast<std::size_t>(nmax));
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const double step = 1.0 / nmax;
  double r = u01(rng_) * step, c = particles_[0].weight;
  std::size_t i = 0;
  for (int m = 0; m < nmax; ++m)
  {
    const double target = r + m * step;
    while (target > c && i + 1 < particles_.size())
      c += particles_[++i].weight;
    draw.push_back(particles_[i].pose);
  }
  std::shuffle(draw.begin(), draw.end(), rng_);
  std::vector<Particle> next;
  next.reserve(static_cast<std::size_t>(nmax));
  std::unordered_map<uint64_t, int> bins;
  bins.reserve(static_cast<std::size_t>(nmax));
  std::size_t d = 0, k = 0;
  while (static_cast<int>(next.size()) < nmax)
  {
    const Pose2 pose = k < injected.size() ? injected[k++] : draw[d++];
    next.push_back({ pose, 0.0 });
    bins[binKey(pose, p_.bin_xy, p_.bin_yaw)] += 1;
    const int n = static_cast<int>(next.size());
    if (n >= p_.min_particles && n >= kldBound(static_cast<int>(bins.size()), p_.kld_err, p_.kld_z) &&
        k >= injected.size())
      break;
    if (d >= draw.size())
      break;
  }
  for (Particle& q : next)
    q.weight = 1.0 / next.size();
  particles_.swap(next);
}

ParticleEstimate ParticleFilter::estimate(const Pose2* reference) const
{
  ParticleEstimate best;
  if (particles_.empty())
    return best;
  // KLD bins by weight, heaviest first
  std::unordered_map<uint64_t, std::pair<double, std::size_t>> bins;
  bins.reserve(particles_.size());
  for (std::size_t j = 0; j < particles_.size(); ++j)
  {
    auto& b = bins[binKey(particles_[j].pose, p_.bin_xy, p_.bin_yaw)];
    if (b.first == 0.0 || particles_[j].weight > particles_[b.second].weight)
      b.second = j;
    b.first += particles_[j].weight;
  }
  std::vector<std::pair<double, std::size_t>> order;
  order.reserve(bins.size());
  for (const auto& kv : bins)
    order.push_back(kv.second);
  std::sort(order.begin(), order.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<uint8_t> taken(particles_.size(), 0);
  const double r2 = p_.cluster_radius * p_.cluster_radius;
  std::vector<ParticleEstimate> modes;
  for (const auto& bin : order)
  {
    if (static_cast<int>(modes.size()) >= p_.max_modes)
      break;
    if (taken[bin.second])
      continue;
    const Pose2 seed = particles_[bin.second].pose;
    double w = 0.0, mx = 0.0, my = 0.0, sc = 0.0, ss = 0.0;
    std::vector<std::size_t> members;
    for (std::size_t j = 0; j < particles_.size(); ++j)
    {
      const Pose2& q = particles_[j].pose;
      if (taken[j] || (q.x - seed.x) * (q.x - seed.x) + (q.y - seed.y) * (q.y - seed.y) > r2 ||
          std::fabs(wrapAngle(q.yaw - seed.yaw)) >= 0.5)
        continue;
      taken[j] = 1;
      members.push_back(j);
      const double qw = particles_[j].weight;
      w += qw;
      mx += qw * q.x;
      my += qw * q.y;
      sc += qw * std::cos(q.yaw);
      ss += qw * std::sin(q.yaw);
    }
    if (w <= 0.0)
      continue;
    ParticleEstimate e;
    e.pose = { mx / w, my / w, std::atan2(ss, sc) };
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (std::size_t j : members)
    {
      const Pose2& q = particles_[j].pose;
      const Eigen::Vector3d d(q.x - e.pose.x, q.y - e.pose.y, wrapAngle(q.yaw - e.pose.yaw));
      cov.noalias() += (particles_[j].weight / w) * d * d.transpose();
    }
    e.covariance = cov;
    e.cluster_weight = w;
    modes.push_back(e);
  }
  auto tight = [&](const ParticleEstimate& e) {
    return std::sqrt(e.covariance(0, 0)) < p_.converged_std_xy && std::sqrt(e.covariance(1, 1)) < p_.converged_std_xy &&
           std::sqrt(e.covariance(2, 2)) < p_.converged_std_yaw;
  };
  best = *std::max_element(modes.begin(), modes.end(),
                           [](const auto& a, const auto& b) { return a.cluster_weight < b.cluster_weight; });
  int strong = 0;
  for (const ParticleEstimate& e : modes)
    strong += e.cluster_weight >= p_.mode_weight ? 1 : 0;
  best.converged = best.cluster_weight >= p_.converged_weight && tight(best);
  if (reference)
  {
    const double heaviest = best.cluster_weight;
    double dmin = 1e300;
    for (const ParticleEstimate& e : modes)
    {
      const double d = std::hypot(e.pose.x - reference->x, e.pose.y - reference->y) +
                       std::fabs(wrapAngle(e.pose.yaw - reference->yaw));  // 1 rad counts as 1 m
      if (e.cluster_weight >= p_.mode_weight * heaviest && tight(e) && d < dmin)
      {
        dmin = d;
        best = e;
        best.converged = true;
      }
    }
  }
  best.modes = strong;
  return best;
}

}  // namespace localization
}  // namespace trolley
