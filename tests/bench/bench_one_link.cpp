// One-link dynamics and planning figures (issues #4 and #5).
#include <benchmark/benchmark.h>

#include "flexlink/dynamics/one_link.hpp"
#include "flexlink/traj/flat_output.hpp"
#include "support/arms.hpp"

using namespace flexlink;

// Forward dynamics of the 1 link × 3 modes De Luca-Panzer arm (linear model + gravity + friction).
static void OneLinkForwardDynamics(benchmark::State& state) {
  ArmSpec arm = test::deluca_panzer(3, BasisKind::Unconstrained, 0.01);
  arm.gravity = {0.0, -9.81};
  const OneLinkPlant plant(arm);
  Eigen::VectorXd q = Eigen::VectorXd::Constant(4, 0.01), qd = q, qdd(4), u(1);
  u << 0.3;
  for (auto _ : state) {
    plant.forward_dynamics(q, qd, u, qdd);
    benchmark::DoNotOptimize(qdd.data());
  }
}
BENCHMARK(OneLinkForwardDynamics);

// Smooth bang-bang plan (case (a), two-stage scaling) of π/2 in 2 s with n_e modes (target < 1 ms).
static void SmoothBangBangPlan(benchmark::State& state) {
  const FlatOutputModel m = flat_output_model(BeamModes(test::deluca_panzer_beam(), static_cast<int>(state.range(0))));
  for (auto _ : state) {
    const FlatOutputPlan plan = smooth_bang_bang_for_duration(m, 1.5707963267948966, 2.0, {0.27845, 0.2});
    benchmark::DoNotOptimize(plan.y(2.0));
  }
}
BENCHMARK(SmoothBangBangPlan)->Arg(3)->Arg(8)->Unit(benchmark::kMicrosecond);

// Evaluating the planned torque (12) at one instant, 8 modes.
static void SmoothBangBangTorque(benchmark::State& state) {
  BeamParameters p;
  p.length = 0.7;
  p.linear_density = 2.975;
  p.flexural_rigidity = 2.4507;
  p.hub_inertia = 1.95e-3;
  p.tip_mass = 0.117;
  const FlatOutputPlan plan = smooth_bang_bang_for_duration(flat_output_model(BeamModes(p, 8)), 1.5707963267948966, 2.0);
  double t = 0.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(plan.torque(t));
    t = t > 2.0 ? 0.0 : t + 1e-3;
  }
}
BENCHMARK(SmoothBangBangTorque);
