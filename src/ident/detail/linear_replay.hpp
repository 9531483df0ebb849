#pragma once
// Internal (diagnosis): exact zero-order-hold replay of a model whose dynamics are linear in the state —
// the one-link modal plant with viscous friction, modal damping and the linear drive effects (delay, lag,
// gearbox spring without backlash). The state is propagated by the exact discretisation
// x_{k+1} = Φ x_k + Γ u (matrix exponential of [A B; 0 0] h), and the sensors are evaluated on it with the
// plant's own (possibly nonlinear) sensor functions, exactly as simulate() records them. Thousands of times
// cheaper than CVODE restarted at every sample; equal to it within the integrator's tolerance (tested).

#include <memory>
#include <vector>

#include "flexlink/ident/recording.hpp"
#include "flexlink/io/scenario.hpp"
#include "flexlink/dynamics/plant.hpp"
#include "flexlink/sim/drive_chain.hpp"

namespace flexlink::detail {

//! The last Gauss-Newton step of LinearReplay::estimate_start kept for another model of the same arm: a
//! nonlinear candidate replayed by CVODE corrects the linear model's start state x by x += step·r, r the
//! weighted residual √w_c (y − ŷ) of its own replay on `rows` (a simplified Newton step: the linear model's
//! Jacobian, the candidate's residual) — so the start state does not absorb the physics being fitted.
struct StartCorrector {
  std::vector<std::pair<std::size_t, std::size_t>> rows;  //!< (channel, sample)
  std::vector<double> sqrt_weight;                         //!< per row
  Eigen::MatrixXd step;                                    //!< 2·dofs × rows, the scaled pseudo-inverse
  std::size_t window_end = 0;                              //!< one past the last sample of `rows`
};

class LinearReplay {
 public:
  //! nullptr when the model is not linear (Coulomb/stiction friction, dead zone, backlash, gravity,
  //! geometric stiffening or inertia approximations, more than one link) or the recording's sampling is not
  //! uniform. A joint PD is replayed in closed loop when it is sampled at an integer multiple or an integer
  //! fraction of the recording's rate with a constant set point (no reference, no gravity compensation): the recorded torque is then not used, and
  //! the PD's torque goes into the channel after the sensors' (out[sensor count]).
  static std::unique_ptr<LinearReplay> make(const Scenario& model, const Recording& rec);

  //! Sensor channels (in the model's sensor_columns order) at samples [first, last), written into
  //! out[c][first..last), starting at sample `first` from q = (θ0, δ0), q̇ = (θ̇0, δ̇0) (drive states:
  //! lag 0, gearbox spring relaxed). Returns the state at the last sample in q_end/qd_end when given.
  void run(std::size_t first, std::size_t last, const std::vector<double>& theta0, const std::vector<double>& theta_dot0,
           const std::vector<double>& delta0, const std::vector<double>& delta_dot0, std::vector<std::vector<double>>& out,
           std::vector<double>* delta_end = nullptr, std::vector<double>* delta_dot_end = nullptr) const;

  //! The start state x0 = (θ, δ, θ̇, δ̇) at sample `first` that minimises Σ_c w_c Σ_k (y_ck − ŷ_ck(x0))² over the
  //! samples k in [first, last) with use[k] (and finite measurements) — multiple shooting's segment states,
  //! eliminated by least squares for every model (variable projection). The replay is affine in x0 but for
  //! the accelerometer's velocity products: two Gauss-Newton steps from rest, central-difference columns,
  //! column-scaled, by a complete orthogonal decomposition (directions below 1e-12 of the largest left
  //! alone). Empty when there are fewer rows than twice the unknowns.
  Eigen::VectorXd estimate_start(std::size_t first, std::size_t last, const std::vector<std::vector<double>>& measured,
                                 const std::vector<double>& weights, const std::vector<char>& use,
                                 struct StartCorrector* corrector = nullptr) const;
  int dofs() const { return nq_; }

 private:
  LinearReplay() = default;
  Scenario model_;
  std::shared_ptr<const Recording> rec_;
  std::unique_ptr<Plant> plant_;
  std::unique_ptr<DriveChain> drive_;  // of *plant_
  int nq_ = 0, nx_ = 0;
  long delay_samples_ = 0;
  bool closed_loop_ = false;
  int substeps_ = 1;       // closed loop: the PD's samples per recording sample (Φ, Γ over Ts / substeps_)
  int control_every_ = 1;  // closed loop: recording samples per PD sample
  double delay_fraction_ = 0.0;
  Eigen::MatrixXd phi_a_, gam_a_, phi_b_, gam_b_;  // over f·Ts and (1 − f)·Ts (only b when f = 0)
};

}  // namespace flexlink::detail
