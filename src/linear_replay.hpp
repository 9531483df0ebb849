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
#include "flexlink/model/plant.hpp"

namespace flexlink::detail {

class LinearReplay {
 public:
  //! nullptr when the model is not linear (Coulomb/stiction friction, dead zone, backlash, gravity,
  //! geometric stiffening or inertia approximations, more than one link) or the recording's sampling is not
  //! uniform. A joint PD is replayed in closed loop when it is sampled at the recording's rate with a
  //! constant set point (no reference, no gravity compensation): the recorded torque is then not used, and
  //! the PD's torque goes into the channel after the sensors' (out[sensor count]).
  static std::unique_ptr<LinearReplay> make(const Scenario& model, const Recording& rec);

  //! Sensor channels (in the model's sensor_columns order) at samples [first, last), written into
  //! out[c][first..last), starting at sample `first` from q = (θ0, δ0), q̇ = (θ̇0, δ̇0) (drive states:
  //! lag 0, gearbox spring relaxed). Returns the state at the last sample in q_end/qd_end when given.
  void run(std::size_t first, std::size_t last, const std::vector<double>& theta0, const std::vector<double>& theta_dot0,
           const std::vector<double>& delta0, const std::vector<double>& delta_dot0, std::vector<std::vector<double>>& out,
           std::vector<double>* delta_end = nullptr, std::vector<double>* delta_dot_end = nullptr) const;

 private:
  LinearReplay() = default;
  Scenario model_;
  std::shared_ptr<const Recording> rec_;
  std::unique_ptr<Plant> plant_;
  int nq_ = 0, nx_ = 0, lag_ = -1, motor_ = -1;
  double k_spring_ = 0.0;
  long delay_samples_ = 0;
  bool closed_loop_ = false;
  double delay_fraction_ = 0.0;
  Eigen::MatrixXd phi_a_, gam_a_, phi_b_, gam_b_;  // over f·Ts and (1 − f)·Ts (only b when f = 0)
};

}  // namespace flexlink::detail
