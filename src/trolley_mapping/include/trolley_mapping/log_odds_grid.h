#ifndef TROLLEY_MAPPING_LOG_ODDS_GRID_H
#define TROLLEY_MAPPING_LOG_ODDS_GRID_H

/// @file log_odds_grid.h
/// Occupancy grid mapping with known poses (Thrun, Burgard, Fox, Probabilistic Robotics, 9.2):
/// every cell keeps the log odds l = log(p / (1 - p)) of being occupied, updated per scan by
/// l += log(p_hit / (1 - p_hit)) at a return and l += log(p_miss / (1 - p_miss)) on the cells the
/// beam crossed before it (integer Bresenham walk from the sensor's cell), clamped to
/// [min_log_odds, max_log_odds]. A cell gets at most one update per scan, hits first, so a beam
/// grazing a wall another beam of the same scan hit does not erase it.
/// Moving people leave no ghosts: the cells a person stood on are hit a few times, then crossed by
/// the beams of every later scan that sees the floor behind them, and their log odds fall back
/// below the free threshold; the clamping bounds how long that takes (max_log_odds / |miss|).

#include <cstdint>
#include <stdexcept>
#include <vector>

#include "trolley_common/grid.h"
#include "trolley_mapping/pose2.h"

namespace trolley_mapping
{

/// Inverse sensor model and rendering thresholds. Defaults match config/mapping.yaml.
struct LogOddsParams
{
  double hit_probability{ 0.70 };       ///< p(occupied | return in the cell) (0.5, 1) [-]
  double miss_probability{ 0.40 };      ///< p(occupied | beam crossed the cell) (0, 0.5) [-]
  double min_log_odds{ -2.0 };          ///< clamp [-]
  double max_log_odds{ 3.5 };           ///< clamp [-]
  double occupied_probability{ 0.65 };  ///< rendered occupied (100) above this [-] (map_server's occupied_thresh)
  double free_probability{ 0.196 };     ///< rendered free (0) below this [-] (map_server's free_thresh)
  double max_range{ 30.0 };             ///< returns beyond this are not hits; their beams clear up to it [m]

  /// Throws std::invalid_argument naming the first bad parameter.
  void validate() const;
};

class LogOddsGrid
{
public:
  /// An empty (unknown) grid of width x height cells whose cell (0, 0) has its lower-left corner at
  /// (origin_x, origin_y) [m]. Throws std::invalid_argument on a bad size or parameter.
  LogOddsGrid(double resolution, double origin_x, double origin_y, int width, int height,
              const LogOddsParams& params = LogOddsParams());

  /// A grid covering [min, max] plus `margin` [m], its origin a multiple of the resolution.
  static LogOddsGrid covering(const Eigen::Vector2d& min, const Eigen::Vector2d& max, double margin, double resolution,
                              const LogOddsParams& params = LogOddsParams());

  /// Integrates one scan: `sensor` is the sensor's position in the map frame [m], `points` the
  /// returns in the map frame [m]. Non-finite points are ignored. `clear_length` > 0 [m]: each beam
  /// clears only its last clear_length before the return (a submap needs free space only near its
  /// walls; the full beams cost ~20x more).
  void insertScan(const Eigen::Vector2d& sensor, const Points2& points, double clear_length = 0.0);

  int width() const { return width_; }
  int height() const { return height_; }
  double resolution() const { return resolution_; }
  double originX() const { return origin_x_; }
  double originY() const { return origin_y_; }

  /// Log odds of a cell (0 where never updated) [-].
  float logOdds(int cx, int cy) const { return cells_[index(cx, cy)]; }
  /// True when the cell was updated at least once.
  bool observed(int cx, int cy) const { return stamp_[index(cx, cy)] != 0; }
  /// Probability of occupation of a cell [-].
  double probability(int cx, int cy) const;
  /// Cell containing a map-frame point; false when outside.
  bool cellOf(double x, double y, int& cx, int& cy) const;

  /// The trinary grid: 100 above occupied_probability, 0 below free_probability, -1 otherwise
  /// and where never observed.
  trolley::Grid toGrid() const;

private:
  std::size_t index(int cx, int cy) const { return static_cast<std::size_t>(cy) * width_ + cx; }
  void update(std::size_t i, float delta);

  LogOddsParams params_;
  double resolution_;
  double origin_x_;
  double origin_y_;
  int width_;
  int height_;
  float hit_;
  float miss_;
  std::vector<float> cells_;
  std::vector<uint32_t> stamp_;  ///< scan number of the cell's last update (0: never)
  uint32_t scan_{ 0 };
};

}  // namespace trolley_mapping

#endif  // TROLLEY_MAPPING_LOG_ODDS_GRID_H
