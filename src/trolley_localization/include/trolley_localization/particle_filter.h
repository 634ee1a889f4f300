#ifndef TROLLEY_LOCALIZATION_PARTICLE_FILTER_H
#define TROLLEY_LOCALIZATION_PARTICLE_FILTER_H

/// @file particle_filter.h
/// Monte Carlo localization on a 2D map (no ROS): KLD-sampling, the likelihood-field sensor model,
/// the odometry motion model (motion_model.h), resampling only when the effective sample size
/// drops, and augmented MCL with sensor resetting for kidnap recovery.
///
/// Sensor model (likelihood field, Probabilistic Robotics table 6.3): for a beam endpoint at
/// distance d from the nearest wall surface, p = z_hit exp(-d^2 / (2 sigma_hit^2)) + z_rand.
/// Beams without a return (max range) are not in the scan (the builders drop them) and carry no
/// information, as in AMCL's likelihood field; endpoints off the map get d = max_distance. The
/// scan's beams are not independent (neighbours see the same wall, people hide several), so the
/// log-likelihood sum is scaled to `independent_beams` beams: log w = (independent_beams / n)
/// sum_i log p_i. This keeps the weights from collapsing on one particle.
///
/// KLD-sampling (Fox, "Adapting the sample size in particle filters through KLD-sampling", IJRR
/// 2003): after resampling, the particle count is the smallest n >= min_particles with
///   n >= (k - 1) / (2 eps) (1 - 2 / (9 (k - 1)) + sqrt(2 / (9 (k - 1))) z)^3,
/// k the number of histogram bins (bin_xy x bin_xy x bin_yaw) the first n samples occupy, capped
/// at max_particles. The samples come from a low-variance (systematic) draw of max_particles,
/// shuffled, so that any prefix is an unbiased sample.
///
/// Augmented MCL (Probabilistic Robotics table 8.3): w_avg = sum_j w_j m_j, with m_j = exp(mean_i
/// log p_i) the per-beam likelihood of particle j; w_slow += alpha_slow (w_avg - w_slow), w_fast
/// += alpha_fast (w_avg - w_fast); on resampling, a share max(0, 1 - w_fast / w_slow) of the
/// particles (when above injection_threshold) is replaced by poses drawn from the free space. A
/// uniform draw would almost never land near the truth in a 10 000 m^2 terminal, so the injected
/// poses come from the current scan (sensor resetting, Lenser and Veloso 2000): candidate
/// positions, one random free cell per block of a lattice over the free space (candidate_density
/// per m^2, within [min_candidates, max_candidates]), each with candidate_yaws headings, are scored
/// by the squared distances of candidate_beams beam endpoints truncated at candidate_truncation;
/// the best `polish` (exact pruning: a candidate stops as soon as its partial cost exceeds the
/// worst kept) are refined by the scan matcher (scan_matcher.h) and the particles are drawn around
/// the best reset_modes distinct refined poses. On an injection with a search centre (the last
/// good pose carried by odometry, setSearchCentre()) a dense lattice within local_radius and
/// local_yaw of it is searched too and local_share of the injected particles goes to its 3 best
/// modes: a kidnapped robot is usually near its last pose, and in a symmetric map the true pose
/// must outweigh its images, which the global search finds as well.
/// The averages w_slow/w_fast restart when the filter first converges (resetAverages()): begun on
/// a spread-out cloud they would sit below a tracked pose's likelihood for minutes and hide a kidnap.
/// Global localization starts from the same draw.
///
/// The search is incremental (issue 15): it scores one candidate heading or refines one candidate
/// per work item and stops when a call's budget (search_budget, in distance-field lookups) is spent,
/// so a search of ~1 s never stalls the scan callback; the caller advances it once per scan
/// (advanceSearch()) while the particles keep tracking by odometry. The odometry since the search's
/// scan (accumulated by predict()) moves its candidate poses to the present when it ends; then a
/// global search replaces the particles, an injection search resamples with its poses injected.
/// search_budget 0 runs every search to its end at once (the former, blocking behaviour).

