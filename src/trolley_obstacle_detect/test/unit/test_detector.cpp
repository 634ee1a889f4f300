// Unit tests of the LiDAR obstacle detector on synthetic scenes: walls from a map, moving people,
// the assembly; both robots' OS1-128-like scans. Deterministic (fixed seeds), no ROS.
#include <gtest/gtest.h>
#include <pcl/conversions.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "trolley_obstacle_detect/detector.h"
#include "trolley_obstacle_detect/synthetic_cloud.h"

namespace tod = trolley_obstacle_detect;
namespace syn = trolley_obstacle_detect::synthetic;

namespace
{
constexpr double kDt = 0.1;  // LiDAR period [s]

/// Runs the detector on the scene for `frames` frames, both LiDARs, moving the people.
struct SceneRun
{
  trolley::AssemblyParams assembly;
  tod::Pose2 leader{ 0.8, 0.0, 0.0 };
  tod::Pose2 follower;
  syn::Scene scene;
  syn::LidarModel model;
  tod::Detector detector;
  std::mt19937 rng{ 42 };
  int eligible = 0, detected = 0, false_tracks = 0, frames = 0;
  double yaw_error = 0.0;  ///< heading error of the poses given to the detector (localisation) [rad]

  SceneRun() { follower = { leader.x - assembly.stackLength(), 0.0, 0.0 }; }
  void setScene(const syn::Scene& s)
  {
    scene = s;
    detector.setAssembly(assembly);
    detector.setMap(scene.rasterize(-6.0, -5.0, 12.0, 10.0, 0.05, 0.1));
  }
  std::vector<tod::Track> frame(double t, int warmup = 2)
  {
    detector.setAssemblyPose(leader, follower);
    detector.beginFrame();
    std::vector<int> hits(scene.people.size(), 0);
    const auto sl = scene.scan(leader.x + assembly.leader_lidar_x, leader.y, assembly.leader_lidar_z, leader.theta,
                               model, rng);
    const auto sf = scene.scan(follower.x + assembly.follower_lidar_x, follower.y, assembly.follower_lidar_z,
                               follower.theta, model, rng);
    syn::countHits(sl, hits);
    syn::countHits(sf, hits);
    const tod::Pose2 leader_est{ leader.x, leader.y, leader.theta + yaw_error };
    const tod::Pose2 follower_est{ follower.x, follower.y, follower.theta + yaw_error };
    detector.addCloud(syn::toCloud(sl, model),
                      syn::lidarPose(leader_est, assembly.leader_lidar_x, assembly.leader_lidar_z));
    detector.addCloud(syn::toCloud(sf, model),
                      syn::lidarPose(follower_est, assembly.follower_lidar_x, assembly.follower_lidar_z));
    const auto tracks = detector.endFrame(t);
    if (frames >= warmup)  // the first frames confirm tracks
    {
      const syn::Score s = syn::score(scene, leader, tracks, hits);
      eligible += s.eligible;
      detected += s.detected;
      false_tracks += s.false_tracks;
    }
    ++frames;
    return tracks;
  }
};
}  // namespace

