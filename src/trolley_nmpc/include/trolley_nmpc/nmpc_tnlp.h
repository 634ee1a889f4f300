#ifndef TROLLEY_NMPC_NMPC_TNLP_H
#define TROLLEY_NMPC_NMPC_TNLP_H

/// @file nmpc_tnlp.h
/// Ipopt TNLP of the collaborative NMPC (layout and maths in nmpc_problem.h). Exact, hand-derived
/// gradient, constraint Jacobian and Hessian of the Lagrangian (lower triangle). Structure is
/// filled on the `values == nullptr` pass, values otherwise, from the same code path, so the two
/// always agree. The sparsity depends only on (horizon, workspace).

#include <IpTNLP.hpp>

#include <chrono>
#include <vector>

#include "trolley_nmpc/nmpc_problem.h"

namespace trolley_nmpc
{

/// Result of the last solve as reported by finalize_solution().
struct TnlpSolution
{
  bool available{ false };
  int status{ -1 };  ///< Ipopt::SolverReturn
  double objective{ 0.0 };
  std::vector<double> x, z_l, z_u, lambda;
};

class NmpcTnlp : public Ipopt::TNLP
{
public:
  /// The problem is read at every evaluation; the caller updates it between solves.
  explicit NmpcTnlp(const NmpcProblem& problem) : problem_(problem) {}

  /// Starting point for the next solve (primal, and multipliers when `with_multipliers`).
  void setStart(std::vector<double> x, std::vector<double> z_l, std::vector<double> z_u, std::vector<double> lambda,
                bool with_multipliers);
  const TnlpSolution& solution() const { return solution_; }
  /// The starting point of the last solve (primal, bound and constraint multipliers).
  const std::vector<double>& startX() const { return start_x_; }
  const std::vector<double>& startZl() const { return start_zl_; }
  const std::vector<double>& startZu() const { return start_zu_; }
  const std::vector<double>& startLambda() const { return start_lambda_; }
  /// Wall-clock budget of the next solve, counted from this call [s]. Enforced in
  /// intermediate_callback (Ipopt 3.11's own max_cpu_time is not reset by ReOptimizeTNLP).
  void startClock(double budget_s);
  /// True when the last solve was stopped by the time budget.
  bool timedOut() const { return timed_out_; }
  void clearSolution() { solution_.available = false; }

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g, Ipopt::Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override;
  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index m, Ipopt::Number* g_l,
                       Ipopt::Number* g_u) override;
  bool get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool init_z, Ipopt::Number* z_L,
                          Ipopt::Number* z_U, Ipopt::Index m, bool init_lambda, Ipopt::Number* lambda) override;
  bool eval_f(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Number& obj_value) override;
  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Number* grad_f) override;
  bool eval_g(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Index m, Ipopt::Number* g) override;
  bool eval_jac_g(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Index m, Ipopt::Index nele_jac,
                  Ipopt::Index* iRow, Ipopt::Index* jCol, Ipopt::Number* values) override;
  bool eval_h(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Number obj_factor, Ipopt::Index m,
              const Ipopt::Number* lambda, bool new_lambda, Ipopt::Index nele_hess, Ipopt::Index* iRow,
              Ipopt::Index* jCol, Ipopt::Number* values) override;
  bool intermediate_callback(Ipopt::AlgorithmMode mode, Ipopt::Index iter, Ipopt::Number obj_value,
                             Ipopt::Number inf_pr, Ipopt::Number inf_du, Ipopt::Number mu, Ipopt::Number d_norm,
                             Ipopt::Number regularization_size, Ipopt::Number alpha_du, Ipopt::Number alpha_pr,
                             Ipopt::Index ls_trials, const Ipopt::IpoptData* ip_data,
                             Ipopt::IpoptCalculatedQuantities* ip_cq) override;
  void finalize_solution(Ipopt::SolverReturn status, Ipopt::Index n, const Ipopt::Number* x, const Ipopt::Number* z_L,
                         const Ipopt::Number* z_U, Ipopt::Index m, const Ipopt::Number* g, const Ipopt::Number* lambda,
                         Ipopt::Number obj_value, const Ipopt::IpoptData* ip_data,
                         Ipopt::IpoptCalculatedQuantities* ip_cq) override;

  /// Number of nonzeros of the constraint Jacobian and of the lower-triangular Hessian.
  int jacobianNonzeros() const;
  int hessianNonzeros() const;

private:
  /// State x_k (k = 0: x_init) inside the variable vector.
  const double* stateAt(const double* z, int k) const { return k == 0 ? problem_.x0.data() : z + problem_.ix(k, 0); }

  const NmpcProblem& problem_;
  std::vector<double> start_x_, start_zl_, start_zu_, start_lambda_;
  bool start_multipliers_{ false };
  TnlpSolution solution_;
  std::chrono::steady_clock::time_point deadline_{};
  bool timed_out_{ false };
};

}  // namespace trolley_nmpc

#endif  // TROLLEY_NMPC_NMPC_TNLP_H
