/// @file localizer_params.cpp
/// The parameter table of LocalizerParams (localizer_params.h). No ROS.

#include "trolley_localization/localizer_params.h"

namespace trolley
{
namespace localization
{

namespace
{
const Bounds kPos = Bounds::positive(), kNonNeg = Bounds::nonNegative();
const Bounds kUnitOpen{ 0.0, 1.0, true, false };  // (0, 1]

const ParamTable<ScanFilterParams>& scanTable()
{
  using S = ScanFilterParams;
  static const auto t = ParamTable<S>()
                            .add("z_min", &S::z_min, "m", "height band in the base frame, lower bound")
                            .add("z_max", &S::z_max, "m", "upper bound (> z_min)")
                            .add("range_min", &S::range_min, "m", "closer returns are the robot itself", kNonNeg)
                            .add("range_max", &S::range_max, "m", "farther returns are dropped (> range_min)", kPos)
                            .add("voxel", &S::voxel, "m", "one point per voxel x voxel cell (0: none)", kNonNeg)
                            .add("max_points", &S::max_points, "-", "cap after the voxel filter (0: none)",
                                 Bounds::atLeast(0));
  return t;
}

const ParamTable<DistanceFieldParams>& fieldTable()
{
  using S = DistanceFieldParams;
  static const auto t = ParamTable<S>()
                            .add("max_distance", &S::max_distance, "m", "clamp of the signed distance", kPos)
                            .add("occupied_threshold", &S::occupied_threshold, "-", "OccupancyGrid value of a wall",
                                 Bounds::between(1, 100));
  return t;
}

const ParamTable<MotionModelParams>& motionTable()
{
  using S = MotionModelParams;
  static const auto t =
      ParamTable<S>()
          .add("alpha1", &S::alpha1, "rad^2/rad^2", "rotation noise from rotation [odom_alpha1]", kNonNeg)
          .add("alpha2", &S::alpha2, "rad^2/m^2", "rotation noise from translation [odom_alpha2]", kNonNeg)
          .add("alpha3", &S::alpha3, "m^2/m^2", "translation noise from translation [odom_alpha3]", kNonNeg)
          .add("alpha4", &S::alpha4, "m^2/rad^2", "translation noise from rotation [odom_alpha4]", kNonNeg);
  return t;
}

const ParamTable<LikelihoodFieldParams>& sensorTable()
{
  using S = LikelihoodFieldParams;
  static const auto t = ParamTable<S>()
                            .add("z_hit", &S::z_hit, "-", "weight of the Gaussian around the wall [laser_z_hit]",
                                 kNonNeg)
                            .add("z_rand", &S::z_rand, "-", "weight of unexplained returns [laser_z_rand]", kPos)
                            .add("sigma_hit", &S::sigma_hit, "m", "[laser_sigma_hit]", kPos)
                            .add("max_beams", &S::max_beams, "-", "beams per particle [laser_max_beams]",
                                 Bounds::atLeast(1))
                            .add("independent_beams", &S::independent_beams, "-",
                                 "the scan's log-likelihood counts as this many beams", kPos);
  return t;
}

const ParamTable<ParticleFilterParams>& filterTable()
{
  using S = ParticleFilterParams;
  static const auto t =
      ParamTable<S>()
          .add("filter/min_particles", &S::min_particles, "-", "[min_particles]", Bounds::atLeast(1))
          .add("filter/max_particles", &S::max_particles, "-", "[max_particles] (>= min_particles)", Bounds::atLeast(1))
          .add("filter/kld_err", &S::kld_err, "-", "[kld_err]", kPos)
          .add("filter/kld_z", &S::kld_z, "-", "upper standard normal quantile [kld_z]", kPos)
          .add("filter/bin_xy", &S::bin_xy, "m", "KLD histogram bin", kPos)
          .add("filter/bin_yaw", &S::bin_yaw, "rad", "KLD histogram bin", kPos)
          .add("filter/resample_ess_ratio", &S::resample_ess_ratio, "-", "resample when ESS < this x particles",
               kUnitOpen)
          .add("filter/alpha_slow", &S::alpha_slow, "-", "[recovery_alpha_slow]", Bounds{ 0.0, 1.0, true, true })
          .add("filter/alpha_fast", &S::alpha_fast, "-", "[recovery_alpha_fast] (> alpha_slow)", kUnitOpen)
          .add("filter/injection_threshold", &S::injection_threshold, "-", "inject when 1 - w_fast/w_slow exceeds this",
               Bounds{ 0.0, 1.0, false, true })
          .add("filter/candidate_density", &S::candidate_density, "1/m^2",
               "sensor resetting: candidate positions per m^2", kPos)
          .add("filter/min_candidates", &S::min_candidates, "-", "candidate positions at least", Bounds::atLeast(1))
          .add("filter/max_candidates", &S::max_candidates, "-", "candidate positions at most (>= min_candidates)",
               Bounds::atLeast(1))
          .add("filter/candidate_yaws", &S::candidate_yaws, "-", "headings per candidate position", Bounds::atLeast(1))
          .add("filter/candidate_beams", &S::candidate_beams, "-", "beams of the coarse candidate score",
               Bounds::atLeast(3))
          .add("filter/polish", &S::polish, "-", "best candidates refined by the scan matcher", Bounds::atLeast(1))
          .add("filter/candidate_truncation", &S::candidate_truncation, "m",
               "coarse score: per-beam distance truncated here", kPos)
          .add("filter/reset_modes", &S::reset_modes, "-",
               "distinct refined candidates the reset particles are drawn around", Bounds::atLeast(1))
          .add("filter/local_radius", &S::local_radius, "m",
               "injection: also a dense lattice within this of the last pose", kNonNeg)
          .add("filter/local_step", &S::local_step, "m", "spacing of that lattice", kPos)
          .add("filter/local_yaw", &S::local_yaw, "rad", "... and its headings within this of the last pose's", kNonNeg)
          .add("filter/injection_global_share", &S::injection_global_share, "-",
               "an injection with a local search scores this share of the global lattice", Bounds::between(0.0, 1.0))
          .add("filter/local_share", &S::local_share, "-", "share of the injected particles around the local modes",
               Bounds::between(0.0, 1.0))
          .add("filter/free_clearance", &S::free_clearance, "m", "free-space poses keep this far from walls", kNonNeg)
          .add("filter/cluster_radius", &S::cluster_radius, "m", "estimate = weighted mean around the heaviest bin",
               kPos)
          .add("filter/converged_std_xy", &S::converged_std_xy, "m",
               "converged when the cluster's std-dev is below this", kPos)
          .add("filter/converged_std_yaw", &S::converged_std_yaw, "rad", "... and this", kPos)
          .add("filter/converged_weight", &S::converged_weight, "-", "... and it holds this share of the weight",
               kUnitOpen)
          .add("filter/mode_weight", &S::mode_weight, "-",
               "after a good pose: the tight cluster nearest to it holding this share of the heaviest's weight",
               kUnitOpen)
          .add("filter/max_modes", &S::max_modes, "-", "clusters considered", Bounds::atLeast(1))
          .add("filter/search_budget", &S::search_budget, "-",
               "candidate search work per scan [distance-field lookups] (global localization, kidnap recovery); 0: a "
               "search at once",
               Bounds::atLeast(0))
          .add("filter/seed", &S::seed, "-", "random generator seed", Bounds::atLeast(0))
          .include("motion/", &S::motion, motionTable())
          .include("sensor/", &S::sensor, sensorTable());
  return t;
}

const ParamTable<ScanMatcherParams>& matcherTable()
{
  using S = ScanMatcherParams;
  static const auto t = ParamTable<S>()
                            .add("loss_scale", &S::loss_scale, "m", "residual where the loss turns robust", kPos)
                            .add("max_iterations", &S::max_iterations, "-", "linearisations", Bounds::atLeast(1))
                            .add("inlier_distance", &S::inlier_distance, "m", "|residual| below this is an inlier",
                                 kPos)
                            .add("min_points", &S::min_points, "-", "fewer valid points: no match", Bounds::atLeast(3))
                            .add("covariance_floor_xy", &S::covariance_floor_xy, "m", "added std-dev", kNonNeg)
                            .add("covariance_floor_yaw", &S::covariance_floor_yaw, "rad", "added std-dev", kNonNeg);
  return t;
}
}  // namespace

const ParamTable<LocalizerParams>& localizerParamTable()
{
  using S = LocalizerParams;
  static const auto t =
      ParamTable<S>()
          .include("scan/", &S::scan, scanTable())
          .include("field/", &S::field, fieldTable())
          .include("", &S::filter, filterTable())
          .include("matcher/", &S::matcher, matcherTable())
          .add("refine", &S::refine, "refine the MCL estimate by scan matching (false: MCL alone)")
          .add("refine_feedback", &S::refine_feedback, "shift the particles by the accepted correction")
          .add("refine_min_inlier_ratio", &S::refine_min_inlier_ratio, "-",
               "accept the refinement with this share of inliers", Bounds::between(0.0, 1.0))
          .add("refine_max_correction", &S::refine_max_correction, "m", "... moving the estimate less than this", kPos)
          .add("refine_max_correction_yaw", &S::refine_max_correction_yaw, "rad", "... and this", kPos)
          .add("prior_min_std_xy", &S::prior_min_std_xy, "m", "the MCL covariance as prior, std-devs floored", kPos)
          .add("prior_min_std_yaw", &S::prior_min_std_yaw, "rad", "floor of the prior's yaw std-dev", kPos)
          .add("update_min_d", &S::update_min_d, "m", "update after this much travel [update_min_d]", kNonNeg)
          .add("update_min_a", &S::update_min_a, "rad", "... or this much turning [update_min_a]", kNonNeg)
          .add("update_min_rate", &S::update_min_rate, "Hz", "... or at least this often while still (0: motion only)",
               kNonNeg)
          .add("odom_jump_distance", &S::odom_jump_distance, "m", "a longer odometry step between scans is a jump",
               kPos)
          .add("odom_jump_angle", &S::odom_jump_angle, "rad", "a larger odometry turn between scans is a jump", kPos)
          .add("covariance_growth_xy", &S::covariance_growth_xy, "m/sqrt(s)", "std-dev growth without a good update",
               kNonNeg)
          .add("covariance_growth_yaw", &S::covariance_growth_yaw, "rad/sqrt(s)",
               "std-dev growth without a good update", kNonNeg);
  return t;
}

}  // namespace localization
}  // namespace trolley
