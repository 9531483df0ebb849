// 03 — your own controller: an LQR on linearize()'s (A, B), reading the model's state, sampled at 1 kHz and
// plugged into simulate(). The De Luca-Panzer arm (1 % damping) starts bent in its first mode; the LQR stills
// the vibration faster than the joint PD (kp 1, kd 0.5): here 0.42 s against 1.37 s.
#include <cstdio>
#include <flexlink/flexlink.hpp>

class Lqr : public flexlink::Controller {
 public:
  explicit Lqr(Eigen::MatrixXd K) : K_(std::move(K)) {}
  std::string name() const override { return "lqr"; }
  double rate() const override { return 1000.0; }  // Hz, zero-order hold
  flexlink::ControllerReads reads() const override { return {false, false, true, {}}; }  // the full state
  void reset(const flexlink::Plant& plant) override { x_.resize(2 * plant.dofs()); }
  void update(const flexlink::Measurement& m, Eigen::Ref<Eigen::VectorXd> tau) override {
    x_ << m.q, m.qd;
    tau.noalias() = -K_ * x_;  // about the equilibrium q = 0
  }
  std::unique_ptr<flexlink::Controller> clone() const override { return std::make_unique<Lqr>(*this); }

 private:
  Eigen::MatrixXd K_;
  Eigen::VectorXd x_;
};

int main() {
  flexlink::Scenario s = flexlink::load_scenario(FLEXLINK_EXAMPLE_DATA "/scenarios/deluca_panzer_2008.yaml");
  s.arm.links[0].modes.damping_ratio = {0.01, 0.01, 0.01};
  const auto plant = flexlink::make_plant(s.arm);
  const flexlink::Linearization lin = flexlink::linearize(*plant, Eigen::VectorXd::Zero(plant->dofs()));
  Eigen::VectorXd q(lin.A.rows());
  q << 10.0, 1e6, 1e6, 1e6, 1e-2, 1e-2, 1e-2, 1e-2;  // weights on θ, δ_1..3, then the rates
  Lqr lqr(-flexlink::lqr(lin.A, lin.B, q.asDiagonal(), Eigen::MatrixXd::Identity(1, 1)));  // τ = −K x
  flexlink::JointPd pd({{1.0}, {0.5}, {0.0}, 1000.0});

  flexlink::SimulationSetup setup = flexlink::simulation_setup(s);
  setup.initial.delta = {0.002, 0.0, 0.0};  // bent in mode 1, at rest
  auto settling = [&](flexlink::Controller& c) {  // when every modal amplitude stays below 2 % of the bend
    const flexlink::SimulationResult r = flexlink::simulate(*plant, setup, &c);
    const Eigen::MatrixXd q = r.q();
    Eigen::Index k = q.rows() - 1;
    while (k > 0 && q.row(k).tail(3).cwiseAbs().maxCoeff() < 0.02 * 0.002) --k;
    return r.t()(k);
  };
  const double t_pd = settling(pd), t_lqr = settling(lqr);
  std::printf("vibration within 2 %% after: PD %.3f s, LQR %.3f s\n", t_pd, t_lqr);
  return t_lqr < t_pd ? 0 : 1;
}
