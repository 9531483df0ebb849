#include "flexlink/traj/optimal_planner.hpp"

#include <coin/IpIpoptApplication.hpp>
#include <coin/IpSolveStatistics.hpp>
#include <coin/IpTNLP.hpp>
#include <nlopt.h>

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <unsupported/Eigen/MatrixFunctions>

#include "flexlink/dynamics/transfer.hpp"
#include "flexlink/modes/beam_modes.hpp"
#include "flexlink/format.hpp"

namespace flexlink {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kIpoptInf = 2e19;  // beyond Ipopt's nlp_*_bound_inf (1e19): no bound

// ---- exact flow of ẋ = A x + b τ over one interval with a linear τ ----------------------------------------

struct Flow {
  double h = 0.0;
  Eigen::MatrixXd Phi, dPhi, ddPhi;                // e^{Ah} and its h-derivatives
  Eigen::VectorXd G0, G1, dG0, dG1, ddG0, ddG1;    // Γ_0, Γ_1 and their h-derivatives
};

Flow make_flow(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, double h, bool derivatives) {
  const int n = static_cast<int>(A.rows());
  // exp(h [A b 0; 0 0 1; 0 0 0]) = [Φ Γ_a Γ_b; 0 1 h; 0 0 1]
  Eigen::MatrixXd F = Eigen::MatrixXd::Zero(n + 2, n + 2);
  F.topLeftCorner(n, n) = h * A;
  F.block(0, n, n, 1) = h * b;
  F(n, n + 1) = h;
  const Eigen::MatrixXd E = F.exp();
  Flow f;
  f.h = h;
  f.Phi = E.topLeftCorner(n, n);
  const Eigen::VectorXd Ga = E.block(0, n, n, 1), Gb = E.block(0, n + 1, n, 1);
  f.G1 = Gb / h;
  f.G0 = Ga - f.G1;
  if (derivatives) {
    // dΦ/dh = AΦ, dΓ_a/dh = Φb, dΓ_b/dh = Γ_a
    const Eigen::VectorXd Pb = f.Phi * b;
    f.dPhi = A * f.Phi;
    f.ddPhi = A * f.dPhi;
    f.dG1 = Ga / h - Gb / (h * h);
    f.dG0 = Pb - f.dG1;
    f.ddG1 = Pb / h - 2.0 * Ga / (h * h) + 2.0 * Gb / (h * h * h);
    f.ddG0 = A * Pb - f.ddG1;
  }
  return f;
}

// ---- the scaled problem ------------------------------------------------------------------------------------

struct Problem {
  OptimalObjective objective = OptimalObjective::MinimumTime;
  int N = 0, nx = 0;
  Eigen::MatrixXd A;      // scaled: Ã = S⁻¹AS
  Eigen::VectorXd b;      // b̃ = S⁻¹b σ_u
  Eigen::VectorXd x_end;  // scaled target
  double umax = kInf;     // scaled torque bound
  double T_fixed = 0.0, T_lo = 0.0, T_hi = 0.0;
  Eigen::MatrixXd x0;     // warm start, scaled, nx × (N + 1)
  Eigen::VectorXd u0;
  double T0 = 0.0;
  bool minimum_time() const { return objective == OptimalObjective::MinimumTime; }
  bool minimum_peak() const { return objective == OptimalObjective::MinimumPeak; }
  bool has_extra() const { return objective != OptimalObjective::MinimumEnergy; }
};

// ∫ũ² of the piecewise-linear ũ with step h and its gradient
double foh_energy(const double* u, int N, double h) {
  double e = 0.0;
  for (int k = 0; k < N; ++k) e += u[k] * u[k] + u[k] * u[k + 1] + u[k + 1] * u[k + 1];
  return e * h / 3.0;
}
void foh_energy_gradient(const double* u, int N, double h, double* g) {
  for (int k = 0; k <= N; ++k) g[k] = 0.0;
  for (int k = 0; k < N; ++k) {
    g[k] += h / 3.0 * (2.0 * u[k] + u[k + 1]);
    g[k + 1] += h / 3.0 * (u[k] + 2.0 * u[k + 1]);
  }
}

// ---- Ipopt: the sparse multiple-shooting NLP ---------------------------------------------------------------
// Variables per node k: x̃_k (nx), ũ_k; then T (minimum time) or s (minimum peak). Constraints: the N defects
// x̃_{k+1} − Φx̃_k − Γ_0ũ_k − Γ_1ũ_{k+1} = 0, then (minimum peak) s − ũ_k ≥ 0, s + ũ_k ≥ 0.

using Ipopt::Index;
using Ipopt::Number;

class ShootingNlp : public Ipopt::TNLP {
 public:
  ShootingNlp(const Problem& p, bool exact_hessian) : p_(p), exact_(exact_hessian) {
    if (!p_.minimum_time()) flow_ = make_flow(p_.A, p_.b, p_.T_fixed / p_.N, false);
  }

  std::vector<double> solution;
  Ipopt::SolverReturn status = Ipopt::UNASSIGNED;

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_h, IndexStyleEnum& style) override {
    const int N = p_.N, nx = p_.nx;
    n = (N + 1) * (nx + 1) + (p_.has_extra() ? 1 : 0);
    m = N * nx + (p_.minimum_peak() ? 2 * (N + 1) : 0);
    nnz_jac = N * (nx * nx + 3 * nx + (p_.minimum_time() ? nx : 0)) + (p_.minimum_peak() ? 4 * (N + 1) : 0);
    if (p_.minimum_time()) nnz_h = N * nx + (N + 1) + 1;
    else if (p_.objective == OptimalObjective::MinimumEnergy) nnz_h = 2 * N + 1;
    else nnz_h = 0;
    style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* xl, Number* xu, Index m, Number* gl, Number* gu) override {
    const int N = p_.N, nx = p_.nx;
    for (Index i = 0; i < n; ++i) {
      xl[i] = -kIpoptInf;
      xu[i] = kIpoptInf;
    }
    for (int j = 0; j < nx; ++j) {
      xl[xi(0) + j] = xu[xi(0) + j] = 0.0;                // at rest at the start
      xl[xi(N) + j] = xu[xi(N) + j] = p_.x_end(j);        // at rest, undeformed, Δθ on at the end
    }
    if (std::isfinite(p_.umax))
      for (int k = 0; k <= N; ++k) {
        xl[ui(k)] = -p_.umax;
        xu[ui(k)] = p_.umax;
      }
    if (p_.minimum_time()) {
      xl[ei()] = p_.T_lo;
      xu[ei()] = p_.T_hi;
    } else if (p_.minimum_peak()) {
      xl[ei()] = 0.0;
    }
    for (Index i = 0; i < m; ++i) {
      gl[i] = 0.0;
      gu[i] = i < N * nx ? 0.0 : kIpoptInf;
    }
    return true;
  }

