#ifndef TROLLEY_MAPPING_CORRELATIVE_MATCHER_H
#define TROLLEY_MAPPING_CORRELATIVE_MATCHER_H

/// @file correlative_matcher.h
/// Global search of a scan's pose in a window, exact on a grid of candidates: correlative scan
/// matching (Olson, "Real-time correlative scan matching", ICRA 2009) with the branch-and-bound
/// of Hess et al. ("Real-time loop closure in 2D LIDAR SLAM", ICRA 2016, Algorithm 3).
///
/// The score of a candidate pose is the mean, over the scan's points, of a likelihood grid L0
/// (exp(-d^2 / 2 sigma^2) of the distance d to the nearest submap point). Candidates are every
/// rotation of the window at the angular step and every translation on the grid's cells. Level h of
/// the precomputed pyramid holds the maximum of L0 over the 2^h x 2^h block of cells starting at
/// each cell, so the mean of level h at an offset bounds the score of all 4^h translations of that
/// block: whole blocks whose bound cannot beat the best leaf found are never expanded. The result
/// is the best candidate of the window, the same as an exhaustive search.
///
/// Ambiguity: a second search excludes a neighbourhood of the best pose and returns the best score
/// elsewhere in the window (a corridor shifted along itself, a repeated room); a match is only as
/// good as its margin over that second best.

#include <cstdint>
#include <vector>

#include "trolley_mapping/pose2.h"

namespace trolley_mapping
{

/// Likelihood of a return per cell, in [0, 1].
class LikelihoodGrid
{
public:
  LikelihoodGrid() = default;
  /// A zero grid; origin = lower-left corner of cell (0, 0) [m].
  LikelihoodGrid(double resolution, double origin_x, double origin_y, int width, int height);

  /// The likelihood field of a point set (in the grid's frame) [m]: the points fall into cells,
  /// and each cell gets the maximum of exp(-d^2 / 2 sigma^2) over the occupied cells within 3 sigma,
  /// d between the cell centres. The grid covers the points plus `margin`.
  static LikelihoodGrid fromPoints(const Points2& points, double resolution, double sigma, double margin);

  int width() const { return width_; }
  int height() const { return height_; }
  double resolution() const { return resolution_; }
  double originX() const { return origin_x_; }
  double originY() const { return origin_y_; }
  bool empty() const { return cells_.empty(); }
  /// 0 outside the grid.
  float at(int cx, int cy) const
  {
    return (cx < 0 || cy < 0 || cx >= width_ || cy >= height_) ? 0.0f
                                                               : cells_[static_cast<std::size_t>(cy) * width_ + cx];
  }
  float& cell(int cx, int cy) { return cells_[static_cast<std::size_t>(cy) * width_ + cx]; }
  /// Mean likelihood of points (grid frame) [-].
  double score(const Points2& points) const;

private:
  double resolution_{ 0.05 };
  double origin_x_{ 0.0 };
  double origin_y_{ 0.0 };
  int width_{ 0 };
  int height_{ 0 };
  std::vector<float> cells_;
};

/// The search window and acceptance.
struct CorrelativeSearch
{
  double linear_window{ 0.3 };     ///< half width of the translation window [m]
  double angular_window{ 0.35 };   ///< half width of the rotation window [rad]
  double angular_step{ 0.0 };      ///< [rad]; 0: the step that moves the farthest point by one cell
  double exclusion_radius{ 0.4 };  ///< second best: at least this far (Chebyshev) from the best [m] ...
  double exclusion_angle{ 0.1 };   ///< ... or this far in heading [rad]
  bool find_second{ true };        ///< run the second (ambiguity) search
};

/// The outcome of a search.
struct CorrelativeResult
{
  bool found{ false };         ///< false: no candidate scored above 0 (no overlap)
  Pose2 pose;                  ///< the best candidate: scan frame -> grid frame [m, m, rad]
  double score{ 0.0 };         ///< its mean likelihood [0, 1]
  double second_score{ 0.0 };  ///< best score outside the exclusion neighbourhood [0, 1]
  long leaves{ 0 };            ///< candidates scored exactly (the search's cost) [-]
  long candidates{ 0 };        ///< candidates in the window [-]

  /// second_score / score (1: as good a match elsewhere, 0: unique) [-].
  double ambiguity() const { return score > 0.0 ? second_score / score : 1.0; }
};

class CorrelativeMatcher
{
public:
  /// Precomputes `depth` pyramid levels (depth >= 1; level depth - 1 has blocks of 2^(depth-1)
  /// cells) of `grid`, which is kept by value.
  CorrelativeMatcher(LikelihoodGrid grid, int depth);

  const LikelihoodGrid& grid() const { return grid_; }

  /// Best pose of `scan` (points in the scan frame [m]) in the window around `initial`.
  CorrelativeResult match(const Points2& scan, const Pose2& initial, const CorrelativeSearch& search) const;

private:
  struct Candidate
  {
    int angle;    ///< index into the rotated scans
    int dx, dy;   ///< translation offset [cells]
    int level;    ///< pyramid level
    float bound;  ///< score bound (exact at level 0)
  };
  struct Exclusion
  {
    bool active{ false };
    int angle_lo{ 0 }, angle_hi{ 0 };  ///< excluded angle indices
    int dx_lo{ 0 }, dx_hi{ 0 }, dy_lo{ 0 }, dy_hi{ 0 };
  };

  float levelAt(int level, int cx, int cy) const;
  float bound(const std::vector<Eigen::Vector2i>& cells, int level, int dx, int dy) const;
  bool excluded(const Candidate& c, const Exclusion& ex) const;
  Candidate search(const std::vector<std::vector<Eigen::Vector2i>>& rotated, int window, const Exclusion& ex,
                   float min_score, long& leaves) const;

  LikelihoodGrid grid_;
  int depth_;
  int pad_;  ///< cells of padding on the low side of every level
  int level_width_, level_height_;
  std::vector<std::vector<float>> levels_;  ///< levels_[h]: (width + pad) x (height + pad), h >= 1
};

/// The points of `scan` (scan frame [m]) that, placed at `pose`, lie within `max_distance` of a
/// point of `submap` (the submap's frame [m]): what a scan shares with a submap seen from elsewhere.
Points2 overlappingPoints(const Points2& scan, const Pose2& pose, const Points2& submap, double max_distance);

}  // namespace trolley_mapping

#endif  // TROLLEY_MAPPING_CORRELATIVE_MATCHER_H
