#!/usr/bin/env python3
"""The randomized diagnosis benchmark of issue #17 item 6.

Draws cases with fixed seeds: an arm (length, rigidity, hub, payload, damping of the De Luca-Panzer family), an
input and a loop (open-loop bang-bang moves from a file, or a digital PD move), and the physics concealed in the
truth plant (nothing, one effect, or two), each effect's size brought to a 2-10 % RMS change of the recording. Each
case is recorded on the truth plant (flexrecord), diagnosed against the nominal scenario (flexdiag), and scored
against its answer, which only this script knows: the tool sees the nominal scenario and the recording, nothing else.

    tests/benchmark/random_diagnosis.py --build build --out /tmp/bench [--cases 60] [--seed 17] [--jobs 2] [--check]
                                        [--rescore]  (score OUT/results.json again)

Writes OUT/cases/<id>/ (nominal.yaml, input.csv, recording.csv, the diagnosis), OUT/results.json and OUT/summary.md
(the confusion table, the parameter errors, the coverage of the reported 95 % intervals, the run time). --check exits
1 unless the four numbers of #17's check hold: >= 90 % named right (a two-effect case only with both), no false
alarm on the clean cases, the main parameter within 15 % in >= 90 % of the named cases, the true value inside the
reported 95 % interval in >= 85 % of them. Parameters that scale a nominal value (stiffness_error's factor,
sensor_gain's gain) are scored on their deviation from 1, not on the value, which would be within 15 % trivially.
"""
import argparse
import concurrent.futures as cf
import json
import math
import os
import random
import shutil
import subprocess
import sys
import time

RATE = 500.0  # Hz, as the proof recordings

# Per effect: flexrecord's parameter (= flexdiag's), its log-uniform starting range, whether it scales a nominal 1
# (scored and calibrated on its deviation from 1), whether the change grows as it falls (a spring's stiffness), and
# the sensor it acts on. Calibration keeps a value within a factor 4 of its range: backlash's gear spring changes the
# recording even at a vanishing gap, so its change does not fall with the gap and the calibration must not chase it.
EFFECTS = {
    "coulomb_friction": dict(param="torque", lo=0.001, hi=0.006),
    "viscous_friction": dict(param="coefficient", lo=0.0005, hi=0.004),
    "structural_damping": dict(param="ratio", lo=0.01, hi=0.04),
    "payload_mass": dict(param="mass", lo=0.008, hi=0.04),
    "gravity": dict(param="tilt", lo=0.001, hi=0.006),
    "actuator_lag": dict(param="time_constant", lo=0.004, hi=0.02),
    "time_delay": dict(param="delay", lo=0.004, hi=0.02),
    "joint_compliance": dict(param="stiffness", lo=10.0, hi=60.0, inverse=True),  # softer: larger change
    "stiffness_error": dict(param="factor", lo=0.03, hi=0.15, unit_scale=True),
    "sensor_gain": dict(param="gain", lo=0.02, hi=0.05, unit_scale=True, sensor="hub_angle"),
    "sensor_bias": dict(param="bias", lo=0.005, hi=0.02, signed=True, sensor="hub_angle"),
    "dead_zone": dict(param="width", lo=0.003, hi=0.015),
    "backlash": dict(param="gap", lo=0.002, hi=0.01),
}
# pairs that can be told apart in principle (not two frictions, not lag with delay)
PAIR_KINDS = ["coulomb_friction", "payload_mass", "gravity", "actuator_lag", "stiffness_error", "sensor_gain",
              "structural_damping", "joint_compliance"]


def log_uniform(rng, lo, hi):
    return math.exp(rng.uniform(math.log(lo), math.log(hi)))


def draw_case(seed, kind_of_case):
    """One case: the arm, loop, input and concealed effects (sizes before calibration)."""
    rng = random.Random(seed)
    arm = dict(length=0.7 * rng.uniform(0.85, 1.15), ei=2.4507 * rng.uniform(0.7, 1.4), rho=2.975,
               hub=1.95e-3 * rng.uniform(0.8, 1.25), payload=rng.uniform(0.06, 0.18), zeta=rng.uniform(0.005, 0.02))
    loop = "closed" if rng.random() < 0.4 else "open"
    if loop == "open":
        moves, t = [], 0.4
        for _ in range(4):
            amp = rng.uniform(0.07, 0.13) * rng.choice([-1.0, 1.0])
            half = rng.uniform(0.3, 0.6)
            moves.append((t, amp, half))
            t += 2.0 * half + rng.uniform(0.8, 1.4)
        inp = dict(moves=moves, duration=max(10.0, t))
    else:
        kp = rng.uniform(0.4, 0.9)
        inp = dict(kp=kp, kd=0.1 * kp, setpoint=rng.uniform(0.5, 1.1) * rng.choice([-1.0, 1.0]), duration=8.0)
    kinds = []
    if kind_of_case == "single":
        kinds = [rng.choice(sorted(EFFECTS))]
    elif kind_of_case == "pair":
        kinds = rng.sample(PAIR_KINDS, 2)
    effects = []
    for k in kinds:
        e = EFFECTS[k]
        size = log_uniform(rng, e["lo"], e["hi"])
        if e.get("unit_scale"):
            value = 1.0 + size * rng.choice([-1.0, 1.0])
        elif e.get("signed"):
            value = size * rng.choice([-1.0, 1.0])
        else:
            value = size
        effects.append(dict(kind=k, param=e["param"], value=value, sensor=e.get("sensor")))
    return dict(seed=seed, arm=arm, loop=loop, input=inp, effects=effects, noise_seed=rng.randrange(1, 10**6))