  bool get_starting_point(Index, bool init_x, Number* x, bool init_z, Number*, Number*, Index, bool init_lambda,
                          Number*) override {
    if (init_z || init_lambda) return false;
    if (!init_x) return true;
    const int N = p_.N, nx = p_.nx;
    for (int k = 0; k <= N; ++k) {
      for (int j = 0; j < nx; ++j) x[xi(k) + j] = p_.x0(j, k);
      x[ui(k)] = p_.u0(k);
    }
    for (int j = 0; j < nx; ++j) {
      x[xi(0) + j] = 0.0;
      x[xi(N) + j] = p_.x_end(j);
    }
    if (p_.minimum_time()) x[ei()] = p_.T0;
    if (p_.minimum_peak()) x[ei()] = p_.u0.cwiseAbs().maxCoeff();
    return true;
  }

  bool eval_f(Index, const Number* x, bool, Number& f) override {
    if (p_.minimum_time() || p_.minimum_peak()) {
      f = x[ei()];
    } else {
      f = 0.0;
      const double h = p_.T_fixed / p_.N;
      for (int k = 0; k < p_.N; ++k) {
        const double a = x[ui(k)], c = x[ui(k + 1)];
        f += a * a + a * c + c * c;
      }
      f *= h / 3.0;
    }
    return true;
  }

  bool eval_grad_f(Index n, const Number* x, bool, Number* g) override {
    for (Index i = 0; i < n; ++i) g[i] = 0.0;
    if (p_.has_extra()) {
      g[ei()] = 1.0;
    } else {
      const double h = p_.T_fixed / p_.N;
      for (int k = 0; k < p_.N; ++k) {
        const double a = x[ui(k)], c = x[ui(k + 1)];
        g[ui(k)] += h / 3.0 * (2.0 * a + c);
        g[ui(k + 1)] += h / 3.0 * (a + 2.0 * c);
      }
    }
    return true;
  }

  bool eval_g(Index, const Number* x, bool, Index, Number* g) override {
    const int N = p_.N, nx = p_.nx;
    const Flow& f = flow_at(x);
    for (int k = 0; k < N; ++k) {
      const Eigen::Map<const Eigen::VectorXd> xk(x + xi(k), nx), xk1(x + xi(k + 1), nx);
      Eigen::Map<Eigen::VectorXd> d(g + k * nx, nx);
      d = xk1 - f.Phi * xk - f.G0 * x[ui(k)] - f.G1 * x[ui(k + 1)];
    }
    if (p_.minimum_peak()) {
      const int r = N * nx;
      for (int k = 0; k <= N; ++k) {
        g[r + 2 * k] = x[ei()] - x[ui(k)];
        g[r + 2 * k + 1] = x[ei()] + x[ui(k)];
      }
    }
    return true;
  }

  bool eval_jac_g(Index, const Number* x, bool, Index, Index, Index* row, Index* col, Number* v) override {
    const int N = p_.N, nx = p_.nx;
    Index e = 0;
    if (v == nullptr) {
      for (int k = 0; k < N; ++k) {
        const int r = k * nx;
        for (int i = 0; i < nx; ++i) {
          for (int j = 0; j < nx; ++j) set(row, col, e, r + i, xi(k) + j);
          set(row, col, e, r + i, ui(k));
          set(row, col, e, r + i, xi(k + 1) + i);
          set(row, col, e, r + i, ui(k + 1));
          if (p_.minimum_time()) set(row, col, e, r + i, ei());
        }
      }
      if (p_.minimum_peak())
        for (int k = 0; k <= N; ++k) {
          const int r = N * nx + 2 * k;
          set(row, col, e, r, ui(k));
          set(row, col, e, r, ei());
          set(row, col, e, r + 1, ui(k));
          set(row, col, e, r + 1, ei());
        }
      return true;
    }
    const Flow& f = flow_at(x);
    Eigen::VectorXd dT(nx);
    for (int k = 0; k < N; ++k) {
      if (p_.minimum_time()) {  // ∂/∂T = (1/N)∂/∂h
        const Eigen::Map<const Eigen::VectorXd> xk(x + xi(k), nx);
        dT = -(f.dPhi * xk + f.dG0 * x[ui(k)] + f.dG1 * x[ui(k + 1)]) / N;
      }
      for (int i = 0; i < nx; ++i) {
        for (int j = 0; j < nx; ++j) v[e++] = -f.Phi(i, j);
        v[e++] = -f.G0(i);
        v[e++] = 1.0;
        v[e++] = -f.G1(i);
        if (p_.minimum_time()) v[e++] = dT(i);
      }
    }
    if (p_.minimum_peak())
      for (int k = 0; k <= N; ++k) {
        v[e++] = -1.0;
        v[e++] = 1.0;
        v[e++] = 1.0;
        v[e++] = 1.0;
      }
    return true;
  }

