#pragma once
/// \file tip_regulation.hpp
/// End-effector regulation under gravity, seed 000 sect. 6.3.1 remark (6.98): the hub angles θ_d that put the tip of
/// the statically deflected arm at p_d, k(θ_d, δ_s(θ_d)) = p_d with δ_s the static deflection (−K⁻¹g_δ(θ_d) for
/// hub-frame bases; static_equilibrium in general), then the joint PD with gravity compensation (6.85)-(6.86) to θ_d.
/// θ_d by Newton's method on the two tip coordinates (two joints), from the rigid arm's inverse kinematics on the
/// chosen elbow branch; for one joint the tip is turned toward p_d (its distance is the arm's).

#include <memory>

#include "flexlink/control/joint_pd.hpp"

namespace flexlink {

struct TipRegulationGains {
  Eigen::Vector2d tip = Eigen::Vector2d::Zero();  //!< p_d [m] in the base frame
  std::vector<double> kp, kd;  //!< the joint PD's gains [N m/rad], [N m s/rad]
  double rate = 0.0;           //!< [Hz]; 0 = continuous
  bool elbow_positive = true;  //!< two joints: the branch with θ₂ > 0 of the rigid inverse kinematics
};

class TipRegulation final : public Controller {
 public:
  explicit TipRegulation(TipRegulationGains gains);
  std::string name() const override { return "tip_regulation"; }
  double rate() const override { return gains_.rate; }
  ControllerReads reads() const override;
  //! Solves (6.98) for θ_d (to 1e-12 m); InputError naming the controller for more than two joints, an unreachable
  //! p_d or no convergence.
  void reset(const Plant& plant) override;
  void update(const Measurement& m, Eigen::Ref<Eigen::VectorXd> tau) override { pd_->update(m, tau); }
  std::unique_ptr<Controller> clone() const override;
  std::string describe() const override;
  const Eigen::VectorXd& joint_setpoint() const { return theta_d_; }  //!< θ_d of the last reset()

 private:
  TipRegulationGains gains_;
  Eigen::VectorXd theta_d_;
  std::unique_ptr<JointPd> pd_;
};

}  // namespace flexlink
