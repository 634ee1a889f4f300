#include "trolley_marker_detect/marker_detector.h"

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "trolley_common/angles.h"

namespace trolley_marker_detect
{
namespace
{
template <typename T>
float readAs(const uint8_t* p)
{
  T v;
  std::memcpy(&v, p, sizeof(T));
  return static_cast<float>(v);
}

/// The crop of step 1-2: one loop over the raw points, no PCL object touched.
struct CropBox
{
  Eigen::Matrix3f rot;
  Eigen::Vector3f trans;
  float z_lo, z_hi;
  float rho2_lo, rho2_hi;
  float tan_bearing;  ///< |y| <= tan_bearing * x (ahead); < 0: bearing up to pi allowed
  float cos_bearing;  ///< used when the bearing exceeds pi/2
  float intensity_min;
  float min_return2;              ///< squared coverage.min_return_range: closer points are no returns (Ouster's zeros)
  float sx, sy;                   ///< sensor xy in base_link
  float inv_az_res;               ///< 1 / azimuth bin width [1/rad]
  std::vector<float>* min_range;  ///< per azimuth bin: closest return in the height band [m]
};

template <typename IntensityT>
void cropPoints(const CloudView& cloud, const CloudFields& f, const CropBox& box, pcl::PointCloud<pcl::PointXYZ>& out)
{
  const uint32_t ox = f.x.offset, oy = f.y.offset, oz = f.z.offset, oi = f.intensity.offset;
  const trolley::CloudLayout& v = cloud.layout;
  const float r00 = box.rot(0, 0), r01 = box.rot(0, 1), r02 = box.rot(0, 2);
  const float r10 = box.rot(1, 0), r11 = box.rot(1, 1), r12 = box.rot(1, 2);
  const float r20 = box.rot(2, 0), r21 = box.rot(2, 1), r22 = box.rot(2, 2);
  const float tx = box.trans.x(), ty = box.trans.y(), tz = box.trans.z();
  for (uint32_t row = 0; row < v.height; ++row)
  {
    const uint8_t* p = cloud.data + static_cast<std::size_t>(row) * v.row_step;
    for (uint32_t col = 0; col < v.width; ++col, p += v.point_step)
    {
      float lx, ly, lz;
      std::memcpy(&lx, p + ox, 4);
      std::memcpy(&ly, p + oy, 4);
      std::memcpy(&lz, p + oz, 4);
      // Height first: it rejects most of a frame; NaN fails every comparison.
      const float z = r20 * lx + r21 * ly + r22 * lz + tz;
      if (!(z >= box.z_lo && z <= box.z_hi) || lx * lx + ly * ly + lz * lz < box.min_return2)
        continue;
      const float x = r00 * lx + r01 * ly + r02 * lz + tx;
      const float y = r10 * lx + r11 * ly + r12 * lz + ty;
      const float rho2 = x * x + y * y;
      if (!(rho2 <= box.rho2_hi))
        continue;
      {
        // Occlusion map: closest return of any intensity per azimuth, seen from the sensor.
        const float dx = x - box.sx, dy = y - box.sy;
        const int n_bins = static_cast<int>(box.min_range->size());
        int bin = static_cast<int>((std::atan2(dy, dx) + static_cast<float>(M_PI)) * box.inv_az_res);
        bin = std::clamp(bin, 0, n_bins - 1);
        float& mr = (*box.min_range)[static_cast<std::size_t>(bin)];
        mr = std::min(mr, std::sqrt(dx * dx + dy * dy));
      }
      if (!(rho2 >= box.rho2_lo))
        continue;
      if (box.tan_bearing >= 0.0f ? (x <= 0.0f || std::fabs(y) > box.tan_bearing * x)
                                  : (x < box.cos_bearing * std::sqrt(rho2)))
        continue;
      if (!(readAs<IntensityT>(p + oi) >= box.intensity_min))
        continue;
      out.push_back(pcl::PointXYZ(x, y, z));
    }
  }
}

/// Connected components of the occupied cells of an xy grid (8-neighbourhood, cell edge `cell`)
/// over the crop disc of radius `r_max`; removes the points of components whose silhouette seen
/// from `sensor` is wider than `max_width` or that are taller than `max_height`. O(points + cells).
/// Points in 8-adjacent cells are at most 2 sqrt(2) cell apart.
void prefilterBlobs(pcl::PointCloud<pcl::PointXYZ>& pts, const Eigen::Vector2d& sensor, double r_max, double cell,
                    double max_width, double max_height)
{
  const int n_side = static_cast<int>(std::ceil(2.0 * r_max / cell)) + 1;
  if (pts.empty() || n_side > 2000)
    return;  // a huge crop: leave it to the Euclidean clustering
  const std::size_t n_cells = static_cast<std::size_t>(n_side) * n_side;
  std::vector<int> cell_of(pts.size());
  std::vector<int> label(n_cells, -1);  // -1 empty, -2 occupied unlabelled, >= 0 component
  for (std::size_t i = 0; i < pts.size(); ++i)
  {
    const int cx = std::clamp(static_cast<int>((pts[i].x + r_max) / cell), 0, n_side - 1);
    const int cy = std::clamp(static_cast<int>((pts[i].y + r_max) / cell), 0, n_side - 1);
    cell_of[i] = cy * n_side + cx;
    label[static_cast<std::size_t>(cell_of[i])] = -2;
  }
  int n_comp = 0;
  std::vector<int> stack;
  for (std::size_t start = 0; start < n_cells; ++start)
  {
    if (label[start] != -2)
      continue;
    label[start] = n_comp;
    stack.assign(1, static_cast<int>(start));
    while (!stack.empty())
    {
      const int c = stack.back();
      stack.pop_back();
      const int cx = c % n_side, cy = c / n_side;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
        {
          const int nx = cx + dx, ny = cy + dy;
          if (nx < 0 || ny < 0 || nx >= n_side || ny >= n_side)
            continue;
          const std::size_t nc = static_cast<std::size_t>(ny) * n_side + nx;
          if (label[nc] == -2)
          {
            label[nc] = n_comp;
            stack.push_back(static_cast<int>(nc));
          }
        }
    }
    ++n_comp;
  }
  // Angular extent of each component around its first point's ray.
  std::vector<Eigen::Vector2d> ref(static_cast<std::size_t>(n_comp), Eigen::Vector2d::Zero());
  std::vector<double> a_lo(static_cast<std::size_t>(n_comp), 0.0), a_hi(static_cast<std::size_t>(n_comp), 0.0),
      range_sum(static_cast<std::size_t>(n_comp), 0.0);
  std::vector<float> z_lo(static_cast<std::size_t>(n_comp), std::numeric_limits<float>::infinity()),
      z_hi(static_cast<std::size_t>(n_comp), -std::numeric_limits<float>::infinity());
  std::vector<int> count(static_cast<std::size_t>(n_comp), 0);
  for (std::size_t i = 0; i < pts.size(); ++i)
  {
    const std::size_t l = static_cast<std::size_t>(label[static_cast<std::size_t>(cell_of[i])]);
    const Eigen::Vector2d d(pts[i].x - sensor.x(), pts[i].y - sensor.y());
    const double dn = d.norm();
    if (count[l] == 0)
      ref[l] = d / std::max(dn, 1e-9);
    const double a = std::atan2(ref[l].x() * d.y() - ref[l].y() * d.x(), ref[l].dot(d));
    a_lo[l] = std::min(a_lo[l], a);
    a_hi[l] = std::max(a_hi[l], a);
    range_sum[l] += dn;
    z_lo[l] = std::min(z_lo[l], pts[i].z);
    z_hi[l] = std::max(z_hi[l], pts[i].z);
    ++count[l];
  }
  std::vector<char> keep(static_cast<std::size_t>(n_comp));
  for (std::size_t l = 0; l < keep.size(); ++l)
    keep[l] = (a_hi[l] - a_lo[l]) * range_sum[l] / std::max(count[l], 1) <= max_width &&
              z_hi[l] - z_lo[l] <= max_height;
  std::size_t j = 0;
  for (std::size_t i = 0; i < pts.size(); ++i)
    if (keep[static_cast<std::size_t>(label[static_cast<std::size_t>(cell_of[i])])])
      pts[j++] = pts[i];
  pts.resize(j);
}
}  // namespace

const char* toString(DetectStatus status)
{
  switch (status)
  {
    case DetectStatus::kDetected:
      return "detected";
    case DetectStatus::kBadCloud:
      return "bad cloud";
    case DetectStatus::kSparseCloud:
      return "too few LiDAR returns";
    case DetectStatus::kNoPoints:
      return "no reflective points";
    case DetectStatus::kNoCandidate:
      return "no marker-shaped cluster";
    case DetectStatus::kOutsideGate:
      return "no candidate near the prediction";
  }
  return "unknown";
}

MarkerDetector::MarkerDetector(const MarkerDetectorParams& params, const Eigen::Isometry3d& lidar_to_base)
  : lidar_to_base_(lidar_to_base)
{
  setParams(params);
}

void MarkerDetector::setParams(const MarkerDetectorParams& params)
{
  params.validate();
  params_ = params;
}

DetectResult MarkerDetector::detect(const CloudView& cloud, const std::optional<Eigen::Vector2d>& prediction) const
{
  DetectResult res;
  res.input_points = cloud.size();
  const MarkerDetectorParams& P = params_;
  CloudFields fields;
  const trolley::ScanCheck scan = checkCloudView(cloud, P.coverage, fields);
  res.valid_returns = scan.coverage.returns;
  if (!scan.ok())
  {
    res.status = scan.status == trolley::ScanStatus::kMalformed ? DetectStatus::kBadCloud : DetectStatus::kSparseCloud;
    res.message = scan.message;
    return res;
  }
  if (prediction && !prediction->allFinite())
  {
    res.status = DetectStatus::kBadCloud;
    res.message = "prediction is not finite";
    return res;
  }

  // 1-2. Crop and intensity threshold over the raw buffer.
  CropBox box;
  box.rot = lidar_to_base_.rotation().cast<float>();
  box.trans = lidar_to_base_.translation().cast<float>();
  box.z_lo = static_cast<float>(P.marker_z_min - P.z_crop_margin);
  box.z_hi = static_cast<float>(P.marker_z_max + P.z_crop_margin);
  const double r_lo = std::max(0.0, P.expected_range - P.range_margin), r_hi = P.expected_range + P.range_margin;
  box.rho2_lo = static_cast<float>(r_lo * r_lo);
  box.rho2_hi = static_cast<float>(r_hi * r_hi);
  box.tan_bearing = P.max_bearing < M_PI_2 - 1e-6 ? static_cast<float>(std::tan(P.max_bearing)) : -1.0f;
  box.cos_bearing = static_cast<float>(std::cos(P.max_bearing));
  box.intensity_min = static_cast<float>(P.intensity_min);
  box.min_return2 = static_cast<float>(P.coverage.min_return_range * P.coverage.min_return_range);

  const int n_bins = std::max(8, static_cast<int>(std::ceil(2.0 * M_PI / P.azimuth_resolution)));
  std::vector<float> min_range(static_cast<std::size_t>(n_bins), std::numeric_limits<float>::infinity());
  box.sx = static_cast<float>(lidar_to_base_.translation().x());
  box.sy = static_cast<float>(lidar_to_base_.translation().y());
  box.inv_az_res = static_cast<float>(n_bins / (2.0 * M_PI));
  box.min_range = &min_range;

  pcl::PointCloud<pcl::PointXYZ>::Ptr pts(new pcl::PointCloud<pcl::PointXYZ>);
  pts->reserve(4096);
  switch (fields.intensity.datatype)
  {
    case trolley::kInt8:
      cropPoints<int8_t>(cloud, fields, box, *pts);
      break;
    case trolley::kUint8:
      cropPoints<uint8_t>(cloud, fields, box, *pts);
      break;
    case trolley::kInt16:
      cropPoints<int16_t>(cloud, fields, box, *pts);
      break;
    case trolley::kUint16:
      cropPoints<uint16_t>(cloud, fields, box, *pts);
      break;
    case trolley::kInt32:
      cropPoints<int32_t>(cloud, fields, box, *pts);
      break;
    case trolley::kUint32:
      cropPoints<uint32_t>(cloud, fields, box, *pts);
      break;
    case trolley::kFloat32:
      cropPoints<float>(cloud, fields, box, *pts);
      break;
    default:
      cropPoints<double>(cloud, fields, box, *pts);
      break;
  }
  res.cropped_points = pts->size();
  if (pts->size() < static_cast<std::size_t>(P.min_cluster_points))
  {
    res.status = DetectStatus::kNoPoints;
    res.message = std::to_string(pts->size()) + " retroreflective points where the marker can be (need " +
                  std::to_string(P.min_cluster_points) + ")";
    return res;
  }

  // 3. Pre-filter (linear time): drop xy-connected blobs wider or taller than the marker.
  const Eigen::Vector2d sensor = lidar_to_base_.translation().head<2>();
  prefilterBlobs(*pts, sensor, r_hi, 0.5 * P.cluster_tolerance, 2.0 * P.marker_radius + P.width_tolerance,
                 P.marker_z_max - P.marker_z_min + 2.0 * P.height_tolerance);
  res.cropped_points = pts->size();
  if (pts->size() < static_cast<std::size_t>(P.min_cluster_points))
  {
    res.status = DetectStatus::kNoCandidate;
    res.message = "only objects wider or taller than the marker among the retroreflective points";
    return res;
  }

  // Vertical ring spacing: organised clouds have one row per ring; otherwise the ring field.
  int rings = P.rings;
  const FieldRef& ring = fields.ring;
  if (cloud.layout.height > 1)
    rings = static_cast<int>(cloud.layout.height);
  else if (ring.present && (ring.datatype == trolley::kUint16 || ring.datatype == trolley::kUint8))
  {
    int max_ring = -1;
    const uint8_t* p = cloud.data + ring.offset;
    for (uint32_t i = 0; i < cloud.layout.width; ++i, p += cloud.layout.point_step)
      max_ring = std::max(max_ring, ring.datatype == trolley::kUint16 ? static_cast<int>(readAs<uint16_t>(p))
                                                                      : static_cast<int>(*p));
    if (max_ring >= 1)
      rings = max_ring + 1;
  }
  const double d_el = P.vertical_fov / std::max(1, rings - 1);

  // A sparse LiDAR's rings can lie further apart on the marker than cluster_tolerance: compress
  // heights for the clustering so that neighbouring rings at the far end of the crop connect.
  const double ring_gap = r_hi * d_el;
  const float z_scale = static_cast<float>(std::min(1.0, 0.7 * P.cluster_tolerance / std::max(ring_gap, 1e-9)));
  if (z_scale < 1.0f)
    for (pcl::PointXYZ& q : *pts)
      q.z *= z_scale;

  // 4. Euclidean clustering.
  pts->width = static_cast<uint32_t>(pts->size());
  pts->height = 1;
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  tree->setInputCloud(pts);
  std::vector<pcl::PointIndices> clusters;
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> ece;
  ece.setClusterTolerance(P.cluster_tolerance);
  ece.setMinClusterSize(P.min_cluster_points);
  ece.setMaxClusterSize(P.max_cluster_points);
  ece.setSearchMethod(tree);
  ece.setInputCloud(pts);
  ece.extract(clusters);

  // 5. Shape tests and the circle fits per cluster.
  const double R = P.marker_radius;
  std::vector<Eigen::Vector2d> xy;
  for (const pcl::PointIndices& cl : clusters)
  {
    Candidate cand;
    cand.points = static_cast<int>(cl.indices.size());
    xy.clear();
    double z_lo = std::numeric_limits<double>::infinity(), z_hi = -z_lo;
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (int i : cl.indices)
    {
      const pcl::PointXYZ& q = (*pts)[static_cast<std::size_t>(i)];
      xy.emplace_back(q.x, q.y);
      mean += xy.back();
      z_lo = std::min(z_lo, static_cast<double>(q.z / z_scale));
      z_hi = std::max(z_hi, static_cast<double>(q.z / z_scale));
    }
    mean /= static_cast<double>(xy.size());
    cand.height_extent = z_hi - z_lo;
    cand.centre = mean;

    // Silhouette width seen from the LiDAR (angles are exact; noise is along the rays).
    const Eigen::Vector2d ray = (mean - sensor).normalized();
    double a_lo = std::numeric_limits<double>::infinity(), a_hi = -a_lo;
    for (const Eigen::Vector2d& p : xy)
    {
      const Eigen::Vector2d d = p - sensor;
      const double a = std::atan2(ray.x() * d.y() - ray.y() * d.x(), ray.dot(d));
      a_lo = std::min(a_lo, a);
      a_hi = std::max(a_hi, a);
    }
    const double mean_range = (mean - sensor).norm();
    cand.width = (a_hi - a_lo) * (mean_range + R);
    {
      const double a_ray = std::atan2(ray.y(), ray.x());
      auto bin_of = [&](double a) {
        const int b = static_cast<int>(std::floor((trolley::wrapAngle(a) + M_PI) * n_bins / (2.0 * M_PI)));
        return ((b % n_bins) + n_bins) % n_bins;
      };
      const int b_lo = bin_of(a_ray + a_lo), b_hi = bin_of(a_ray + a_hi);
      for (int k : { b_lo - 1, b_lo - 2, b_hi + 1, b_hi + 2 })
        if (min_range[static_cast<std::size_t>(((k % n_bins) + n_bins) % n_bins)] < mean_range - P.occlusion_margin)
          cand.edge_occluded = true;
    }

    cand.required_height = std::max(P.min_height_extent,
                                    (P.marker_z_max - P.marker_z_min) - 2.0 * mean_range * d_el - P.height_slack);
    if (cand.height_extent < cand.required_height)
      cand.reject_reason = "height extent " + std::to_string(cand.height_extent) + " m < " +
                           std::to_string(cand.required_height) + " m";
    else if (z_lo < P.marker_z_min - P.height_tolerance || z_hi > P.marker_z_max + P.height_tolerance)
      cand.reject_reason = "extends beyond the marker's height band";
    else if (cand.width > 2.0 * R + P.width_tolerance)
      cand.reject_reason = "too wide (" + std::to_string(cand.width) + " m)";
    else if (cand.width < (cand.edge_occluded ? P.min_width_ratio_occluded : P.min_width_ratio) * 2.0 * R)
      cand.reject_reason = "too narrow (" + std::to_string(cand.width) + " m)";
    else
    {
      CircleFit fixed_fit;
      fixed_fit.centre = mean + 0.7 * R * ray;
      fixed_fit.radius = R;
      CircleFit free_fit;
      if (!fitCircle(xy, sensor, false, fixed_fit))
        cand.reject_reason = "fixed-radius circle fit failed";
      else if (cand.points >= P.min_radius_test_points &&
               (free_fit = fixed_fit, !fitCircle(xy, sensor, true, free_fit)))
        cand.reject_reason = "free-radius circle fit failed";
      else if (cand.points >= P.min_radius_test_points &&
               (cand.fitted_radius = free_fit.radius,
                std::fabs(free_fit.radius - R) >
                    std::min(3.0 * P.radius_tolerance,
                             std::max(P.radius_tolerance, P.radius_sigmas * free_fit.radius_std))))
        cand.reject_reason = "radius " + std::to_string(free_fit.radius) + " m is not the marker's";
      else
      {
        cand.centre = fixed_fit.centre;
        cand.covariance = fixed_fit.covariance;
        cand.residual_rms = fixed_fit.residual_rms;
        if (cand.residual_rms > P.max_residual_rms)
          cand.reject_reason = "fit residual " + std::to_string(cand.residual_rms) + " m too large";
        else
          cand.accepted = true;
      }
    }
    res.candidates.push_back(cand);
  }

  // 6. Selection.
  const Candidate* best = nullptr;
  double best_cost = std::numeric_limits<double>::infinity();
  int accepted = 0;
  for (const Candidate& c : res.candidates)
  {
    if (!c.accepted)
      continue;
    if (c.edge_occluded && !prediction)
      continue;  // possibly part of a larger object: only trusted near a prediction
    ++accepted;
    const double cost = prediction ? (c.centre - *prediction).norm() : std::fabs(c.centre.norm() - P.expected_range);
    if (cost < best_cost)
    {
      best_cost = cost;
      best = &c;
    }
  }
  if (best == nullptr)
  {
    res.status = DetectStatus::kNoCandidate;
    res.message = std::to_string(res.candidates.size()) + " cluster(s), none shaped like the marker";
    for (const Candidate& c : res.candidates)
      res.message += "; " + (c.accepted ? std::string("partially occluded, no prediction") : c.reject_reason);
    return res;
  }
  if (prediction && best_cost > P.prediction_gate)
  {
    res.status = DetectStatus::kOutsideGate;
    res.message = "nearest of " + std::to_string(accepted) + " candidate(s) is " + std::to_string(best_cost) +
                  " m from the prediction (gate " + std::to_string(P.prediction_gate) + " m)";
    return res;
  }
  res.status = DetectStatus::kDetected;
  res.position = best->centre;
  res.covariance = best->covariance;
  res.residual_rms = best->residual_rms;
  res.marker_points = best->points;
  return res;
}

}  // namespace trolley_marker_detect