  bool eval_h(Index, const Number* x, bool, Number sigma, Index, const Number* lambda, bool, Index, Index* row,
              Index* col, Number* v) override {
    if (!exact_) return false;
    const int N = p_.N, nx = p_.nx;
    Index e = 0;
    if (p_.minimum_time()) {
      if (v == nullptr) {
        for (int k = 0; k < N; ++k)
          for (int j = 0; j < nx; ++j) set(row, col, e, ei(), xi(k) + j);
        for (int k = 0; k <= N; ++k) set(row, col, e, ei(), ui(k));
        set(row, col, e, ei(), ei());
        return true;
      }
      // L = σT + Σ λ_kᵀ(x̃_{k+1} − Φx̃_k − Γ_0ũ_k − Γ_1ũ_{k+1}): only T's row is non-zero.
      const Flow& f = flow_at(x);
      const double iN = 1.0 / N;
      Eigen::VectorXd t(nx);
      for (int k = 0; k < N; ++k) {
        const Eigen::Map<const Eigen::VectorXd> lk(lambda + k * nx, nx);
        t.noalias() = f.dPhi.transpose() * lk;
        for (int j = 0; j < nx; ++j) v[e++] = -iN * t(j);
      }
      for (int k = 0; k <= N; ++k) {
        double s = 0.0;
        if (k < N) s += Eigen::Map<const Eigen::VectorXd>(lambda + k * nx, nx).dot(f.dG0);
        if (k > 0) s += Eigen::Map<const Eigen::VectorXd>(lambda + (k - 1) * nx, nx).dot(f.dG1);
        v[e++] = -iN * s;
      }
      double tt = 0.0;
      for (int k = 0; k < N; ++k) {
        const Eigen::Map<const Eigen::VectorXd> lk(lambda + k * nx, nx), xk(x + xi(k), nx);
        t.noalias() = f.ddPhi * xk;
        t += f.ddG0 * x[ui(k)] + f.ddG1 * x[ui(k + 1)];
        tt += lk.dot(t);
      }
      v[e++] = -iN * iN * tt;
      (void)sigma;  // the objective T is linear
      return true;
    }
    if (p_.objective == OptimalObjective::MinimumEnergy) {
      const double c = p_.T_fixed / p_.N / 3.0;
      if (v == nullptr) {
        for (int k = 0; k <= N; ++k) set(row, col, e, ui(k), ui(k));
        for (int k = 0; k < N; ++k) set(row, col, e, ui(k + 1), ui(k));
        return true;
      }
      for (int k = 0; k <= N; ++k) v[e++] = sigma * c * 2.0 * ((k < N ? 1.0 : 0.0) + (k > 0 ? 1.0 : 0.0));
      for (int k = 0; k < N; ++k) v[e++] = sigma * c;
    }
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn s, Index n, const Number* x, const Number*, const Number*, Index,
                         const Number*, const Number*, Number, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    status = s;
    solution.assign(x, x + n);
  }

  int xi(int k) const { return k * (p_.nx + 1); }
  int ui(int k) const { return k * (p_.nx + 1) + p_.nx; }
  int ei() const { return (p_.N + 1) * (p_.nx + 1); }

 private:
  static void set(Index* row, Index* col, Index& e, int r, int c) {
    row[e] = r;
    col[e] = c;
    ++e;
  }
  const Flow& flow_at(const Number* x) {
    if (p_.minimum_time()) {
      const double h = x[ei()] / p_.N;
      if (h != flow_.h) flow_ = make_flow(p_.A, p_.b, h, true);
    }
    return flow_;
  }

  const Problem& p_;
  bool exact_;
  Flow flow_;
};

const char* ipopt_status_name(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded: return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level: return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected: return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small: return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates: return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop: return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found: return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded: return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed: return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation: return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded: return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom: return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition: return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option: return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected: return "Invalid_Number_Detected";
    case Ipopt::Unrecoverable_Exception: return "Unrecoverable_Exception";
    case Ipopt::NonIpopt_Exception_Thrown: return "NonIpopt_Exception_Thrown";
    case Ipopt::Insufficient_Memory: return "Insufficient_Memory";
    case Ipopt::Internal_Error: return "Internal_Error";
  }
  return "unknown Ipopt status";
}

struct Solved {
  Eigen::VectorXd u;  // scaled torques
  double T = 0.0;
  std::string status;
  int iterations = 0;
  bool infeasible = false;  // the solver says so
  bool converged = false;
};

Solved solve_ipopt(const Problem& p, const OptimalOptions& o) {
  Ipopt::SmartPtr<ShootingNlp> nlp = new ShootingNlp(p, o.hessian == HessianKind::Exact);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  Ipopt::OptionsList& opt = *app->Options();
  opt.SetIntegerValue("print_level", 0);
  opt.SetStringValue("sb", "yes");
  opt.SetNumericValue("tol", o.tolerance);
  opt.SetNumericValue("constr_viol_tol", o.tolerance);
  opt.SetIntegerValue("max_iter", o.max_iterations);
  opt.SetNumericValue("bound_relax_factor", 0.0);  // no relaxed torque bounds: the solution is feasible as returned
  if (o.hessian == HessianKind::QuasiNewton) opt.SetStringValue("hessian_approximation", "limited-memory");
  if (!p.minimum_time()) {  // linear constraints; a constant (or zero) Hessian
    opt.SetStringValue("jac_c_constant", "yes");
    opt.SetStringValue("jac_d_constant", "yes");
    if (o.hessian == HessianKind::Exact) opt.SetStringValue("hessian_constant", "yes");
  }
  Solved s;
  Ipopt::ApplicationReturnStatus st = app->Initialize("");
  if (st != Ipopt::Solve_Succeeded) {
    s.status = ipopt_status_name(st);
    return s;
  }
  st = app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(GetRawPtr(nlp)));
  s.status = ipopt_status_name(st);
  if (Ipopt::IsValid(app->Statistics())) s.iterations = app->Statistics()->IterationCount();
  s.infeasible = st == Ipopt::Infeasible_Problem_Detected;
  s.converged = st == Ipopt::Solve_Succeeded || st == Ipopt::Solved_To_Acceptable_Level;
  if (nlp->solution.empty()) return s;
  s.u.resize(p.N + 1);
  for (int k = 0; k <= p.N; ++k) s.u(k) = nlp->solution[nlp->ui(k)];
  s.T = p.minimum_time() ? nlp->solution[nlp->ei()] : p.T_fixed;
  return s;
}