def write_nominal(case, folder):
    a, inp = case["arm"], case["input"]
    lines = [f"name: bench_{case['seed']}", "gravity: [0.0, 0.0]", "links:",
             f"  - length: {a['length']:.6g}", f"    linear_density: {a['rho']:.6g}",
             f"    flexural_rigidity: {a['ei']:.6g}", f"    hub: {{mass: 0.0, inertia: {a['hub']:.6g}}}",
             f"    modes: {{basis: unconstrained, count: 5, damping_ratio: {a['zeta']:.6g}}}",
             f"payload: {{mass: {a['payload']:.6g}, inertia: 0.0}}"]
    if case["loop"] == "open":
        lines.append("input: {file: input.csv, column: tau1}")
        rows = int(round(inp["duration"] * RATE)) + 1
        ramp = 0.02
        with open(os.path.join(folder, "input.csv"), "w") as f:
            f.write("t,tau1\n")
            for k in range(rows):
                t = k / RATE
                u = 0.0
                for (t0, amp, half) in inp["moves"]:
                    # +amp on [t0, t0 + half), -amp on [t0 + half, t0 + 2 half), linear ramps of 20 ms between
                    def edge(x):
                        return min(max(x / ramp, 0.0), 1.0)
                    u += amp * (edge(t - t0) - 2.0 * edge(t - t0 - half) + edge(t - t0 - 2.0 * half))
                f.write(f"{t:.3f},{u:.7f}\n")
    else:
        lines.append(f"controller: {{type: joint_pd, kp: [{inp['kp']:.6g}], kd: [{inp['kd']:.6g}], "
                     f"setpoint: [{inp['setpoint']:.6g}], rate: 500, derivative: backward_difference}}")
    lines += ["sensors:", "  - {name: hub_angle, type: joint_angle, joint: 1}",
              "  - {name: strain_base, type: strain, link: 1, position: 0.02, half_thickness: 0.0005}",
              "  - {name: tip_acc, type: tip_acceleration, link: 1}",
              f"simulate: {{duration: {inp['duration']:.6g}, integrator: cvode_adams, rtol: 1.0e-7, atol: 1.0e-10, "
              f"output_rate: {RATE:g}}}"]
    with open(os.path.join(folder, "nominal.yaml"), "w") as f:
        f.write("\n".join(lines) + "\n")


def effect_arg(e):
    s = f"{e['kind']}:"
    if e.get("sensor"):
        s += f"sensor={e['sensor']},"
    return s + f"{e['param']}={e['value']:.6g}"


def record(build, folder, case, effects, out):
    cmd = [os.path.join(build, "apps", "flexrecord"), "nominal.yaml", "--seed", str(case["noise_seed"]), "--quiet",
           "-o", out]
    for e in effects:
        cmd += ["--effect", effect_arg(e)]
    subprocess.run(cmd, cwd=folder, check=True, capture_output=True, text=True)


def read_columns(path):
    with open(path) as f:
        names = f.readline().strip().split(",")
        cols = [[] for _ in names]
        for line in f:
            for i, v in enumerate(line.strip().split(",")):
                cols[i].append(float(v))
    return dict(zip(names, cols))


def rms_change(clean, other):
    """Mean over the sensor channels of RMS(other - clean) / RMS(clean)."""
    out = []
    for name in ("hub_angle", "strain_base", "tip_acc"):
        a, b = clean[name], other[name]
        d = math.sqrt(sum((y - x) ** 2 for x, y in zip(a, b)) / len(a))
        r = math.sqrt(sum(x * x for x in a) / len(a))
        out.append(d / r if r > 0 else 0.0)
    return sum(out) / len(out)


