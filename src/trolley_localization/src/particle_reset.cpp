/// @file particle_reset.cpp
/// The particle filter's sensor resetting (particle_filter.h): candidate poses from the scan over
/// the free space (global) and around the last pose (local), refined into distinct modes, and the
/// reset particles drawn around them. Incremental: advanceSearch() does one work item (a heading of
/// a candidate position, or one refinement) at a time until its budget is spent. No ROS.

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
constexpr int kRefineBeams = 120;  ///< more beams for the refinement than for the coarse score
}  // namespace

const char* toString(SearchKind k)
{
  switch (k)
  {
    case SearchKind::kNone:
      return "none";
    case SearchKind::kGlobal:
      return "global localization";
    case SearchKind::kInjection:
      return "kidnap recovery";
  }
  return "?";
}

void ParticleFilter::cancelSearch()
{
  search_ = Search();
}

long ParticleFilter::searchItemCost() const
{
  // a refinement: up to two linearisations per iteration, one at the start and the final evaluation
  const long refine = (2L * polisher_.params().max_iterations + 2L) * kRefineBeams;
  return std::max<long>({ refine, p_.candidate_beams, 1L });
}

double ParticleFilter::searchProgress() const
{
  const Search& s = search_;
  if (s.kind == SearchKind::kNone)
    return 0.0;
  const double n_global = static_cast<double>(blocks_.size());
  const double side = 2.0 * s.n_local + 1.0;
  const double n_local = s.with_local ? side * side : 0.0;
  const double n_refine = static_cast<double>(s.global.size() + s.local.size());
  // positions and refinements weighted by their typical cost (a refinement ~ 10 positions)
  const double total = n_global + n_local + 10.0 * std::max(n_refine, 2.0 * p_.polish);
  double done = 0.0;
  if (s.phase == 0)
    done = static_cast<double>(s.next);
  else if (s.phase == 1)
    done = n_global + static_cast<double>(s.next);
  else
    done = n_global + n_local + 10.0 * static_cast<double>(s.next);
  return std::clamp(done / total, 0.0, 1.0);
}

bool ParticleFilter::startGlobalSearch(const Scan2D& scan)
{
  return startSearch(SearchKind::kGlobal, scan, nullptr, p_.max_particles);
}

bool ParticleFilter::startSearch(SearchKind kind, const Scan2D& scan, const Pose2* around, int count)
{
  cancelSearch();
  if (!field_ || free_.empty() || count <= 0)
    return false;
  Search s;
  selectBeams(scan, p_.candidate_beams, s.beams);
  if (s.beams.size() < 3)
    return false;
  std::vector<Point2> fine;
  selectBeams(scan, kRefineBeams, fine);
  for (const Point2& b : fine)
    s.sub.push(b.x, b.y);
  s.kind = kind;
  s.count = count;
  // (with a local search, an injection covers a random share of the blocks: it is paid while
  // tracking, the local search finds the usual kidnap, the share a far one over a few injections)
  s.with_local = around && around->finite() && p_.local_radius > 0.0;
  if (s.with_local)
  {
    s.around = *around;
    s.share = p_.injection_global_share;
    s.n_local = static_cast<int>(std::floor(p_.local_radius / p_.local_step));
    s.ky = std::min(p_.candidate_yaws / 2,
                    static_cast<int>(std::floor(p_.local_yaw * p_.candidate_yaws / (2.0 * M_PI))));
  }
  search_ = std::move(s);
  return true;
}

bool ParticleFilter::openPosition()
{
  Search& s = search_;
  const Grid& g = field_->grid();
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  if (s.phase == 0)
  {  // global: one random free cell per block of the lattice (stratified over the free space)
    while (s.next < blocks_.size())
    {
      const std::vector<int>& block = blocks_[s.next++];
      if (s.share < 1.0 && u01(rng_) >= s.share)
        continue;
      const int idx = block[static_cast<std::size_t>(u01(rng_) * block.size()) % block.size()];
      g.cellToWorld(idx % g.width, idx / g.width, s.x, s.y);
      s.yaw0 = 2.0 * M_PI * u01(rng_);
      s.k = 0;
      s.k1 = p_.candidate_yaws - 1;
      return s.open = true;
    }
    return false;
  }
  // local: a dense lattice around the last pose (a kidnapped robot is usually near it)
  const int side = 2 * s.n_local + 1;
  while (s.with_local && s.next < static_cast<std::size_t>(side) * side)
  {
    const int i = static_cast<int>(s.next / side) - s.n_local, j = static_cast<int>(s.next % side) - s.n_local;
    ++s.next;
    if (std::hypot(i, j) * p_.local_step > p_.local_radius)
      continue;
    const double x = s.around.x + i * p_.local_step, y = s.around.y + j * p_.local_step;
    int cx, cy;
    if (!g.worldToCell(x, y, cx, cy) || g.at(cx, cy) < 0 || g.at(cx, cy) >= 20 ||
        field_->cell(cx, cy) < p_.free_clearance)
      continue;
    s.x = x;
    s.y = y;
    s.yaw0 = s.around.yaw;
    s.k = -s.ky;
    s.k1 = s.ky;
    return s.open = true;
  }
  return false;
}