// ---- NLopt: the condensed problem --------------------------------------------------------------------------
// For a given T the end state is linear in the torques, x̃_N = C ũ with C_k = [k < N] Φ^{N−1−k}Γ_0 +
// [k > 0] Φ^{N−k}Γ_1 (x̃_0 = 0). SLSQP takes the nx equality constraints C ũ = x̃_N as they are; MMA (no
// equality constraints in NLopt) works in their null space, ũ = ũ_p + Z w with C ũ_p = x̃_N and C Z = 0 (QR of
// Cᵀ), so only the inequalities (peak, |τ| ≤ τ_max) remain. Minimum time uses the duality of the two
// problems: the least peak torque P(T) for duration T falls with T, and the minimum time under τ_max is the
// root of P(T) = τ_max (Illinois regula falsi on log P, each P(T) a warm-started minimum-peak solve).

//! C of a given T (nx × (N + 1)).
Eigen::MatrixXd end_state_map(const Problem& p, double T) {
  const int N = p.N;
  const Flow f = make_flow(p.A, p.b, T / N, false);
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(p.nx, N + 1);
  Eigen::VectorXd v0 = f.G0, v1 = f.G1;  // Φ^jΓ_0, Φ^jΓ_1
  for (int j = 0; j <= N; ++j) {
    if (N - 1 - j >= 0) C.col(N - 1 - j) += v0;
    if (N - j >= 1) C.col(N - j) += v1;
    v0 = f.Phi * v0;
    v1 = f.Phi * v1;
  }
  return C;
}

struct Condensed {
  OptimalObjective objective = OptimalObjective::MinimumEnergy;  // MinimumPeak or MinimumEnergy
  int N = 0;
  double h = 0.0, umax = kInf;
  bool null_space = false;
  Eigen::MatrixXd C;            // equality form
  Eigen::VectorXd x_end;
  Eigen::VectorXd up;           // null-space form: ũ = up + Z w
  Eigen::MatrixXd Z;
  int evaluations = 0;
  Eigen::VectorXd u, g;         // scratch: ũ and ∂f/∂ũ
  int nu() const { return null_space ? static_cast<int>(Z.cols()) : N + 1; }  // torque variables
  bool peak() const { return objective == OptimalObjective::MinimumPeak; }
  void torques(const double* x) {
    if (null_space) u = up + Z * Eigen::Map<const Eigen::VectorXd>(x, nu());
    else u = Eigen::Map<const Eigen::VectorXd>(x, N + 1);
  }
};

double nlopt_objective(unsigned n, const double* x, double* grad, void* data) {
  Condensed& c = *static_cast<Condensed*>(data);
  ++c.evaluations;
  if (c.peak()) {
    if (grad) {
      std::fill(grad, grad + n, 0.0);
      grad[n - 1] = 1.0;
    }
    return x[n - 1];
  }
  c.torques(x);
  if (grad) {
    c.g.resize(c.N + 1);
    foh_energy_gradient(c.u.data(), c.N, c.h, c.g.data());
    Eigen::Map<Eigen::VectorXd> G(grad, c.nu());
    if (c.null_space) G.noalias() = c.Z.transpose() * c.g;
    else G = c.g;
  }
  return foh_energy(c.u.data(), c.N, c.h);
}

void nlopt_end_state(unsigned m, double* result, unsigned n, const double* x, double* grad, void* data) {
  Condensed& c = *static_cast<Condensed*>(data);
  const int N = c.N;
  const Eigen::Map<const Eigen::VectorXd> u(x, N + 1);
  Eigen::Map<Eigen::VectorXd>(result, m) = c.C * u - c.x_end;
  if (!grad) return;
  Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> G(grad, m, n);
  G.setZero();
  G.leftCols(N + 1) = c.C;
}

//! Rows 2k, 2k + 1: ũ_k − b ≤ 0 and −ũ_k − b ≤ 0, with b = s (the last variable, peak) or umax (bound).
void nlopt_bound(unsigned m, double* result, unsigned n, const double* x, double* grad, void* data) {
  Condensed& c = *static_cast<Condensed*>(data);
  const int N = c.N;
  c.torques(x);
  const double b = c.peak() ? x[n - 1] : c.umax;
  for (int k = 0; k <= N; ++k) {
    result[2 * k] = c.u(k) - b;
    result[2 * k + 1] = -c.u(k) - b;
  }
  if (!grad) return;
  Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> G(grad, m, n);
  G.setZero();
  for (int k = 0; k <= N; ++k) {
    if (c.null_space) {
      G.row(2 * k).head(c.nu()) = c.Z.row(k);
      G.row(2 * k + 1).head(c.nu()) = -c.Z.row(k);
    } else {
      G(2 * k, k) = 1.0;
      G(2 * k + 1, k) = -1.0;
    }
    if (c.peak()) G(2 * k, n - 1) = G(2 * k + 1, n - 1) = -1.0;
  }
}

const char* nlopt_status_name(nlopt_result r) {
  switch (r) {
    case NLOPT_FAILURE: return "NLOPT_FAILURE";
    case NLOPT_INVALID_ARGS: return "NLOPT_INVALID_ARGS";
    case NLOPT_OUT_OF_MEMORY: return "NLOPT_OUT_OF_MEMORY";
    case NLOPT_ROUNDOFF_LIMITED: return "NLOPT_ROUNDOFF_LIMITED";
    case NLOPT_FORCED_STOP: return "NLOPT_FORCED_STOP";
    case NLOPT_SUCCESS: return "NLOPT_SUCCESS";
    case NLOPT_STOPVAL_REACHED: return "NLOPT_STOPVAL_REACHED";
    case NLOPT_FTOL_REACHED: return "NLOPT_FTOL_REACHED";
    case NLOPT_XTOL_REACHED: return "NLOPT_XTOL_REACHED";
    case NLOPT_MAXEVAL_REACHED: return "NLOPT_MAXEVAL_REACHED";
    case NLOPT_MAXTIME_REACHED: return "NLOPT_MAXTIME_REACHED";
    default: break;
  }
  return "unknown NLopt result";
}

