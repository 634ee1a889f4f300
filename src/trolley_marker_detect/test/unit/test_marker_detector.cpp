/// Unit tests of the marker detector core on synthetic OS1-128 frames (no ROS).

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <stdexcept>

#include "trolley_marker_detect/marker_detector.h"
#include "trolley_marker_detect/synthetic_os1.h"

namespace tmd = trolley_marker_detect;

namespace
{
constexpr double kPosTol = 0.01;       ///< per-frame position tolerance [m] (issue: <= 1 cm RMS)
constexpr double kOccludedTol = 0.02;  ///< partially occluded marker [m]

Eigen::Isometry3d defaultMount()
{
  Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
  m.translation() = Eigen::Vector3d(0.20, 0.0, 1.30);
  return m;
}

tmd::MarkerDetector makeDetector(double l)
{
  tmd::MarkerDetectorParams p;
  p.expected_range = l;
  return tmd::MarkerDetector(p, defaultMount());
}

tmd::SyntheticFrame render(const tmd::Scene& scene, uint32_t seed, bool organised = true)
{
  tmd::Os1Config cfg;
  cfg.organised = organised;
  std::mt19937 rng(seed);
  return tmd::renderOs1(scene, cfg, rng);
}

double error(const tmd::DetectResult& r, const tmd::Scenario& sc)
{
  return std::hypot(r.position.x() - sc.marker_x, r.position.y() - sc.marker_y);
}
}  // namespace

TEST(MarkerDetectorParams, ValidateNamesTheBadParameter)
{
  tmd::MarkerDetectorParams p;
  EXPECT_NO_THROW(p.validate());
  p.marker_radius = -0.05;
  try
  {
    p.validate();
    FAIL() << "negative radius accepted";
  }
  catch (const std::invalid_argument& e)
  {
    EXPECT_NE(std::string(e.what()).find("radius"), std::string::npos);
  }
  p = tmd::MarkerDetectorParams();
  p.marker_z_max = 1.0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = tmd::MarkerDetectorParams();
  p.cluster_tolerance = std::nan("");
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = tmd::MarkerDetectorParams();
  p.min_cluster_points = 1;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  // setParams keeps the old parameters on failure.
  tmd::MarkerDetector d = makeDetector(2.0);
  tmd::MarkerDetectorParams bad;
  bad.range_margin = 0.0;
  EXPECT_THROW(d.setParams(bad), std::invalid_argument);
  EXPECT_DOUBLE_EQ(d.params().expected_range, 2.0);
}

TEST(MarkerDetector, FitsPerfectArcExactly)
{
  const tmd::MarkerDetector d = makeDetector(2.0);
  const Eigen::Vector2d sensor(0.2, 0.0), centre(2.0, 0.5);
  std::vector<Eigen::Vector2d> pts;
  const double a0 = std::atan2(sensor.y() - centre.y(), sensor.x() - centre.x());
  for (int i = -10; i <= 10; ++i)
    pts.push_back(centre + 0.05 * Eigen::Vector2d(std::cos(a0 + 0.12 * i), std::sin(a0 + 0.12 * i)));
  tmd::CircleFit fixed;
  fixed.centre = centre + Eigen::Vector2d(-0.03, 0.02);
  ASSERT_TRUE(d.fitCircle(pts, sensor, false, fixed));
  EXPECT_NEAR((fixed.centre - centre).norm(), 0.0, 1e-5);
  tmd::CircleFit free_fit = fixed;
  free_fit.radius = 0.06;
  ASSERT_TRUE(d.fitCircle(pts, sensor, true, free_fit));
  EXPECT_NEAR(free_fit.radius, 0.05, 1e-4);
  EXPECT_GT(fixed.covariance.determinant(), 0.0);
  EXPECT_NEAR(fixed.covariance(0, 1), fixed.covariance(1, 0), 1e-15);
}

