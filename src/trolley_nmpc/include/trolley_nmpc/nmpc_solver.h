#ifndef TROLLEY_NMPC_NMPC_SOLVER_H
#define TROLLEY_NMPC_NMPC_SOLVER_H

/// @file nmpc_solver.h
/// Solver wrapper: one Ipopt::IpoptApplication kept alive across solves (ReOptimizeTNLP while the
/// sparsity is unchanged), silent, time-bounded (max_cpu_time), warm-started from the previous
/// solution shifted by the elapsed control period (primal by roll-out, multipliers interpolated).

#include <IpIpoptApplication.hpp>

#include <functional>
#include <string>
#include <vector>

#include "trolley_nmpc/nmpc_params.h"
#include "trolley_nmpc/nmpc_problem.h"
#include "trolley_nmpc/nmpc_tnlp.h"

namespace trolley_nmpc
{

/// Typed result of one solve.
struct SolveResult
{
  bool success{ false };        ///< Solve_Succeeded or Solved_To_Acceptable_Level, finite solution
  int status{ -100 };           ///< Ipopt::ApplicationReturnStatus
  std::string status_text;      ///< readable status
  int iterations{ 0 };          ///< Ipopt iterations
  double solve_ms{ 0.0 };       ///< wall-clock time of the Ipopt call [ms]
  double cpu_ms{ 0.0 };         ///< process CPU time of the Ipopt call [ms] (insensitive to other processes)
  bool warm_start{ false };     ///< started from the shifted previous solution (else the feed-forward cold start)
  int kkt_factorizations{ 0 };  ///< MUMPS numerical factorizations of the KKT matrix in this solve
  int symbolic_analyses{ 0 };   ///< MUMPS symbolic analyses performed (0 when the previous one was kept)
  double cost{ 0.0 };           ///< objective value
  double max_slack{ 0.0 };      ///< max over stages of eps_k and s_k [m]
  std::vector<Input> inputs;    ///< u_0 .. u_{T-1}
  std::vector<State> states;    ///< x_0 .. x_T
};

/// Readable form of an Ipopt::ApplicationReturnStatus.
std::string statusText(int application_return_status);

/// Observer of every solve of every NmpcSolver in the process: the problem as solved and its result
/// (nmpc_bench --dump-problems: the same problems for the CasADi comparison). Empty: none (default).
/// Set it before solving, from the solving thread.
using SolveObserver = std::function<void(const NmpcProblem&, const SolveResult&)>;
void setSolveObserver(SolveObserver observer);

class NmpcSolver
{
public:
  /// Applies the Ipopt options of `params` (tol, max_iter, max_cpu_time, mu_strategy).
  explicit NmpcSolver(const NmpcParams& params);

  /// Re-applies Ipopt options after a parameter change.
  void configure(const NmpcParams& params);

  /// Solves `problem`. Warm-starts from the last successful solution shifted by `shift` stages
  /// (control_period / dt) per cycle since it, when available and the sparsity is unchanged; cold
  /// start otherwise.
  SolveResult solve(const NmpcProblem& problem, double shift);

  /// The TNLP (tests and diagnostics: starting point of the last solve).
  const NmpcTnlp& tnlp() const { return *tnlp_; }

  /// Forgets the previous solution (next solve is a cold start).
  void reset();

  /// Sets one Ipopt option (tests: derivative_test). Returns false when Ipopt rejects it.
  bool setOption(const std::string& name, const std::string& value);
  bool setOption(const std::string& name, double value);
  bool setOption(const std::string& name, int value);

private:
  SolveResult solveOnce(const NmpcProblem& problem, double shift);
  void coldStart(const NmpcProblem& problem, std::vector<double>& x) const;
  void warmStart(const NmpcProblem& problem, double shift);
  /// Largest violation of the variable and constraint bounds at z (problem_).
  double constraintViolation(const std::vector<double>& z);
  /// The first bound of problem_ with lower > upper (or NaN), described; empty when all bounds can be met.
  /// (Every solve, at the control rate: reads the bounds into bounds_, allocated once per problem size.)
  std::string inconsistentBounds();
  /// One Ipopt call from the start already set, stopped after budget_s; adds its wall and CPU time
  /// and iterations to `result` and sets its status and status text.
  Ipopt::ApplicationReturnStatus runIpopt(double budget_s, bool reoptimize, SolveResult& result);

  Ipopt::SmartPtr<Ipopt::IpoptApplication> app_;
  NmpcProblem problem_;  ///< copy read by the TNLP during a solve
  Ipopt::SmartPtr<NmpcTnlp> tnlp_;
  bool optimized_once_{ false };
  int structure_n_{ -1 }, structure_m_{ -1 };
  bool warm_start_enabled_{ true };
  double time_budget_{ 0.02 };  ///< warm start [s]
  double cold_budget_{ 0.1 };   ///< cold start [s]
  double warm_mu_init_{ 1e-3 };
  bool have_previous_{ false };
  TnlpSolution previous_;        ///< last successful solution (warm start source)
  double pending_shift_{ 0.0 };  ///< stages elapsed since previous_ [-]
  std::string mu_strategy_{ "monotone" };
  int max_iter_{ 50 };
  int rti_iterations_{ 0 };
  double rti_max_violation_{ 1e-3 };
  bool rti_recovery_{ false };
  std::vector<double> bounds_x_l_, bounds_x_u_, bounds_g_l_, bounds_g_u_;  ///< inconsistentBounds()' scratch
};

/// Forward-Euler unicycle step of both robots (eq. 1): x + G(x) u dt.
State predict(const State& x, const Input& u, double dt);

}  // namespace trolley_nmpc

#endif  // TROLLEY_NMPC_NMPC_SOLVER_H
