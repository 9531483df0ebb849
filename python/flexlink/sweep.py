"""Sweeps on Dask: simulate or diagnose many scenarios or recordings on a distributed.Client.

Each task loads its scenario on the worker (dicts and paths travel, C++ objects do not), runs it, and returns
one row (a dict) of plain numbers that a `measure` function takes from the result. A task that fails gives a
row with its "error" (the one-line message) and the others are returned; rows come back in input order,
whatever order the workers finished in, so a sweep gives the same table as the serial loop, bit for bit.

    from flexlink import sweep
    base = flexlink.scenario_dict("data/scenarios/default.yaml")
    cases = sweep.monte_carlo(base, perturb, n=200, seed=1)     # reproducible: one seed per task
    rows = sweep.simulate_many(cases, measure=my_measure)       # a LocalCluster with 2 workers by default
"""
from __future__ import annotations

import contextlib
import copy
from typing import Any, Callable, Iterable, Mapping, Sequence

import numpy as np


def monte_carlo(base: Mapping, perturb: Callable[[dict, np.random.Generator], dict | None], n: int,
                seed: int = 0) -> list[dict]:
    """n scenario dicts: perturb(copy of base, rng_i) for i < n, with rng_i a generator of its own
    (numpy SeedSequence(seed).spawn(n)[i]), so task i draws the same values however the sweep is scheduled.
    perturb changes the dict in place (or returns a new one); each case records its seed as `_seed`."""
    if n < 1:
        raise ValueError(f"monte_carlo: n must be at least 1, got {n}")
    out = []
    for i, child in enumerate(np.random.SeedSequence(seed).spawn(n)):
        d = copy.deepcopy(dict(base))
        r = perturb(d, np.random.default_rng(child))
        d = d if r is None else r
        d["name"] = f"{d.get('name', 'case')}_{i}"
        out.append(d)
    return out


# ---- measures: what a row keeps of a simulation -----------------------------------------------------------

def settling_time(r, channel: str, band: float = 0.02, final: float | None = None) -> float:
    """Time after which `channel` (a sensor or any CSV column) stays within band·|step| of its final value
    (default its last sample), the step counted from its first sample; 0 if it never leaves, NaN if never in."""
    y = r.table[channel]
    yf = y[-1] if final is None else final
    tol = band * max(abs(yf - y[0]), 1e-300)
    outside = np.nonzero(np.abs(y - yf) > tol)[0]
    if outside.size == 0:
        return 0.0
    if outside[-1] == y.size - 1:
        return float("nan")
    return float(r.t[outside[-1] + 1])


def residual_vibration(r, channel: str, after: float) -> float:
    """Peak-to-peak of `channel` over t ≥ after, less its mean (the vibration left when the move is done)."""
    y = r.table[channel][r.t >= after]
    return float(np.max(y) - np.min(y)) if y.size else float("nan")


def default_measure(r) -> dict:
    """Final joint angles [rad], peak |u| [N m] and the integrator's steps."""
    return {"final_theta": r.q[-1, : r.joints].tolist(), "peak_torque": float(np.max(np.abs(r.u))) if r.u.size else 0.0,
            "steps": r.stats["steps"]}


# ---- tasks (run on the workers) ---------------------------------------------------------------------------

def _name(item: Any, i: int) -> str:
    if isinstance(item, Mapping):
        return str(item.get("name", f"case_{i}"))
    return str(item)


def _simulate_task(i: int, scenario: Any, measure: Callable, base_dir: str | None) -> dict:
    import flexlink

    row: dict = {"index": i, "name": _name(scenario, i), "error": None}
    try:
        r = flexlink.simulate(flexlink.load_scenario(scenario, base_dir=base_dir))
        row.update(measure(r))
    except Exception as e:  # one failing case is reported in its row; the sweep goes on
        row["error"] = f"{type(e).__name__}: {e}"
    return row


