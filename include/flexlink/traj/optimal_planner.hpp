#pragma once
/// \file optimal_planner.hpp
/// Optimal rest-to-rest torque for one flexible link (issue #5, `trajectory: {type: optimal}`): minimum time
/// under |τ| ≤ τ_max, minimum peak torque for a given time, or minimum energy ∫τ² dt for a given time, with the
/// arm at rest and undeformed at both ends: θ(0) = 0, θ(T) = Δθ, θ̇ = δ = δ̇ = 0 at 0 and T.
///
/// Transcription: multiple shooting on the full linear model of the link (OneLinkPlant: M q̈ + D q̇ + K q = B τ,
/// every mode of the scenario's basis, modal damping and viscous joint friction) with the torque piecewise
/// linear on N equal intervals of h = T/N (first-order hold, τ_k at the nodes), each interval integrated
/// exactly by the flow of ẋ = A x + b τ, x = (q, q̇):
///   x_{k+1} = Φ(h) x_k + Γ_0(h) τ_k + Γ_1(h) τ_{k+1},  Φ = e^{Ah},
///   Γ_0 = Γ_a − Γ_b/h, Γ_1 = Γ_b/h,  Γ_a = ∫₀ʰe^{Aσ}dσ b,  Γ_b = ∫₀ʰe^{Aσ}(h − σ)dσ b
/// (one exponential of the augmented matrix [A b 0; 0 0 1; 0 0 0]). There is no discretisation error: the
/// piecewise-linear torque, simulated on the model, ends exactly at rest; what is left is the solver's
/// tolerance and the simulator's. The bound |τ_k| ≤ τ_max at the nodes bounds τ(t) everywhere. For minimum
/// time T is a variable and Φ, Γ depend on it (dΦ/dh = AΦ, dΓ_a/dh = Φb, dΓ_b/dh = Γ_a and their second
/// derivatives give the exact Hessian, which lives in T's row only); for a given T the constraints are linear
/// (minimum peak is a linear programme in (τ, s) with −s ≤ τ_k ≤ s, minimum energy a quadratic programme with
/// ∫τ² = (h/3)Σ(τ_k² + τ_kτ_{k+1} + τ_{k+1}²) exactly).
///
/// Solvers: Ipopt on the sparse problem (states and torques at every node; the Jacobian has the block-banded
/// pattern of the shooting defects), exact Hessian or limited-memory quasi-Newton (slow on the fixed-T LP/QP,
/// where the exact Hessian is constant: use it there); or NLopt on the condensed problem (the states
/// eliminated: for a given T the end state is linear in the torques, x_N = C τ): SLSQP with the end constraints
/// as equalities, MMA (no equality constraints in NLopt) in their null space τ = τ_p + Z w. NLopt's minimum
/// time is the root of P(T) = τ_max, P(T) the least peak torque for duration T (it falls with T: a shorter plan
/// padded with rest is a longer one), by Illinois regula falsi on log P with warm-started minimum-peak solves;
/// MMA needs minutes on those linear programmes (2(N + 1) constraints), so it takes minimum_energy only. States
/// and torque are scaled by the warm start's magnitudes. Warm start: the smooth bang-bang plan of seed 003 (case
/// (b) at τ_max for minimum time, case (a) at T otherwise, default fractions) on the link's unconstrained modes,
/// its torque sampled at the nodes (a rigid quintic profile if the link is not uniform).

#include <Eigen/Core>
#include <string>
#include <vector>

#include "flexlink/dynamics/linear_system.hpp"
#include "flexlink/dynamics/one_link.hpp"
#include "flexlink/error.hpp"
#include "flexlink/traj/flat_output.hpp"
#include "flexlink/traj/optimal_kind.hpp"
#include "flexlink/traj/torque_plan.hpp"

namespace flexlink {

//! The optimiser stopped without a solution (not bad input): the message names the solver and its status.
//! An infeasible problem (e.g. a τ_max too small for the given T) is an InputError with the status instead.
class OptimizationError : public Error {
 public:
  OptimizationError(const std::string& message, const std::string& status) : Error(message), status_(status) {}
  //! The solver's status name (Ipopt's ApplicationReturnStatus or NLopt's result).
  const std::string& status() const { return status_; }

