// Unit tests of the constant-velocity multi-target tracker (Eigen only, no PCL, no ROS).
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <stdexcept>
#include <string>

#include "trolley_obstacle_detect/tracker.h"

using trolley_obstacle_detect::Detection;
using trolley_obstacle_detect::Track;
using trolley_obstacle_detect::Tracker;
using trolley_obstacle_detect::TrackerParams;

namespace
{
constexpr double kDt = 0.1;  // LiDAR period [s]
Detection det(double x, double y, bool person = true)
{
  Detection d;
  d.x = x;
  d.y = y;
  d.radius = 0.25;
  d.person_like = person;
  return d;
}
}  // namespace

TEST(Tracker, ConfirmsAfterTwoHitsAndEstimatesVelocity)
{
  Tracker tr;
  tr.update(0.0, { det(0.0, 0.0) });
  EXPECT_TRUE(tr.reported().empty());  // tentative
  EXPECT_EQ(tr.all().size(), 1u);
  std::uint32_t id = 0;
  for (int k = 1; k <= 30; ++k)
  {
    tr.update(k * kDt, { det(1.0 * k * kDt, 0.5 * k * kDt) });  // (1.0, 0.5) m/s
    const auto rep = tr.reported();
    ASSERT_EQ(rep.size(), 1u) << "frame " << k;
    if (k == 1)
      id = rep[0].id;
    EXPECT_EQ(rep[0].id, id);
  }
  const Track t = tr.reported()[0];
  EXPECT_NEAR(t.vx, 1.0, 0.05);
  EXPECT_NEAR(t.vy, 0.5, 0.05);
  EXPECT_NEAR(t.x, 3.0, 0.05);
  EXPECT_GT(t.person_score, 0.9);
  EXPECT_GT(t.confidence, 0.9);
}

TEST(Tracker, CoastsThroughShortOcclusionsAndDiesAfterMaxMisses)
{
  TrackerParams p;  // max_misses 5, publish_max_misses 2
  Tracker tr(p);
  for (int k = 0; k < 10; ++k)
    tr.update(k * kDt, { det(1.0 * k * kDt, 0.0) });
  const std::uint32_t id = tr.reported().at(0).id;
  // Occluded for 2 frames: still reported, at the predicted position.
  tr.update(1.0, {});
  tr.update(1.1, {});
  ASSERT_EQ(tr.reported().size(), 1u);
  EXPECT_NEAR(tr.reported()[0].x, 1.1, 0.1);
  // Reappears: the same id.
  tr.update(1.2, { det(1.2, 0.0) });
  ASSERT_EQ(tr.reported().size(), 1u);
  EXPECT_EQ(tr.reported()[0].id, id);
  // Gone: not reported after 3 misses, deleted after 6.
  for (int k = 1; k <= 3; ++k)
    tr.update(1.2 + k * kDt, {});
  EXPECT_TRUE(tr.reported().empty());
  EXPECT_EQ(tr.all().size(), 1u);
  for (int k = 4; k <= 6; ++k)
    tr.update(1.2 + k * kDt, {});
  EXPECT_TRUE(tr.all().empty());
}

TEST(Tracker, SingleFalseDetectionNeverReported)
{
  Tracker tr;
  tr.update(0.0, { det(2.0, 2.0) });
  tr.update(0.1, {});
  EXPECT_TRUE(tr.reported().empty());
  EXPECT_TRUE(tr.all().empty());  // tentative track died at its first miss
}

TEST(Tracker, TwoPeoplePassingKeepTheirIds)
{
  Tracker tr;
  std::set<std::uint32_t> ids_a, ids_b;
  for (int k = 0; k < 60; ++k)  // opposite directions, 0.9 m apart laterally, 1.2 m/s each
  {
    const double t = k * kDt;
    const double xa = -3.0 + 1.2 * t, xb = 3.0 - 1.2 * t;
    tr.update(t, { det(xa, 0.0), det(xb, 0.9) });
    for (const Track& tk : tr.reported())
      (std::fabs(tk.y) < 0.45 ? ids_a : ids_b).insert(tk.id);
  }
  EXPECT_EQ(ids_a.size(), 1u);
  EXPECT_EQ(ids_b.size(), 1u);
  EXPECT_NE(*ids_a.begin(), *ids_b.begin());
}

