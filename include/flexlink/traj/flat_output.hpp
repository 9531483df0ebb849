#pragma once
/// \file flat_output.hpp
/// Rest-to-rest planning on the flat output of a one-link arm (De Luca-Panzer, seed 003):
/// the model (5)-(6) J θ̈ = τ, δ̈_i + ω_i² δ_i = φ_i'(0) τ, the flat output y = θ + Σ c_i δ_i (7) with c_i
/// of (8) and the map Q of (10), and plans for y_d made of pieces whose acceleration ÿ_d is a polynomial in
/// normalised local time s = (t − t_0)/h ∈ [0, 1] held in Bernstein form. The torque (12) is evaluated in
/// the factored form τ = J Π_j (1 + D²/ω_j²) ÿ_d = J Σ_i e_i(1/ω²) ÿ_d^[2i] (e_i the elementary symmetric
/// polynomials of the 1/ω_j², D = d/dt), and the deformations as the particular solution
/// δ_i = (φ_i'(0) J/ω_i²) Π_{j≠i}(1 + D²/ω_j²) ÿ_d — no Vandermonde solve, no power series in absolute time.
///
/// θ here is seed 003's angle to the instantaneous centre of mass; flexlink's hub angle (q's θ with
/// hub-frame modes) is θ + Σ φ_i'(0) δ_i.
///
/// Modal damping and viscous joint friction (the extension seed 003 cites as [9]; derived here, the
/// paper gives no formulas): J θ̈ = u, δ̈_i + 2ζ_i ω_i δ̇_i + ω_i² δ_i = φ_i'(0) u with the net joint torque
/// u = τ − b θ̇_h. With P(s) = Π_j p_j(s)/ω_j², p_j = s² + 2ζ_j ω_j s + ω_j², the flat output y has
/// u = J s² P(s) y, θ = P(s) y, δ_i = (φ_i'(0) J/ω_i²) s² Π_{j≠i}(p_j/ω_j²) y — damping changes P, friction
/// only adds b θ̇_h to the torque, so y itself does not depend on b. Undamped, P = Π(1 + s²/ω²) and this is (8)-(12).

#include <Eigen/Core>
#include <vector>

#include "flexlink/modes/beam_modes.hpp"
#include "flexlink/traj/bernstein.hpp"
#include "flexlink/traj/torque_plan.hpp"

namespace flexlink {

//! The data of (5)-(6), with the damped extension.
struct FlatOutputModel {
  double J = 0.0;                 //!< J = J_0 + J_p + M_p ℓ² + ρℓ³/3 [kg m²]
  std::vector<double> omega;      //!< ω_i [rad/s], distinct
  std::vector<double> hub_slope;  //!< φ_i'(0) (unit-mass unconstrained modes) [1/unit of δ]
  std::vector<double> zeta;       //!< ζ_i modal damping ratios, 0 ≤ ζ_i < 1 (empty: undamped)
  double viscous = 0.0;           //!< b ≥ 0, viscous joint friction −b θ̇_h [N m s/rad]
  bool damped() const;            //!< any ζ_i ≠ 0 (b alone leaves y and Q as undamped)
};

//! (5)-(6) from unconstrained modes (BeamBase::Hub); ζ and b default to 0.
FlatOutputModel flat_output_model(const BeamModes& unconstrained_modes, std::vector<double> zeta = {},
                                  double viscous = 0.0);

//! c_i = −1/(J φ_i'(0)) Π_{j≠i} ω_j²/(ω_j² − ω_i²)  (8) (the undamped model; Error when damped()).
std::vector<double> flat_output_coefficients(const FlatOutputModel& m);

//! Q of (10): rows (y, ÿ, …, y^[2n_e]) in terms of (θ, δ_1 … δ_ne) (undamped model; Error when damped()).
Eigen::MatrixXd flat_output_map(const FlatOutputModel& m);

//! The flat output of the damped model as a function of the state: y = θ + a θ̇ + Σ_i (c_i δ_i + d_i δ̇_i).
struct FlatOutputDefinition {
  double a = 0.0;          //!< a = −P'(0) = −Σ 2ζ_j/ω_j
  std::vector<double> c;   //!< undamped: (8)
  std::vector<double> d;   //!< undamped: 0
};

//! Derived (see the file comment): 1 − (1 + a s) P(s) = s² R(s) fixes a, and c_i + d_i s is R(s)·Π ω_j²/(J φ_i'(0)
//! Π_{j≠i} p_j(s)) reduced modulo p_i(s), i.e. matched at the root s_i = −ζ_i ω_i + jω_i √(1 − ζ_i²).
FlatOutputDefinition flat_output_definition(const FlatOutputModel& m);

//! A planned flat-output trajectory and everything derived from it.
class FlatOutputPlan : public TorquePlan {
 public:
  //! ÿ_d(t) = acc((t − t0)/h) on [t0, t0 + h]; y and ẏ continuous across pieces.
  struct Piece {
    double t0 = 0.0, h = 0.0;
    Bernstein acc;
  };
  FlatOutputPlan(const FlatOutputModel& model, std::vector<Piece> pieces, double y_start = 0.0);