TEST(MarkerDetector, DetectsUnoccludedMarkerAt1p5To3m)
{
  double se = 0.0;
  int n = 0;
  for (int i = 0; i < 16; ++i)
  {
    tmd::ScenarioOptions o;
    o.marker_range = 1.5 + 0.1 * i;
    o.marker_bearing = -0.75 + 0.1 * i;
    const auto sc = tmd::makeScenario(o, 100u + static_cast<uint32_t>(i));
    const auto frame = render(sc.scene, 200u + static_cast<uint32_t>(i));
    const auto res = makeDetector(o.marker_range).detect(frame.view());
    ASSERT_TRUE(res.detected()) << "range " << o.marker_range << ": " << res.message;
    const double e = error(res, sc);
    EXPECT_LT(e, kPosTol) << "range " << o.marker_range;
    se += e * e;
    ++n;
    // Covariance from the fit: a few mm at most, symmetric positive definite.
    EXPECT_GT(res.covariance.determinant(), 0.0);
    EXPECT_LT(std::sqrt(res.covariance.trace()), 0.02);
    EXPECT_EQ(res.input_points, 131072u);
  }
  EXPECT_LT(std::sqrt(se / n), 0.005);
}

TEST(MarkerDetector, DetectsWithSixteenBeamsUnorganised)
{
  // The simulator's default LiDAR: 16 beams over 45 deg (3 deg apart), unorganised with a ring
  // field, so the ring spacing comes from the ring field.
  tmd::Os1Config cfg;
  cfg.rings = 16;
  cfg.organised = false;
  double se = 0.0;
  int n = 0;
  for (int i = 0; i < 16; ++i)
  {
    tmd::ScenarioOptions o;
    o.marker_range = 1.5 + 0.1 * i;
    o.marker_bearing = 0.7 - 0.09 * i;
    o.people = 2;
    o.decoys = 0;
    const auto sc = tmd::makeScenario(o, 300u + static_cast<uint32_t>(i));
    std::mt19937 rng(400u + static_cast<uint32_t>(i));
    const auto frame = tmd::renderOs1(sc.scene, cfg, rng);
    ASSERT_EQ(frame.height, 1u);
    const auto res = makeDetector(o.marker_range).detect(frame.view());
    ASSERT_TRUE(res.detected()) << "range " << o.marker_range << ": " << res.message;
    EXPECT_LT(error(res, sc), 2.0 * kPosTol) << "range " << o.marker_range;
    se += error(res, sc) * error(res, sc);
    ++n;
  }
  EXPECT_LT(std::sqrt(se / n), kPosTol);
}

TEST(MarkerDetector, UnorganisedFrameGivesTheSameAnswer)
{
  tmd::ScenarioOptions o;
  o.marker_range = 2.3;
  o.marker_bearing = 0.4;
  const auto sc = tmd::makeScenario(o, 31u);
  const auto org = render(sc.scene, 32u, true), unorg = render(sc.scene, 32u, false);
  const auto d = makeDetector(2.3);
  const auto r1 = d.detect(org.view()), r2 = d.detect(unorg.view());
  ASSERT_TRUE(r1.detected()) << r1.message;
  ASSERT_TRUE(r2.detected()) << r2.message;
  EXPECT_LT(unorg.view().size(), org.view().size());
  EXPECT_NEAR((r1.position - r2.position).norm(), 0.0, 1e-9);  // same returns, same noise draws
}

TEST(MarkerDetector, NoMarkerNoDetectionAmongDecoys)
{
  for (uint32_t seed = 0; seed < 20; ++seed)
  {
    tmd::ScenarioOptions o;
    o.marker = false;
    o.marker_range = 1.6 + 0.07 * seed;
    o.marker_bearing = 0.3;
    o.people = 6;
    o.decoys = 10;
    const auto sc = tmd::makeScenario(o, 500u + seed);
    const auto res = makeDetector(o.marker_range).detect(render(sc.scene, 600u + seed).view());
    EXPECT_FALSE(res.detected()) << "seed " << seed << " at " << res.position.transpose();
  }
}