long ParticleFilter::scoreHeading()
{
  // the coarse score, with exact pruning (a cost only grows with the beams) against the worst of
  // the best `polish` kept in a max-heap
  Search& s = search_;
  std::vector<Cand>& heap = s.phase == 0 ? s.global : s.local;
  const std::size_t keep = static_cast<std::size_t>(p_.polish);
  const double trunc2 = p_.candidate_truncation * p_.candidate_truncation;
  const double yaw = wrapAngle(s.yaw0 + 2.0 * M_PI * s.k / p_.candidate_yaws);
  if (++s.k > s.k1)
    s.open = false;
  const double c = std::cos(yaw), sn = std::sin(yaw);
  const double bound = heap.size() >= keep ? heap.front().cost : 1e300;
  double cost = 0.0;
  long work = 0;
  for (const Point2& b : s.beams)
  {
    ++work;
    const double d = field_->nearestDistance(s.x + c * b.x - sn * b.y, s.y + sn * b.x + c * b.y);
    cost += std::min(d * d, trunc2);
    if (cost >= bound)
      return work;
  }
  heap.push_back({ cost, { s.x, s.y, yaw } });
  std::push_heap(heap.begin(), heap.end());
  if (heap.size() > keep)
  {
    std::pop_heap(heap.begin(), heap.end());
    heap.pop_back();
  }
  return work;
}

SearchStep ParticleFilter::advanceSearch(long budget)
{
  SearchStep st;
  Search& s = search_;
  st.kind = s.kind;
  if (s.kind == SearchKind::kNone || !field_)
    return st;
  while ((budget <= 0 || st.work < budget) && s.phase < 3)
  {
    if (s.phase <= 1)
    {
      if (!s.open && !openPosition())
      {
        ++s.phase;
        s.next = 0;
        st.work += 1;  // the lattice's bookkeeping
        continue;
      }
      st.work += scoreHeading();
      continue;
    }
    // refinement of the kept candidates, the global lattice's then the local one's
    if (s.next >= s.global.size() + s.local.size())
    {
      s.phase = 3;
      break;
    }
    const bool global = s.next < s.global.size();
    const Cand& c = global ? s.global[s.next] : s.local[s.next - s.global.size()];
    ++s.next;
    const MatchResult r = polisher_.match(*field_, s.sub, c.pose);
    st.work += (2L * std::max(r.iterations, 0) + 2L) * static_cast<long>(s.sub.size());
    if (r.usable())
      (global ? s.polished_global : s.polished_local).push_back({ -r.score, r.pose });
  }
  if (s.phase >= 3)
    finishSearch(st);
  st.progress = s.kind == SearchKind::kNone ? 1.0 : searchProgress();
  return st;
}

void ParticleFilter::finishSearch(SearchStep& st)
{
  Search s = std::move(search_);
  cancelSearch();
  // refined, distinct (as estimate() clusters), best first, moved to the present by the odometry
  auto modes = [&](std::vector<Cand>& polished, int max_modes) {
    std::vector<Pose2> poses;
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
    for (Pose2& q : poses)
      q = compose(q, s.moved);
    return poses;
  };
  const std::vector<Pose2> global = modes(s.polished_global, p_.reset_modes);
  // the local share goes to the few best local modes: the true pose near the last one must
  // outweigh its images among the global modes, not be one of many local look-alikes
  const std::vector<Pose2> local = modes(s.polished_local, 3);
  std::normal_distribution<double> nxy(0.0, 0.1), nyaw(0.0, 0.03);
  // a share local_share around the local modes (continuity: in a symmetric map the images of
  // the true pose fit as well, the local search finds the one near the last pose), the rest global
  const int n_local = local.empty() ? 0 : static_cast<int>(std::lround(p_.local_share * s.count));
  std::vector<Pose2> poses;
  poses.reserve(static_cast<std::size_t>(s.count));
  for (int i = 0; i < s.count; ++i)
  {
    const std::vector<Pose2>& from = i < n_local ? local : global;
    if (from.empty())
    {
      poses.push_back(randomFreePose());
      continue;
    }
    const Pose2& m = from[static_cast<std::size_t>(i) % from.size()];
    poses.push_back({ m.x + nxy(rng_), m.y + nxy(rng_), wrapAngle(m.yaw + nyaw(rng_)) });
  }
  st.finished = true;
  if (s.kind == SearchKind::kGlobal || particles_.empty())
  {
    particles_.resize(poses.size());
    for (std::size_t i = 0; i < poses.size(); ++i)
      particles_[i] = { poses[i], 1.0 / poses.size() };
    w_slow_ = w_fast_ = 0.0;
    return;
  }
  resample(poses);
  w_fast_ = w_slow_;  // the injected hypotheses get a fresh chance before the next injection
  st.injected = static_cast<int>(poses.size());
}

std::vector<Pose2> ParticleFilter::uniformPoses(int count)
{
  std::vector<Pose2> out;
  if (!field_ || free_.empty())
    return out;
  for (int i = 0; i < count; ++i)
    out.push_back(randomFreePose());
  return out;
}

}  // namespace localization
}  // namespace trolley
