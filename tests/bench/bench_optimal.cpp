// The optimal planner (issue #5): minimum time under |τ| ≤ 1.2 N m on the De Luca-Panzer arm (π/2, 3 modes)
// with 200 shooting intervals, Ipopt with the exact Hessian (target < 2 s), and the fixed-T objectives.
#include <benchmark/benchmark.h>

#include <cmath>
#include <string>

#include "flexlink/traj/optimal_planner.hpp"
#include "support/arms.hpp"

using namespace flexlink;

static void OptimalPlanning(benchmark::State& state, OptimalObjective objective, OptimalSolver solver, HessianKind hessian) {
  const OneLinkPlant plant(test::deluca_panzer(3));
  OptimalOptions o;
  o.objective = objective;
  o.displacement = M_PI / 2;
  o.intervals = static_cast<int>(state.range(0));
  o.solver = solver;
  o.hessian = hessian;
  if (objective == OptimalObjective::MinimumTime) o.tau_max = 1.2;
  else o.duration = 2.0;
  double T = 0.0;
  for (auto _ : state) {
    const flexlink::OptimalPlan plan = optimal_plan(plant, o);
    T = plan.info().objective;
    benchmark::ClobberMemory();  // (DoNotOptimize(T) left T garbage here, GCC 12 with benchmark 1.7)
  }
  state.SetLabel("objective " + std::to_string(T));
}
BENCHMARK_CAPTURE(OptimalPlanning, minimum_time_ipopt_exact, OptimalObjective::MinimumTime, OptimalSolver::Ipopt,
                  HessianKind::Exact)
    ->Arg(200)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(OptimalPlanning, minimum_time_ipopt_quasi_newton, OptimalObjective::MinimumTime, OptimalSolver::Ipopt,
                  HessianKind::QuasiNewton)
    ->Arg(200)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(OptimalPlanning, minimum_time_nlopt_slsqp, OptimalObjective::MinimumTime, OptimalSolver::NloptSlsqp,
                  HessianKind::Exact)
    ->Arg(200)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(OptimalPlanning, minimum_peak_ipopt, OptimalObjective::MinimumPeak, OptimalSolver::Ipopt, HessianKind::Exact)
    ->Arg(200)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(OptimalPlanning, minimum_energy_ipopt, OptimalObjective::MinimumEnergy, OptimalSolver::Ipopt,
                  HessianKind::Exact)
    ->Arg(200)->Unit(benchmark::kMillisecond);