TEST(MarkerDetector, RejectsEachDecoyKindInsideTheCrop)
{
  struct Case
  {
    const char* name;
    tmd::Scene scene;
  };
  auto base = []() {
    tmd::Scene s;
    s.plates.push_back({ 6.0, -6.0, 6.0, 6.0, 0.0, 3.0, 40.0f });
    return s;
  };
  std::vector<Case> cases;
  cases.push_back({ "thin pole", base() });
  cases.back().scene.cylinders.push_back({ 2.0, 0.3, 0.015, 0.0, 2.0, 230.0f });
  cases.push_back({ "thick pillar", base() });
  cases.back().scene.cylinders.push_back({ 2.0, 0.3, 0.12, 0.0, 2.0, 230.0f });
  cases.push_back({ "flat sign", base() });
  cases.back().scene.plates.push_back({ 2.0, 0.1, 2.0, 0.5, 1.1, 1.45, 230.0f });
  cases.push_back({ "low marker-sized reflector", base() });
  cases.back().scene.cylinders.push_back({ 2.0, 0.3, 0.05, 0.2, 0.8, 230.0f });
  cases.push_back({ "vest", base() });
  cases.back().scene.cylinders.push_back({ 2.0, 0.3, 0.21, 1.0, 1.4, 200.0f });
  cases.push_back({ "marker-sized reflector out of reach", base() });
  cases.back().scene.cylinders.push_back({ 3.2, 0.3, 0.05, 1.1, 1.5, 230.0f });
  const auto d = makeDetector(2.0);
  for (const Case& c : cases)
  {
    const auto res = d.detect(render(c.scene, 9u).view());
    EXPECT_FALSE(res.detected()) << c.name << " detected at " << res.position.transpose();
    EXPECT_FALSE(res.message.empty()) << c.name;
  }
  // The same scene with the real marker is detected.
  tmd::Scene s = base();
  s.cylinders.push_back({ 2.0, 0.3, 0.05, 1.1, 1.5, 230.0f });
  const auto res = d.detect(render(s, 9u).view());
  ASSERT_TRUE(res.detected()) << res.message;
  EXPECT_LT((res.position - Eigen::Vector2d(2.0, 0.3)).norm(), kPosTol);
}

TEST(MarkerDetector, PredictionSelectsAndGates)
{
  tmd::Scene s;
  s.cylinders.push_back({ 2.0, 0.6, 0.05, 1.1, 1.5, 230.0f });
  s.cylinders.push_back({ 2.0, -0.6, 0.05, 1.1, 1.5, 230.0f });
  const auto frame = render(s, 12u);
  const auto d = makeDetector(2.1);
  const auto a = d.detect(frame.view(), Eigen::Vector2d(2.0, -0.55));
  ASSERT_TRUE(a.detected()) << a.message;
  EXPECT_LT((a.position - Eigen::Vector2d(2.0, -0.6)).norm(), kPosTol);
  const auto b = d.detect(frame.view(), Eigen::Vector2d(2.05, 0.62));
  ASSERT_TRUE(b.detected()) << b.message;
  EXPECT_LT((b.position - Eigen::Vector2d(2.0, 0.6)).norm(), kPosTol);
  const auto c = d.detect(frame.view(), Eigen::Vector2d(2.0, 0.0));
  EXPECT_EQ(c.status, tmd::DetectStatus::kOutsideGate);
  const auto bad = d.detect(frame.view(), Eigen::Vector2d(std::nan(""), 0.0));
  EXPECT_EQ(bad.status, tmd::DetectStatus::kBadCloud);
}

TEST(MarkerDetector, PartialOcclusionNeedsAPrediction)
{
  tmd::ScenarioOptions o;
  o.marker_range = 2.0;
  o.marker_bearing = 0.2;
  o.people = 0;
  o.decoys = 0;
  o.occluded_fraction = 0.3;
  const auto sc = tmd::makeScenario(o, 41u);
  const auto frame = render(sc.scene, 42u);
  const auto d = makeDetector(2.0);
  const auto without = d.detect(frame.view());
  EXPECT_FALSE(without.detected());
  const auto with = d.detect(frame.view(), Eigen::Vector2d(sc.marker_x + 0.05, sc.marker_y - 0.05));
  ASSERT_TRUE(with.detected()) << with.message;
  EXPECT_LT(error(with, sc), kOccludedTol);
  // Hidden completely: nothing.
  o.occluded_fraction = 1.0;
  const auto hidden = tmd::makeScenario(o, 41u);
  EXPECT_FALSE(d.detect(render(hidden.scene, 42u).view(), Eigen::Vector2d(sc.marker_x, sc.marker_y)).detected());
}