#include <Eigen/Core>
#include <random>
#include <vector>

#include "trolley_localization/distance_field.h"
#include "trolley_localization/motion_model.h"
#include "trolley_localization/pose2.h"
#include "trolley_localization/scan2d.h"
#include "trolley_localization/scan_matcher.h"

namespace trolley
{
namespace localization
{

struct LikelihoodFieldParams
{
  double z_hit{ 0.8 };               ///< weight of the Gaussian around the wall [-]
  double z_rand{ 0.2 };              ///< weight of unexplained returns (people, the stack) [-]
  double sigma_hit{ 0.08 };          ///< [m]
  int max_beams{ 60 };               ///< beams evaluated per particle, evenly taken from the scan [-]
  double independent_beams{ 10.0 };  ///< the scan's log-likelihood counts as this many beams [-]

  void validate() const;
};

struct ParticleFilterParams
{
  int min_particles{ 200 };            ///< [-]
  int max_particles{ 3000 };           ///< [-]
  double kld_err{ 0.01 };              ///< eps: bound on the KL divergence [-]
  double kld_z{ 2.33 };                ///< upper standard normal quantile of 1 - delta (2.33: 99 %) [-]
  double bin_xy{ 0.5 };                ///< KLD histogram bin [m]
  double bin_yaw{ 0.1745 };            ///< [rad] (10 deg)
  double resample_ess_ratio{ 0.5 };    ///< resample when ESS < this x particles [-]
  double alpha_slow{ 0.001 };          ///< augmented MCL long-term average rate [-]
  double alpha_fast{ 0.1 };            ///< short-term average rate [-]
  double injection_threshold{ 0.1 };   ///< inject only when 1 - w_fast / w_slow exceeds this [-]
  double candidate_density{ 4.0 };     ///< candidate positions per m^2 of free space [1/m^2]
  int min_candidates{ 3000 };          ///< candidate positions at least (small maps) [-]
  int max_candidates{ 40000 };         ///< cap on candidate positions [-]
  int candidate_yaws{ 72 };            ///< headings tried per candidate position [-]
  int candidate_beams{ 24 };           ///< beams per candidate score [-]
  int polish{ 200 };                   ///< best candidates refined by the scan matcher [-]
  double candidate_truncation{ 0.4 };  ///< coarse score: per-beam distance truncated here [m]
  int reset_modes{ 30 };               ///< distinct refined candidates the reset particles are drawn around [-]
  double local_radius{ 4.0 };  ///< injection: also a dense lattice within this of the search centre (0: off) [m]
  double local_step{ 0.2 };    ///< its spacing [m]
  double local_yaw{ 0.6 };     ///< ... and headings within this of the centre's [rad]
  double local_share{ 0.5 };   ///< share of the injected particles drawn around the local modes [-]
  double injection_global_share{
    0.25
  };                                 ///< an injection with a local search scores this share of the global lattice [-]
  double free_clearance{ 0.2 };      ///< free-space poses keep this distance from walls [m]
  double cluster_radius{ 1.0 };      ///< the estimate is the mean of the best bin's neighbourhood [m]
  double converged_std_xy{ 0.3 };    ///< converged: cluster std-dev below this ... [m]
  double converged_std_yaw{ 0.15 };  ///< ... and this [rad]
  double converged_weight{ 0.8 };    ///< ... holding this share of the weight [-]
  double mode_weight{
    0.3
  };  ///< with a reference pose: a tight cluster holding this share of the heaviest one's weight, nearest to it, is the estimate [-]
  int max_modes{ 5 };  ///< clusters considered by estimate() [-]
  /// candidate search work per advanceSearch() call; 0: the whole search at once [distance-field lookups]
  int search_budget{ 500000 };
  int seed{ 1 };  ///< random generator seed (deterministic runs), >= 0 [-]
  MotionModelParams motion;
  LikelihoodFieldParams sensor;