TEST(Tracker, TimeGoingBackRestartsAndNanIsIgnored)
{
  Tracker tr;
  tr.update(5.0, { det(0.0, 0.0) });
  tr.update(5.1, { det(0.0, 0.0) });
  ASSERT_EQ(tr.reported().size(), 1u);
  tr.update(1.0, { det(std::nan(""), 0.0) });  // simulation restarted; a NaN detection
  EXPECT_TRUE(tr.all().empty());
}

TEST(Tracker, ValidateNamesTheParameter)
{
  TrackerParams p;
  EXPECT_NO_THROW(p.validate());
  p.publish_max_misses = 9;
  try
  {
    p.validate();
    FAIL() << "expected std::invalid_argument";
  }
  catch (const std::invalid_argument& e)
  {
    EXPECT_NE(std::string(e.what()).find("publish_max_misses"), std::string::npos) << e.what();
  }
  p = TrackerParams();
  p.gate = -1.0;
  EXPECT_THROW(Tracker{ p }, std::invalid_argument);
}

// Issue 19: a non-person object that stays put becomes static after static_time; a person standing
// as long stays a person; an object that walks away is no longer still; P is reported.
TEST(Tracker, StillObjectBecomesStaticAfterStaticTimePersonStaysPerson)
{
  using trolley_obstacle_detect::classify;
  using trolley_obstacle_detect::TrackClass;
  TrackerParams p;
  p.static_time = 2.0;
  Tracker tr(p);
  double t = 0.0;
  const auto track = [&tr](double x) {
    for (const Track& k : tr.reported())
      if (std::fabs(k.x - x) < 0.5)
        return k;
    return Track();
  };
  // Cart at x = 2 (jitter 3 cm), person at x = 6 standing, both for 1.5 s: nothing static yet.
  for (int i = 0; i < 15; ++i, t += kDt)
    tr.update(t, { det(2.0 + 0.03 * std::sin(i), 1.0, false), det(6.0, 1.0 + 0.02 * std::cos(i), true) });
  ASSERT_EQ(tr.reported().size(), 2u);
  EXPECT_EQ(classify(track(2.0)), TrackClass::kUnknown);
  EXPECT_NEAR(track(2.0).still_time, 1.4, 0.11);
  for (int i = 0; i < 10; ++i, t += kDt)
    tr.update(t, { det(2.0 + 0.03 * std::sin(i), 1.0, false), det(6.0, 1.0, true) });
  const Track cart = track(2.0);
  EXPECT_GT(cart.still_time, 2.0);
  EXPECT_TRUE(cart.is_static);
  EXPECT_EQ(classify(cart), TrackClass::kStatic);
  EXPECT_EQ(classify(track(6.0)), TrackClass::kPerson);
  EXPECT_GT(track(6.0).still_time, 2.0);
  // Covariance: the Kalman P, symmetric, positive, position variance below the measurement's.
  EXPECT_GT(cart.position_covariance[0], 0.0);
  EXPECT_LT(cart.position_covariance[0], p.sigma_meas * p.sigma_meas);
  EXPECT_DOUBLE_EQ(cart.position_covariance[1], cart.position_covariance[2]);
  EXPECT_GT(cart.velocity_covariance[3], 0.0);
  // The cart is pushed away at 1 m/s: no longer still, no longer static.
  double x = 2.0;
  for (int i = 0; i < 10; ++i, t += kDt)
  {
    x += 1.0 * kDt;
    tr.update(t, { det(x, 1.0, false), det(6.0, 1.0, true) });
  }
  const Track moved = track(x);
  EXPECT_LT(moved.still_time, 0.5);
  EXPECT_EQ(classify(moved), TrackClass::kUnknown);
}