struct NloptHandle {
  nlopt_opt o = nullptr;
  explicit NloptHandle(nlopt_opt x) : o(x) {}
  ~NloptHandle() {
    if (o) nlopt_destroy(o);
  }
  NloptHandle(const NloptHandle&) = delete;
  NloptHandle& operator=(const NloptHandle&) = delete;
};

//! Minimum peak or energy for the duration T (scaled units), from the torques u0.
Solved solve_nlopt_fixed(const Problem& p, OptimalObjective objective, double T, double umax,
                         const Eigen::VectorXd& u0, const OptimalOptions& o) {
  const int N = p.N, nx = p.nx;
  const bool mma = o.solver == OptimalSolver::NloptMma;
  Condensed c;
  c.objective = objective;
  c.N = N;
  c.h = T / N;
  c.umax = umax;
  c.null_space = mma;
  const Eigen::MatrixXd C = end_state_map(p, T);
  Solved s;
  s.T = T;
  if (mma) {
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(C.transpose());
    const Eigen::MatrixXd Q = qr.householderQ();
    const Eigen::MatrixXd R = qr.matrixQR().topRows(nx).triangularView<Eigen::Upper>();
    if (R.diagonal().cwiseAbs().minCoeff() < 1e-13 * R.diagonal().cwiseAbs().maxCoeff()) {
      s.status = "rank-deficient end-state map (uncontrollable model)";
      return s;
    }
    c.up = Q.leftCols(nx) * R.transpose().triangularView<Eigen::Lower>().solve(p.x_end);
    c.Z = Q.rightCols(N + 1 - nx);
  } else {
    c.C = C;
    c.x_end = p.x_end;
  }
  const unsigned nv = static_cast<unsigned>(c.nu() + (c.peak() ? 1 : 0));
  NloptHandle opt(nlopt_create(mma ? NLOPT_LD_MMA : NLOPT_LD_SLSQP, nv));
  std::vector<double> lb(nv, -kInf), ub(nv, kInf);
  if (!mma && std::isfinite(umax))
    for (int k = 0; k <= N; ++k) {
      lb[k] = -umax;
      ub[k] = umax;
    }
  if (c.peak()) lb[nv - 1] = 0.0;
  nlopt_set_lower_bounds(opt.o, lb.data());
  nlopt_set_upper_bounds(opt.o, ub.data());
  nlopt_set_min_objective(opt.o, nlopt_objective, &c);
  const std::vector<double> eq_tol(nx, 1e-12), in_tol(2 * (N + 1), 1e-12);
  if (!mma) nlopt_add_equality_mconstraint(opt.o, nx, nlopt_end_state, &c, eq_tol.data());
  if (c.peak() || (mma && std::isfinite(umax)))
    nlopt_add_inequality_mconstraint(opt.o, 2 * (N + 1), nlopt_bound, &c, in_tol.data());
  nlopt_set_ftol_rel(opt.o, std::min(1e-12, o.tolerance));
  nlopt_set_xtol_rel(opt.o, o.tolerance);
  nlopt_set_maxeval(opt.o, 10 * o.max_iterations);
  std::vector<double> x(nv, 0.0);
  Eigen::VectorXd u = u0;
  if (std::isfinite(umax)) u = u.cwiseMax(-umax).cwiseMin(umax);
  if (mma) Eigen::Map<Eigen::VectorXd>(x.data(), c.nu()) = c.Z.transpose() * (u - c.up);
  else Eigen::Map<Eigen::VectorXd>(x.data(), N + 1) = u;
  if (c.peak()) {  // start feasible: s above every torque
    c.torques(x.data());
    x[nv - 1] = 1.01 * c.u.cwiseAbs().maxCoeff();
  }
  double f = 0.0;
  const nlopt_result r = nlopt_optimize(opt.o, x.data(), &f);
  s.status = nlopt_status_name(r);
  s.iterations = c.evaluations;
  s.converged = r > 0 && r != NLOPT_MAXEVAL_REACHED && r != NLOPT_MAXTIME_REACHED;
  c.torques(x.data());
  s.u = c.u;
  return s;
}

Solved solve_nlopt(const Problem& p, const OptimalOptions& o) {
  if (!p.minimum_time()) return solve_nlopt_fixed(p, p.objective, p.T_fixed, p.umax, p.u0, o);
  // minimum time: the root of P(T) = τ_max (just under it, so that the torque keeps the bound)
  const double target = std::log(p.umax * (1.0 - 1e-9));
  int evaluations = 0;
  Eigen::VectorXd warm = p.u0;
  double warm_T = p.T0;
  auto peak_at = [&](double T, Solved& out) {
    out = solve_nlopt_fixed(p, OptimalObjective::MinimumPeak, T, kInf, warm * (warm_T / T) * (warm_T / T), o);
    evaluations += out.iterations;
    if (!out.converged || out.u.size() != p.N + 1) return std::nan("");
    warm = out.u;
    warm_T = T;
    return std::log(out.u.cwiseAbs().maxCoeff()) - target;
  };
  Solved hi, lo, mid;
  double T_hi = p.T0, g_hi = peak_at(T_hi, hi);
  for (int k = 0; k < 20 && g_hi > 0.0; ++k) g_hi = peak_at(T_hi *= 1.25, hi);
  double T_lo = std::max(p.T_lo, 0.999 * 2.0 * p.T_lo), g_lo = peak_at(T_lo, lo);  // T_lo = T_rigid/2
  for (int k = 0; k < 20 && g_lo < 0.0; ++k) g_lo = peak_at(T_lo *= 0.9, lo);
  Solved s = hi;
  if (!(g_hi <= 0.0) || !(g_lo > 0.0)) {
    s.converged = false;
    s.status = "no bracket of the minimum time (" + hi.status + ")";
    s.iterations = evaluations;
    return s;
  }
  int side = 0;
  for (int it = 0; it < 100 && T_hi - T_lo > 1e-13 * T_hi; ++it) {
    const double T = (T_lo * g_hi - T_hi * g_lo) / (g_hi - g_lo);
    const double g = peak_at(T, mid);
    if (std::isnan(g)) {
      s = mid;
      s.iterations = evaluations;
      return s;
    }
    if (g <= 0.0) {
      T_hi = T;
      g_hi = g;
      hi = mid;
      if (side == -1) g_lo *= 0.5;  // Illinois
      side = -1;
    } else {
      T_lo = T;
      g_lo = g;
      lo = mid;
      if (side == 1) g_hi *= 0.5;
      side = 1;
    }
    if (std::abs(g) < 1e-11) {  // P(T) = τ_max(1 − 1e-9 ± 1e-11): within the bound either side
      T_hi = T;
      hi = mid;
      break;
    }
  }
  s = hi;  // the feasible side: peak ≤ τ_max
  s.T = T_hi;
  s.u = hi.u;
  s.iterations = evaluations;
  return s;
}