TEST(MarkerDetector, UsesTheLidarMount)
{
  // The same returns expressed in a LiDAR frame yawed by 0.3 rad: a detector told about the yaw
  // finds the marker where it is.
  tmd::ScenarioOptions o;
  o.marker_range = 2.2;
  o.marker_bearing = -0.2;
  const auto sc = tmd::makeScenario(o, 51u);
  auto frame = render(sc.scene, 52u);
  const double yaw = 0.3, c = std::cos(yaw), s = std::sin(yaw);
  for (std::size_t i = 0; i < frame.data.size(); i += frame.point_step)
  {
    float x, y;
    std::memcpy(&x, &frame.data[i], 4);
    std::memcpy(&y, &frame.data[i + 4], 4);
    const float xr = static_cast<float>(c * x + s * y), yr = static_cast<float>(-s * x + c * y);
    std::memcpy(&frame.data[i], &xr, 4);
    std::memcpy(&frame.data[i + 4], &yr, 4);
  }
  Eigen::Isometry3d mount = defaultMount();
  mount.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  tmd::MarkerDetectorParams p;
  p.expected_range = 2.2;
  const tmd::MarkerDetector d(p, mount);
  const auto res = d.detect(frame.view());
  ASSERT_TRUE(res.detected()) << res.message;
  EXPECT_LT(error(res, sc), kPosTol);
}

TEST(MarkerDetector, ReadsOtherIntensityTypes)
{
  tmd::ScenarioOptions o;
  o.people = 2;
  o.decoys = 2;
  const auto sc = tmd::makeScenario(o, 61u);
  auto frame = render(sc.scene, 62u);
  // Move the intensity to a UINT16 "reflectivity" field at offset 24 (Ouster driver style).
  for (std::size_t i = 0; i < frame.data.size(); i += frame.point_step)
  {
    float v;
    std::memcpy(&v, &frame.data[i + 16], 4);
    const uint16_t u = static_cast<uint16_t>(std::min(65535.0f, std::max(0.0f, v)));
    std::memcpy(&frame.data[i + 24], &u, 2);
  }
  frame.fields = { { "x", 0, trolley::kFloat32, 1 },
                   { "y", 4, trolley::kFloat32, 1 },
                   { "z", 8, trolley::kFloat32, 1 },
                   { "reflectivity", 24, trolley::kUint16, 1 } };
  const auto res = makeDetector(o.marker_range).detect(frame.view());
  ASSERT_TRUE(res.detected()) << res.message;
  EXPECT_LT(error(res, sc), kPosTol);
}

