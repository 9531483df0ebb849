#!/usr/bin/env python3
"""Runs flexlink, Pinocchio and Exudyn side by side and prints the issue #16 table (scripts/bench_peers.sh).

Usage: report.py FLEXLINK_BENCH FLEXSIM PINOCCHIO_ABA REFERENCE_CSV
All figures come from this one invocation on this machine; the claims are the ratios. Walls are medians of
repeated runs: flexsim's whole process (start, scenario, simulation, CSV) against Exudyn's solve alone (its
Python start-up and model assembly not counted, in Exudyn's favour).
"""
import json
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
bench, flexsim, pin_aba, reference = sys.argv[1:5]


def run(cmd, **kw):
    return subprocess.run(cmd, check=True, capture_output=True, text=True, **kw)


def tip_error(t, theta, w, ref):
    """max |w - w_ref| over the reference's 0-3 s, as a fraction of its peak."""
    w_at = np.interp(ref["t"], t, w)
    return float(np.max(np.abs(w_at - ref["w_tip"])) / np.max(np.abs(ref["w_tip"])))


ref = np.genfromtxt(reference, delimiter=",", names=True)

# ---- forward dynamics: flexlink's recursion and dense path, Pinocchio's ABA on as many revolute joints ----------
out = run([bench, "--benchmark_filter=^ForwardDynamics(Dense)?/[124]$", "--benchmark_repetitions=5",
           "--benchmark_report_aggregates_only=true", "--benchmark_format=json"]).stdout
fd = {}
for b in json.loads(out)["benchmarks"]:
    if b.get("aggregate_name") == "median":
        fd[(b["run_name"].split("/")[0], b["label"])] = b["real_time"] * {"ns": 1, "us": 1e3}[b["time_unit"]]
pin = {}
for line in run([pin_aba, "6", "24", "96"]).stdout.split("\n"):
    if line.startswith("pinocchio_aba"):
        _, n, ns = line.split()
        pin[int(n)] = float(ns)

# ---- one link, linear regime: flexsim (exact discretisation) against Exudyn ANCF ------------------------------------
work = tempfile.mkdtemp(prefix="flexlink_peers_")
for f in ("deluca_panzer_linear.yaml", "bang_bang_hundredth.csv"):
    shutil.copy(os.path.join(HERE, f), work)
scenario = os.path.join(work, "deluca_panzer_linear.yaml")
walls = []
for _ in range(7):
    t0 = time.perf_counter()
    run([flexsim, scenario, "-o", os.path.join(work, "fl30.csv"), "--quiet"], cwd=work)
    walls.append(time.perf_counter() - t0)
fl_wall = statistics.median(walls) / 30.0
short = open(scenario).read().replace("duration: 30.0, output_rate: 100", "duration: 3.0, output_rate: 1000")
open(os.path.join(work, "short.yaml"), "w").write(short)
run([flexsim, os.path.join(work, "short.yaml"), "-o", os.path.join(work, "fl3.csv"), "--quiet"], cwd=work)
fl = np.genfromtxt(os.path.join(work, "fl3.csv"), delimiter=",", names=True)
fl_err = tip_error(fl["t"], fl["theta1"], -fl["tip_x"] * np.sin(fl["theta1"]) + fl["tip_y"] * np.cos(fl["theta1"]), ref)

ex_walls = []
for _ in range(3):
    line = run([sys.executable, "-W", "ignore", os.path.join(HERE, "exudyn_deluca_panzer.py"), "--end", "30",
                "--out", os.path.join(work, "ex.csv")]).stdout.strip().split("\n")[-1]
    ex_walls.append(float(line.split("wall=")[1]))
ex_wall = statistics.median(ex_walls) / 30.0
ex = np.genfromtxt(os.path.join(work, "ex.csv"), delimiter=",", names=True)
ex_err = tip_error(ex["t"], ex["theta_hub"], ex["w_tip"], ref)

# ---- default.yaml (no peer): the whole flexsim process ---------------------------------------------------------------
default = os.path.join(HERE, "..", "..", "data", "scenarios", "default.yaml")
walls = []
for _ in range(5):
    t0 = time.perf_counter()
    run([flexsim, default, "-o", os.path.join(work, "default.csv"), "--quiet"], cwd=work)
    walls.append(time.perf_counter() - t0)
default_wall = statistics.median(walls)
shutil.rmtree(work)

import exudyn  # noqa: E402  (versions for the record)
try:
    from importlib.metadata import version
    pin_version = version("pin")
except Exception:  # pragma: no cover
    pin_version = "?"
cpu = "?"
try:
    for l in open("/proc/cpuinfo"):
        if l.startswith("model name"):
            cpu = l.split(":", 1)[1].strip()
            break
except OSError:
    pass

print(f"Machine: {cpu}, {os.cpu_count()} cores, {platform.system()} {platform.release()}; "
      f"Pinocchio {pin_version} (pip `pin`), Exudyn {exudyn.__version__} (pip), one run of scripts/bench_peers.sh.")
print()
print("| work | flexlink | peer, same run | ratio (flexlink / peer) | goal |")
print("| --- | --- | --- | --- | --- |")
print(f"| one link, linear regime (De Luca-Panzer arm, ±0.006274 N m bang-bang, 30 s, CSV at 100 Hz) | "
      f"{fl_wall * 1e3:.2f} ms wall per simulated second, whole flexsim process (6 constrained modes, exact "
      f"discretisation), tip error {fl_err * 100:.2f} % of peak | Exudyn ANCF 16 elements, dt 2.5e-4, "
      f"{ex_wall * 1e3:.0f} ms per simulated second (solve only), tip error {ex_err * 100:.2f} % | "
      f"{fl_wall / ex_wall:.4f} ({ex_wall / fl_wall:.0f}× faster) | ≤ 0.5 ms/s and ≥ 500× at equal or better "
      f"accuracy: {'met' if fl_wall <= 5e-4 and ex_wall / fl_wall >= 500 and fl_err <= ex_err else 'not met'} |")
print(f"| `default.yaml` (6 s, sampled joint PD, Coulomb friction: CVODE) | {default_wall * 1e3:.0f} ms wall | — | — | "
      f"≤ 5 ms: {'met' if default_wall <= 5e-3 else 'not met'} |")
for label, n, coords in (("RALF_2x2", 6, "6 coordinates (RALF, 2 links × 2 modes)"),
                         ("6x3", 24, "24 coordinates (6 links × 3 modes)"),
                         ("24x3", 96, "96 coordinates (24 links × 3 modes)")):
    rec, dense = fd[("ForwardDynamics", label)], fd[("ForwardDynamicsDense", label)]
    goal = "" if n == 6 else f"≤ 0.5: {'met' if rec / pin[n] <= 0.5 else 'not met'}"
    print(f"| forward dynamics, {coords} | recursion {rec / 1e3:.2f} µs (dense H and Cholesky {dense / 1e3:.2f} µs) | "
          f"Pinocchio ABA, {n} revolute joints: {pin[n] / 1e3:.2f} µs | {rec / pin[n]:.2f} | {goal} |")