TEST(Background, MapMaskDilatesByTheTolerance)
{
  trolley::Grid g;
  g.width = 20;
  g.height = 20;
  g.resolution = 0.1;
  g.data.assign(400, 0);
  g.data[10 * 20 + 10] = 100;  // cell (10, 10): centre (1.05, 1.05)
  g.data[0] = -1;              // unknown
  tod::StaticBackground bg;
  bg.build(g, 0.2, 65, true);
  EXPECT_TRUE(bg.explained(1.05, 1.05));
  EXPECT_TRUE(bg.explained(1.25, 1.05));
  EXPECT_FALSE(bg.explained(1.45, 1.05));
  EXPECT_FALSE(bg.explained(0.5, 0.5));
  EXPECT_TRUE(bg.explained(0.05, 0.05));  // unknown = background
  EXPECT_TRUE(bg.explained(-3.0, 0.5));   // outside the map
  EXPECT_TRUE(bg.explained(std::nan(""), 0.5));
  tod::StaticBackground strict;
  strict.build(g, 0.2, 65, false);
  EXPECT_FALSE(strict.explained(0.05, 0.05));
  EXPECT_FALSE(strict.explained(-3.0, 0.5));
  trolley::Grid bad;
  EXPECT_THROW(bg.build(bad, 0.2), std::invalid_argument);
  // Per-point tolerances up to the build's maximum (0.6 m).
  tod::StaticBackground wide;
  wide.build(g, 0.2, 65, true, 0.6);
  EXPECT_FALSE(wide.explained(1.45, 1.05));  // the default tolerance stays 0.2 m
  EXPECT_TRUE(wide.explained(1.45, 1.05, 0.4));
  EXPECT_FALSE(wide.explained(1.55, 1.05, 0.4));
  EXPECT_TRUE(wide.explained(1.55, 1.05, 10.0));  // capped at 0.6 m (+ half a cell)
  EXPECT_FALSE(wide.explained(1.85, 1.05, 10.0));
}

TEST(Background, AssemblyFootprintCoversRobotsAndStack)
{
  trolley::AssemblyParams a;
  tod::AssemblyFootprint fp;
  fp.set(a, 0.1);
  const double l = a.stackLength();
  fp.setPose({ 0.0, 0.0, 0.3 }, { -l, 0.0, -0.2 });
  EXPECT_TRUE(fp.contains(0.0, 0.0));
  EXPECT_TRUE(fp.contains(-0.5 * l, 0.3));  // stack, within width/2 + margin = 0.38
  EXPECT_FALSE(fp.contains(-0.5 * l, 0.45));
  EXPECT_TRUE(fp.contains(-l, 0.0));
  EXPECT_FALSE(fp.contains(1.0, 0.0));
}

