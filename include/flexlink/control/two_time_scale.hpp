#pragma once
/// \file two_time_scale.hpp
/// Composite two-time-scale control, seed 000 sect. 6.4.2 (6.123)-(6.134). With K = K_m K̄ (K_m the smallest
/// stiffness, ε² = 1/K_m) the arm is a singularly perturbed system (6.127)-(6.128); u = u_s + u_f (6.134):
///   slow: inverse dynamics of the equivalent rigid arm (6.132), u_s = H_θθ(θ, 0) a + c_θ(θ, 0, θ̇, 0) + g_θ(θ, 0),
///         a = θ̈_d + K_D(θ̇_d − θ̇) + K_P(θ_d − θ);
///   fast: the boundary layer (6.133), written in t and δ (z = Kδ, τ = t/ε): δ̈_f = −M_δδK δ_f + M_θδᵀ u_f, stabilised
///         by u_f = F_f (δ − δ_s, δ̇) with F_f by pole placement at one design configuration (the set point or the
///         reference's end, δ = 0) — the fast system is slowly time-varying; fast_pole_scan() shows how its closed-loop
///         poles move over the workspace. δ_s = K⁻¹z_s on the slow manifold (6.129),
///         z_s = M_δδ⁻¹M_θδᵀ(u_s − c_θ − g_θ) − c_δ − g_δ (all at δ = 0; u_f(0, 0) = 0 there, as (6.134) requires),
///         evaluated along the reference (θ_d, θ̇_d, θ̈_d), not the measured state: see update().
/// c and g at δ = 0 come from the plant's forward dynamics at zero torque (b = −H q̈₀), joint friction included. The
/// seed's (6.133) drops the O(ε²) damping D; so does the design. Hub-frame bases (B_δ = 0) only.

#include <Eigen/Cholesky>
#include <vector>

#include "flexlink/control/controller.hpp"
#include "flexlink/control/reference.hpp"
#include "flexlink/table.hpp"

namespace flexlink {

struct TwoTimeScaleGains {
  std::vector<double> kp, kd;   //!< slow gains of a [1/s²], [1/s]: one per joint or one for all
  std::vector<double> setpoint; //!< θ_d without a reference
  JointReference reference;     //!< θ_d(t) (overrides setpoint)
  Eigen::VectorXd design_theta; //!< the configuration the fast gains are placed at (empty: setpoint / reference end)
  Eigen::VectorXcd fast_poles;  //!< 2 × deflection coordinates; empty: each open-loop fast pair ±jω at ω(−ζ ± j√(1−ζ²))
  double fast_damping = 0.7;    //!< ζ of the default fast poles
  bool fast_control = true;     //!< false: the slow control alone (u_f = 0), to see what the fast part adds
  //! Output feedback for the fast part: δ̇ is not measured but the backward difference (δ_k − δ_{k−1})·rate of the
  //! deflections (e.g. from strain gauges) stands for it (0 at the first sample); needs rate > 0.
  bool fast_rate_from_deflection = false;
  double rate = 0.0;            //!< [Hz]; 0 = continuous
};

class TwoTimeScale final : public Controller {
 public:
  explicit TwoTimeScale(TwoTimeScaleGains gains);  //!< InputError "controller 'two_time_scale': …"
  std::string name() const override { return "two_time_scale"; }
  double rate() const override { return gains_.rate; }
  ControllerReads reads() const override;
  //! K_m, ε, the fast design; InputError for a pinned basis (B_δ ≠ 0), no modes, or an uncontrollable fast pair.
  void reset(const Plant& plant) override;
  void update(const Measurement& m, Eigen::Ref<Eigen::VectorXd> tau) override;
  std::unique_ptr<Controller> clone() const override { return std::make_unique<TwoTimeScale>(*this); }
  std::string describe() const override;

  double epsilon() const { return epsilon_; }                          //!< ε = 1/√K_m
  const Eigen::MatrixXd& fast_gain() const { return F_f_; }            //!< F_f (joints × 2 n_e)
  const Eigen::MatrixXd& fast_A() const { return A_f_; }               //!< A_f of (6.133) at the design point (t, δ)
  const Eigen::MatrixXd& fast_B() const { return B_f_; }               //!< B_f
  const Eigen::VectorXcd& fast_poles() const { return fast_poles_; }  //!< eig(A_f + B_f F_f)

 private:
  TwoTimeScaleGains gains_;
  const Plant* plant_ = nullptr;
  WorkspaceHandle ws_;  // the plant evaluated in a workspace of this controller's own
  double epsilon_ = 0.0;
  Eigen::MatrixXd K_, F_f_, A_f_, B_f_, H_, M_;
  Eigen::VectorXcd fast_poles_;
  Eigen::LLT<Eigen::MatrixXd> h_llt_, mdd_llt_, k_llt_;
  Eigen::VectorXd kp_, kd_, setpoint_, th_d_, thd_d_, thdd_d_, q0_, qd0_, zero_u_, qdd0_, b_, a_, u_s_, z_s_, x_f_, u_f_, w_,
      previous_delta_;
  bool first_sample_ = true;
};

//! The fast subsystem's closed-loop poles eig(A_f(θ) + B_f(θ) F_f) over a grid of joint angles (`points` per joint
//! over a full turn; joint 1 is irrelevant for a planar arm without gravity but scanned all the same): columns
//! theta1…, then re_k, im_k for each pole sorted by imaginary part, one row per configuration (seed 001 Fig. 4 in
//! free motion). F_f from TwoTimeScale::fast_gain().
CsvTable fast_pole_scan(const Plant& plant, const Eigen::MatrixXd& fast_gain, int points);

//! A_f, B_f of (6.133) in (t, δ) at configuration q (δ = 0 is the seed's): A_f = [0 I; −M_δδK 0], B_f = [0; M_θδᵀ].
void fast_subsystem(const Plant& plant, const Eigen::VectorXd& q, Eigen::MatrixXd& A_f, Eigen::MatrixXd& B_f);

}  // namespace flexlink