// ---- warm start --------------------------------------------------------------------------------------------

//! The smooth bang-bang plan of seed 003 on the link's unconstrained modes (null when the link is not one the
//! flat-output planner takes: sections, point masses or no hub inertia).
std::unique_ptr<FlatOutputPlan> smooth_bang_bang(const ArmSpec& arm, const OptimalOptions& o, int modes) {
  const LinkSpec& l = arm.links[0];
  if (!l.sections.empty() || !l.point_masses.empty() || !(l.linear_density > 0.0) || !(l.hub.inertia > 0.0))
    return nullptr;
  BeamParameters bp;
  bp.length = l.length;
  bp.linear_density = l.linear_density;
  bp.flexural_rigidity = l.flexural_rigidity;
  bp.hub_inertia = l.hub.inertia;
  bp.tip_mass = arm.payload.mass;
  bp.tip_inertia = arm.payload.inertia;
  bp.base = BeamBase::Hub;
  try {
    const FlatOutputModel m = flat_output_model(BeamModes(bp, modes));
    return std::make_unique<FlatOutputPlan>(o.objective == OptimalObjective::MinimumTime
                                                ? smooth_bang_bang_for_torque(m, o.displacement, o.tau_max,
                                                                              o.warm_start_fractions)
                                                : smooth_bang_bang_for_duration(m, o.displacement, o.duration,
                                                                                o.warm_start_fractions));
  } catch (const InputError&) {
    return nullptr;
  }
}

void check_options(const OptimalOptions& o) {
  auto bad = [](const std::string& what) { throw InputError("optimal planner: " + what); };
  if (!std::isfinite(o.displacement) || o.displacement == 0.0) bad("the displacement must be a non-zero number");
  if (o.intervals < 2 || o.intervals > 100000)
    bad("intervals must be in [2, 100000], got " + std::to_string(o.intervals));
  if (!(o.tau_max >= 0.0) || !std::isfinite(o.tau_max)) bad("tau_max must be >= 0 (0: no bound)");
  if (o.objective == OptimalObjective::MinimumTime) {
    if (!(o.tau_max > 0.0)) bad("minimum_time needs tau_max > 0");
    if (o.duration != 0.0) bad("minimum_time finds the duration: do not give one");
  } else if (!(o.duration > 0.0) || !std::isfinite(o.duration)) {
    bad(std::string(to_string(o.objective)) + " needs a duration > 0");
  }
  if (o.solver == OptimalSolver::NloptMma && o.objective != OptimalObjective::MinimumEnergy)
    bad("nlopt_mma takes minimum_energy only (MMA on the linear programme of minimum_peak and minimum_time takes "
        "minutes); use ipopt or nlopt_slsqp");
  if (!(o.tolerance > 0.0 && o.tolerance < 1e-2)) bad("tolerance must be in (0, 1e-2)");
  if (o.max_iterations < 1) bad("max_iterations must be >= 1");
}

std::string solver_name(const OptimalOptions& o) {
  switch (o.solver) {
    case OptimalSolver::Ipopt:
      return o.hessian == HessianKind::Exact ? "Ipopt (exact Hessian)" : "Ipopt (limited-memory quasi-Newton)";
    case OptimalSolver::NloptSlsqp: return "NLopt SLSQP";
    case OptimalSolver::NloptMma: return "NLopt MMA (null space of the end constraints)";
  }
  return "?";
}

}  // namespace

const char* to_string(OptimalObjective o) {
  switch (o) {
    case OptimalObjective::MinimumTime: return "minimum_time";
    case OptimalObjective::MinimumPeak: return "minimum_peak";
    case OptimalObjective::MinimumEnergy: return "minimum_energy";
  }
  return "?";
}

const char* to_string(OptimalSolver s) {
  switch (s) {
    case OptimalSolver::Ipopt: return "ipopt";
    case OptimalSolver::NloptSlsqp: return "nlopt_slsqp";
    case OptimalSolver::NloptMma: return "nlopt_mma";
  }
  return "?";
}

LinearPlanningModel linear_planning_model(const OneLinkPlant& plant) {
  const ArmSpec& arm = plant.arm();
  if (arm.gravity.norm() > 0.0)
    throw InputError("optimal planner: works on the linear one-link model, which gravity makes nonlinear (cos θ); "
                     "plan in a horizontal plane (gravity: [0, 0])");
  for (const JointSpec& j : arm.joints) {
    if (j.friction.coulomb > 0.0 || j.friction.stiction > 0.0)
      throw InputError("optimal planner: Coulomb friction and stiction are nonlinear; the planner's linear model "
                       "takes viscous friction only");
    if (j.actuator.active())
      throw InputError("optimal planner: the planner's model has no actuator dynamics (delay, lag, dead zone, joint "
                       "spring); remove joints[0].actuator to plan");
  }
  const LinearLinkModel& lm = plant.linear_model();
  LinearPlanningModel m;
  static_cast<LinearSystem&>(m) = torque_system(plant, TransferOutput{});
  m.hub = lm.B;  // B = (1, φ'(0)ᵀ)ᵀ: the torque's work rate is the hub rate
  m.J = lm.M(0, 0);
  return m;
}

// ---- the plan ----------------------------------------------------------------------------------------------