TEST(Tracker, StaticParametersAreValidated)
{
  TrackerParams p;
  p.static_time = 0.0;
  try
  {
    p.validate();
    FAIL() << "static_time 0 accepted";
  }
  catch (const std::invalid_argument& e)
  {
    EXPECT_NE(std::string(e.what()).find("static_time"), std::string::npos) << e.what();
  }
  p = TrackerParams();
  p.still_radius = NAN;
  EXPECT_THROW(p.validate(), std::invalid_argument);
}

// Issue 19 (blocked aisle): a parked cart whose track is lost for a moment (missed frames) and
// re-born at the same place keeps its still time and stays static; a person there never inherits.
TEST(Tracker, TrackReBornWhereAStaticObjectWasInheritsItsStillTimeButNoPerson)
{
  using trolley_obstacle_detect::classify;
  using trolley_obstacle_detect::TrackClass;
  const auto cart = [](int i, bool person = false) {
    Detection d = det(2.0 + 0.03 * std::sin(i), 1.0 + 0.02 * std::cos(i), person);
    d.radius = person ? 0.3 : 1.0;
    return d;
  };
  // Runs 4 s of the cart (static), 8 frames without it (its track dies), then `after` frames of
  // `back` (or nothing); returns the reported tracks of the last frame.
  const auto run = [&](const TrackerParams& p, double gap, int after, bool person_back, std::uint32_t& first_id) {
    Tracker tr(p);
    double t = 0.0;
    for (int i = 0; i < 40; ++i, t += kDt)
      tr.update(t, { cart(i) });
    EXPECT_EQ(classify(tr.reported().at(0)), TrackClass::kStatic);
    first_id = tr.reported().at(0).id;
    for (; t < 4.0 + gap - 1e-9; t += kDt)
      tr.update(t, {});
    EXPECT_TRUE(tr.all().empty()) << "the cart's track died";
    for (int i = 0; i < after; ++i, t += kDt)
      tr.update(t, { cart(i, person_back) });
    return tr.reported();
  };
  TrackerParams p;  // static_time 3 s, inherit_time 3 s, max_misses 5
  std::uint32_t id = 0;
  auto rep = run(p, 0.8, 2, false, id);
  ASSERT_EQ(rep.size(), 1u);
  EXPECT_NE(rep[0].id, id) << "a new track";
  EXPECT_GT(rep[0].still_time, 4.0);
  EXPECT_EQ(classify(rep[0]), TrackClass::kStatic) << "static at once: it inherited the still time";

  // A person at the cart's place (person-like from its first detection): no inheritance.
  rep = run(p, 0.8, 2, true, id);
  ASSERT_EQ(rep.size(), 1u);
  EXPECT_LT(rep[0].still_time, 0.5);
  EXPECT_EQ(classify(rep[0]), TrackClass::kPerson);

  // Born not person-like (inherits), then person-like votes: the inheritance is cancelled.
  {
    Tracker tr(p);
    double t = 0.0;
    for (int i = 0; i < 40; ++i, t += kDt)
      tr.update(t, { cart(i) });
    for (int i = 0; i < 8; ++i, t += kDt)
      tr.update(t, {});
    tr.update(t, { cart(0) });
    t += kDt;
    Detection d = cart(1, true);
    d.radius = 1.0;  // same size, but person-like (e.g. someone leaning over where the cart was)
    for (int i = 0; i < 3; ++i, t += kDt)
      tr.update(t, { d });
    ASSERT_EQ(tr.reported().size(), 1u);
    EXPECT_LT(tr.reported()[0].still_time, 0.5);
    EXPECT_NE(classify(tr.reported()[0]), TrackClass::kStatic);
  }

  // Too late (after inherit_time) or inheritance off: the new track starts its own still time.
  rep = run(p, 3.6, 2, false, id);
  ASSERT_EQ(rep.size(), 1u);
  EXPECT_LT(rep[0].still_time, 0.5);
  EXPECT_EQ(classify(rep[0]), TrackClass::kUnknown);
  p.inherit_time = 0.0;
  rep = run(p, 0.8, 2, false, id);
  ASSERT_EQ(rep.size(), 1u);
  EXPECT_EQ(classify(rep[0]), TrackClass::kUnknown);
  p.inherit_time = -1.0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
}