TEST(MarkerDetector, MalformedAndEmptyClouds)
{
  const auto d = makeDetector(2.0);
  const auto sc = tmd::makeScenario(tmd::ScenarioOptions(), 71u);
  const auto frame = render(sc.scene, 72u);
  auto expectBad = [&](const tmd::CloudView& v, const std::string& text) {
    const tmd::DetectResult r = d.detect(v);
    EXPECT_EQ(r.status, tmd::DetectStatus::kBadCloud) << r.message;
    EXPECT_NE(r.message.find(text), std::string::npos) << r.message;
  };
  tmd::CloudView v = frame.view();
  v.layout.data_size = v.layout.data_size / 2;  // truncated data
  expectBad(v, "data has");
  v = frame.view();
  v.layout.width = 1000000;  // a huge width with the buffer of one frame (crashed the obstacle detector)
  expectBad(v, "row_step");
  v = frame.view();
  v.layout.fields.erase(v.layout.fields.begin() + 3);  // no intensity
  expectBad(v, "no field 'intensity', 'reflectivity' or 'signal'");
  v = frame.view();
  v.layout.fields[0].datatype = trolley::kFloat64;  // unsupported xyz type
  expectBad(v, "field 'x' is FLOAT64");
  v = frame.view();
  v.layout.fields[3].offset = 30;  // intensity beyond point_step 32
  expectBad(v, "outside point_step");
  v = frame.view();
  v.layout.row_step = 4;  // inconsistent layout
  expectBad(v, "row_step 4");
  v = frame.view();
  v.layout.is_bigendian = !trolley::hostIsBigEndian();
  expectBad(v, "endian");
  v = frame.view();
  v.data = nullptr;
  expectBad(v, "null");
  // Well formed but empty, and all-NaN: a blind LiDAR, reported as such (no crash, no measurement).
  tmd::CloudView empty = frame.view();
  empty.layout.width = 0;
  empty.layout.height = 0;
  tmd::DetectResult r = d.detect(empty);
  EXPECT_EQ(r.status, tmd::DetectStatus::kSparseCloud);
  EXPECT_EQ(r.message, "LiDAR returned 0 of 0 points (at least 1000 valid returns needed)");
  tmd::SyntheticFrame nan_frame = frame;
  const float nan = std::nanf("");
  for (std::size_t i = 0; i < nan_frame.data.size(); i += nan_frame.point_step)
    for (int k = 0; k < 3; ++k)
      std::memcpy(&nan_frame.data[i + 4 * k], &nan, 4);
  r = d.detect(nan_frame.view());
  EXPECT_EQ(r.status, tmd::DetectStatus::kSparseCloud);
  EXPECT_EQ(r.valid_returns, 0u);
  EXPECT_NE(r.message.find("LiDAR returned 0 of 131072 points"), std::string::npos) << r.message;
}

TEST(MarkerDetector, SparseFrameGivesNoMeasurementEvenWithTheMarkerInIt)
{
  // A frame whose LiDAR lost most returns, the marker's included: only the rows that see the
  // marker survive. The marker could still be found, but a LiDAR that blind is a fault, not a view.
  const auto sc = tmd::makeScenario(tmd::ScenarioOptions(), 81u);
  tmd::SyntheticFrame frame = render(sc.scene, 82u);
  tmd::MarkerDetector d = makeDetector(2.0);
  ASSERT_TRUE(d.detect(frame.view()).detected());
  const tmd::DetectResult full = d.detect(frame.view());
  EXPECT_GT(full.valid_returns, 26215u);  // more than 20 % of 131072
  const float zero = 0.0f;
  std::size_t kept = 0;
  for (uint32_t row = 0; row < frame.height; ++row)
    for (uint32_t col = 0; col < frame.width; ++col)
    {
      uint8_t* p = &frame.data[row * frame.row_step + col * frame.point_step];
      float x, y, z;
      std::memcpy(&x, p, 4);
      std::memcpy(&y, p + 4, 4);
      std::memcpy(&z, p + 8, 4);
      const bool on_marker = std::hypot(x - (sc.marker_x - 0.2), y - sc.marker_y) < 0.3;
      if (on_marker)
      {
        ++kept;
        continue;
      }
      for (int k = 0; k < 3; ++k)  // Ouster's "no return"
        std::memcpy(p + 4 * k, &zero, 4);
    }
  ASSERT_GT(kept, 0u);
  const tmd::DetectResult r = d.detect(frame.view());
  EXPECT_EQ(r.status, tmd::DetectStatus::kSparseCloud) << r.message;
  EXPECT_FALSE(r.detected());
  // With the check off (min_valid_points 0, min_valid_fraction 0) the same frame would be measured.
  tmd::MarkerDetectorParams p = d.params();
  p.coverage.min_valid_points = 0;
  p.coverage.min_valid_fraction = 0.0;
  d.setParams(p);
  EXPECT_TRUE(d.detect(frame.view()).detected()) << d.detect(frame.view()).message;
}