// Issue 19: the tracker keeps static discs off the assembly by this distance.
TEST(Background, AssemblyFootprintDistance)
{
  trolley::AssemblyParams a;
  tod::AssemblyFootprint fp;
  fp.set(a, 0.1);
  const double l = a.stackLength();
  fp.setPose({ 0.0, 0.0, 0.0 }, { -l, 0.0, 0.0 });  // straight along +x
  const double half_w = 0.5 *
                        std::max(a.robotBox().y_max - a.robotBox().y_min, a.stackBox().y_max - a.stackBox().y_min);
  EXPECT_DOUBLE_EQ(fp.distance(0.0, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(fp.distance(-0.5 * l, 0.0), 0.0);
  EXPECT_NEAR(fp.distance(-0.5 * l, 2.0), 2.0 - half_w - 0.1, 1e-9);          // beside the stack
  EXPECT_NEAR(fp.distance(a.robotBox().x_max + 0.1 + 1.5, 0.0), 1.5, 1e-9);   // ahead of the leader
  const double cx = a.robotBox().x_max + 0.1, cy = a.robotBox().y_max + 0.1;  // the leader's front corner
  EXPECT_NEAR(fp.distance(cx + 0.3, cy + 0.4), 0.5, 1e-9);
  // Turned by 90 deg: what was beside is ahead.
  fp.setPose({ 0.0, 0.0, M_PI / 2 }, { 0.0, -l, M_PI / 2 });
  EXPECT_NEAR(fp.distance(0.0, a.robotBox().x_max + 0.1 + 1.5), 1.5, 1e-9);
  EXPECT_DOUBLE_EQ(fp.distance(0.0, -0.5 * l), 0.0);
}

TEST(Detector, ValidateNamesTheParameter)
{
  tod::DetectorParams p;
  EXPECT_NO_THROW(p.validate());
  p.cluster_tolerance = 0.01;  // < cell_size
  try
  {
    p.validate();
    FAIL() << "expected std::invalid_argument";
  }
  catch (const std::invalid_argument& e)
  {
    EXPECT_NE(std::string(e.what()).find("cluster_tolerance"), std::string::npos) << e.what();
  }
  tod::Detector d;
  p = tod::DetectorParams();
  p.max_range = std::nan("");
  EXPECT_THROW(d.setParams(p), std::invalid_argument);
  EXPECT_DOUBLE_EQ(d.params().max_range, tod::DetectorParams().max_range);
}

TEST(Detector, NoObstacleOnMapWallsOrOnTheStack)
{
  SceneRun run;
  run.setScene(syn::makeRoom(run.assembly, run.leader, run.follower, 0, 1));
  std::size_t total = 0;
  for (int k = 0; k < 15; ++k)
  {
    total += run.frame(k * kDt).size();
    EXPECT_EQ(run.detector.clusters().size(), 0u) << "frame " << k;
  }
  EXPECT_EQ(total, 0u);
  const tod::FrameStats& s = run.detector.stats();
  EXPECT_EQ(s.points, 2u * 1024u * 128u);
  EXPECT_GT(s.map, 1000u);       // the walls were seen and explained by the map
  EXPECT_GT(s.assembly, 1000u);  // the stack and the other robot were seen and removed
  EXPECT_GT(s.ground, 50000u);
}

TEST(Detector, HeadingErrorOfTheLocalisationMakesNoWallObstacle)
{
  // Both scans posed 3 deg off: the walls 4-6 m away land 0.2-0.3 m beside the map. A constant
  // tolerance of 0.2 m reports them as obstacles; growing it with the range does not.
  for (double per_m : { 0.0, 0.035 })
  {
    SceneRun run;
    tod::DetectorParams p;
    p.map_tolerance_per_m = per_m;
    run.detector.setParams(p);
    run.yaw_error = 3.0 * M_PI / 180.0;
    run.setScene(syn::makeRoom(run.assembly, run.leader, run.follower, 0, 1));
    std::size_t tracks = 0, clusters = 0;
    for (int k = 0; k < 10; ++k)
    {
      tracks += run.frame(k * kDt).size();
      clusters += run.detector.clusters().size();
    }
    SCOPED_TRACE(per_m);
    if (per_m == 0.0)
    {
      EXPECT_GT(clusters, 0u) << "the test must provoke phantom walls without the range term";
    }
    else
    {
      EXPECT_EQ(clusters, 0u);
      EXPECT_EQ(tracks, 0u);
    }
  }
}

TEST(Detector, UnmappedBoxIsReportedButNotAsPerson)
{
  SceneRun run;
  syn::Scene s = syn::makeRoom(run.assembly, run.leader, run.follower, 0, 1);
  syn::Box3 crate;  // 0.6 m cube 3 m ahead, not in the map
  crate.x = 3.5;
  crate.half_length = crate.half_width = 0.3;
  crate.z_max = 0.6;
  s.boxes.push_back(crate);
  run.setScene(s);
  std::vector<tod::Track> tracks;
  for (int k = 0; k < 5; ++k)
    tracks = run.frame(k * kDt);
  ASSERT_EQ(tracks.size(), 1u);
  EXPECT_NEAR(tracks[0].x, 3.3, 0.25);  // the visible face is at x = 3.2
  EXPECT_LT(tracks[0].person_score, 0.5);
}

TEST(Detector, RecallForPeopleWithinSixMetres)
{
  for (double per_m : { 0.0, 0.035 })  // constant map tolerance, and growing with range as deployed
  {
    SCOPED_TRACE(per_m);
    SceneRun run;
    tod::DetectorParams p;
    p.map_tolerance_per_m = per_m;
    run.detector.setParams(p);
    run.setScene(syn::makeRoom(run.assembly, run.leader, run.follower, 5, 7));
    for (int k = 0; k < 40; ++k)
    {
      run.frame(k * kDt);
      run.scene.step(kDt);
    }
    ASSERT_GT(run.eligible, 100);
    const double recall = static_cast<double>(run.detected) / run.eligible;
    const double false_per_frame = static_cast<double>(run.false_tracks) / (run.frames - 2);
    EXPECT_GE(recall, 0.95) << run.detected << " / " << run.eligible;
    EXPECT_LE(false_per_frame, 0.05) << run.false_tracks << " false tracks";
  }
}

TEST(Detector, RecallWithTheSimulatorsSixteenRings)
{
  // config/sim.yaml's default LiDAR: 16 rings over 45 deg, 2.5 cm range noise.
  SceneRun run;
  run.model.rings = 16;
  run.model.range_sigma = 0.025;
  run.setScene(syn::makeRoom(run.assembly, run.leader, run.follower, 6, 3));
  for (int k = 0; k < 60; ++k)
  {
    run.frame(k * kDt);
    run.scene.step(kDt);
  }
  ASSERT_GT(run.eligible, 150);
  EXPECT_GE(static_cast<double>(run.detected) / run.eligible, 0.95) << run.detected << " / " << run.eligible;
  EXPECT_LE(static_cast<double>(run.false_tracks) / (run.frames - 2), 0.05) << run.false_tracks << " false tracks";
}

TEST(Detector, IdStableAndClassifiedPersonWhileWalkingPast)
{
  // One person walks along the assembly's left side, 1.5 m from the stack axis, at 1.2 m/s.
  SceneRun run;
  syn::Scene s = syn::makeRoom(run.assembly, run.leader, run.follower, 0, 1);
  syn::Person p;
  p.x = -4.0;
  p.y = 1.5;
  p.vx = 1.2;
  s.people.push_back(p);
  run.setScene(s);
  std::set<std::uint32_t> ids;
  int reported = 0;
  for (int k = 0; k < 55; ++k)  // x from -4 to 2.6
  {
    const auto tracks = run.frame(k * kDt);
    for (const tod::Track& t : tracks)
    {
      EXPECT_LT(std::hypot(t.x - run.scene.people[0].x, t.y - run.scene.people[0].y), 0.5) << "frame " << k;
      if (k >= 3)
      {
        ids.insert(t.id);
        EXPECT_GT(t.person_score, 0.5);
        EXPECT_NEAR(t.vx, 1.2, 0.4) << "frame " << k;
        EXPECT_NEAR(t.vy, 0.0, 0.4) << "frame " << k;
      }
      ++reported;
    }
    run.scene.step(kDt);
  }
  EXPECT_EQ(ids.size(), 1u);
  EXPECT_GE(reported, 50);
}

TEST(Detector, BadCloudsDoNotCrash)
{
  tod::Detector d;
  pcl::PointCloud<pcl::PointXYZI> empty;
  d.beginFrame();
  d.addCloud(empty, Eigen::Isometry3d::Identity());
  EXPECT_TRUE(d.endFrame(0.0).empty());
  pcl::PointCloud<pcl::PointXYZI> nan_cloud;
  pcl::PointXYZI q;
  q.x = q.y = q.z = std::numeric_limits<float>::quiet_NaN();
  nan_cloud.push_back(q);
  d.beginFrame();
  d.addCloud(nan_cloud, Eigen::Isometry3d::Identity());
  EXPECT_TRUE(d.endFrame(0.1).empty());
  EXPECT_EQ(d.stats().invalid, 1u);
}

namespace
{
/// The serialised form the nodelet receives (same members as sensor_msgs/PointCloud2).
pcl::PCLPointCloud2 serialise(const pcl::PointCloud<pcl::PointXYZI>& cloud)
{
  pcl::PCLPointCloud2 msg;
  pcl::toPCLPointCloud2(cloud, msg);
  return msg;
}

trolley::ScanCheck checkScan(const pcl::PCLPointCloud2& msg, const tod::DetectorParams& p = tod::DetectorParams())
{
  return trolley::checkScan(msg.data.data(), trolley::layoutOf(msg), p.coverage);
}
}  // namespace

TEST(Detector, DefaultCoverageAcceptsHealthyScansAndRejectsBlindOnes)
{
  // The room of the recall tests, seen by the simulator's 16 rings and by an OS1-128.
  for (int rings : { 16, 128 })
  {
    SCOPED_TRACE(rings);
    SceneRun run;
    run.model.rings = rings;
    run.setScene(syn::makeRoom(run.assembly, run.leader, run.follower, 6, 3));
    const auto scan = run.scene.scan(run.leader.x + run.assembly.leader_lidar_x, run.leader.y,
                                     run.assembly.leader_lidar_z, run.leader.theta, run.model, run.rng);
    pcl::PointCloud<pcl::PointXYZI> cloud = syn::toCloud(scan, run.model);
    trolley::ScanCheck c = checkScan(serialise(cloud));
    ASSERT_TRUE(c.ok()) << c.message;
    // Healthy scans have several times the returns required (no false stops).
    EXPECT_GE(c.coverage.returns, 2 * c.coverage.required) << c.coverage.describe();
    // A LiDAR that lost its returns: the well-formed empty cloud ...
    c = checkScan(serialise(pcl::PointCloud<pcl::PointXYZI>()));
    EXPECT_EQ(c.status, trolley::ScanStatus::kTooFewReturns);
    EXPECT_EQ(c.message, "LiDAR returned 0 of 0 points (at least 1000 valid returns needed)");
    // ... and the organised scan with 7 of 8 returns gone (NaN, as the Ouster driver may give).
    std::size_t kept = 0;
    for (std::size_t i = 0; i < cloud.size(); ++i)
    {
      if (i % 8 != 0)
        cloud[i].x = cloud[i].y = cloud[i].z = std::numeric_limits<float>::quiet_NaN();
      else
        kept += std::isfinite(cloud[i].x) ? 1 : 0;
    }
    c = checkScan(serialise(cloud));
    EXPECT_EQ(c.status, trolley::ScanStatus::kTooFewReturns) << c.coverage.describe();
    EXPECT_LE(c.coverage.returns, kept);
    EXPECT_NE(c.message.find("LiDAR returned " + std::to_string(c.coverage.returns) + " of " +
                             std::to_string(cloud.size()) + " points"),
              std::string::npos)
        << c.message;
  }
}

TEST(Detector, MalformedSerialisedCloudsAreRejectedBeforeConversion)
{
  SceneRun run;
  run.model.rings = 16;
  run.setScene(syn::makeRoom(run.assembly, run.leader, run.follower, 0, 3));
  const auto scan = run.scene.scan(run.leader.x + run.assembly.leader_lidar_x, run.leader.y,
                                   run.assembly.leader_lidar_z, run.leader.theta, run.model, run.rng);
  const pcl::PCLPointCloud2 good = serialise(syn::toCloud(scan, run.model));
  ASSERT_TRUE(checkScan(good).ok());
  // The trial's cloud: a huge width over a short buffer, row_step and data still consistent
  // with each other (data.size() >= row_step * height, all the old check asked).
  pcl::PCLPointCloud2 bad = good;
  bad.height = 1;
  bad.row_step = static_cast<uint32_t>(bad.data.size());
  bad.width = 50000000;
  ASSERT_GE(bad.data.size(), static_cast<std::size_t>(bad.row_step) * bad.height);
  trolley::ScanCheck c = checkScan(bad);
  EXPECT_EQ(c.status, trolley::ScanStatus::kMalformed);
  EXPECT_NE(c.message.find("row_step"), std::string::npos) << c.message;
  bad = good;
  bad.fields.pop_back();  // intensity: optional for the detector
  EXPECT_TRUE(checkScan(bad).ok());
  bad = good;
  bad.fields.erase(bad.fields.begin() + 2);  // no z
  EXPECT_NE(checkScan(bad).message.find("no field 'z'"), std::string::npos);
}

TEST(Detector, ParkedCartSeenAsAnLKeepsItsTracksAndBecomesStatic)
{
  // Issue 19's blocked aisle: a 1.2 m x 1.6 m cart, 1.0 m high, 2 m ahead of the standing assembly
  // and offset to one side, so that both LiDARs see two faces (an L) and its top. The radius around
  // the centroid of an L was ~1.2 m (= max_obstacle_radius): frames alternated between reported and
  // dropped, the track died and was re-born every few seconds and never became static. The ring
  // arcs on its top (1.0 m high, small) clustered apart and were person-like.
  for (double dy : { 1.0, 1.4 })
  {
    SCOPED_TRACE(dy);
    SceneRun run;
    run.model.rings = 16;  // the simulator's LiDAR
    run.model.range_sigma = 0.025;
    syn::Scene s = syn::makeRoom(run.assembly, run.leader, run.follower, 0, 1);
    syn::Box3 cart;
    cart.x = 3.7;
    cart.y = -dy;
    cart.half_length = 0.6;
    cart.half_width = 0.8;
    cart.z_max = 1.0;
    s.boxes.push_back(cart);
    run.setScene(s);
    std::set<std::uint32_t> ids;
    int static_frames = 0, track_frames_after_static_time = 0;
    std::size_t last = 0;
    for (int k = 0; k < 100; ++k)  // 10 s
    {
      const auto tracks = run.frame(k * kDt);
      if (k < 2)
        continue;  // confirmation
      ASSERT_GE(tracks.size(), 1u) << "frame " << k;
      last = tracks.size();
      for (const tod::Track& t : tracks)
      {
        ids.insert(t.id);
        EXPECT_LT(std::hypot(t.x - cart.x, t.y - cart.y), 1.1) << "frame " << k;
        EXPECT_LT(t.person_score, 0.5) << "frame " << k << " track " << t.id;
        if (k * kDt > 3.5)  // past static_time (3 s)
        {
          ++track_frames_after_static_time;
          static_frames += tod::classify(t) == tod::TrackClass::kStatic ? 1 : 0;
        }
      }
    }
    EXPECT_EQ(ids.size(), last) << "a track was lost and re-created";
    EXPECT_EQ(static_frames, track_frames_after_static_time);
    EXPECT_GT(track_frames_after_static_time, 50);
  }
}

TEST(Detector, StaticCartBesideTheAssemblyKeepsItsDiscOffIt)
{
  // Issue 19's blocked aisle, the assembly beside the cart: the disc of the cart's box (radius
  // 1.0 m) reaches 0.2 m beyond its faces, over the assembly 0.35 m away. The detector gives the
  // tracker the assembly's footprint: the reported disc keeps static_clearance off it.
  SceneRun run;
  run.model.rings = 16;
  run.model.range_sigma = 0.025;
  syn::Scene s = syn::makeRoom(run.assembly, run.leader, run.follower, 0, 1);
  syn::Box3 cart;
  cart.x = 0.5 * (run.leader.x + run.follower.x);
  cart.y = -(0.5 * run.assembly.trolley_width + 0.35 + 0.8);
  cart.half_length = 0.6;
  cart.half_width = 0.8;
  cart.z_max = 1.0;
  s.boxes.push_back(cart);
  run.setScene(s);
  const tod::DetectorParams dp;
  const tod::TrackerParams tp;
  tod::AssemblyFootprint fp;
  fp.set(run.assembly, dp.assembly_margin);
  fp.setPose(run.leader, run.follower);
  int static_frames = 0;
  double max_radius = 0.0;
  for (int k = 0; k < 80; ++k)
    for (const tod::Track& t : run.frame(k * kDt))
    {
      if (tod::classify(t) != tod::TrackClass::kStatic)
        continue;
      ++static_frames;
      max_radius = std::max(max_radius, t.radius);
      EXPECT_LT(std::hypot(t.x - cart.x, t.y - cart.y), 0.3) << "frame " << k;
      EXPECT_GE(fp.distance(t.x, t.y) - t.radius, tp.static_clearance - 1e-6) << "frame " << k << " r " << t.radius;
      EXPECT_GE(t.radius, 0.5) << "frame " << k << ": still covers the cart's middle";
    }
  EXPECT_GT(static_frames, 30);
  EXPECT_LT(max_radius, 0.95) << "shrunk: the box's half diagonal is about 1.0 m";
}
