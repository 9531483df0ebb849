#pragma once
/// \file force_position.hpp
/// Rocco-Book's two-time-scale force/position control (seed 001 sect. 4, (15)-(23)), sampled:
///   u = τ̄ + u_f                                                     (sect. 4.4; B̄_rᵀ = I for joint torques)
///   τ̄ = K_P(q^M − q_r) + K_D(q̇^M − q̇_r) + ḡ_r(q_r) + Ā_rᵀ(q_r) u^F   (16), with (17) q_dr = q^M + q^F and (19)-(20):
/// the filter (19) K_P q^F + K_D q̇^F = v^F is the PD's exact inverse, so q^F enters τ̄ as v^F = Ā_rᵀu^F itself — the
/// appendix's form, used here. ḡ_r = g_r(q_r, 0), Ā_r = ∂Φ/∂q_r at (q_r, 0) for the surfaces of the force loop.
///   u^F = K_I^F ∫(λ̄ − λ_d) dt                                         (21)
/// (21) is printed as K_I^F ∫(λ_d − λ̄); with λ the reaction on the tip (TipConstraint, as in (4)) and v^F = +Ā_rᵀu^F,
/// (22) reads λ̄ = −u^F + γ, so the printed sign would be positive feedback; the appendix's (A.2), ẋ^F = −K_I^F x^F + γ −
/// λ_d, is the sign used here. The loop is then λ̇ ≈ K_I^F(λ_d − λ): first order with its crossover at K_I^F rad/s.
/// Off the surface (measured force 0) the integral is reset and v^F = 0: the force loop disconnects by itself.
///   u_f = F₁ η₁ + F₂ ζ̇,   η₁ = ζ − ζ̄,   ζ = K q_f        (23) in the original time scale: F = [K₁ K₂/ε], η₂ = εζ̇
/// ζ̄ a first-order low pass of ζ at the slow crossover (sect. 4.3's remark), F by multi-input pole placement
/// (Kautsky-Nichols) on the fast system (14) at a design configuration — on the surfaces or free —:
///   d/dt(η₁, ζ̇) = [0 I; −K H_cff 0](η₁, ζ̇) + [0; K G] u_f,   G = the q_f rows of M_c⁻¹ B_cᵀ
/// (H_c = M_c⁻¹, B_cᵀ = TᵀBᵀ; free, T = I), each open-loop frequency ω_i kept with damping `fast_damping`.
/// (14) is the ε → 0 limit, in which the slow PD is frozen. With `fast_model = SlowLoopClosed` the fast law is placed
/// instead on the fast subsystem of the arm linearised under the slow PD (derived here; the seed has no such step):
/// at rest at (q_r, 0), no gravity, M_c z̈ + Tᵀ blkdiag(0, K) T z = TᵀBᵀ(−K_P C T z − K_D C T ż + u_f), C the rows
/// the PD reads; its 2 n_f eigenvalues of largest modulus span an invariant subspace that (ζ, ζ̇) coordinatise, and
/// (A, B) are that subspace's dynamics in them. On RALF this is what lets the fast law repair a PD on the chord
/// angles (free, at the contact configuration: +49 s⁻¹ unstable without u_f, +68 with (14)'s, −5.4 with this one).
/// Position gains: K_P,i = ω_p² M̄_ii, K_D,i = 2ζ_p ω_p M̄_ii (M̄ the rigid inertia H_θθ at the design configuration,
/// q_f = 0), unless given. q̄_r is read from the joint encoders — for pinned bases the hub angles θ + φ'(0)ᵀδ, not the
/// pinned-pinned model's chord angles θ: on RALF a PD on the chord angles is unstable (linearised at the contact
/// configuration, free: max Re +49 s⁻¹), and the fast law, designed as if ū saw only slow variables, does not repair
/// it (+68 s⁻¹); on the encoders the loop is stable (−7.0 s⁻¹; −4.7 s⁻¹ with the fast law). ḡ_r and Ā_r are taken
/// at (encoder angles, q_f = 0). Reads the encoders, the model's q_f and q̇_f (strain gauges on a rig) through the
/// full state, and the contact forces; needs the multilink model.

#include <Eigen/Core>
#include <functional>
#include <vector>

#include "flexlink/control/controller.hpp"
#include "flexlink/model/surface.hpp"

