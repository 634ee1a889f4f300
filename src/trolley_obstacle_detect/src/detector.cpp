#include "trolley_obstacle_detect/detector.h"

#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace trolley_obstacle_detect
{
Detector::Detector(const DetectorParams& params, const TrackerParams& tracker) : tracker_(tracker)
{
  setParams(params);
  setAssembly(assembly_);
}

void Detector::setParams(const DetectorParams& params)
{
  params.validate();
  const bool rebuild = have_map_grid_ && (params.map_tolerance != params_.map_tolerance ||
                                          params.map_tolerance_per_m != params_.map_tolerance_per_m ||
                                          params.max_range != params_.max_range ||
                                          params.unknown_is_background != params_.unknown_is_background);
  params_ = params;
  sizeWindow();
  if (rebuild)
    background_.build(map_, params_.map_tolerance, 65, params_.unknown_is_background, maxMapTolerance());
  footprint_.set(assembly_, params_.assembly_margin);
}

void Detector::setTrackerParams(const TrackerParams& params)
{
  tracker_.setParams(params);
}

void Detector::setMap(const trolley::Grid& grid)
{
  StaticBackground bg;
  bg.build(grid, params_.map_tolerance, 65, params_.unknown_is_background, maxMapTolerance());  // throws on a bad grid
  background_ = std::move(bg);
  map_ = grid;
  have_map_grid_ = true;
}

void Detector::setAssembly(const trolley::AssemblyParams& assembly)
{
  assembly.validate();
  assembly_ = assembly;
  footprint_.set(assembly_, params_.assembly_margin);
  sizeWindow();
}

void Detector::sizeWindow()
{
  // Sensors lie within half the stack + a robot of the midpoint; points within max_range of them.
  const double half = params_.max_range + 0.5 * assembly_.stackLength() + assembly_.robot_length + 1.0;
  const int dim = static_cast<int>(std::ceil(2.0 * half / params_.cell_size));
  if (dim != window_dim_)
  {
    window_dim_ = dim;
    cells_.assign(static_cast<std::size_t>(dim) * dim, Cell());
    touched_.clear();
  }
}

void Detector::setAssemblyPose(const Pose2& leader, const Pose2& follower)
{
  footprint_.setPose(leader, follower);
  tracker_.setClearance([this](double x, double y) { return footprint_.distance(x, y); });
  centre_x_ = 0.5 * (leader.x + follower.x);
  centre_y_ = 0.5 * (leader.y + follower.y);
}

void Detector::beginFrame()
{
  stats_ = FrameStats();
  for (std::uint32_t i : touched_)
    cells_[i] = Cell();
  touched_.clear();
  clusters_.clear();
  const double half = 0.5 * window_dim_ * params_.cell_size;
  window_x0_ = std::isfinite(centre_x_) ? centre_x_ - half : -half;
  window_y0_ = std::isfinite(centre_y_) ? centre_y_ - half : -half;
}

void Detector::addCloud(const pcl::PointCloud<pcl::PointXYZI>& cloud, const Eigen::Isometry3d& map_T_sensor)
{
  const DetectorParams& p = params_;
  const Eigen::Matrix3f R = map_T_sensor.linear().cast<float>();
  const Eigen::Vector3f t = map_T_sensor.translation().cast<float>();
  const float min_r2 = static_cast<float>(p.min_range * p.min_range);
  const float max_r2 = static_cast<float>(p.max_range * p.max_range);
  const float z_lo = static_cast<float>(p.ground_z_max), z_hi = static_cast<float>(p.max_z);
  const double inv_cell = 1.0 / p.cell_size;
  const double x0 = window_x0_, y0 = window_y0_;
  const int dim = window_dim_;
  stats_.points += cloud.size();
  for (const pcl::PointXYZI& pt : cloud.points)
  {
    const float r2 = pt.x * pt.x + pt.y * pt.y + pt.z * pt.z;
    if (!(r2 >= min_r2 && r2 <= max_r2))  // also drops NaN
    {
      ++stats_.invalid;
      continue;
    }
    // z first: the cheapest test and it removes about half of the scan (the floor).
    const float z = R(2, 0) * pt.x + R(2, 1) * pt.y + R(2, 2) * pt.z + t(2);
    if (z < z_lo || z > z_hi)
    {
      ++stats_.ground;
      continue;
    }
    const float x = R(0, 0) * pt.x + R(0, 1) * pt.y + R(0, 2) * pt.z + t(0);
    const float y = R(1, 0) * pt.x + R(1, 1) * pt.y + R(1, 2) * pt.z + t(1);
    if (footprint_.contains(x, y))
    {
      ++stats_.assembly;
      continue;
    }
    if (background_.explained(x, y, p.map_tolerance + p.map_tolerance_per_m * std::sqrt(r2)))
    {
      ++stats_.map;
      continue;
    }
    const int cx = static_cast<int>(std::floor((x - x0) * inv_cell)),
              cy = static_cast<int>(std::floor((y - y0) * inv_cell));
    if (cx < 0 || cy < 0 || cx >= dim || cy >= dim)  // beyond every sensor's max_range: a wrong pose
    {
      ++stats_.invalid;
      continue;
    }
    ++stats_.foreground;
    const std::uint32_t idx = static_cast<std::uint32_t>(cy) * static_cast<std::uint32_t>(dim) +
                              static_cast<std::uint32_t>(cx);
    Cell& c = cells_[idx];
    if (c.n == 0)
      touched_.push_back(idx);
    c.sx += x;
    c.sy += y;
    c.z_min = std::min(c.z_min, z);
    c.z_max = std::max(c.z_max, z);
    ++c.n;
  }
}

namespace
{
/// Half the largest distance between two of the cluster's cell centroids [m]; stops as soon as it
/// exceeds `enough` (the caller only needs to know that).
double halfExtent(const pcl::PointCloud<pcl::PointXYZ>& pts, const std::vector<int>& idx, double enough)
{
  double d2_max = 0.0;
  const double stop = 4.0 * enough * enough;
  for (std::size_t a = 0; a < idx.size(); ++a)
  {
    const pcl::PointXYZ& p = pts[static_cast<std::size_t>(idx[a])];
    for (std::size_t b = a + 1; b < idx.size(); ++b)
    {
      const pcl::PointXYZ& q = pts[static_cast<std::size_t>(idx[b])];
      const double dx = static_cast<double>(p.x) - q.x, dy = static_cast<double>(p.y) - q.y;
      d2_max = std::max(d2_max, dx * dx + dy * dy);
    }
    if (d2_max > stop)
      break;
  }
  return 0.5 * std::sqrt(d2_max);
}
}  // namespace

void Detector::cluster()
{
  const DetectorParams& p = params_;
  pcl::PointCloud<pcl::PointXYZ>::Ptr centres(new pcl::PointCloud<pcl::PointXYZ>);
  std::vector<const Cell*> cell_of;
  centres->reserve(touched_.size());
  cell_of.reserve(touched_.size());
  std::sort(touched_.begin(), touched_.end());  // deterministic order
  for (std::uint32_t idx : touched_)
  {
    const Cell& c = cells_[idx];
    if (c.n < static_cast<std::uint32_t>(p.min_cell_points))
      continue;
    centres->push_back(pcl::PointXYZ(c.sx / c.n, c.sy / c.n, 0.0f));
    cell_of.push_back(&c);
  }
  if (centres->empty())
    return;
  const pcl::PointCloud<pcl::PointXYZ>::Ptr& sorted = centres;
  const std::vector<const Cell*>& sorted_cells = cell_of;

  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  tree->setInputCloud(sorted);
  std::vector<pcl::PointIndices> groups;
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
  ec.setClusterTolerance(p.cluster_tolerance);
  ec.setMinClusterSize(1);
  ec.setMaxClusterSize(static_cast<int>(sorted->size()));
  ec.setSearchMethod(tree);
  ec.setInputCloud(sorted);
  ec.extract(groups);

  for (const pcl::PointIndices& g : groups)
  {
    Cluster cl;
    double sx = 0.0, sy = 0.0;
    cl.z_min = 1e9;
    cl.z_max = -1e9;
    for (int i : g.indices)
    {
      const pcl::PointXYZ& q = (*sorted)[static_cast<std::size_t>(i)];
      const Cell& c = *sorted_cells[static_cast<std::size_t>(i)];
      sx += q.x;
      sy += q.y;
      cl.points += c.n;
      cl.z_min = std::min(cl.z_min, static_cast<double>(c.z_min));
      cl.z_max = std::max(cl.z_max, static_cast<double>(c.z_max));
    }
    if (cl.points < static_cast<std::size_t>(p.min_cluster_points))
      continue;
    const double n = static_cast<double>(g.indices.size());
    cl.detection.x = sx / n;
    cl.detection.y = sy / n;
    double r = 0.0;
    for (int i : g.indices)
    {
      const pcl::PointXYZ& q = (*sorted)[static_cast<std::size_t>(i)];
      r = std::max(r, std::hypot(q.x - cl.detection.x, q.y - cl.detection.y));
    }
    cl.detection.radius = r + 0.5 * p.cell_size;
    cl.detection.min_x = cl.detection.min_y = 1e300;
    cl.detection.max_x = cl.detection.max_y = -1e300;
    for (int i : g.indices)
    {
      const pcl::PointXYZ& q = (*sorted)[static_cast<std::size_t>(i)];
      cl.detection.min_x = std::min(cl.detection.min_x, q.x - 0.5 * p.cell_size);
      cl.detection.min_y = std::min(cl.detection.min_y, q.y - 0.5 * p.cell_size);
      cl.detection.max_x = std::max(cl.detection.max_x, q.x + 0.5 * p.cell_size);
      cl.detection.max_y = std::max(cl.detection.max_y, q.y + 0.5 * p.cell_size);
    }
    // Too large (unmapped structure)? Judged by half the cluster's largest extent, not by the radius
    // around the centroid: a box seen as an L (two faces) has its centroid near the corner, and that
    // radius overstates its size (a 1.2 m x 1.6 m cart: 1.2 m against a half diagonal of 1.0 m). At
    // max_obstacle_radius, frames alternated between reported and dropped, and the cart's track died
    // and was re-born (never still for static_time). Half the extent <= the centroid radius.
    if (cl.detection.radius > p.max_obstacle_radius &&
        halfExtent(*sorted, g.indices, p.max_obstacle_radius - 0.5 * p.cell_size) + 0.5 * p.cell_size >
            p.max_obstacle_radius)
    {
      ++stats_.large_clusters;
      continue;
    }
    cl.detection.person_like = cl.detection.radius >= p.person_min_radius &&
                               cl.detection.radius <= p.person_max_radius && cl.z_max >= p.person_min_top &&
                               cl.z_max <= p.person_max_top && cl.z_max - cl.z_min >= p.person_min_span;
    clusters_.push_back(cl);
  }
  stats_.clusters = clusters_.size();
}

std::vector<Track> Detector::endFrame(double stamp)
{
  cluster();
  std::vector<Detection> detections;
  detections.reserve(clusters_.size());
  for (const Cluster& c : clusters_)
    detections.push_back(c.detection);
  tracker_.update(stamp, detections);
  return tracker_.reported();
}

}  // namespace trolley_obstacle_detect
