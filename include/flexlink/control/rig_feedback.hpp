#pragma once
/// \file rig_feedback.hpp
/// A rig's joint-level state feedback as vendors ship it (Quanser 2DSFL's per-stage LQR, the SRV02 P and full-state
/// loops): for each joint j
///   u_j = −K_j (x_j − x_ref,j),   x_j = (θ_j, α_j, θ̇_j, α̇_j),   x_ref,j = (θ_ref,j, 0, 0, 0)
/// with θ_j the joint encoder, α_j a named sensor channel (a strain-gauge deflection sensor; none: α ≡ 0, the P or
/// rigid-arm loops) and the rates their filtered derivatives ω² s/(s² + 2ζωs + ω²) (the Quanser default: 40 Hz,
/// ζ = 0.9), discretised by Tustin's rule (bilinear, with feedthrough: the rate at t_k sees the reading at t_k), as the
/// rig's own discrete blocks are: fed the 2026 Quanser run's θ, α (../shared/data/real/quanser-2dsfl) the law
/// reproduces its logged current command to 2.1 % (stage 1) and 3.1 % (stage 2) RMS, against 8.5 % and 3.5 % with a
/// zero-order-hold discretisation. The output is the joint's command — on a real rig a motor current or voltage
/// (joints[j].motor), so K is in A or V per rad and per rad/s.

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "flexlink/control/controller.hpp"
#include "flexlink/control/reference.hpp"

namespace flexlink {

struct RigFeedbackGains {
  std::vector<Eigen::Vector4d> K;       //!< per joint, on (θ, α, θ̇, α̇)
  std::vector<std::string> deflection;  //!< per joint the channel of α ("" or empty list: α ≡ 0)
  double filter_frequency = 40.0;       //!< [Hz] of the derivative filters
  double filter_damping = 0.9;
  double rate = 0.0;                    //!< [Hz], > 0: the law is sampled
  std::vector<double> setpoint;         //!< θ_ref without a reference (one per joint or one for all)
  JointReference reference;             //!< θ_ref(t) (overrides the setpoint), e.g. a recording's reference column
};

class RigFeedback final : public Controller {
 public:
  explicit RigFeedback(RigFeedbackGains gains);  //!< InputError "controller 'rig_feedback': …"
  std::string name() const override { return "rig_feedback"; }
  double rate() const override { return gains_.rate; }
  ControllerReads reads() const override;
  void reset(const Plant& plant) override;
  void update(const Measurement& m, Eigen::Ref<Eigen::VectorXd> tau) override;
  std::unique_ptr<Controller> clone() const override { return std::make_unique<RigFeedback>(*this); }
  std::string describe() const override;

 private:
  RigFeedbackGains gains_;
  Eigen::Matrix2d phi_;                 // Tustin: z_{k+1} = Φ z_k + Γ u_k, rate_k = c z_k + d u_k
  Eigen::Vector2d gamma_, c_, ss_;      // ss_: the state at rest per unit reading
  double d_ = 0.0;
  Eigen::MatrixXd z_theta_, z_alpha_;  // filter states per joint (2 × joints)
  std::vector<int> alpha_channel_;     // index into Measurement::sensors, −1: none
  Eigen::VectorXd setpoint_, ref_, ref_rate_, ref_acc_;
  bool started_ = false;
};

}  // namespace flexlink
