#include "trolley_hybrid_astar/curvature_blend.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "trolley_hybrid_astar/angles.h"

namespace trolley_hybrid_astar
{
namespace
{
/// Appends the blended poses of one run without direction change (`run` has >= 2 poses). The
/// run's first pose is appended only when `with_first`.
void blendRun(const std::vector<Pose2>& run, double window, double step, bool with_first, std::vector<Pose2>& out)
{
  std::vector<double> s(run.size(), 0.0);
  for (std::size_t k = 1; k < run.size(); ++k)
    s[k] = s[k - 1] + std::hypot(run[k].x - run[k - 1].x, run[k].y - run[k - 1].y);
  const int n = std::max(1, static_cast<int>(std::ceil(s.back() / step)));
  const double h = s.back() / n;
  // Uniform samples in arc length, linear between the run's poses.
  std::vector<Pose2> u(static_cast<std::size_t>(n) + 1);
  std::size_t seg = 0;
  for (int i = 0; i <= n; ++i)
  {
    const double si = i == n ? s.back() : i * h;
    while (seg + 2 < run.size() && s[seg + 1] < si)
      ++seg;
    const double len = s[seg + 1] - s[seg];
    const double t = len > 0.0 ? std::clamp((si - s[seg]) / len, 0.0, 1.0) : 0.0;
    const Pose2& a = run[seg];
    const Pose2& b = run[seg + 1];
    u[i] = { a.x + t * (b.x - a.x), a.y + t * (b.y - a.y), a.theta + t * (b.theta - a.theta) };
  }
  // Moving mean of the poses (x, y, unwrapped heading) over the window: a positive kernel, so the
  // curvature of the result stays within the range of the original's (a step becomes a ramp, no
  // overshoot). Beyond the run's ends the poses are continued by their mirror image across the
  // end's normal (a circle continues as itself), so every window is full.
  const int half = static_cast<int>(std::floor(0.5 * window / h));
  auto mirrored = [&](int i) -> Pose2 {
    const bool before = i < 0;
    const int e = before ? 0 : n;                                     // the end mirrored at
    const int j = before ? std::min(n, -i) : std::max(0, 2 * n - i);  // its image inside
    const Pose2& o = u[e];
    const Pose2& nb = u[before ? 1 : n - 1];
    double tx = o.x - nb.x, ty = o.y - nb.y;  // direction through the end
    const double tl = std::hypot(tx, ty);
    tx /= tl;
    ty /= tl;
    const double dx = u[j].x - o.x, dy = u[j].y - o.y;
    const double along = dx * tx + dy * ty;  // flip the component along the direction
    return { u[j].x - 2.0 * along * tx, u[j].y - 2.0 * along * ty, 2.0 * o.theta - u[j].theta };
  };
  auto at = [&](int i) { return (i < 0 || i > n) ? mirrored(i) : u[i]; };
  std::vector<Pose2> m(u);
  if (half >= 1)
  {
    double sx = 0.0, sy = 0.0, st = 0.0;
    for (int j = -half; j <= half; ++j)
    {
      const Pose2 q = at(j);
      sx += q.x;
      sy += q.y;
      st += q.theta;
    }
    const double cnt = 2.0 * half + 1.0;
    for (int i = 0; i <= n; ++i)
    {
      if (i > 0)
      {
        const Pose2 in = at(i + half), gone = at(i - half - 1);
        sx += in.x - gone.x;
        sy += in.y - gone.y;
        st += in.theta - gone.theta;
      }
      // The mean of a curved end is off the end (inside the curve); within two windows of the
      // ends the result fades into the original (cosine ramp), so the ends stay exact.
      const double edge = std::min(i, n - i) * h;
      const double a = edge >= 2.0 * window ? 1.0 : 0.5 * (1.0 - std::cos(M_PI * edge / (2.0 * window)));
      m[i] = { u[i].x + a * (sx / cnt - u[i].x), u[i].y + a * (sy / cnt - u[i].y),
               u[i].theta + a * (st / cnt - u[i].theta) };
    }
  }
  for (Pose2& q : m)
    q.theta = normalizeYaw(q.theta);
  m.front() = { run.front().x, run.front().y, normalizeYaw(run.front().theta) };
  m.back() = { run.back().x, run.back().y, normalizeYaw(run.back().theta) };
  out.insert(out.end(), m.begin() + (with_first ? 0 : 1), m.end());
}
}  // namespace

std::vector<Pose2> blendCurvature(const std::vector<Pose2>& path, double window, double step)
{
  if (!(step > 0.0) || !std::isfinite(step))
    throw std::invalid_argument("blendCurvature: step must be > 0");
  // Drop repeated positions (no direction, no arc length).
  std::vector<Pose2> p;
  for (const Pose2& q : path)
    if (p.empty() || std::hypot(q.x - p.back().x, q.y - p.back().y) > 1e-9)
      p.push_back(q);
  if (p.size() < 3 || !(window > step) || !std::isfinite(window))
    return path;
  std::vector<Pose2> out;
  std::size_t begin = 0;
  while (begin + 1 < p.size())
  {
    // One run: consecutive motions of the same direction.
    const int dir = travelDirection(p[begin], p[begin + 1]);
    std::vector<Pose2> run{ p[begin] };
    std::size_t k = begin + 1;
    for (; k < p.size(); ++k)
    {
      if (k > begin + 1 && travelDirection(p[k - 1], p[k]) != dir)
        break;
      Pose2 q = p[k];
      q.theta = run.back().theta + normalizeYaw(q.theta - run.back().theta);  // unwrapped
      run.push_back(q);
    }
    blendRun(run, window, step, out.empty(), out);
    begin = k - 1;
  }
  return out;
}

double maxCurvatureRate(const std::vector<Pose2>& path)
{
  double worst = 0.0;
  bool have = false;
  double prev_kappa = 0.0, prev_len = 0.0;
  for (std::size_t k = 1; k < path.size(); ++k)
  {
    const double len = std::hypot(path[k].x - path[k - 1].x, path[k].y - path[k - 1].y);
    if (len < 1e-9)
      continue;
    const double kappa = normalizeYaw(path[k].theta - path[k - 1].theta) / len;
    if (have)
      worst = std::max(worst, std::fabs(kappa - prev_kappa) / (0.5 * (len + prev_len)));
    prev_kappa = kappa;
    prev_len = len;
    have = true;
  }
  return worst;
}

}  // namespace trolley_hybrid_astar