OptimalPlan::OptimalPlan(LinearPlanningModel model, double duration, std::vector<double> torques, Eigen::MatrixXd states,
                         OptimalOptions options, OptimalSolveInfo info)
    : model_(std::move(model)), T_(duration), tau_(std::move(torques)), x_(std::move(states)), opt_(options),
      info_(std::move(info)) {
  const int N = static_cast<int>(tau_.size()) - 1;
  const int nq = static_cast<int>(model_.hub.size());
  if (N < 1 || x_.cols() != N + 1 || x_.rows() != 2 * nq || !(T_ > 0.0))
    throw InputError("OptimalPlan: inconsistent node data");
  h_ = T_ / N;
  qdd_.resize(nq, N + 1);
  for (int k = 0; k <= N; ++k) {
    qdd_.col(k) = (model_.A * x_.col(k) + model_.b * tau_[k]).tail(nq);  // continuous: τ is
    p_.push_back(model_.hub.dot(x_.col(k).head(nq)));
    v_.push_back(model_.hub.dot(x_.col(k).tail(nq)));
    a_.push_back(model_.hub.dot(qdd_.col(k)));
  }
}

int OptimalPlan::interval(double t) const {
  const int N = static_cast<int>(tau_.size()) - 1;
  return std::max(0, std::min(N - 1, static_cast<int>(t / h_)));
}

double OptimalPlan::torque(double t) const {
  if (!(t >= 0.0) || t > T_) return 0.0;
  const int k = interval(t);
  const double s = (t - k * h_) / h_;
  return (1.0 - s) * tau_[k] + s * tau_[k + 1];
}

std::vector<double> OptimalPlan::breakpoints() const {
  std::vector<double> b;
  const int N = static_cast<int>(tau_.size()) - 1;
  for (int k = 0; k < N; ++k) b.push_back(k * h_);
  b.push_back(T_);
  return b;
}

double OptimalPlan::hermite(double t, double p0, double v0, double a0, double p1, double v1, double a1,
                            bool rate) const {
  const int k = interval(t);
  const double s = (t - k * h_) / h_, s2 = s * s, s3 = s2 * s, s4 = s3 * s, s5 = s4 * s;
  if (rate) {
    const double D0 = -30.0 * s2 + 60.0 * s3 - 30.0 * s4, D1 = 1.0 - 18.0 * s2 + 32.0 * s3 - 15.0 * s4;
    const double D2 = 0.5 * (2.0 * s - 9.0 * s2 + 12.0 * s3 - 5.0 * s4), D3 = 0.5 * (3.0 * s2 - 8.0 * s3 + 5.0 * s4);
    const double D4 = -12.0 * s2 + 28.0 * s3 - 15.0 * s4;
    return D0 * (p0 - p1) / h_ + (D1 * v0 + D4 * v1) + h_ * (D2 * a0 + D3 * a1);  // D5 = −D0
  }
  const double H0 = 1.0 - 10.0 * s3 + 15.0 * s4 - 6.0 * s5, H1 = s - 6.0 * s3 + 8.0 * s4 - 3.0 * s5;
  const double H2 = 0.5 * (s2 - 3.0 * s3 + 3.0 * s4 - s5), H3 = 0.5 * (s3 - 2.0 * s4 + s5);
  const double H4 = -4.0 * s3 + 7.0 * s4 - 3.0 * s5;
  return H0 * p0 + (1.0 - H0) * p1 + h_ * (H1 * v0 + H4 * v1) + h_ * h_ * (H2 * a0 + H3 * a1);  // H5 = 1 − H0
}

double OptimalPlan::hub_angle(double t) const {
  if (!(t > 0.0)) return p_.front();
  if (t >= T_) return p_.back();
  const int k = interval(t);
  return hermite(t, p_[k], v_[k], a_[k], p_[k + 1], v_[k + 1], a_[k + 1], false);
}

double OptimalPlan::hub_rate(double t) const {
  if (!(t > 0.0) || t >= T_) return 0.0;
  const int k = interval(t);
  return hermite(t, p_[k], v_[k], a_[k], p_[k + 1], v_[k + 1], a_[k + 1], true);
}

double OptimalPlan::coordinate(double t, int i, bool rate) const {
  const int nq = static_cast<int>(model_.hub.size()), N = static_cast<int>(tau_.size()) - 1;
  if (i < 0 || i >= nq) throw InputError("OptimalPlan::coordinate: index " + std::to_string(i) + " out of range");
  if (!(t > 0.0)) return rate ? 0.0 : x_(i, 0);
  if (t >= T_) return rate ? 0.0 : x_(i, N);
  const int k = interval(t);
  return hermite(t, x_(i, k), x_(nq + i, k), qdd_(i, k), x_(i, k + 1), x_(nq + i, k + 1), qdd_(i, k + 1), rate);
}

double OptimalPlan::peak_torque() const {
  double m = 0.0;
  for (double t : tau_) m = std::max(m, std::abs(t));
  return m;
}

double OptimalPlan::energy() const {
  return foh_energy(tau_.data(), static_cast<int>(tau_.size()) - 1, h_);
}

// ---- the solve ---------------------------------------------------------------------------------------------

