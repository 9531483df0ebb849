"""The Python layer's cost (issue #18; a benchmark, not a timed test): (1) flexlink.simulate's wall time on a 10 s
simulation against the C++ run inside it (SimulationResult.run_time), (2) the cost of one update() of a
controller written in Python, from the same 10 s run under the built-in joint PD and under a Python one.
usage: PYTHONPATH=build/python python3 tests/bench/python_overhead.py [--repeat N]"""
import argparse
import os
import platform
import time

import numpy as np

import flexlink

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


class PythonPd(flexlink.Controller):
    def __init__(self, rate):
        self._rate = rate

    def rate(self):
        return self._rate

    def update(self, m):
        return 1.0 * (0.5 - m.joint_angle) + 0.5 * (0.0 - m.joint_rate) + 0.0


def best(f, repeat):
    out = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        r = f()
        wall = time.perf_counter() - t0
        if out is None or wall < out[0]:
            out = (wall, r)
    return out


def main():
    a = argparse.ArgumentParser()
    a.add_argument("--repeat", type=int, default=5)
    args = a.parse_args()
    d = flexlink.scenario_dict(os.path.join(ROOT, "data/scenarios/default.yaml"))
    d["simulate"]["duration"] = 10.0
    s = flexlink.load_scenario(d)
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores; best of {args.repeat}")

    wall, r = best(lambda: flexlink.simulate(s), args.repeat)
    arrays = (r.t, r.q, r.qd, r.u, r.sensors)  # noqa: F841  (the views a user reads)
    print(f"default.yaml for 10 s (joint PD at 1 kHz, CVODE): Python call {wall * 1e3:.1f} ms, C++ run "
          f"{r.run_time * 1e3:.1f} ms: Python layer {100 * (wall - r.run_time) / r.run_time:.2f} % of the C++ time")

    for rate, what in ((1000.0, "sampled at 1 kHz"), (0.0, "continuous (in the right-hand side)")):
        dd = flexlink.scenario_dict(os.path.join(ROOT, "data/scenarios/default.yaml"))
        dd["simulate"]["duration"] = 10.0
        if rate == 0.0:
            del dd["controller"]["rate"]
        sc = flexlink.load_scenario(dd)
        _, builtin = best(lambda: flexlink.simulate(sc), args.repeat)
        calls = []

        class Counting(PythonPd):
            def update(self, m):
                calls.append(None)
                return super().update(m)

        pd = PythonPd(rate)
        _, mine = best(lambda: flexlink.simulate(sc, controller=pd), args.repeat)
        calls.clear()
        flexlink.simulate(sc, controller=Counting(rate))
        n = len(calls)
        per_call = (mine.run_time - builtin.run_time) / n
        same = max(np.max(np.abs(mine.table[c] - builtin.table[c])) for c in builtin.columns)
        print(f"Python joint PD {what}: {n} update() calls, {per_call * 1e6:.2f} µs each over the built-in "
              f"({builtin.run_time * 1e3:.1f} → {mine.run_time * 1e3:.1f} ms); largest difference {same:.1e}")


if __name__ == "__main__":
    main()