// Issue 19: the centroid of a parked cart jumps with the view (0.3 m between frames in the
// simulator: one LiDAR or both, a face, its top); its Kalman speed is no measure of stillness.
TEST(Tracker, LargeObjectWhoseCentroidJumpsWithTheViewStillBecomesStaticAMovingOneNot)
{
  using trolley_obstacle_detect::classify;
  using trolley_obstacle_detect::TrackClass;
  const auto object = [](double x, bool person = false) {
    Detection d = det(x, 1.0, person);
    d.radius = 1.0;
    return d;
  };
  Tracker still, moving;
  double t = 0.0;
  for (int i = 0; i < 40; ++i, t += kDt)
  {
    still.update(t, { object((i % 3 == 0) ? 2.35 : 2.0) });  // jumps 0.35 m (Kalman speed ~1 m/s)
    moving.update(t, { object(2.0 + 0.3 * t) });             // pushed at 0.3 m/s
  }
  ASSERT_EQ(still.reported().size(), 1u);
  ASSERT_EQ(moving.reported().size(), 1u);
  EXPECT_GT(std::hypot(still.reported()[0].vx, still.reported()[0].vy), 0.5) << "the test's jump is large";
  EXPECT_GT(still.reported()[0].still_time, 3.5);
  EXPECT_EQ(classify(still.reported()[0]), TrackClass::kStatic);
  EXPECT_LT(moving.reported()[0].still_time, 3.0);
  EXPECT_EQ(classify(moving.reported()[0]), TrackClass::kUnknown);
}

// Issue 19: a static object is reported as the box of everything seen of it since it came to rest,
// not as the disc of the face seen last (which stuck out of the cart into the assembly's passage).
TEST(Tracker, StaticObjectIsReportedAsTheBoxOfItsFacesSeenSinceItCameToRest)
{
  using trolley_obstacle_detect::classify;
  using trolley_obstacle_detect::TrackClass;
  // A 1.2 m x 1.6 m cart on [1.9, 3.1] x [0.2, 1.8]: its west face, then an L of the west face and
  // the west half of its north face (centroid 0.32 m away).
  const auto face = [](bool west) {
    Detection d = west ? det(1.95, 1.0, false) : det(2.1, 1.25, false);
    d.min_x = 1.9;
    d.max_x = west ? 2.0 : 2.5;
    d.min_y = 0.2;
    d.max_y = 1.8;
    d.radius = 0.85;
    return d;
  };
  Tracker tr;
  double t = 0.0;
  for (int i = 0; i < 20; ++i, t += kDt)
    tr.update(t, { face(true) });
  ASSERT_EQ(classify(tr.reported().at(0)), TrackClass::kUnknown);
  EXPECT_NEAR(tr.reported()[0].x, 1.95, 0.05) << "not static: the filtered centroid";
  for (int i = 0; i < 20; ++i, t += kDt)
    tr.update(t, { face(false) });
  const Track k = tr.reported().at(0);
  ASSERT_EQ(classify(k), TrackClass::kStatic);
  EXPECT_NEAR(k.x, 2.2, 1e-9);
  EXPECT_NEAR(k.y, 1.0, 1e-9);
  EXPECT_NEAR(k.radius, 0.5 * std::hypot(0.6, 1.6), 1e-3);
  EXPECT_LT(k.y + k.radius, 1.9) << "the disc of the L seen last reached y = 2.1 (the north face: 1.8)";
}