  void validate() const;
};

struct Particle
{
  Pose2 pose;
  double weight{ 0.0 };  ///< normalised [-]
};

/// The filter's estimate.
struct ParticleEstimate
{
  Pose2 pose;
  Eigen::Matrix3d covariance{ Eigen::Matrix3d::Identity() };  ///< of the cluster [m^2, rad^2]
  double cluster_weight{ 0.0 };                               ///< weight of the chosen cluster [-]
  int modes{ 0 };                                             ///< clusters holding at least mode_weight [-]
  bool converged{ false };
};

/// What an update did.
struct ParticleUpdate
{
  bool resampled{ false };
  int injected{ 0 };    ///< particles replaced by free-space poses [-]
  double ess{ 0.0 };    ///< effective sample size before resampling [-]
  double w_avg{ 0.0 };  ///< mean per-beam likelihood (match quality) [-]
  double w_slow{ 0.0 };
  double w_fast{ 0.0 };
  int beams{ 0 };            ///< beams evaluated [-]
  bool recovering{ false };  ///< 1 - w_fast / w_slow above injection_threshold: the match collapsed
};

/// The candidate search running in the filter.
enum class SearchKind
{
  kNone,
  kGlobal,    ///< global localization: replaces the particles when it ends
  kInjection  ///< augmented MCL's sensor resetting (the match collapsed): injects its poses when it ends
};
const char* toString(SearchKind k);

/// What one advanceSearch() call did.
struct SearchStep
{
  SearchKind kind{ SearchKind::kNone };  ///< the search worked on (kNone: none was running)
  bool finished{ false };                ///< it ended in this call and its result was applied
  long work{ 0 };                        ///< work done [distance-field lookups]
  double progress{ 0.0 };                ///< share of the search done after this call [0, 1]
  int injected{ 0 };                     ///< kInjection ended: particles injected [-]
};

/// KLD-sampling's required sample count for k occupied bins.
int kldBound(int k, double err, double z);

class ParticleFilter
{
public:
  /// Throws std::invalid_argument when params are bad.
  explicit ParticleFilter(const ParticleFilterParams& params = ParticleFilterParams());

  const ParticleFilterParams& params() const { return p_; }

  /// Sets the map (and its free space); the particles are kept.
  void setMap(const DistanceField* field);
  /// Free-space cells usable for global localization [-].
  std::size_t freeCells() const { return free_.size(); }

  /// Gaussian cloud of max(min_particles, ...) particles around `pose` with covariance `cov`.
  void initialise(const Pose2& pose, const Eigen::Matrix3d& cov);
  /// Global localization at once (blocking): max_particles poses uniform over the free space, or,
  /// with a scan, drawn around the best candidate poses (sensor resetting). Returns false without a
  /// map or free space.
  bool initialiseGlobal(const Scan2D* scan);
  /// Starts an incremental global localization on `scan` (a running search is dropped); the
  /// particles stay until it ends. Returns false without a map, free space or 3 usable beams.
  bool startGlobalSearch(const Scan2D& scan);
  /// Advances the running search by about `budget` work (it stops at the first item past it, see
  /// searchItemCost()); budget <= 0: to its end. Applies the result when it ends.
  SearchStep advanceSearch(long budget);
  SearchKind searching() const { return search_.kind; }
  double searchProgress() const;
  /// The most work one item of the search costs: a call does at most budget + this [lookups].
  long searchItemCost() const;
  void cancelSearch();

  /// Applies the odometry step u0 -> u1 (odometry frame) to every particle (and to a running search's candidates).
  void predict(const Pose2& u0, const Pose2& u1);
  /// Weights by the scan, updates w_slow/w_fast, resamples when the ESS drops (KLD-sampling). A
  /// collapsed match starts an injection search (none running), finished at once with
  /// search_budget 0. Without a map or usable beams, nothing changes.
  ParticleUpdate update(const Scan2D& scan);
  /// Where the injection's local lattice is centred (the last good pose carried by odometry);
  /// nullptr: no local search.
  void setSearchCentre(const Pose2* centre)
  {
    has_centre_ = centre != nullptr;
    if (centre)
      centre_ = *centre;
  }
  /// Forgets w_slow and w_fast: the next update starts both from its w_avg. The localizer calls it
  /// when the particles first converge: averages that began on a spread-out cloud (global
  /// localization, a wide initial pose) sit far below the likelihood of a tracked pose, and with
  /// alpha_slow ~ 0.001 they would take minutes to rise, hiding a kidnap from the injection.
  void resetAverages() { w_slow_ = w_fast_ = 0.0; }
  /// Moves every particle by the same correction (the refinement's), in the map frame.
  void shift(const Pose2& from, const Pose2& to);