def scaled(e, factor):
    """The effect with its size times `factor` (the stiffness divided by it), kept within 4x of its range."""
    e = dict(e)
    spec = EFFECTS[e["kind"]]
    lo, hi = spec["lo"] / 4.0, spec["hi"] * 4.0
    if spec.get("unit_scale"):
        dev = min(max(abs(e["value"] - 1.0) * factor, lo), hi)
        e["value"] = 1.0 + math.copysign(dev, e["value"] - 1.0)
    elif spec.get("inverse"):
        e["value"] = min(max(e["value"] / factor, lo), hi)
    else:
        e["value"] = math.copysign(min(max(abs(e["value"]) * factor, lo), hi), e["value"])
    return e


def run_case(build, root, cid, case):
    folder = os.path.join(root, "cases", cid)
    os.makedirs(folder, exist_ok=True)
    t0 = time.time()
    write_nominal(case, folder)
    record(build, folder, case, [], "clean.csv")
    clean = read_columns(os.path.join(folder, "clean.csv"))
    effects = case["effects"]
    change = 0.0
    if effects:
        # each effect alone to a 2-10 % RMS change: rescaled toward 5 % (the change is near linear in the size) until
        # it lands there, at most four recordings; what it reached is reported
        for i, e in enumerate(effects):
            for attempt in range(4):
                record(build, folder, case, [e], "single.csv")
                c = rms_change(clean, read_columns(os.path.join(folder, "single.csv")))
                e = dict(e, solo_rms_change=c)
                if 0.02 <= c <= 0.10 or attempt == 3:
                    break
                e = scaled(e, 0.05 / max(c, 1e-6))
            effects[i] = e
        record(build, folder, case, effects, "recording.csv")
        change = rms_change(clean, read_columns(os.path.join(folder, "recording.csv")))
    else:
        shutil.copy(os.path.join(folder, "clean.csv"), os.path.join(folder, "recording.csv"))
    t1 = time.time()
    diag = subprocess.run([os.path.join(build, "apps", "flexdiag"), "--scenario", "nominal.yaml", "--recording",
                           "recording.csv", "--out", "diagnosis", "--threads", "1", "--quiet"],
                          cwd=folder, capture_output=True, text=True)
    t2 = time.time()
    result = dict(id=cid, case=case, effects=effects, rms_change=change, record_s=t1 - t0, diagnose_s=t2 - t1,
                  exit=diag.returncode, stderr=diag.stderr[-2000:])
    if diag.returncode == 0:
        with open(os.path.join(folder, "diagnosis", "report.json")) as f:
            report = json.load(f)
        result["verdict"] = report["verdict"]
        result["named"] = [dict(name=e["name"], parameters=e.get("parameters", {}), interval95=e.get("interval95", {}),
                                at_bound=e.get("at_bound", [])) for e in report["effects"]]
    return result


def named_effects(r):
    """The effects a report names, each with its own parameters: a pair is one entry "a+b" keyed "a.param"."""
    out = []
    for n in r.get("named", []):
        kinds = n["name"].split("+")
        for k in kinds:
            strip = (lambda d: {key.split(".", 1)[1]: v for key, v in d.items() if key.startswith(k + ".")}) \
                if len(kinds) > 1 else (lambda d: d)
            out.append(dict(name=k, parameters=strip(n["parameters"]), interval95=strip(n["interval95"])))
    return out


def score(results):
    """Per case: named right, and for every concealed effect named its relative error and interval coverage."""
    for r in results:
        concealed = sorted(e["kind"] for e in r["effects"])
        effects = named_effects(r)
        named = sorted(e["name"] for e in effects)
        r["right"] = r["exit"] == 0 and named == concealed
        r["false_alarm"] = not concealed and bool(named)
        r["params"] = []
        for e in r["effects"]:
            found = [n for n in effects if n["name"] == e["kind"]]
            if not found or e["param"] not in found[0]["parameters"]:
                continue
            fit = found[0]["parameters"][e["param"]]
            lo_hi = found[0]["interval95"].get(e["param"])
            ref = 1.0 if EFFECTS[e["kind"]].get("unit_scale") else 0.0
            err = abs((fit - ref) - (e["value"] - ref)) / abs(e["value"] - ref)
            covered = bool(lo_hi) and lo_hi[0] is not None and lo_hi[0] <= e["value"] <= lo_hi[1]
            r["params"].append(dict(kind=e["kind"], true=e["value"], fit=fit, interval95=lo_hi, rel_error=err,
                                    covered=covered))
    n = len(results)
    clean = [r for r in results if not r["effects"]]
    named_cases = [r for r in results if r["right"] and r["effects"]]
    params = [p for r in named_cases for p in r["params"]]
    return dict(cases=n, right=sum(r["right"] for r in results), clean=len(clean),
                false_alarms=sum(r["false_alarm"] for r in clean),
                params=len(params), within_15=sum(p["rel_error"] <= 0.15 for p in params),
                covered=sum(p["covered"] for p in params),
                failed_runs=sum(r["exit"] != 0 for r in results))


