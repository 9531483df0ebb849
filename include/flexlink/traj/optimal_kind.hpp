#pragma once
/// \file optimal_kind.hpp
/// The choices of an optimal rest-to-rest plan (optimal_planner.hpp), in a header of their own so that the
/// scenario structs can name them without pulling in the solvers.

namespace flexlink {

enum class OptimalObjective {
  MinimumTime,    ///< min T subject to |τ| ≤ τ_max
  MinimumPeak,    ///< min max|τ| for a given T (optionally also |τ| ≤ τ_max)
  MinimumEnergy,  ///< min ∫τ² dt for a given T (optionally |τ| ≤ τ_max)
};

enum class OptimalSolver {
  Ipopt,       ///< interior point on the sparse multiple-shooting problem (Ipopt 3.11, MUMPS)
  NloptSlsqp,  ///< NLopt's SLSQP on the condensed problem (states eliminated)
  NloptMma,    ///< NLopt's MMA inside its augmented Lagrangian (AUGLAG_EQ) on the condensed problem
};

enum class HessianKind {
  Exact,        ///< the analytic Hessian of the Lagrangian (Ipopt)
  QuasiNewton,  ///< Ipopt's limited-memory BFGS (hessian_approximation limited-memory)
};

}  // namespace flexlink