  double duration() const override;
  //! y_d^[k](t), 0 ≤ k ≤ 2 n_e + 2 (outside [0, T] the arm is at rest at its end values).
  double y(double t, int k = 0) const;
  //! Nominal torque (12) [N m]; damped: τ = J s² P(s) y + b θ̇_h.
  double torque(double t) const override;
  //! Deformation δ_i(t) (and its rate with `rate`).
  double delta(double t, int i, bool rate = false) const;
  //! Seed 003's θ = P(d/dt) y (undamped: y − Σ c_i δ_i) (and θ̇).
  double theta(double t, bool rate = false) const;
  //! The hub (joint) angle θ + Σ φ_i'(0) δ_i.
  double hub_angle(double t) const override;
  //! Its rate θ̇ + Σ φ_i'(0) δ̇_i (0 after T).
  double hub_rate(double t) const override;
  //! The piece boundaries t0 of every piece and T.
  std::vector<double> breakpoints() const override;
  //! max |τ| sampled on `samples` points per piece.
  double peak_torque(int samples = 400) const;
  const FlatOutputModel& model() const { return model_; }
  const std::vector<Piece>& pieces() const { return pieces_; }

 private:
  // Σ_k w_k y^[k + order] at t (y^[0] = y, y^[1] = ẏ, y^[k ≥ 2] from the ÿ pieces).
  double derivatives(double t, const std::vector<double>& w, int order) const;
  int locate(double t, double& s) const;

  FlatOutputModel model_;
  std::vector<Piece> pieces_;
  std::vector<std::vector<Bernstein>> dacc_;  // per piece: ÿ and its s-derivatives up to order 2 n_e + 1
  std::vector<Bernstein> vel_, pos_;           // per piece: ∫ÿ ds and ∫∫ÿ ds² (zero at s = 0)
  std::vector<double> y0_, yd0_;               // y and ẏ at each piece's start
  std::vector<double> P_;                      // coefficients of P(s) = Π p_j/ω_j² in s, degree 2 n_e
  std::vector<std::vector<double>> P_but_;     // of Π_{j≠k} p_j/ω_j², per mode k
};

//! The flat-output polynomial of degree 4 n_e + 5 (seed 003 sect. 4): y_d = Δθ·S_{2n_e+2}(t/T).
FlatOutputPlan polynomial_plan(const FlatOutputModel& m, double displacement, double duration);

//! User fractions of the smooth bang-bang plan: T̃_S = t_AB/T, T̃_M = (t_CD − t_BC)/T, T̃_S + T̃_M/2 < 1/2.
struct SmoothBangBangFractions {
  double start = 0.2;  //!< T̃_S
  double mid = 0.2;    //!< T̃_M
};

//! Case (a): duration T given, the bang-bang level (≈ the peak torque) follows from the two-stage scaling.
FlatOutputPlan smooth_bang_bang_for_duration(const FlatOutputModel& m, double displacement, double duration,
                                             const SmoothBangBangFractions& f = {});
//! Case (b): torque level τ_max given, the duration follows (with friction b > 0 the torque of the constant-
//! acceleration phases grows with the rate, so T is found by bisection on the peak |τ| = τ_max).
FlatOutputPlan smooth_bang_bang_for_torque(const FlatOutputModel& m, double displacement, double tau_max,
                                           const SmoothBangBangFractions& f = {});
//! The level |τ| in the middle of phase B of a smooth bang-bang plan (constant over B and D unless b > 0).
double bang_bang_level(const FlatOutputPlan& plan);

}  // namespace flexlink