 private:
  std::string status_;
};

struct OptimalOptions {
  OptimalObjective objective = OptimalObjective::MinimumTime;
  double displacement = 0.0;  //!< Δθ of the hub angle [rad], ≠ 0
  double duration = 0.0;      //!< T [s] (minimum_peak, minimum_energy; must be 0 for minimum_time)
  double tau_max = 0.0;       //!< |τ| ≤ τ_max [N m]: required for minimum_time, an optional bound otherwise (0: none)
  int intervals = 200;        //!< N
  OptimalSolver solver = OptimalSolver::Ipopt;
  HessianKind hessian = HessianKind::Exact;  //!< Ipopt only
  double tolerance = 1e-10;   //!< convergence tolerance (Ipopt tol and constr_viol_tol, NLopt ftol_rel/xtol_rel)
  int max_iterations = 3000;  //!< Ipopt iterations / NLopt evaluations (×10)
  SmoothBangBangFractions warm_start_fractions;  //!< T̃_S, T̃_M of the warm start (seed 003)
};

//! What the solve did.
struct OptimalSolveInfo {
  std::string solver;          //!< e.g. "Ipopt (exact Hessian)"
  std::string status;          //!< the solver's status name, e.g. Solve_Succeeded, NLOPT_XTOL_REACHED
  int iterations = 0;          //!< Ipopt iterations, NLopt objective evaluations
  double objective = 0.0;      //!< T [s], max|τ| [N m] or ∫τ² [N² m² s]
  double warm_start_objective = 0.0;  //!< the same figure for the smooth bang-bang warm start
  double end_state_error = 0.0;       //!< |x_N − x_target| of the discrete model, relative to the largest state
  double seconds = 0.0;               //!< wall time of the solve
};

//! The linear model ẋ = A x + b τ the planner uses: torque_system() of the hub angle, x = (q, q̇) of the plant's
//! (M, D, K, B), y = c x the hub angle; its coordinates' row hub (hub angle = hubᵀq = θ + φ'(0)ᵀδ).
struct LinearPlanningModel : LinearSystem {
  Eigen::VectorXd hub;
  double J = 0.0;  //!< M_θθ, the rigid inertia of seed 003 (13)
};

//! The model of a OneLinkPlant; InputError with gravity, Coulomb friction or stiction (nonlinear terms the
//! linear transcription cannot carry) or an active actuator model.
LinearPlanningModel linear_planning_model(const OneLinkPlant& plant);

//! A solved optimal plan: the torque linear between the nodes, the hub angle by quintic Hermite interpolation
//! of the nodes' exact angle, rate and acceleration.
class OptimalPlan : public TorquePlan {
 public:
  OptimalPlan(LinearPlanningModel model, double duration, std::vector<double> torques, Eigen::MatrixXd states,
              OptimalOptions options, OptimalSolveInfo info);

  double torque(double t) const override;
  double duration() const override { return T_; }
  //! The node times (the torque's slope changes there).
  std::vector<double> breakpoints() const override;
  double hub_angle(double t) const override;
  double hub_rate(double t) const override;
  //! q_i(t) (the plant's coordinate i: θ, then the δ of its basis), quintic Hermite on the nodes' q, q̇, q̈;
  //! its rate with `rate`. At rest outside [0, T].
  double coordinate(double t, int i, bool rate = false) const;

  //! τ_k at t_k = kT/N, k = 0…N.
  const std::vector<double>& node_torques() const { return tau_; }
  //! x_k = (q_k, q̇_k) as columns (2 dofs × (N + 1)).
  const Eigen::MatrixXd& node_states() const { return x_; }
  double peak_torque() const;
  //! ∫τ² dt of the piecewise-linear torque (exact).
  double energy() const;
  const OptimalOptions& options() const { return opt_; }
  const OptimalSolveInfo& info() const { return info_; }
  const LinearPlanningModel& model() const { return model_; }

 private:
  LinearPlanningModel model_;
  double T_ = 0.0, h_ = 0.0;
  std::vector<double> tau_;
  Eigen::MatrixXd x_;
  Eigen::MatrixXd qdd_;              // q̈ at the nodes (dofs × (N + 1))
  std::vector<double> p_, v_, a_;    // hub angle, rate, acceleration at the nodes
  //! Quintic Hermite through (p, v, a) at nodes k and k + 1 at t (rate: its derivative).
  double hermite(double t, double p0, double v0, double a0, double p1, double v1, double a1, bool rate) const;
  int interval(double t) const;
  OptimalOptions opt_;
  OptimalSolveInfo info_;
};

//! Solves the optimal rest-to-rest problem on the plant's linear model. InputError for invalid options (nlopt_mma
//! takes minimum_energy only: NLopt's MMA needs minutes on the linear programme of the other two), a model the
//! planner cannot carry, or an infeasible problem (Ipopt's Infeasible_Problem_Detected, or NLopt ending with the
//! end constraints unmet; the message has the status and the rigid bound (13)); OptimizationError when the
//! solver stops without converging.
OptimalPlan optimal_plan(const OneLinkPlant& plant, const OptimalOptions& options);

//! Name of an objective / solver as the scenario spells it (minimum_time, ipopt, nlopt_slsqp, …).
const char* to_string(OptimalObjective objective);
const char* to_string(OptimalSolver solver);

}  // namespace flexlink