namespace flexlink {

class MultilinkPlant;

struct ForcePositionGains {
  std::vector<double> kp, kd;             //!< K_P [N m/rad], K_D [N m s/rad] per joint; empty: from the bandwidth below
  double position_bandwidth = 30.0;       //!< ω_p [rad/s] of each position loop (sect. 5: 30)
  double position_damping = 0.6;          //!< ζ_p (sect. 5: 0.6)
  std::vector<double> setpoint;           //!< q^M [rad] (constant), one per joint, satisfying (18) on the surfaces
  //! Optional moving q^M(t), q̇^M(t) (e.g. the inverse kinematics of a tip path along the surface).
  std::function<void(double, Eigen::Ref<Eigen::VectorXd>, Eigen::Ref<Eigen::VectorXd>)> motion;
  std::vector<Surface> surfaces;          //!< the constraint directions of the force loop (the host's surfaces, in order)
  std::vector<double> force_setpoint;     //!< λ_d [N], one per surface
  double force_gain = 30.0;               //!< K_I^F [1/s] (sect. 5: 30)
  double force_start = 0.0;               //!< [s] the force loop closes at this time (open before: u^F = 0)
  bool fast = true;                       //!< the fast control (23) on (false: slow control only, Fig. 6)
  double fast_damping = 0.6;              //!< damping of the placed fast poles (sect. 5: 0.6)
  double filter_frequency = 0.0;          //!< ζ̄'s low pass [rad/s]; 0: position_bandwidth (the slow crossover)
  std::vector<double> design;             //!< joint angles of the fast design; empty: setpoint
  bool design_in_contact = true;          //!< design on the surfaces (the constrained fast system) or free
  double rate = 0.0;                      //!< [Hz], required (the law reads the contact force)
  //! The PD on the model's θ (the pinned-pinned chord angles, Rocco-Book's q_r) instead of the encoders — unstable
  //! on RALF without a fast law that sees it (see above): Fig. 6's mechanism.
  bool chord_angles = false;
  //! The model the fast law is placed on: the boundary layer (14) (the seed's) or the fast subsystem under the slow PD.
  enum class FastModel { BoundaryLayer, SlowLoopClosed } fast_model = FastModel::BoundaryLayer;
};

//! The slow PD as the fast subsystem under it sees it (FastModel::SlowLoopClosed): gains per joint, on the encoders
//! or the chord angles.
struct SlowLoop {
  Eigen::VectorXd kp, kd;
  bool chord_angles = false;
};

class ForcePosition final : public Controller {
 public:
  //! InputError "controller 'force_position': …" for a non-positive rate or gains, or mismatched sizes.
  explicit ForcePosition(ForcePositionGains gains);
  std::string name() const override { return "force_position"; }
  double rate() const override { return g_.rate; }
  ControllerReads reads() const override;
  //! Needs the multilink model; designs K_P, K_D and the fast gain at the design configuration.
  void reset(const Plant& plant) override;
  void update(const Measurement& m, Eigen::Ref<Eigen::VectorXd> tau) override;
  std::unique_ptr<Controller> clone() const override { return std::make_unique<ForcePosition>(*this); }
  std::string describe() const override;

  const Eigen::VectorXd& kp() const { return kp_; }
  const Eigen::VectorXd& kd() const { return kd_; }
  //! F = [F₁ F₂] (joints × 2 n_f) of the fast law on (η₁, ζ̇).
  const Eigen::MatrixXd& fast_gain() const { return F_; }
  //! The slow PD as designed (for fast_system() and closed_loop_poles()).
  SlowLoop slow_loop() const { return {kp_, kd_, g_.chord_angles}; }
  //! u^F of the last update.
  const Eigen::VectorXd& force_command() const { return uF_; }

 private:
  ForcePositionGains g_;
  const MultilinkPlant* plant_ = nullptr;
  WorkspaceHandle ws_;  // the plant evaluated in a workspace of this controller's own
  int n_ = 0, nq_ = 0, nf_ = 0;
  Eigen::VectorXd kp_, kd_, lam_d_, qM_, qdM_, q0_, grav_, zeta_, zeta_bar_, zeta_dot_, eta_, xF_, uF_, uf_;
  Eigen::MatrixXd F_, J_, Kff_;
  double alpha_ = 0.0;  // the low pass's step 1 − e^{−ω_f h}
  bool first_ = true;
};

//! The fast system (14) of `plant` at q_r (q_f = 0), free or with the tip on `surfaces` (their dependent joints
//! best conditioned): A (2 n_f square) and B (2 n_f × joints) on the state (ζ − ζ̄, ζ̇) under joint torques. With
//! `slow`, the fast subsystem of the arm under that PD instead (see the file's comment); InputError when its fast
//! and slow eigenvalues do not separate or (ζ, ζ̇) do not coordinatise the fast subspace.
void fast_system(const MultilinkPlant& plant, const Eigen::VectorXd& q_r, const std::vector<Surface>& surfaces,
                 Eigen::MatrixXd& A, Eigen::MatrixXd& B, const SlowLoop* slow = nullptr);

//! The eigenvalues of the arm linearised at rest at (q_r, 0) (no gravity; on `surfaces`, in the partition's
//! independent coordinates) under the slow PD `slow` and the fast law u_f = F (ζ, ζ̇) (F empty: none) — with ζ̄ = 0, so
//! F also acts on the slow deflection, which the running law's low pass keeps out.
Eigen::VectorXcd closed_loop_poles(const MultilinkPlant& plant, const Eigen::VectorXd& q_r,
                                   const std::vector<Surface>& surfaces, const SlowLoop& slow, const Eigen::MatrixXd& F);

//! The largest real part of eig(A + B F) of the fast system over joint configurations: `free` on a grid of
//! `points` angles per joint over [lo_j, hi_j], and on the surfaces at `points` values of the independent joints
//! (the dependent ones solved on them at q_f = 0); {max over free, max over the surfaces}. With `slow`, of the whole
//! linearised closed loop under that PD and F (closed_loop_poles()) instead of (14).
std::pair<double, double> fast_stability_scan(const MultilinkPlant& plant, const Eigen::MatrixXd& F,
                                              const std::vector<Surface>& surfaces, const Eigen::VectorXd& lo,
                                              const Eigen::VectorXd& hi, int points, const SlowLoop* slow = nullptr);

}  // namespace flexlink