def summary_md(results, s, wall):
    out = [f"{s['cases']} cases, {wall / 60:.1f} min wall; named right {s['right']}/{s['cases']} "
           f"({100 * s['right'] / s['cases']:.0f} %, target >= 90 %); false alarms {s['false_alarms']}/{s['clean']} "
           f"clean (target 0); main parameter within 15 % in {s['within_15']}/{s['params']} of the named effects "
           f"(target >= 90 %); true value inside the reported 95 % interval in {s['covered']}/{s['params']} "
           f"(target >= 85 %); runs that failed: {s['failed_runs']}.", "",
           "| concealed | cases | named right | named instead (count) |", "| --- | --- | --- | --- |"]
    rows = {}
    for r in results:
        key = " + ".join(sorted(e["kind"] for e in r["effects"])) or "nothing"
        key = key if len(r["effects"]) < 2 else "two effects"
        row = rows.setdefault(key, dict(n=0, right=0, instead={}))
        row["n"] += 1
        row["right"] += r["right"]
        if not r["right"]:
            got = " + ".join(sorted(e["name"] for e in named_effects(r))) or (
                "nothing" if r["exit"] == 0 else f"exit {r['exit']}")
            row["instead"][got] = row["instead"].get(got, 0) + 1
    for key in sorted(rows):
        row = rows[key]
        inst = ", ".join(f"{k} ({v})" for k, v in sorted(row["instead"].items()))
        out.append(f"| {key} | {row['n']} | {row['right']} | {inst} |")
    out += ["", "| case | concealed (true value, its RMS change alone) | RMS change | verdict | parameter error | in 95 % interval | diagnosis [s] |",
            "| --- | --- | --- | --- | --- | --- | --- |"]
    for r in results:
        conc = ", ".join(f"{e['kind']} {e['param']}={e['value']:.4g} ({100 * e['solo_rms_change']:.1f} %)"
                         for e in r["effects"]) or "nothing"
        errs = ", ".join(f"{100 * p['rel_error']:.1f} %" for p in r["params"]) or "-"
        cov = ", ".join("yes" if p["covered"] else "no" for p in r["params"]) or "-"
        verdict = r.get("verdict", f"exit {r['exit']}")
        out.append(f"| {r['id']} ({r['case']['loop']}) | {conc} | {100 * r['rms_change']:.1f} % | {verdict} | {errs} | "
                   f"{cov} | {r['diagnose_s']:.1f} |")
    return "\n".join(out) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default="build")
    ap.add_argument("--out", required=True)
    ap.add_argument("--cases", type=int, default=60)
    ap.add_argument("--seed", type=int, default=17)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--check", action="store_true")
    ap.add_argument("--rescore", action="store_true", help="score OUT/results.json again")
    a = ap.parse_args()
    if a.cases < 3:
        sys.exit("--cases: at least 3 (clean, single and two-effect cases)")
    if a.rescore:  # score an earlier run again (results.json), without recording or diagnosing
        with open(os.path.join(a.out, "results.json")) as f:
            old = json.load(f)
        return finish(a, old["results"], old["wall_s"])
    build = os.path.abspath(a.build)
    os.makedirs(a.out, exist_ok=True)
    n_clean = max(1, a.cases // 6)  # 10 of 60
    n_pair = max(1, a.cases // 6)
    kinds = ["clean"] * n_clean + ["pair"] * n_pair + ["single"] * (a.cases - n_clean - n_pair)
    cases = [(f"c{i:02d}", draw_case(a.seed * 1000 + i, kinds[i])) for i in range(a.cases)]
    t0 = time.time()
    with cf.ThreadPoolExecutor(max_workers=a.jobs) as pool:
        results = list(pool.map(lambda c: run_case(build, a.out, c[0], c[1]), cases))
    return finish(a, results, time.time() - t0)


def finish(a, results, wall):
    s = score(results)
    with open(os.path.join(a.out, "results.json"), "w") as f:
        json.dump(dict(summary=s, wall_s=wall, results=results), f, indent=1)
    text = summary_md(results, s, wall)
    with open(os.path.join(a.out, "summary.md"), "w") as f:
        f.write(text)
    print(text.split("\n")[0])
    if a.check:
        ok = (s["right"] >= 0.9 * s["cases"] and s["false_alarms"] == 0 and s["params"] > 0 and
              s["within_15"] >= 0.9 * s["params"] and s["covered"] >= 0.85 * s["params"])
        sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
