#pragma once
/// \file joint_pd.hpp
/// The joint PD with optional gravity compensation, (6.85)-(6.86):
///   τ_j = K_P,j (θ_d,j − θ_j) + K_D,j (θ̇_d,j − θ̇_j) + u_d,j,   u_d = g_θ(θ_d, δ_d), K δ_d + g_δ(θ_d, δ_d) = 0,
/// on each joint's encoder reading; continuous, or sampled at `rate` with zero-order hold, where the rate can
/// be the encoder's backward difference (θ_k − θ_{k−1})·rate (0 at the first sample), as a digital controller
/// gets it. With a reference (a planned motion) θ_d(t), θ̇_d(t) move; without one θ̇_d = 0.

#include <functional>

#include "flexlink/control/controller.hpp"

namespace flexlink {

struct JointPdGains {
  std::vector<double> kp;        //!< K_P [N m/rad]: one per joint, or one for all
  std::vector<double> kd;        //!< K_D [N m s/rad]: one per joint, or one for all
  std::vector<double> setpoint;  //!< θ_d [rad]: one per joint, one for all, or none (zeros)
  double rate = 0.0;             //!< sampling rate [Hz]; 0 = continuous-time law
  bool gravity_compensation = false;  //!< add u_d of (6.86) at the set point (needs a constant set point)
  bool backward_difference = false;   //!< sampled only: the rate from two encoder readings, not the true rate
  //! Optional moving reference (θ_d(t), θ̇_d(t)), written into two vectors of joints() entries.
  std::function<void(double, Eigen::Ref<Eigen::VectorXd>, Eigen::Ref<Eigen::VectorXd>)> reference;
};

class JointPd final : public Controller {
 public:
  //! InputError "controller 'joint_pd': …" for a negative or non-finite rate, backward_difference without a
  //! rate, or gravity compensation with a reference.
  explicit JointPd(JointPdGains gains);
  std::string name() const override { return "joint_pd"; }
  double rate() const override { return gains_.rate; }
  ControllerReads reads() const override;
  void reset(const Plant& plant) override;  //!< sizes the gains to the joints; computes u_d
  void update(const Measurement& m, Eigen::Ref<Eigen::VectorXd> tau) override;
  std::unique_ptr<Controller> clone() const override { return std::make_unique<JointPd>(*this); }
  std::string describe() const override;
  const JointPdGains& gains() const { return gains_; }
  //! u_d of (6.86) found by the last reset() (zeros without gravity compensation).
  const Eigen::VectorXd& gravity_torque() const { return u_gravity_; }

 private:
  JointPdGains gains_;
  Eigen::VectorXd kp_, kd_, setpoint_, u_gravity_, ref_theta_, ref_rate_, previous_angle_;
  bool first_sample_ = true;
};

//! The sufficient condition (6.87) of Theorem 6.1 for PD + gravity compensation: λ_min(diag(K_P, K)) > α with α
//! of (6.83), the bound on ‖∂g/∂q‖. α is evaluated, not proven: the largest spectral norm of the analytic ∂g/∂q over
//! a grid of joint angles (24 per joint, each over a full turn, for up to two joints; 2000 seeded random
//! configurations beyond), each at δ = 0 and at the static deflection there (static_equilibrium) — the bound holds
//! for deflections up to the static ones. K is the elastic stiffness of the δδ block.
struct PdStability {
  double alpha = 0.0;         //!< α of (6.83) [N m/rad]
  double kp_min = 0.0;        //!< λ_min(K_P)
  double k_min = 0.0;         //!< λ_min(K) (δδ block; +inf without modes)
  bool holds() const { return kp_min > alpha && k_min > alpha; }  //!< (6.87)
};
PdStability pd_stability(const Plant& plant, const std::vector<double>& kp);

}  // namespace flexlink