  /// The estimate: particles are grouped into up to max_modes clusters (cluster_radius, 0.5 rad)
  /// around the heaviest KLD bins. Without `reference`, the heaviest cluster, converged when it is
  /// tight (converged_std_*) and holds converged_weight. With a reference (the last good pose
  /// carried by odometry), among the tight clusters holding at least mode_weight x the heaviest cluster's weight the one nearest
  /// to it (1 rad counting as 1 m), converged (else as without a reference): in a symmetric hall a kidnapped robot's true pose and its mirror image
  /// explain the scan equally well, and continuity picks the nearer.
  ParticleEstimate estimate(const Pose2* reference = nullptr) const;
  const std::vector<Particle>& particles() const { return particles_; }
  bool initialised() const { return !particles_.empty(); }

  /// Mean per-beam likelihood of one pose (exp of the mean log p over the beams) [-].
  double beamLikelihood(const Pose2& pose, const std::vector<Point2>& beams) const;

private:
  void selectBeams(const Scan2D& scan, int max_beams, std::vector<Point2>& out) const;
  Pose2 randomFreePose();
  struct Cand
  {
    double cost;
    Pose2 pose;
    bool operator<(const Cand& o) const { return cost < o.cost; }
  };
  /// The search of the file comment (particle_reset.cpp), one work item at a time.
  struct Search
  {
    SearchKind kind{ SearchKind::kNone };
    int count{ 0 };             ///< poses drawn at the end
    std::vector<Point2> beams;  ///< of the coarse score
    Scan2D sub;                 ///< of the refinement
    bool with_local{ false };
    Pose2 around;           ///< the local lattice's centre
    double share{ 1.0 };    ///< of the global lattice's blocks scored
    Pose2 moved;            ///< odometry since the search's scan (its base frame)
    int phase{ 0 };         ///< 0 global lattice, 1 local lattice, 2 refinement, 3 done
    std::size_t next{ 0 };  ///< next block / local lattice node / candidate to refine
    bool open{ false };     ///< a position is being scored ...
    double x{ 0.0 }, y{ 0.0 }, yaw0{ 0.0 };
    int k{ 0 }, k1{ 0 };              ///< ... at headings yaw0 + k 2 pi / candidate_yaws, k up to k1
    int n_local{ 0 }, ky{ 0 };        ///< local lattice half-width [nodes], heading half-width [-]
    std::vector<Cand> global, local;  ///< max-heaps of the best `polish` of each lattice
    std::vector<Cand> polished_global, polished_local;
  };
  bool startSearch(SearchKind kind, const Scan2D& scan, const Pose2* around, int count);
  bool openPosition();
  long scoreHeading();
  void finishSearch(SearchStep& st);
  std::vector<Pose2> uniformPoses(int count);
  void resample(const std::vector<Pose2>& injected);

  ParticleFilterParams p_;
  const DistanceField* field_{ nullptr };
  std::vector<int> free_;                 ///< indices of free cells with clearance
  std::vector<std::vector<int>> blocks_;  ///< free_ grouped by the global candidates' lattice blocks
  bool has_centre_{ false };
  Pose2 centre_;  ///< the local search's centre (setSearchCentre)
  std::vector<Particle> particles_;
  double w_slow_{ 0.0 }, w_fast_{ 0.0 };
  std::mt19937_64 rng_;
  ScanMatcher polisher_;
  std::vector<Point2> beams_;  ///< scratch
  Search search_;
};

}  // namespace localization
}  // namespace trolley

#endif  // TROLLEY_LOCALIZATION_PARTICLE_FILTER_H