def _diagnose_task(i: int, case: tuple, options: dict) -> dict:
    import flexlink

    scenario, recording = case
    row: dict = {"index": i, "name": _name(scenario, i), "recording": str(recording), "error": None}
    try:
        d = flexlink.diagnose(scenario, recording, **options)
        row["verdict"] = d.verdict
        row["verdict_line"] = d.verdict_line
        selected = d.selected[0] if d.selected else None
        nominal = d.candidates[0]["heldout_before"] if d.candidates else float("nan")  # the nominal model's
        row["effect"] = selected["name"] if selected else None
        row["parameters"] = selected["parameters"] if selected else []
        row["heldout_before"] = nominal
        row["heldout_after"] = selected["heldout_after"] if selected else nominal
        row["run_time"] = d.run_time
    except Exception as e:
        row["error"] = f"{type(e).__name__}: {e}"
    return row


# ---- the sweeps -------------------------------------------------------------------------------------------

@contextlib.contextmanager
def _client(client):
    if client is not None:
        yield client
        return
    from distributed import Client, LocalCluster

    # processes, one thread each: the GIL is released inside the C++ library, but a worker per core keeps
    # Python-side measures parallel too
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Client(cluster) as c:
        yield c


def _run(client, task, args: list[tuple], names: Sequence[str]) -> list[dict]:
    """Submits task(*args[i]) for every i and returns the rows in input order. A task that did not return (its
    worker died, …) is run again alone: a dying worker takes the tasks it was holding with it, and Dask then
    blames them too (KilledWorker); alone, only the task that kills its worker fails, and its row says why."""
    futures = [client.submit(task, *a, pure=False) for a in args]
    rows: list = [None] * len(args)
    suspects = []
    for i, f in enumerate(futures):
        try:
            rows[i] = f.result()
        except Exception:
            suspects.append(i)
    for i in suspects:
        try:
            rows[i] = client.submit(task, *args[i], pure=False).result()
        except Exception as e:
            rows[i] = {"index": i, "name": names[i], "error": f"{type(e).__name__}: {e}"}
    return rows


def simulate_many(scenarios: Iterable, measure: Callable = default_measure, client=None,
                  base_dir: str | None = None, serial: bool = False) -> list[dict]:
    """Simulates every scenario (dicts or paths) on `client` (default: a LocalCluster of 2 worker processes)
    and returns one row per scenario, in input order: index, name, error (None or the message) and what
    measure(result) returns. serial=True runs the same tasks in this process (the reference for a sweep)."""
    items = list(scenarios)
    names = [_name(s, i) for i, s in enumerate(items)]
    if serial:
        return [_simulate_task(i, s, measure, base_dir) for i, s in enumerate(items)]
    with _client(client) as c:
        return _run(c, _simulate_task, [(i, s, measure, base_dir) for i, s in enumerate(items)], names)


def diagnose_many(cases: Iterable[tuple], client=None, serial: bool = False, **options) -> list[dict]:
    """flexdiag over many (scenario, recording) pairs — a fleet of arms — one row each: verdict, the effect and
    its parameters (value, sigma, interval95), held-out NRMSE before and after, run time, or the error.
    options go to flexlink.diagnose (replay, threads, input_columns, out is not allowed: rows are the output)."""
    if "out" in options:
        raise ValueError("diagnose_many: rows are the output; write reports with flexlink.diagnose(out=...)")
    items = list(cases)
    names = [_name(c[0], i) for i, c in enumerate(items)]
    if serial:
        return [_diagnose_task(i, c, options) for i, c in enumerate(items)]
    with _client(client) as c:
        return _run(c, _diagnose_task, [(i, case, options) for i, case in enumerate(items)], names)


def table(rows: Sequence[Mapping], columns: Sequence[str] | None = None) -> str:
    """The rows as an aligned text table (columns: default every key of the first row)."""
    if not rows:
        return ""
    cols = list(columns or rows[0].keys())

    def cell(v):
        if isinstance(v, float):
            return f"{v:.4g}"
        if isinstance(v, (list, tuple)):
            return "[" + ", ".join(cell(x) for x in v) + "]"
        return "" if v is None else str(v)

    cells = [[cell(r.get(c)) for c in cols] for r in rows]
    width = [max(len(c), *(len(x[k]) for x in cells)) for k, c in enumerate(cols)]
    lines = ["  ".join(c.ljust(w) for c, w in zip(cols, width))]
    lines += ["  ".join(x.ljust(w) for x, w in zip(row, width)) for row in cells]
    return "\n".join(lines)
