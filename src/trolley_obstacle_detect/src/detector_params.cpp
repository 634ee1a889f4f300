/// @file detector_params.cpp
/// The parameter tables of the obstacle detector (config/obstacles.yaml; cfg/Detector.cfg) and the
/// validate() of its params structs. No ROS.

#include <string>

#include "trolley_common/validation.h"
#include "trolley_obstacle_detect/detector.h"

namespace trolley_obstacle_detect
{

using trolley::Bounds;
using trolley::ParamError;

const trolley::ParamTable<DetectorParams>& detectorParamTable()
{
  using P = DetectorParams;
  using C = trolley::CloudCoverageParams;
  const Bounds pos = Bounds::positive(), nonneg = Bounds::nonNegative();
  static const auto t =
      trolley::ParamTable<P>()
          .add("min_range", &P::min_range, "m", "drop returns closer to the sensor (marker, mount)", nonneg)
          .add("max_range", &P::max_range, "m", "drop returns farther away (> min_range)")
          .add("ground_z_max", &P::ground_z_max, "m", "points below this height are ground")
          .add("max_z", &P::max_z, "m", "points above are ignored (> ground_z_max)")
          .add("map_tolerance", &P::map_tolerance, "m", "points within this of an occupied map cell are background",
               nonneg)
          .add("map_tolerance_per_m", &P::map_tolerance_per_m, "m/m", "... plus this per metre of the point's range",
               nonneg)
          .add("unknown_is_background", &P::unknown_is_background,
               "unknown cells and points outside the map count as background")
          .add("assembly_margin", &P::assembly_margin, "m", "robot and stack boxes grown by this", nonneg)
          .add("min_valid_points", &P::coverage, &C::min_valid_points, "-",
               "fewer valid returns: a blind LiDAR (0: no floor)", Bounds::atLeast(0))
          .add("min_valid_fraction", &P::coverage, &C::min_valid_fraction, "-",
               "... or fewer than this share of width x height", Bounds::between(0.0, 1.0))
          .add("min_return_range", &P::coverage, &C::min_return_range, "m", "closer points are no returns", nonneg)
          .add("cell_size", &P::cell_size, "m", "ground-plane bin of the foreground", pos)
          .add("min_cell_points", &P::min_cell_points, "-", "cells with fewer points are noise", Bounds::atLeast(1))
          .add("cluster_tolerance", &P::cluster_tolerance, "m", "Euclidean cluster tolerance (>= cell_size)")
          .add("min_cluster_points", &P::min_cluster_points, "-", "smaller clusters are dropped", Bounds::atLeast(1))
          .add("max_obstacle_radius", &P::max_obstacle_radius, "m", "bigger clusters are not reported", pos)
          .add("person_min_radius", &P::person_min_radius, "m", "person footprint radius, lower bound", nonneg)
          .add("person_max_radius", &P::person_max_radius, "m", "person footprint radius, upper bound (> min)")
          .add("person_min_top", &P::person_min_top, "m", "person top height, lower bound")
          .add("person_max_top", &P::person_max_top, "m", "person top height, upper bound (> min)")
          .add("person_min_span", &P::person_min_span, "m",
               "a person-like cluster spans at least this height; thinner: a surface seen from above", nonneg);
  return t;
}

const trolley::ParamTable<TrackerParams>& trackerParamTable()
{
  using P = TrackerParams;
  const Bounds pos = Bounds::positive(), nonneg = Bounds::nonNegative();
  static const auto t =
      trolley::ParamTable<P>()
          .add("gate", &P::gate, "m", "association gate, detection to predicted position", pos)
          .add("sigma_accel", &P::sigma_accel, "m/s^2", "process noise, white acceleration", pos)
          .add("sigma_meas", &P::sigma_meas, "m", "cluster centroid noise", pos)
          .add("initial_speed_sigma", &P::initial_speed_sigma, "m/s", "initial velocity uncertainty", pos)
          .add("confirm_hits", &P::confirm_hits, "-", "hits before a track is reported", Bounds::atLeast(1))
          .add("max_misses", &P::max_misses, "-", "a confirmed track dies after this many missed frames",
               Bounds::atLeast(0))
          .add("publish_max_misses", &P::publish_max_misses, "-",
               "still reported (predicted) while missed at most this often (<= max_misses)", Bounds::atLeast(0))
          .add("max_dt", &P::max_dt, "s", "a longer gap between frames restarts tracking", pos)
          .add("class_smoothing", &P::class_smoothing, "-", "EMA weight of the newest person vote",
               Bounds{ 0.0, 1.0, true, false })
          .add("static_time", &P::static_time, "s", "a non-person track still for longer is CLASS_STATIC", pos)
          .add("still_speed", &P::still_speed, "m/s", "still: filtered speed at most this", pos)
          .add("still_radius", &P::still_radius, "m", "... and within this of where it came to rest", pos)
          .add("still_size_factor", &P::still_size_factor, "-",
               "non-person tracks: still within still_radius + this x their radius, at any speed", nonneg)
          .add("inherit_time", &P::inherit_time, "s",
               "a track born where a still object's track died this recently inherits its still time (0: off)", nonneg)
          .add("static_join", &P::static_join, "m", "a still object's box grows by detections within this of it",
               nonneg)
          .add("max_static_size", &P::max_static_size, "m", "... up to this side length (else its still time restarts)",
               pos)
          .add("static_clearance", &P::static_clearance, "m", "a static object's disc stays this far off the assembly",
               nonneg);
  return t;
}

const trolley::ParamTable<NodeSettings>& nodeSettingsTable()
{
  using S = NodeSettings;
  const Bounds pos = Bounds::positive(), nonneg = Bounds::nonNegative();
  static const auto t =
      trolley::ParamTable<S>()
          .add("map_frame", &S::map_frame, "frame of /map, the obstacles and the tf lookups", trolley::nonEmpty())
          .add("use_follower", &S::use_follower, "also use /follower/lidar/points")
          .add("pair_tolerance", &S::pair_tolerance, "s", "leader and follower clouds this close are paired at once",
               nonneg)
          .add("follower_max_age", &S::follower_max_age, "s",
               "a waiting leader cloud takes a follower cloud up to this far apart", nonneg)
          .add("primary_timeout", &S::primary_timeout, "s", "no leader cloud for this long: follower clouds alone", pos)
          .add("state_timeout", &S::state_timeout, "s", "/trolley/state must be this close to the cloud's stamp", pos)
          .add("tf_wait", &S::tf_wait, "s", "wait this long (ROS time) for tf map->lidar at the cloud's stamp", nonneg)
          .add("tf_tolerance", &S::tf_tolerance, "s", "then accept the latest tf this close to the cloud's stamp",
               nonneg);
  return t;
}

void DetectorParams::validate() const
{
  detectorParamTable().check(*this, "detector parameter ");
  const auto exceed = [](double v, double other, const char* name, const char* other_name) {
    if (!(v > other))
      throw ParamError(std::string("detector parameter '") + name + "'",
                       std::string("must exceed ") + other_name + ", got " + trolley::formatNumber(v));
  };
  exceed(max_range, min_range, "max_range", "min_range");
  exceed(max_z, ground_z_max, "max_z", "ground_z_max");
  if (!(cluster_tolerance >= cell_size))
    throw ParamError("detector parameter 'cluster_tolerance'",
                     "must be >= cell_size, got " + trolley::formatNumber(cluster_tolerance));
  exceed(person_max_radius, person_min_radius, "person_max_radius", "person_min_radius");
  exceed(person_max_top, person_min_top, "person_max_top", "person_min_top");
  coverage.validate();
}

void TrackerParams::validate() const
{
  trackerParamTable().check(*this, "tracker parameter ");
  if (publish_max_misses > max_misses)
    throw ParamError("tracker parameter 'publish_max_misses'",
                     "must be in [0, max_misses], got " + std::to_string(publish_max_misses));
}

}  // namespace trolley_obstacle_detect
