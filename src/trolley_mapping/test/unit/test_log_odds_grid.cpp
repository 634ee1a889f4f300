// Log-odds ray casting (free space clears people walking through) and the map files' round trip
// through trolley_map_server's loader.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <random>

#include "synthetic_world.h"
#include "trolley_map_server/map_loader.h"
#include "trolley_mapping/log_odds_grid.h"
#include "trolley_mapping/map_writer.h"

using namespace trolley_mapping;

using test::cellValue;

TEST(LogOddsGrid, WallsOccupiedFreeSpaceFreeUnseenUnknown)
{
  test::SyntheticWorld w;
  w.box(0.0, 0.0, 10.0, 6.0);
  LogOddsGrid grid(0.05, -1.0, -1.0, 240, 160);
  std::mt19937 rng(1);
  for (int i = 0; i < 5; ++i)
  {
    const Pose2 pose{ 3.0 + 0.5 * i, 3.0, 0.0 };
    grid.insertScan(pose.translation(), transformPoints(pose, w.scan(pose, 1440, 0.0, rng)));
  }
  const trolley::Grid g = grid.toGrid();
  EXPECT_EQ(cellValue(g, 10.01, 3.0), 100);  // east wall
  EXPECT_EQ(cellValue(g, 5.0, 0.01), 100);   // south wall
  EXPECT_EQ(cellValue(g, 5.0, 3.0), 0);      // inside
  EXPECT_EQ(cellValue(g, 8.0, 5.0), 0);
  EXPECT_EQ(cellValue(g, 10.5, 3.0), -1);  // behind the wall: never seen
}

TEST(LogOddsGrid, PersonWalkingThroughLeavesNoGhost)
{
  test::SyntheticWorld w;
  w.box(0.0, 0.0, 12.0, 8.0);
  LogOddsGrid grid(0.05, -1.0, -1.0, 280, 200);
  std::mt19937 rng(2);
  // A person stands at (6, 4) for 10 scans while the robot drives along y = 2, then walks away
  // and the robot keeps driving and scanning the floor behind.
  w.discs.push_back({ 6.0, 4.0, 0.25 });
  for (int i = 0; i < 10; ++i)
  {
    const Pose2 pose{ 2.0 + 0.2 * i, 2.0, 0.3 };
    grid.insertScan(pose.translation(), transformPoints(pose, w.scan(pose, 1440, 0.01, rng)));
  }
  EXPECT_EQ(cellValue(grid.toGrid(), 6.0 - 0.24, 4.0 - 0.05), 100) << "the person is seen while standing";
  w.discs.clear();
  for (int i = 0; i < 30; ++i)
  {
    const Pose2 pose{ 4.0 + 0.2 * i, 2.0, 0.0 };
    grid.insertScan(pose.translation(), transformPoints(pose, w.scan(pose, 1440, 0.01, rng)));
  }
  const trolley::Grid g = grid.toGrid();
  int ghosts = 0;
  for (double x = 5.6; x <= 6.4; x += 0.05)
    for (double y = 3.6; y <= 4.4; y += 0.05)
      ghosts += cellValue(g, x, y) == 100;
  EXPECT_EQ(ghosts, 0) << "occupied cells left where the person stood";
  EXPECT_EQ(cellValue(g, 6.0, 4.0 - 0.25), 0);
  EXPECT_EQ(cellValue(g, 12.01, 4.0), 100) << "walls stay";
}

TEST(LogOddsGrid, ValidateNamesTheParameter)
{
  LogOddsParams p;
  p.hit_probability = 0.4;
  try
  {
    p.validate();
    FAIL();
  }
  catch (const std::invalid_argument& e)
  {
    EXPECT_NE(std::string(e.what()).find("grid/hit_probability"), std::string::npos) << e.what();
  }
  EXPECT_THROW(LogOddsGrid(0.05, 0, 0, 0, 10), std::invalid_argument);
}

TEST(MapWriter, RoundTripThroughTheMapServerLoader)
{
  trolley::Grid g;
  g.width = 7;
  g.height = 5;
  g.resolution = 0.05;
  g.origin_x = -1.25;
  g.origin_y = 2.5;
  g.data.assign(35, 0);
  g.data[0] = 100;          // bottom-left
  g.data[6] = -1;           // bottom-right
  g.data[4 * 7 + 3] = 100;  // top row
  g.data[2 * 7 + 1] = -1;
  const std::string base = ::testing::TempDir() + "mapping_round_trip";
  writeMap(g, base, "written by test_log_odds_grid");
  const trolley::Grid back = trolley::loadMap(base + ".yaml");
  EXPECT_EQ(back.width, g.width);
  EXPECT_EQ(back.height, g.height);
  EXPECT_DOUBLE_EQ(back.resolution, g.resolution);
  EXPECT_DOUBLE_EQ(back.origin_x, g.origin_x);
  EXPECT_DOUBLE_EQ(back.origin_y, g.origin_y);
  ASSERT_EQ(back.data.size(), g.data.size());
  for (std::size_t i = 0; i < g.data.size(); ++i)
    EXPECT_EQ(back.data[i], g.data[i]) << "cell " << i;
  std::ifstream tmp(base + ".pgm.tmp");
  EXPECT_FALSE(tmp.good()) << "temporary file left behind";
}

TEST(MapWriter, FailureLeavesNoFileUnderTheFinalName)
{
  trolley::Grid g;
  g.width = 2;
  g.height = 2;
  g.data.assign(4, 0);
  EXPECT_THROW(writeMap(g, "/nonexistent_dir_for_test/map"), MapWriteError);
  trolley::Grid empty;
  const std::string base = ::testing::TempDir() + "mapping_empty";
  EXPECT_THROW(writeMap(empty, base), MapWriteError);
  std::ifstream f(base + ".yaml");
  EXPECT_FALSE(f.good());
}
