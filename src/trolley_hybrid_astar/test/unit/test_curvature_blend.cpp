// Unit tests: curvature blending of planned paths (curvature_blend.h).
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "trolley_hybrid_astar/angles.h"
#include "trolley_hybrid_astar/curvature_blend.h"

using namespace trolley_hybrid_astar;

namespace
{
/// An S-bend sampled every `spacing`: an arc of curvature +kappa, then one of -kappa, each `length` long.
std::vector<Pose2> sBend(double kappa, double length, double spacing)
{
  std::vector<Pose2> p{ { 0.0, 0.0, 0.0 } };
  for (double k : { kappa, -kappa })
    for (double s = spacing; s <= length + 1e-9; s += spacing)
    {
      const Pose2& a = p.back();
      const double th = a.theta + k * spacing;
      p.push_back({ a.x + (std::sin(th) - std::sin(a.theta)) / k, a.y - (std::cos(th) - std::cos(a.theta)) / k, th });
    }
  return p;
}

double distanceToPolyline(const Pose2& q, const std::vector<Pose2>& line)
{
  double best = 1e9;
  for (std::size_t k = 1; k < line.size(); ++k)
  {
    const double ex = line[k].x - line[k - 1].x, ey = line[k].y - line[k - 1].y;
    const double t = std::clamp(((q.x - line[k - 1].x) * ex + (q.y - line[k - 1].y) * ey) / (ex * ex + ey * ey), 0.0,
                                1.0);
    best = std::min(best, std::hypot(line[k - 1].x + t * ex - q.x, line[k - 1].y + t * ey - q.y));
  }
  return best;
}

std::vector<Pose2> everyNth(const std::vector<Pose2>& p, std::size_t n)
{
  std::vector<Pose2> out;
  for (std::size_t k = 0; k < p.size(); k += n)
    out.push_back(p[k]);
  if ((p.size() - 1) % n != 0)
    out.push_back(p.back());
  return out;
}
}  // namespace

TEST(CurvatureBlend, SBendCurvatureStepBecomesRamp)
{
  const double kappa = 0.58, window = 1.0;  // full steer of the 5-trolley assembly
  const std::vector<Pose2> raw = sBend(kappa, 2.5, 0.25);
  const double raw_rate = maxCurvatureRate(raw);
  EXPECT_NEAR(raw_rate, 2.0 * kappa / 0.25, 0.05);  // the step between two waypoints
  const std::vector<Pose2> blended = blendCurvature(raw, window, 0.05);
  // Judged on 0.25 m waypoints, as the planner publishes them.
  const std::vector<Pose2> wp = everyNth(blended, 5);
  const double rate = maxCurvatureRate(wp);
  EXPECT_LT(rate, 1.3 * 2.0 * kappa / window) << "raw " << raw_rate;
  EXPECT_LT(rate, 0.35 * raw_rate);
  // Ends exact; poses close to the original curve (moving mean of a circle of radius R over a
  // window w moves inward by about w^2 / (24 R)).
  EXPECT_DOUBLE_EQ(blended.front().x, raw.front().x);
  EXPECT_DOUBLE_EQ(blended.back().x, raw.back().x);
  EXPECT_DOUBLE_EQ(blended.back().y, raw.back().y);
  EXPECT_NEAR(normalizeYaw(blended.back().theta - raw.back().theta), 0.0, 1e-12);
  double worst = 0.0;
  for (const Pose2& q : blended)
    worst = std::max(worst, distanceToPolyline(q, raw));
  EXPECT_LT(worst, window * window * kappa / 24.0 + 0.01);
  EXPECT_GT(worst, 0.001);  // it did move
  // Headings follow the blended curve's tangent (no crab introduced; within the fade towards the
  // ends up to a degree or two).
  for (std::size_t k = 1; k + 1 < wp.size(); ++k)
  {
    const double tangent = std::atan2(wp[k + 1].y - wp[k - 1].y, wp[k + 1].x - wp[k - 1].x);
    EXPECT_NEAR(normalizeYaw(wp[k].theta - tangent), 0.0, 0.03) << k;
  }
}

TEST(CurvatureBlend, StraightLineUnchanged)
{
  std::vector<Pose2> line;
  for (int k = 0; k <= 20; ++k)
    line.push_back({ 1.0 + 0.25 * k * std::cos(0.3), 2.0 + 0.25 * k * std::sin(0.3), 0.3 });
  const std::vector<Pose2> b = blendCurvature(line, 1.0, 0.05);
  ASSERT_GT(b.size(), line.size());
  for (const Pose2& q : b)
  {
    EXPECT_LT(distanceToPolyline(q, line), 1e-9);
    EXPECT_NEAR(q.theta, 0.3, 1e-9);
  }
}

TEST(CurvatureBlend, KeepsCuspsAndHeadingWrap)
{
  // Forward 2 m along +x at heading ~pi (wrapping), then back (reverse) along an arc.
  std::vector<Pose2> p;
  for (int k = 0; k <= 8; ++k)
    p.push_back({ -0.25 * k, 0.0, k % 2 ? M_PI : -M_PI });
  const Pose2 cusp = p.back();
  for (int k = 1; k <= 8; ++k)
  {
    const double th = M_PI + 0.1 * k;
    p.push_back({ -2.0 + 0.25 * k * std::cos(0.05 * k), 0.25 * k * std::sin(0.05 * k), normalizeYaw(th) });
  }
  const std::vector<Pose2> b = blendCurvature(p, 1.0, 0.05);
  bool found = false;
  for (const Pose2& q : b)
    found = found || (std::hypot(q.x - cusp.x, q.y - cusp.y) < 1e-12);
  EXPECT_TRUE(found) << "the cusp pose is kept";
  EXPECT_NEAR(b.front().x, 0.0, 1e-12);
  EXPECT_NEAR(b.back().x, p.back().x, 1e-12);
  // On the forward run the heading stays pi (the +-pi samples are one heading, not a mean of 0).
  ASSERT_GT(b.size(), 41u);
  for (std::size_t k = 0; k < 40; ++k)  // 2 m of forward run at 0.05 m
  {
    EXPECT_NEAR(b[k].y, 0.0, 1e-12) << k;
    EXPECT_NEAR(std::fabs(b[k].theta), M_PI, 1e-9) << k;
  }
}

TEST(CurvatureBlend, DegenerateInputs)
{
  EXPECT_THROW(blendCurvature({ {}, { 1, 0, 0 }, { 2, 0, 0 } }, 1.0, 0.0), std::invalid_argument);
  EXPECT_THROW(blendCurvature({ {}, { 1, 0, 0 }, { 2, 0, 0 } }, 1.0, NAN), std::invalid_argument);
  const std::vector<Pose2> two{ {}, { 1, 0, 0 } };
  EXPECT_EQ(blendCurvature(two, 1.0).size(), 2u);
  const std::vector<Pose2> s = sBend(0.5, 1.0, 0.25);
  EXPECT_EQ(blendCurvature(s, 0.0).size(), s.size());  // window 0: unchanged
  EXPECT_EQ(maxCurvatureRate({}), 0.0);
}
