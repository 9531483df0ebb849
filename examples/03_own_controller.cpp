// 03 — your own controller: an LQR on linearize()'s (A, B), reading the model's state, sampled at 1 kHz and
// plugged into simulate(). The De Luca-Panzer arm (1 % damping) starts bent in its first mode; the LQR stills
// the vibration faster than the joint PD (kp 1, kd 0.5): here 0.42 s against 1.37 s.
#include <cstdio>
#include <flexlink/flexlink.hpp>
using namespace flexlink;

struct Lqr : Controller {
  explicit Lqr(Eigen::MatrixXd gain) : K(std::move(gain)) {}
  std::string name() const override { return "lqr"; }
  double rate() const override { return 1000.0; }  // Hz, zero-order hold
  ControllerReads reads() const override { return {false, false, true, {}}; }  // the full state
  void reset(const Plant&) override {}
  void update(const Measurement& m, Eigen::Ref<Eigen::VectorXd> tau) override {  // τ = −K x about q = 0
    tau.noalias() = -K.leftCols(m.q.size()) * m.q - K.rightCols(m.qd.size()) * m.qd;
  }
  std::unique_ptr<Controller> clone() const override { return std::make_unique<Lqr>(*this); }
  Eigen::MatrixXd K;
};
int main() {
  Scenario s = load_scenario(FLEXLINK_EXAMPLE_DATA "/scenarios/deluca_panzer_2008.yaml");
  s.arm.links[0].modes.damping_ratio = {0.01, 0.01, 0.01};
  const auto plant = make_plant(s.arm);
  const Linearization lin = linearize(*plant, Eigen::VectorXd::Zero(plant->dofs()));
  const Eigen::VectorXd w = (Eigen::VectorXd(8) << 10.0, 1e6, 1e6, 1e6, 1e-2, 1e-2, 1e-2, 1e-2).finished();  // θ, δ, rates
  Lqr own(-lqr(lin.A, lin.B, w.asDiagonal(), Eigen::MatrixXd::Identity(1, 1)));  // lqr() returns F of τ = F x
  JointPd pd({{1.0}, {0.5}, {0.0}, 1000.0});
  SimulationSetup setup = simulation_setup(s);
  setup.initial.delta = {0.002, 0.0, 0.0};  // bent in mode 1, at rest
  auto settling = [&](Controller& c) {  // when every modal amplitude stays below 2 % of the bend
    const SimulationResult r = simulate(*plant, setup, &c);
    const Eigen::MatrixXd q = r.q();
    Eigen::Index k = q.rows() - 1;
    while (k > 0 && q.row(k).tail(3).cwiseAbs().maxCoeff() < 0.02 * 0.002) --k;
    return r.t()(k);
  };
  const double t_pd = settling(pd), t_lqr = settling(own);
  std::printf("vibration within 2 %% after: PD %.3f s, LQR %.3f s\n", t_pd, t_lqr);
  return t_lqr < t_pd ? 0 : 1;
}
