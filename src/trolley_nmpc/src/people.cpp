/// @file people.cpp
/// People prediction and the people terms of the NMPC cost (maths in people.h).

#include "trolley_nmpc/people.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace trolley_nmpc
{
namespace
{
bool allZero(const std::array<double, 4>& m)
{
  return std::all_of(m.begin(), m.end(), [](double v) { return v == 0.0; });
}

/// Largest eigenvalue of the symmetric part of a row-major 2x2 matrix (0 if negative).
double largestEigenvalue(double a, double b, double c, double d)
{
  const double off = 0.5 * (b + c), mean = 0.5 * (a + d), half = 0.5 * (a - d);
  return std::max(0.0, mean + std::sqrt(half * half + off * off));
}
}  // namespace

bool isPersonTrack(int classification, double vx, double vy, double unknown_moving_speed)
{
  if (classification == static_cast<int>(TrackClass::kPerson))
    return true;
  // NaN speed: not moving by this test; a NaN person track is dropped by personProblem().
  return classification == static_cast<int>(TrackClass::kUnknown) && std::hypot(vx, vy) > unknown_moving_speed;
}

std::string personProblem(const PersonPrediction& p)
{
  auto finite = [](double v) { return std::isfinite(v); };
  if (!finite(p.x) || !finite(p.y))
    return "position not finite";
  if (!finite(p.vx) || !finite(p.vy))
    return "velocity not finite";
  if (!std::all_of(p.position_covariance.begin(), p.position_covariance.end(), finite) ||
      !std::all_of(p.velocity_covariance.begin(), p.velocity_covariance.end(), finite))
    return "covariance not finite";
  if (p.position_covariance[0] < 0.0 || p.position_covariance[3] < 0.0 || p.velocity_covariance[0] < 0.0 ||
      p.velocity_covariance[3] < 0.0)
    return "negative variance";
  if (!finite(p.radius) || p.radius < 0.0)
    return "radius not finite or negative";
  if (!finite(p.age))
    return "age not finite";
  return "";
}

PeopleSettings peopleSettings(const NmpcParams& p)
{
  return {
    p.max_people,           p.social_distance,      p.person_k_sigma, p.person_position_sigma, p.person_velocity_sigma,
    p.person_process_noise, p.person_max_inflation, p.person_range,   p.person_min_gap
  };
}

std::vector<BodyDisc> bodyDiscs(const trolley::AssemblyParams& a, int stack_discs)
{
  const int n = std::max(0, stack_discs);
  const double l = a.stackLength(), half_width = 0.5 * a.trolley_width;
  const double spacing = l / (n + 1);
  // Each disc covers the stack's slab within half a spacing of its centre; the robot discs also cover
  // their chassis (any heading) and the stack's overhang beyond the rotation centres.
  const double robot = std::max(std::hypot(0.5 * a.robot_length, 0.5 * a.robot_width),
                                std::hypot(std::max(0.5 * spacing, a.stack_overhang), half_width));
  std::vector<BodyDisc> discs{ { 0.0, robot }, { 1.0, robot } };
  for (int i = 1; i <= n; ++i)
    discs.push_back({ static_cast<double>(i) / (n + 1), std::hypot(half_width, 0.5 * spacing) });
  return discs;
}

double uncertaintyInflation(const PersonPrediction& p, const PeopleSettings& s, double t)
{
  const double ps2 = s.position_sigma * s.position_sigma, vs2 = s.velocity_sigma * s.velocity_sigma;
  const std::array<double, 4> p0 = allZero(p.position_covariance) ? std::array<double, 4>{ ps2, 0.0, 0.0, ps2 }
                                                                  : p.position_covariance;
  const std::array<double, 4> pv = allZero(p.velocity_covariance) ? std::array<double, 4>{ vs2, 0.0, 0.0, vs2 }
                                                                  : p.velocity_covariance;
  const double tt = std::max(0.0, t);
  const double growth = s.process_noise * tt * tt * tt / 3.0;
  const double lambda = largestEigenvalue(p0[0] + tt * tt * pv[0] + growth, p0[1] + tt * tt * pv[1],
                                          p0[2] + tt * tt * pv[2], p0[3] + tt * tt * pv[3] + growth);
  return std::min(s.k_sigma * std::sqrt(lambda), s.max_inflation);
}

int fillPeople(NmpcProblem& problem, const std::vector<PersonPrediction>& people, const std::vector<BodyDisc>& bodies,
               const PeopleSettings& s, double lead)
{
  const int t = problem.horizon, slots = std::max(0, s.max_people);
  problem.person_slots = slots;
  problem.bodies = bodies;
  problem.people.assign(static_cast<std::size_t>(t * slots), PersonStage{});
  const State& x = problem.x0;
  const double mx = 0.5 * (x[0] + x[3]), my = 0.5 * (x[1] + x[4]);
  std::vector<std::pair<double, const PersonPrediction*>> near;
  for (const PersonPrediction& p : people)
  {
    if (!personProblem(p).empty())
      continue;
    const double gap = std::hypot(p.x - mx, p.y - my) - p.radius;
    if (gap <= s.range)
      near.emplace_back(gap, &p);
  }
  const std::size_t used = std::min(near.size(), static_cast<std::size_t>(slots));
  std::partial_sort(near.begin(), near.begin() + used, near.end(),
                    [](const auto& a, const auto& b) { return a.first < b.first; });
  for (std::size_t j = 0; j < used; ++j)
  {
    const PersonPrediction& p = *near[j].second;
    for (int k = 1; k <= t; ++k)
    {
      const double tk = std::max(0.0, p.age) + lead + k * problem.dt;
      PersonStage& st = problem.people[static_cast<std::size_t>((k - 1) * slots) + j];
      st.x = p.x + tk * p.vx;
      st.y = p.y + tk * p.vy;
      st.reach = p.radius + s.social_distance + uncertaintyInflation(p, s, tk);
      st.min_reach = std::min(st.reach, p.radius + s.min_gap);
    }
  }
  return static_cast<int>(used);
}

int capPeopleToCorridor(NmpcProblem& problem)
{
  if (!problem.workspace || problem.person_slots <= 0 ||
      problem.halfplanes.size() != static_cast<std::size_t>(problem.horizon))
    return 0;
  double r_max = 0.0;
  for (const BodyDisc& b : problem.bodies)
    r_max = std::max(r_max, b.radius);
  int capped = 0;
  for (int k = 1; k <= problem.horizon; ++k)
  {
    const std::array<HalfPlane, 6>& hp = problem.halfplanes[static_cast<std::size_t>(k - 1)];
    for (int j = 0; j < problem.person_slots; ++j)
    {
      PersonStage& ps = problem.people[static_cast<std::size_t>((k - 1) * problem.person_slots + j)];
      if (ps.reach < 0.0)
        continue;
      // Left plane n.p <= b_l, right plane -n.p <= b_r (n: that point's left normal): beyond the person
      // (q = n.p_person) a point may go b_l - q to the left and b_r + q to the right.
      double left = std::numeric_limits<double>::infinity(), right = left;
      for (int point = 0; point < 3; ++point)
      {
        const HalfPlane& l = hp[2 * point];
        const HalfPlane& r = hp[2 * point + 1];
        const double q = l.ax * ps.x + l.ay * ps.y;
        left = std::min(left, l.b - q);
        right = std::min(right, r.b + q);
      }
      const double cap = std::max(ps.min_reach, std::max(left, right) - r_max);
      if (cap < ps.reach)
      {
        ps.reach = cap;
        ++capped;
      }
    }
  }
  return capped;
}

double minPersonClearance(const State& x, const std::vector<BodyDisc>& bodies,
                          const std::vector<PersonPrediction>& people)
{
  double best = std::numeric_limits<double>::infinity();
  for (const PersonPrediction& p : people)
  {
    if (!personProblem(p).empty())
      continue;
    for (const BodyDisc& b : bodies)
    {
      const double cx = x[3] + b.t * (x[0] - x[3]), cy = x[4] + b.t * (x[1] - x[4]);
      best = std::min(best, std::hypot(cx - p.x, cy - p.y) - b.radius - p.radius);
    }
  }
  return best;
}

void addPeopleTerms(const NmpcProblem& problem, int k, const double* xk, double scale, double* f, double* g,
                    double (*h)[6])
{
  const double w = scale * problem.weights.w_person;
  if (problem.person_slots <= 0 || w == 0.0)
    return;
  for (int j = 0; j < problem.person_slots; ++j)
  {
    const PersonStage& ps = problem.person(k, j);
    if (ps.reach < 0.0)
      continue;  // inactive slot
    for (const BodyDisc& b : problem.bodies)
    {
      const double t = b.t, tf = 1.0 - t;
      const double dx = xk[3] + t * (xk[0] - xk[3]) - ps.x, dy = xk[4] + t * (xk[1] - xk[4]) - ps.y;
      const double big_r = b.radius + ps.reach, d2 = dx * dx + dy * dy;
      if (d2 >= big_r * big_r)
        continue;  // constraint met: slack 0, no term
      const double d = std::sqrt(d2), s = big_r - d;
      if (f != nullptr)
        *f += w * s * s;
      if (d < 1e-9)
        continue;  // on the body's centre: no direction (a maximum of the term, gradient 0)
      const double nx = dx / d, ny = dy / d;
      if (g != nullptr)
      {
        const double gx = -2.0 * w * s * nx, gy = -2.0 * w * s * ny;
        g[0] += t * gx;
        g[1] += t * gy;
        g[3] += tf * gx;
        g[4] += tf * gy;
      }
      if (h != nullptr)
      {
        // hess_c = 2 w ((1 + q) n n^T - q I), q = s / d; c = t pL + (1 - t) pF.
        const double q = s / d;
        const double hxx = 2.0 * w * ((1.0 + q) * nx * nx - q), hxy = 2.0 * w * (1.0 + q) * nx * ny,
                     hyy = 2.0 * w * ((1.0 + q) * ny * ny - q);
        h[0][0] += t * t * hxx;
        h[1][0] += t * t * hxy;
        h[1][1] += t * t * hyy;
        h[3][3] += tf * tf * hxx;
        h[4][3] += tf * tf * hxy;
        h[4][4] += tf * tf * hyy;
        h[3][0] += t * tf * hxx;
        h[3][1] += t * tf * hxy;
        h[4][0] += t * tf * hxy;
        h[4][1] += t * tf * hyy;
      }
    }
  }
}

}  // namespace trolley_nmpc
