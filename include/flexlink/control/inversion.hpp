#pragma once
/// \file inversion.hpp
/// Joint tracking by input-output inversion, seed 000 sect. 6.4.1.
///
/// `Inversion` (6.104)-(6.110), full state: with the output y = C q (the joint angles, or for one link the tip angle
/// θ + φ(ℓ)ᵀδ/ℓ) of relative degree two, ÿ = C q̈ and q̈ = q̈₀(q, q̇) + G(q) u is affine in u (q̈₀ the accelerations
/// at zero torque, G = H⁻¹Bᵀ), so ÿ = u₀ is imposed by u = (C G)⁻¹ (u₀ − C q̈₀), with
///   u₀ = ÿ_d + K_D (ẏ_d − ẏ) + K_P (y_d − y)                                                            (6.110)
/// For joint outputs and hub-frame bases this is (6.107): C G = M_θθ = (H_θθ − H_θδH_δδ⁻¹H_θδᵀ)⁻¹ (6.131) and
/// −(C G)⁻¹C q̈₀ = c_θ + g_θ − H_θδH_δδ⁻¹(c_δ + g_δ + Dδ̇ + Kδ). (6.107) as extracted reads "… (c_δ + g_δ + Dδ̇) + Kδ":
/// the Kδ belongs inside the bracket, as (6.104)-(6.105) give it. Evaluated through the plant's own forward dynamics
/// (joints + 1 calls per update), so joint friction is inverted too and pinned bases (whose hub angle is
/// θ + φ'(0)ᵀδ) work unchanged. The zero dynamics (6.111) is the rest: stable for joint outputs (Lemma 6.1), unstable
/// for the tip output of a non-minimum-phase link (its eigenvalues are the tip transfer function's zeros).
///
/// `InversionFeedforward` (6.117)-(6.122), joint measurements only: u = u_d(t) + K_P(t)(θ_d − θ) + K_D(t)(θ̇_d − θ̇)
/// along a nominal (θ_d, δ_d, u_d) computed off line by integrating (6.117) from rest (inversion_nominal(),
/// sim/nominal.hpp), with scheduled gains K_P(t) = S(q_d(t)) K_P, K_D(t) = S(q_d(t)) K_D, S = H_θθ − H_θδH_δδ⁻¹H_θδᵀ
/// (6.120)-(6.121), or constant ones (6.122) frozen at the nominal's first sample. (6.119) as extracted ends
/// "… + c_δ) + g_δ(θ_d) + Kδ_d + Dδ̇_d": again all inside the bracket; the nominal's u_d is the inversion torque
/// itself, so no separate formula is needed.

#include <Eigen/Core>
#include <Eigen/LU>
#include <memory>
#include <vector>

#include "flexlink/control/controller.hpp"
#include "flexlink/control/reference.hpp"

namespace flexlink {

enum class InversionOutput { Joints, Tip };

struct InversionGains {
  std::vector<double> kp;        //!< K_P of (6.110) [1/s²]: one per joint or one for all
  std::vector<double> kd;        //!< K_D of (6.110) [1/s]
  std::vector<double> setpoint;  //!< y_d without a reference: one per joint, one for all, or none (zeros)
  JointReference reference;      //!< y_d(t), ẏ_d(t), ÿ_d(t) (overrides setpoint)
  InversionOutput output = InversionOutput::Joints;  //!< Tip: one link only
  double rate = 0.0;             //!< [Hz]; 0 = continuous
  std::shared_ptr<const Plant> model;  //!< the law's model; null: the plant it is reset on (the exact model)
};

class Inversion final : public Controller {
 public:
  explicit Inversion(InversionGains gains);  //!< InputError "controller 'inversion': …" for a bad rate
  std::string name() const override { return "inversion"; }
  double rate() const override { return gains_.rate; }
  ControllerReads reads() const override;
  void reset(const Plant& plant) override;  //!< sizes the gains; C of the output; InputError for a tip output on n > 1
  void update(const Measurement& m, Eigen::Ref<Eigen::VectorXd> tau) override;
  std::unique_ptr<Controller> clone() const override { return std::make_unique<Inversion>(*this); }
  std::string describe() const override;
  const Eigen::MatrixXd& output_matrix() const { return C_; }  //!< C of y = C q

 private:
  InversionGains gains_;
  const Plant* model_ = nullptr;
  WorkspaceHandle ws_;  // the model evaluated in a workspace of this controller's own
  Eigen::MatrixXd C_, G_, CG_;
  Eigen::VectorXd kp_, kd_, setpoint_, y_d_, yd_d_, ydd_d_, y_, ydot_, qdd0_, qdd_, unit_, u0_;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_;
};

//! The nominal motion of (6.117)-(6.119) sampled at t_k = k/rate, k = 0 … samples − 1.
struct InversionNominal {
  double rate = 0.0;          //!< [Hz]
  Eigen::MatrixXd theta, theta_rate;  //!< θ_d, θ̇_d (samples × joints)
  Eigen::MatrixXd q;          //!< (θ_d, δ_d) (samples × dofs)
  Eigen::MatrixXd u;          //!< u_d held from t_k (samples × joints): the nominal torque at t_k + T/2
  std::vector<Eigen::MatrixXd> S;  //!< H_θθ − H_θδH_δδ⁻¹H_θδᵀ at q_d (joints × joints each), for (6.120)-(6.121)
};

struct InversionFeedforwardGains {
  std::vector<double> kp, kd;  //!< K_P [1/s²], K_D [1/s] of (6.110), scaled by S into torque gains
  bool scheduled = true;       //!< (6.120)-(6.121); false: constant (6.122), S of the first sample
  std::shared_ptr<const InversionNominal> nominal;  //!< required; its rate is the controller's
};

class InversionFeedforward final : public Controller {
 public:
  //! InputError "controller 'inversion_feedforward': …" without a nominal or with a non-positive rate.
  explicit InversionFeedforward(InversionFeedforwardGains gains);
  std::string name() const override { return "inversion_feedforward"; }
  double rate() const override { return gains_.nominal->rate; }
  ControllerReads reads() const override;  //!< joint angles and rates only
  void reset(const Plant& plant) override;
  //! Past the nominal's last sample its last values are held.
  void update(const Measurement& m, Eigen::Ref<Eigen::VectorXd> tau) override;
  std::unique_ptr<Controller> clone() const override { return std::make_unique<InversionFeedforward>(*this); }
  std::string describe() const override;

 private:
  InversionFeedforwardGains gains_;
  Eigen::VectorXd kp_, kd_, e_;
};

}  // namespace flexlink