OptimalPlan optimal_plan(const OneLinkPlant& plant, const OptimalOptions& o) {
  check_options(o);
  const auto start = std::chrono::steady_clock::now();
  const LinearPlanningModel model = linear_planning_model(plant);
  const int N = o.intervals, nq = plant.dofs(), nx = 2 * nq;
  const bool min_time = o.objective == OptimalObjective::MinimumTime;

  // Warm start: the smooth bang-bang torque at the nodes (else a rigid quintic rest-to-rest profile).
  const std::unique_ptr<FlatOutputPlan> sbb = smooth_bang_bang(plant.arm(), o, plant.basis(0).size());
  double T0 = o.duration;
  if (min_time) {  // the rigid quintic's peak acceleration is 5.7735 Δθ/T²
    T0 = sbb ? sbb->duration() : std::sqrt(5.7735 * model.J * std::abs(o.displacement) / o.tau_max);
  }
  const double h0 = T0 / N;
  Eigen::VectorXd u(N + 1);
  for (int k = 0; k <= N; ++k) {
    const double t = k * h0;
    if (sbb) {
      u(k) = sbb->torque(t);
    } else {
      const double s = t / T0;
      u(k) = model.J * o.displacement * (60.0 * s - 180.0 * s * s + 120.0 * s * s * s) / (T0 * T0);
    }
    if (o.tau_max > 0.0) u(k) = std::clamp(u(k), -o.tau_max, o.tau_max);
  }
  const Flow f0 = make_flow(model.A, model.b, h0, false);
  Eigen::MatrixXd x(nx, N + 1);
  x.col(0).setZero();
  for (int k = 0; k < N; ++k) x.col(k + 1) = f0.Phi * x.col(k) + f0.G0 * u(k) + f0.G1 * u(k + 1);
  Eigen::VectorXd x_end = Eigen::VectorXd::Zero(nx);
  x_end(0) = o.displacement;

  // Scaling: x = S x̃, τ = σ ũ with the warm start's magnitudes (floored so that no state is left unscaled).
  Eigen::VectorXd S = x.cwiseAbs().rowwise().maxCoeff().cwiseMax(x_end.cwiseAbs());
  for (int part = 0; part < 2; ++part) {
    auto seg = S.segment(part * nq, nq);
    const double top = seg.maxCoeff();
    for (int i = 0; i < nq; ++i) seg(i) = std::max(seg(i), top > 0.0 ? 1e-6 * top : 1.0);
  }
  const double su = o.tau_max > 0.0 ? o.tau_max : std::max(u.cwiseAbs().maxCoeff(), 1e-300);
  Problem p;
  p.objective = o.objective;
  p.N = N;
  p.nx = nx;
  p.A = S.cwiseInverse().asDiagonal() * model.A * S.asDiagonal();
  p.b = S.cwiseInverse().asDiagonal() * model.b * su;
  p.x_end = x_end.cwiseQuotient(S);
  p.umax = o.tau_max > 0.0 ? o.tau_max / su : kInf;
  p.T_fixed = min_time ? 0.0 : o.duration;
  const double T_rigid = 2.0 * std::sqrt(model.J * std::abs(o.displacement) / std::max(o.tau_max, 1e-300));
  p.T_lo = 0.5 * T_rigid;  // (13) bounds the flexible arm too (J θ̈ = τ for the centre-of-mass angle)
  p.T_hi = 10.0 * std::max(T0, T_rigid);
  p.x0 = S.cwiseInverse().asDiagonal() * x;
  p.u0 = u / su;
  p.T0 = T0;

  OptimalSolveInfo info;
  info.solver = solver_name(o);
  switch (o.objective) {
    case OptimalObjective::MinimumTime: info.warm_start_objective = T0; break;
    case OptimalObjective::MinimumPeak:
      info.warm_start_objective = sbb ? sbb->peak_torque() : u.cwiseAbs().maxCoeff();
      break;
    case OptimalObjective::MinimumEnergy: info.warm_start_objective = foh_energy(u.data(), N, h0); break;
  }

  const Solved s = o.solver == OptimalSolver::Ipopt ? solve_ipopt(p, o) : solve_nlopt(p, o);
  info.status = s.status;
  info.iterations = s.iterations;
  const std::string what = std::string("optimal planner (") + to_string(o.objective) + ", " + std::to_string(N) +
                           " intervals): " + info.solver + " ended with " + s.status + " after " +
                           std::to_string(s.iterations) + (o.solver == OptimalSolver::Ipopt ? " iterations" : " evaluations");
  std::string hint;
  if (o.tau_max > 0.0 && !min_time) {
    hint = "; with |tau| <= " + format_number(o.tau_max, 5) + " N m the rigid body alone needs T >= " + format_number(T_rigid, 5) +
           " s (13), and T = " + format_number(o.duration, 5) + " s was asked";
  }
  if (s.infeasible) throw InputError(what + ": the problem is infeasible" + hint);
  if (s.converged && o.solver != OptimalSolver::Ipopt && s.u.size() == N + 1 && s.u.allFinite()) {
    // NLopt converges to the least violation when the constraints cannot be met
    const Flow fc = make_flow(p.A, p.b, s.T / N, false);
    Eigen::VectorXd xe = Eigen::VectorXd::Zero(nx);
    for (int k = 0; k < N; ++k) xe = fc.Phi * xe + fc.G0 * s.u(k) + fc.G1 * s.u(k + 1);
    const double off = (xe - p.x_end).cwiseAbs().maxCoeff();
    if (!(off < 1e-5))
      throw InputError(what + ": the end constraints cannot be met (off by " + format_number(off, 5) +
                       " of the warm start's state magnitudes): the problem looks infeasible" + hint);
  }
  if (s.u.size() != N + 1 || !s.u.allFinite() || !(s.T > 0.0))
    throw OptimizationError(what + ": no solution" + hint, s.status);

  // The torque at the nodes, the states of the exact discrete model from rest, and how well they end at rest.
  std::vector<double> tau(N + 1);
  for (int k = 0; k <= N; ++k) tau[k] = su * s.u(k);
  const double h = s.T / N;
  const Flow f = make_flow(model.A, model.b, h, false);
  x.col(0).setZero();
  for (int k = 0; k < N; ++k) x.col(k + 1) = f.Phi * x.col(k) + f.G0 * tau[k] + f.G1 * tau[k + 1];
  info.end_state_error = (x.col(N) - x_end).cwiseQuotient(S).cwiseAbs().maxCoeff();
  if (!s.converged || !(info.end_state_error < 1e-5))
    throw OptimizationError(what + " (end state off by " + format_number(info.end_state_error, 5) +
                                " of the warm start's state magnitudes)" + hint,
                            s.status);
  switch (o.objective) {
    case OptimalObjective::MinimumTime: info.objective = s.T; break;
    case OptimalObjective::MinimumPeak:
      for (double t : tau) info.objective = std::max(info.objective, std::abs(t));
      break;
    case OptimalObjective::MinimumEnergy: info.objective = foh_energy(tau.data(), N, h); break;
  }
  info.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return OptimalPlan(model, s.T, std::move(tau), std::move(x), o, std::move(info));
}

}  // namespace flexlink
