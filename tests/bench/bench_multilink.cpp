// Multilink dynamics figures (issue #4): H, c, g and forward dynamics for (a) 1 link × 3 modes,
// (b) RALF 2 links × 2 pinned-pinned modes, (c) 6 links × 3 modes (24 coordinates), and for issue #16 item 3
// (d) 12 × 3 (48) and (e) 24 × 3 (96 coordinates): the O(n) recursion (ForwardDynamics) against the dense
// H(q) and Cholesky (ForwardDynamicsDense). Targets: RALF forward dynamics < 1 µs, 6 × 3 < 10 µs; the
// recursion ≤ 0.5× Pinocchio's ABA on as many revolute joints (scripts/bench_peers.sh) at 24 and 96.
#include <benchmark/benchmark.h>

#include <random>

#include "flexlink/dynamics/multilink.hpp"
#include "flexlink/io/scenario.hpp"
#include "support/arms.hpp"

using namespace flexlink;

namespace {
ArmSpec arm_of(int which) {
  if (which == 1) return load_scenario(std::string(FLEXLINK_SOURCE_DIR) + "/data/scenarios/ralf_rocco_book.yaml").arm;
  ArmSpec arm;
  const int n = which == 0 ? 1 : which == 2 ? 6 : which == 3 ? 12 : 24;
  for (int i = 0; i < n; ++i) {
    LinkSpec l;
    l.length = 0.5;
    l.linear_density = 1.5;
    l.flexural_rigidity = 20.0;
    l.hub.mass = 0.3;
    l.hub.inertia = 1e-3;
    l.modes.basis = i == 0 ? BasisKind::Unconstrained : BasisKind::Constrained;
    l.modes.count = 3;
    l.modes.damping_ratio.assign(3, 0.01);
    arm.links.push_back(l);
  }
  arm.joints.resize(n);
  arm.payload.mass = 0.1;
  arm.gravity = {0.0, -9.81};
  return arm;
}
struct Fixture {
  explicit Fixture(int which) : plant(arm_of(which)) {
    const int nq = plant.dofs(), n = plant.joints();
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> d(-0.5, 0.5);
    q.resize(nq), qd.resize(nq), qdd.resize(nq), out.resize(nq), u.resize(n);
    for (int i = 0; i < nq; ++i) q(i) = d(rng) * (i < n ? 1.0 : 0.01), qd(i) = d(rng);
    for (int j = 0; j < n; ++j) u(j) = d(rng);
    H.resize(nq, nq);
  }
  MultilinkPlant plant;
  Eigen::VectorXd q, qd, qdd, out, u;
  Eigen::MatrixXd H;
};
const char* kNames[] = {"1x3", "RALF_2x2", "6x3", "12x3", "24x3"};
}  // namespace

static void InertiaMatrix(benchmark::State& state) {
  Fixture f(static_cast<int>(state.range(0)));
  state.SetLabel(kNames[state.range(0)]);
  for (auto _ : state) {
    f.plant.inertia_matrix(f.q, f.H);
    benchmark::DoNotOptimize(f.H.data());
  }
}
static void CoriolisVector(benchmark::State& state) {
  Fixture f(static_cast<int>(state.range(0)));
  state.SetLabel(kNames[state.range(0)]);
  for (auto _ : state) {
    f.plant.coriolis_vector(f.q, f.qd, f.out);
    benchmark::DoNotOptimize(f.out.data());
  }
}
static void GravityVector(benchmark::State& state) {
  Fixture f(static_cast<int>(state.range(0)));
  state.SetLabel(kNames[state.range(0)]);
  for (auto _ : state) {
    f.plant.gravity_vector(f.q, f.out);
    benchmark::DoNotOptimize(f.out.data());
  }
}
static void ForwardDynamics(benchmark::State& state) {
  Fixture f(static_cast<int>(state.range(0)));
  state.SetLabel(kNames[state.range(0)]);
  for (auto _ : state) {
    f.plant.forward_dynamics(f.q, f.qd, f.u, f.qdd);
    benchmark::DoNotOptimize(f.qdd.data());
  }
}
static void ForwardDynamicsDense(benchmark::State& state) {
  Fixture f(static_cast<int>(state.range(0)));
  state.SetLabel(kNames[state.range(0)]);
  for (auto _ : state) {
    f.plant.forward_dynamics_dense(f.q, f.qd, f.u, f.qdd);
    benchmark::DoNotOptimize(f.qdd.data());
  }
}
BENCHMARK(InertiaMatrix)->DenseRange(0, 4);
BENCHMARK(CoriolisVector)->DenseRange(0, 4);
BENCHMARK(GravityVector)->DenseRange(0, 4);
BENCHMARK(ForwardDynamics)->DenseRange(0, 4);
BENCHMARK(ForwardDynamicsDense)->DenseRange(0, 4);
