// Unit tests of the constant-velocity multi-target tracker (Eigen only, no PCL, no ROS).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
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

namespace
{
/// A cluster of the cart on [1.9, 3.1] x [0.2, 1.8] (or of anything else): centroid, extent, radius.
Detection extentDet(double x, double y, double min_x, double min_y, double max_x, double max_y)
{
  Detection d = det(x, y, false);
  d.min_x = min_x;
  d.min_y = min_y;
  d.max_x = max_x;
  d.max_y = max_y;
  d.radius = 0.5 * std::hypot(max_x - min_x, max_y - min_y);
  return d;
}
Detection wholeCart()
{
  return extentDet(2.5, 1.0, 1.9, 0.2, 3.1, 1.8);
}
}  // namespace

// Issue 19 (blocked_aisle, 1 run in 4): a cluster that is not the cart (here 0.35 m north of it,
// within the gate of its track) was taken into the static box, which grew toward the passing
// assembly. A static track takes only detections within static_join of its box; the cluster gets a
// (tentative) track of its own, the cart's coasts through that frame and stays static.
TEST(Tracker, StaticBoxDoesNotGrowByAFarDetection)
{
  using trolley_obstacle_detect::classify;
  using trolley_obstacle_detect::TrackClass;
  Tracker tr;  // defaults: static_time 3 s, static_join 0.3 m
  double t = 0.0;
  for (int i = 0; i < 40; ++i, t += kDt)
    tr.update(t, { wholeCart() });
  const Track before = tr.reported().at(0);
  ASSERT_EQ(classify(before), TrackClass::kStatic);
  EXPECT_NEAR(before.radius, 1.0, 1e-9);
  // Every other frame the cart is missed and a blob at y 2.15 - 2.45 (0.35 m off the box; its
  // centroid 0.6 m from the track, inside the gate) is the only detection.
  const Detection blob = extentDet(2.5, 1.6, 2.2, 2.15, 2.8, 2.45);
  ASSERT_LT(std::hypot(blob.x - before.x, blob.y - before.y), TrackerParams().gate);
  for (int i = 0; i < 10; ++i, t += kDt)
  {
    tr.update(t, { (i % 2 == 0) ? blob : wholeCart() });
    ASSERT_EQ(tr.reported().size(), 1u) << "frame " << i << ": the blob's track is never confirmed";
    EXPECT_EQ(tr.reported()[0].id, before.id);
    EXPECT_EQ(classify(tr.reported()[0]), TrackClass::kStatic) << "frame " << i;
  }
  EXPECT_EQ(tr.all().size(), 1u) << "the blob's tentative track died at its miss";
  const Track k = tr.reported().at(0);
  ASSERT_EQ(classify(k), TrackClass::kStatic) << "still the same still object";
  EXPECT_GT(k.still_time, 4.5);
  EXPECT_NEAR(k.x, 2.5, 1e-9);
  EXPECT_NEAR(k.y, 1.0, 1e-9) << "the box grew toward the blob";
  EXPECT_NEAR(k.radius, 1.0, 1e-9);
  // A cluster 0.25 m off the box (within static_join, the cart's handle) is taken.
  tr.update(t, { extentDet(2.5, 1.1, 1.9, 0.2, 3.1, 2.05) });
  EXPECT_NEAR(tr.reported().at(0).y, 1.125, 1e-9);
}

// A union larger than max_static_size is something else merged with the object: the static track
// does not take it (it coasts, then dies); the merged cluster's own track is not static.
TEST(Tracker, StaticBoxUnionTooLargeRestartsTheStillTime)
{
  using trolley_obstacle_detect::classify;
  using trolley_obstacle_detect::TrackClass;
  TrackerParams p;
  ASSERT_DOUBLE_EQ(p.max_static_size, 2.5);
  Tracker tr(p), small(p);
  double t = 0.0;
  for (int i = 0; i < 40; ++i, t += kDt)
  {
    tr.update(t, { wholeCart() });
    small.update(t, { wholeCart() });
  }
  ASSERT_EQ(classify(tr.reported().at(0)), TrackClass::kStatic);
  // The cart and a 1.5 m object beside it in one cluster (2.7 m long, centroid 0.75 m east), and
  // (control) the cart with a 1.0 m one (2.2 m: within max_static_size, the same jump).
  for (int i = 0; i < 10; ++i, t += kDt)
  {
    tr.update(t, { extentDet(3.25, 1.0, 1.9, 0.2, 4.6, 1.8) });
    small.update(t, { extentDet(3.25, 1.0, 1.9, 0.2, 4.1, 1.8) });
  }
  ASSERT_EQ(tr.reported().size(), 1u) << "the cart's track died";
  const Track k = tr.reported()[0];
  EXPECT_EQ(classify(k), TrackClass::kUnknown);
  EXPECT_LT(k.still_time, 1.0);
  EXPECT_NEAR(k.x, 3.25, 0.05) << "the merged cluster's track";
  ASSERT_EQ(small.reported().size(), 1u);
  const Track c = small.reported()[0];
  EXPECT_EQ(classify(c), TrackClass::kStatic) << "a union within max_static_size: the same object";
  EXPECT_NEAR(c.x, 3.0, 1e-9);
  EXPECT_NEAR(c.radius, 0.5 * std::hypot(2.2, 1.6), 1e-9);
}

