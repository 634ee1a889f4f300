/// @file marker_params.cpp
/// The parameter tables of the marker detector (config/marker.yaml; cfg/MarkerDetect.cfg) and
/// MarkerDetectorParams::validate(). No ROS.

#include <cmath>
#include <string>

#include "trolley_common/validation.h"
#include "trolley_marker_detect/marker_detector.h"

namespace trolley_marker_detect
{

using trolley::Bounds;
using trolley::ParamError;

const trolley::ParamTable<MarkerDetectorParams>& markerParamTable()
{
  using P = MarkerDetectorParams;
  using C = trolley::CloudCoverageParams;
  const Bounds pos = Bounds::positive(), nonneg = Bounds::nonNegative();
  static const auto t =
      trolley::ParamTable<P>()
          .add("range_margin", &P::range_margin, "m", "accepted |rho - l| for points (< l)", pos)
          .add("z_crop_margin", &P::z_crop_margin, "m", "height band widened by this for the crop", nonneg)
          .add("intensity_min", &P::intensity_min, "-", "retroreflective threshold")
          .add("cluster_tolerance", &P::cluster_tolerance, "m", "Euclidean clustering distance", pos)
          .add("min_cluster_points", &P::min_cluster_points, "-", "minimum points of a cluster", Bounds::atLeast(3))
          .add("max_cluster_points", &P::max_cluster_points, "-", "maximum points of a cluster (>= min_cluster_points)")
          .add("min_height_extent", &P::min_height_extent, "m", "absolute floor of a cluster's height span", nonneg)
          .add("height_slack", &P::height_slack, "m", "allowed shortfall from the height the rings must see", nonneg)
          .add("vertical_fov", &P::vertical_fov, "rad", "LiDAR vertical field of view", Bounds{ 0.0, M_PI, true, true })
          .add("rings", &P::rings, "-", "beams when the cloud does not tell", Bounds::atLeast(2))
          .add("height_tolerance", &P::height_tolerance, "m", "the cluster's z range may exceed the band by this",
               nonneg)
          .add("min_width_ratio", &P::min_width_ratio, "-", "silhouette width >= ratio * 2 radius",
               Bounds::between(0.0, 1.0))
          .add("min_width_ratio_occluded", &P::min_width_ratio_occluded, "-",
               "the same with an occluded edge (<= min_width_ratio)", nonneg)
          .add("width_tolerance", &P::width_tolerance, "m", "silhouette width <= 2 radius + this", nonneg)
          .add("range_noise", &P::range_noise, "m", "LiDAR range standard deviation (Huber scale)", pos)
          .add("huber_k", &P::huber_k, "-", "Huber threshold in range_noise units", pos)
          .add("max_residual_rms", &P::max_residual_rms, "m", "accepted RMS range residual of the fixed-radius fit",
               pos)
          .add("radius_tolerance", &P::radius_tolerance, "m", "accepted |free-fit radius - radius|", pos)
          .add("radius_sigmas", &P::radius_sigmas, "-", "... widened to this many std-devs of the fitted radius",
               nonneg)
          .add("min_radius_test_points", &P::min_radius_test_points, "-", "fewer points: no radius test",
               Bounds::atLeast(3))
          .add("max_iterations", &P::max_iterations, "-", "Gauss-Newton iterations", Bounds::atLeast(1))
          .add("min_position_std", &P::min_position_std, "m", "floor added to the fit's covariance", nonneg)
          .add("azimuth_resolution", &P::azimuth_resolution, "rad", "LiDAR column spacing", Bounds::between(1e-4, 0.1))
          .add("occlusion_margin", &P::occlusion_margin, "m", "a closer return beside a cluster's edge occludes it",
               nonneg)
          .add("prediction_gate", &P::prediction_gate, "m", "max distance of the chosen candidate from the prediction",
               pos)
          .add("min_valid_points", &P::coverage, &C::min_valid_points, "-",
               "fewer valid returns: a blind LiDAR (0: no floor)", Bounds::atLeast(0))
          .add("min_valid_fraction", &P::coverage, &C::min_valid_fraction, "-",
               "... or fewer than this share of width x height", Bounds::between(0.0, 1.0))
          .add("min_return_range", &P::coverage, &C::min_return_range, "m", "closer points are no returns", nonneg);
  return t;
}

const trolley::ParamTable<MarkerDetectorParams>& markerGeometryTable()
{
  using P = MarkerDetectorParams;
  static const auto t = trolley::ParamTable<P>()
                            .add("radius", &P::marker_radius, "m", "marker radius (default: /trolley/assembly)",
                                 Bounds::positive())
                            .add("z_min", &P::marker_z_min, "m", "marker bottom (default: /trolley/assembly)")
                            .add("z_max", &P::marker_z_max, "m", "marker top, > z_min (default: /trolley/assembly)");
  return t;
}

const trolley::ParamTable<NodeSettings>& nodeSettingsTable()
{
  using S = NodeSettings;
  static const auto t = trolley::ParamTable<S>()
                            .add("base_frame", &S::base_frame, "frame of the published marker", trolley::nonEmpty())
                            .add("lidar_frame", &S::lidar_frame, "the LiDAR's frame", trolley::nonEmpty())
                            .add("use_prediction", &S::use_prediction, "gate candidates with the EKF's prediction")
                            .add("prediction_timeout", &S::prediction_timeout, "s",
                                 "a state further from the cloud's stamp is ignored", Bounds::positive())
                            .add("miss_warn_frames", &S::miss_warn_frames, "-",
                                 "WARN after this many frames without the marker", Bounds::atLeast(1))
                            .add("cloud_timeout", &S::cloud_timeout, "s", "ERROR when no cloud arrived for this long",
                                 Bounds::positive())
                            .add("bearing_margin", &S::bearing_margin, "rad",
                                 "accepted bearing = the assembly's bearing limit + this", Bounds::nonNegative());
  return t;
}

void MarkerDetectorParams::validate() const
{
  markerGeometryTable().check(*this, "marker parameter ");
  markerParamTable().check(*this, "marker parameter ");
  if (!(marker_z_max > marker_z_min))
    throw ParamError("marker parameter 'z_max'", "must exceed 'z_min' (got " + trolley::formatNumber(marker_z_min) +
                                                     ", " + trolley::formatNumber(marker_z_max) + ")");
  trolley::requirePositive(expected_range, "marker parameter 'expected_range'");
  trolley::requireInRange(max_bearing, Bounds{ 0.0, M_PI, true, false }, "marker parameter 'max_bearing'");
  if (max_cluster_points < min_cluster_points)
    throw ParamError("marker parameter 'max_cluster_points'", "must be >= min_cluster_points");
  if (min_width_ratio_occluded > min_width_ratio)
    throw ParamError("marker parameter 'min_width_ratio_occluded'",
                     "must be in [0, min_width_ratio], got " + trolley::formatNumber(min_width_ratio_occluded));
  coverage.validate();
  if (range_margin >= expected_range)
    throw ParamError("marker parameter 'range_margin'",
                     "must be smaller than the stack length l = " + trolley::formatNumber(expected_range));
}

}  // namespace trolley_marker_detect
