/// @file particle_reset.cpp
/// The particle filter's sensor resetting (particle_filter.h): candidate poses from the scan over
/// the free space (global) and around the last pose (local), refined into distinct modes, and the
/// reset particles drawn around them. No ROS.

#include <algorithm>
#include <cmath>
#include <random>

#include "trolley_localization/particle_filter.h"

namespace trolley
{
namespace localization
{

namespace
{
struct Cand
{
  double cost;
  Pose2 pose;
  bool operator<(const Cand& o) const { return cost < o.cost; }
};
}  // namespace

ParticleFilter::Candidates ParticleFilter::bestCandidates(const Scan2D& scan, const Pose2* around)
{
  Candidates out;
  if (!field_ || free_.empty())
    return out;
  std::vector<Point2> beams;
  selectBeams(scan, p_.candidate_beams, beams);
  if (beams.size() < 3)
    return out;
  const Grid& g = field_->grid();
  const double trunc2 = p_.candidate_truncation * p_.candidate_truncation;
  const std::size_t keep = static_cast<std::size_t>(p_.polish);
  // max-heaps of the best `keep` (exact pruning: a cost only grows with the beams)
  // headings yaw0 + k 2 pi / candidate_yaws for k in [k0, k1]
  auto tryPosition = [&](std::vector<Cand>& heap, double x, double y, double yaw0, int k0, int k1) {
    for (int k = k0; k <= k1; ++k)
    {
      const double yaw = wrapAngle(yaw0 + 2.0 * M_PI * k / p_.candidate_yaws);
      const double c = std::cos(yaw), s = std::sin(yaw);
      const double bound = heap.size() >= keep ? heap.front().cost : 1e300;
      double cost = 0.0;
      for (const Point2& b : beams)
      {
        const double d = field_->nearestDistance(x + c * b.x - s * b.y, y + s * b.x + c * b.y);
        cost += std::min(d * d, trunc2);
        if (cost >= bound)
          break;
      }
      if (cost >= bound)
        continue;
      heap.push_back({ cost, { x, y, yaw } });
      std::push_heap(heap.begin(), heap.end());
      if (heap.size() > keep)
      {
        std::pop_heap(heap.begin(), heap.end());
        heap.pop_back();
      }
    }
  };
  // global: one random free cell per block of the lattice (stratified over the free space)
  std::vector<Cand> global, local;
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  // (with a local search, an injection covers a random share of the blocks: it is paid while
  // tracking, the local search finds the usual kidnap, the share a far one over a few injections)
  const bool with_local = around && around->finite() && p_.local_radius > 0.0;
  const double share = with_local ? p_.injection_global_share : 1.0;
  for (const std::vector<int>& block : blocks_)
  {
    if (share < 1.0 && u01(rng_) >= share)
      continue;
    const int idx = block[static_cast<std::size_t>(u01(rng_) * block.size()) % block.size()];
    double x, y;
    g.cellToWorld(idx % g.width, idx / g.width, x, y);
    tryPosition(global, x, y, 2.0 * M_PI * u01(rng_), 0, p_.candidate_yaws - 1);
  }
  // local: a dense lattice around the last pose (a kidnapped robot is usually near it)
  if (with_local)
  {
    const int n = static_cast<int>(std::floor(p_.local_radius / p_.local_step));
    const int ky = std::min(p_.candidate_yaws / 2,
                            static_cast<int>(std::floor(p_.local_yaw * p_.candidate_yaws / (2.0 * M_PI))));
    for (int i = -n; i <= n; ++i)
      for (int j = -n; j <= n; ++j)
      {
        if (std::hypot(i, j) * p_.local_step > p_.local_radius)
          continue;
        const double x = around->x + i * p_.local_step, y = around->y + j * p_.local_step;
        int cx, cy;
        if (!g.worldToCell(x, y, cx, cy) || g.at(cx, cy) < 0 || g.at(cx, cy) >= 20 ||
            field_->cell(cx, cy) < p_.free_clearance)
          continue;
        tryPosition(local, x, y, around->yaw, -ky, ky);
      }
  }
  Scan2D sub;  // more beams for the refinement than for the coarse score
  selectBeams(scan, 120, beams);
  for (const Point2& b : beams)
    sub.push(b.x, b.y);
  // refined, distinct (as estimate() clusters), best first
  auto modes = [&](std::vector<Cand>& heap, std::vector<Pose2>& poses, int max_modes) {
    std::vector<Cand> polished;
    for (const Cand& c : heap)
    {
      const MatchResult r = polisher_.match(*field_, sub, c.pose);
      if (r.usable())
        polished.push_back({ -r.score, r.pose });
    }
    std::sort(polished.begin(), polished.end());
    for (const Cand& c : polished)
    {
      bool dup = false;
      for (const Pose2& o : poses)
        dup = dup || (std::hypot(o.x - c.pose.x, o.y - c.pose.y) < p_.cluster_radius &&
                      std::fabs(wrapAngle(o.yaw - c.pose.yaw)) < 0.5);
      if (!dup)
        poses.push_back(c.pose);
      if (static_cast<int>(poses.size()) >= max_modes)
        break;
    }
  };
  modes(global, out.global, p_.reset_modes);
  // the local share goes to the few best local modes: the true pose near the last one must
  // outweigh its images among the global modes, not be one of many local look-alikes
  modes(local, out.local, 3);
  return out;
}

std::vector<Pose2> ParticleFilter::resetPoses(const Scan2D* scan, int count, const Pose2* around)
{
  std::vector<Pose2> out;
  if (!field_ || free_.empty() || count <= 0)
    return out;
  const Candidates best = scan ? bestCandidates(*scan, around) : Candidates();
  std::normal_distribution<double> nxy(0.0, 0.1), nyaw(0.0, 0.03);
  // a share local_share around the local modes (continuity: in a symmetric map the images of
  // the true pose fit as well, the local search finds the one near the last pose), the rest global
  const int n_local = best.local.empty() ? 0 : static_cast<int>(std::lround(p_.local_share * count));
  for (int i = 0; i < count; ++i)
  {
    const std::vector<Pose2>& from = i < n_local ? best.local : best.global;
    if (from.empty())
    {
      out.push_back(randomFreePose());
      continue;
    }
    const Pose2& m = from[static_cast<std::size_t>(i) % from.size()];
    out.push_back({ m.x + nxy(rng_), m.y + nxy(rng_), wrapAngle(m.yaw + nyaw(rng_)) });
  }
  return out;
}

}  // namespace localization
}  // namespace trolley