// Issue 19: the assembly drives along the cart's north side; the disc of the cart's box (radius
// 1.0 m, reaching 0.2 m beyond the north face) must not reach it: the reported disc keeps
// static_clearance off the assembly, down to the box's inscribed half side (0.6 m), never less.
TEST(Tracker, StaticDiscIsShrunkToKeepClearOfTheAssembly)
{
  using trolley_obstacle_detect::classify;
  using trolley_obstacle_detect::TrackClass;
  TrackerParams p;
  p.static_clearance = 0.2;
  Tracker tr(p);
  double t = 0.0;
  for (int i = 0; i < 40; ++i, t += kDt)
    tr.update(t, { wholeCart() });
  ASSERT_EQ(classify(tr.reported().at(0)), TrackClass::kStatic);
  EXPECT_NEAR(tr.reported()[0].radius, 1.0, 1e-9) << "no assembly known: the half diagonal";
  double north = 2.1;  // the assembly's (grown) footprint is everything north of y = north
  tr.setClearance([&north](double, double y) { return std::max(0.0, north - y); });
  EXPECT_NEAR(tr.reported()[0].radius, 0.9, 1e-9) << "1.1 m to the assembly - 0.2 m clearance";
  north = 3.0;
  EXPECT_NEAR(tr.reported()[0].radius, 1.0, 1e-9) << "far enough: not shrunk";
  north = 1.5;  // (the assembly cannot overlap the cart; a bad pose): the inscribed half side
  EXPECT_NEAR(tr.reported()[0].radius, 0.6, 1e-9);
  tr.setClearance([](double, double) { return std::numeric_limits<double>::infinity(); });
  EXPECT_NEAR(tr.reported()[0].radius, 1.0, 1e-9);
  tr.setClearance([](double, double) { return std::numeric_limits<double>::quiet_NaN(); });
  EXPECT_NEAR(tr.reported()[0].radius, 1.0, 1e-9) << "an unknown distance leaves the disc alone";
  EXPECT_NEAR(tr.reported()[0].x, 2.5, 1e-9) << "the centre stays the box's";

  // A static object seen without extents (centroids only): no inscribed side known, down to 0.
  Tracker points(p);
  for (int i = 0; i < 40; ++i)
    points.update(i * kDt, { det(2.5, 1.0, false) });
  ASSERT_EQ(classify(points.reported().at(0)), TrackClass::kStatic);
  points.setClearance([](double x, double y) { return std::hypot(x - 2.5, y - 1.1); });
  EXPECT_DOUBLE_EQ(points.reported()[0].radius, 0.0);
}

// Issue 19: while the assembly drives along a parked cart, new faces come into view and the
// centroid leaves the still circle; adjacent to the box, it is the same object: a static one keeps
// its still time (it became 'unknown' and the behaviour selector stopped for it). Before it is
// static, the same jump restarts the still time.
TEST(Tracker, NewFaceOfAStaticObjectKeepsItStatic)
{
  using trolley_obstacle_detect::classify;
  using trolley_obstacle_detect::TrackClass;
  const Detection west = extentDet(1.95, 1.0, 1.9, 0.2, 2.0, 1.8);       // radius 0.8
  const Detection west_north = extentDet(2.5, 1.4, 1.9, 0.2, 3.1, 1.8);  // 0.68 m away
  Tracker tr, early;
  double t = 0.0;
  for (int i = 0; i < 40; ++i, t += kDt)
  {
    tr.update(t, { west });
    early.update(t, { i < 20 ? west : west_north });
  }
  ASSERT_EQ(classify(tr.reported().at(0)), TrackClass::kStatic);
  EXPECT_EQ(classify(early.reported().at(0)), TrackClass::kUnknown) << "the jump at 2 s restarted it";
  EXPECT_LT(early.reported()[0].still_time, 3.0);
  double min_still = 1e9;
  for (int i = 0; i < 20; ++i, t += kDt)
  {
    tr.update(t, { west_north });
    const Track k = tr.reported().at(0);
    ASSERT_EQ(classify(k), TrackClass::kStatic) << "frame " << i;
    min_still = std::min(min_still, k.still_time);
  }
  EXPECT_GT(min_still, 3.5);
  const Track k = tr.reported().at(0);
  EXPECT_NEAR(k.x, 2.5, 1e-9);
  EXPECT_NEAR(k.radius, 1.0, 1e-9);
  // Pushed east 0.2 m per frame, each cluster overlapping the box: the box follows it (it covers
  // where the cart is) until the union would exceed max_static_size (2.5 m: after 1.3 m); once the
  // centroid then leaves its circle, the still time restarts.
  for (int i = 1; i <= 12; ++i, t += kDt)
  {
    tr.update(t, { extentDet(2.5 + 0.2 * i, 1.4, 1.9 + 0.2 * i, 0.2, 3.1 + 0.2 * i, 1.8) });
    if (i <= 6)
    {
      EXPECT_EQ(classify(tr.reported().at(0)), TrackClass::kStatic) << "push " << i;
    }
  }
  EXPECT_EQ(classify(tr.reported().at(0)), TrackClass::kUnknown);
  EXPECT_LT(tr.reported()[0].still_time, 0.5);
}
