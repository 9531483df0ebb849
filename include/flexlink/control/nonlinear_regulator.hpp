#pragma once
/// \file nonlinear_regulator.hpp
/// Output regulation of the flexible arm, seed 000 sect. 6.5.2 (6.143)-(6.149): the output y = θ + C δ (6.143)
/// (joint angles, C = 0, or the tip angles θ_i + φ_i(ℓ_i)ᵀδ_i/ℓ_i) tracks the periodic y_d(t) of an exosystem
/// (6.144) (control/exosystem.hpp) along the bounded reference state (θ_d, δ_d) = (y_d − Cπ, π):
///   u = u_d + F(x − x_d)                                                                            (6.149)
/// with u_d the joint rows of the equations of motion on the reference (6.148) and F stabilising the linearised arm.
///
/// π solves the flexible rows of the equations of motion along y_d, (6.147) — the rows that do not see u, N(H q̈ +
/// c + g + D q̇ + K q) = 0 with N Bᵀ = 0; for hub-frame bases exactly the δ rows of (6.146). π is a polynomial of
/// degree p in the exosystem state w; on the exosystem's orbit that is a trigonometric polynomial of order p·N in t,
/// and the polynomial identity principle (every monomial's coefficient of the residual vanishes) is then: every
/// harmonic up to p·N of the residual vanishes. That harmonic balance is solved by Newton's method on the Fourier
/// coefficients of δ_d, with the residual collocated at 2pN + 1 equispaced times (exact for a trigonometric
/// residual of that order) and its Jacobian from the linearised rows at each time. For a linear model (one link,
/// hub-frame or free-free modes) p = 1 is exact and Newton converges in one step; for the nonlinear multilink model
/// the residual left between the collocation times is reported (residual()). The solution exists and is unique
/// when no zero of the output lies at ±jkω₀ (the zero dynamics is hyperbolic for damped links): its value at
/// t = 0 is the unique bounded initial state of sect. 6.5.1's inversion for the same y_d.

#include <Eigen/Core>
#include <Eigen/LU>
#include <memory>
#include <string>
#include <vector>

#include "flexlink/control/controller.hpp"
#include "flexlink/control/exosystem.hpp"

namespace flexlink {

enum class RegulatorOutput { Joints, Tip };
enum class RegulatorFeedback { JointPd, Lqr };

//! π of (6.147) solved along the exosystem: δ_d(t) = X (1, cos ω₀t, sin ω₀t, …, cos Kω₀t, sin Kω₀t)ᵀ.
class RegulatorReference {
 public:
  //! Solves (6.147) on `model` (which may differ from the arm it is run on). `degree` p ∈ [1, 8]; InputError for an
  //! exosystem whose outputs are not the joints, a C with C_θ ≠ I, a zero at a harmonic (singular Jacobian) or no
  //! convergence in 30 Newton steps.
  RegulatorReference(const Plant& model, Exosystem exo, RegulatorOutput output, int degree = 1);
  const Exosystem& exosystem() const { return exo_; }
  int degree() const { return degree_; }
  int harmonics() const { return K_; }          //!< K = p·N
  const Eigen::MatrixXd& output_matrix() const { return C_; }  //!< C of y = C q (joints × dofs)
  const Eigen::MatrixXd& coefficients() const { return X_; }   //!< X (deflections × (2K + 1))
  int newton_steps() const { return steps_; }
  //! max |N f| of (6.147) over 8× the collocation times, and the scale |N K q_d| + |N H q̈_d| it is relative to.
  double residual() const { return residual_; }
  double residual_scale() const { return scale_; }
  //! The reference state q_d, q̇_d, q̈_d at t (dofs each). Does not allocate.
  void state(double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd, Eigen::Ref<Eigen::VectorXd> qdd) const;

 private:
  void deflection(double t, Eigen::Ref<Eigen::VectorXd> d, Eigen::Ref<Eigen::VectorXd> dd,
                  Eigen::Ref<Eigen::VectorXd> ddd) const;
  Exosystem exo_;
  int degree_ = 1, K_ = 0, joints_ = 0, dofs_ = 0, steps_ = 0;
  Eigen::MatrixXd C_, X_;
  double residual_ = 0.0, scale_ = 0.0;
};

struct NonlinearRegulatorGains {
  std::shared_ptr<const RegulatorReference> reference;  //!< required
  RegulatorFeedback feedback = RegulatorFeedback::JointPd;
  std::vector<double> kp, kd;            //!< JointPd: F on the hub angles [N m/rad], [N m s/rad] (joint sensors only)
  Eigen::VectorXd q_weight, r_weight;    //!< Lqr: diagonals of Q (2 × dofs) and R (joints), on linearize() about the
                                         //!< static equilibrium at the mean of θ_d (full state)
  double rate = 0.0;                     //!< [Hz]; 0 = continuous
  std::shared_ptr<const Plant> model;    //!< the law's model for u_d (null: the plant it is reset on)
};

class NonlinearRegulator final : public Controller {
 public:
  explicit NonlinearRegulator(NonlinearRegulatorGains gains);  //!< InputError "controller 'nonlinear_regulator': …"
  std::string name() const override { return "nonlinear_regulator"; }
  double rate() const override { return gains_.rate; }
  ControllerReads reads() const override;
  void reset(const Plant& plant) override;
  void update(const Measurement& m, Eigen::Ref<Eigen::VectorXd> tau) override;
  std::unique_ptr<Controller> clone() const override { return std::make_unique<NonlinearRegulator>(*this); }
  std::string describe() const override;
  const RegulatorReference& reference() const { return *gains_.reference; }
  const Eigen::MatrixXd& feedback_gain() const { return F_; }  //!< Lqr: F (joints × 2 dofs) of the last reset()
  //! u_d of (6.148) at t on the law's model (joints). Allocates: for tests and tables.
  Eigen::VectorXd feedforward(double t) const;

 private:
  void nominal_torque(double t) const;  // fills qd_, qdot_d_, qddot_d_, ud_
  NonlinearRegulatorGains gains_;
  const Plant* model_ = nullptr;
  WorkspaceHandle ws_;  // the model evaluated in a workspace of this controller's own
  Eigen::VectorXd kp_, kd_;
  Eigen::MatrixXd F_, Bt_inv_;  // Bt_inv_: (B_θᵀ)⁻¹
  mutable Eigen::VectorXd q_d_, qdot_d_, qddot_d_, ud_, zero_, a0_, f_, x_;
  mutable Eigen::MatrixXd H_;
};

}  // namespace flexlink
