"""Sweeps on Dask: a LocalCluster of 2 workers gives the serial loop's rows bit for bit, a failing case is
reported in its row, and the Monte Carlo example runs (small)."""
import os
import subprocess
import sys

import cloudpickle
import numpy as np
import pytest

import flexlink
from flexlink import sweep
from conftest import RECORDINGS, ROOT

# the workers cannot import this test module: send its functions by value
cloudpickle.register_pickle_by_value(sys.modules[__name__])

DEFAULT = ROOT / "data/scenarios/default.yaml"


def perturb(d, rng):
    d["simulate"]["duration"] = 1.0
    d["links"][0]["flexural_rigidity"] *= rng.uniform(0.8, 1.2)
    d["payload"]["mass"] *= rng.uniform(0.5, 1.5)
    d["joints"][0]["friction"]["coulomb"] = rng.uniform(0.0, 0.004)


def everything(r):
    return {"theta1": r.table["theta1"].copy(), "strain": r.table["strain_base"].copy(), "final": r.q[-1].tolist()}


@pytest.fixture(scope="module")
def client():
    from distributed import Client, LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as c, Client(c) as cl:
        yield cl


def test_forty_scenarios_on_two_workers_equal_the_serial_loop_bit_for_bit(client):
    cases = sweep.monte_carlo(flexlink.scenario_dict(DEFAULT), perturb, n=40, seed=7)
    assert cases == sweep.monte_carlo(flexlink.scenario_dict(DEFAULT), perturb, n=40, seed=7)  # reproducible
    parallel = sweep.simulate_many(cases, measure=everything, client=client)
    serial = sweep.simulate_many(cases, measure=everything, serial=True)
    assert [r["index"] for r in parallel] == list(range(40))
    assert len({r["final"][0] for r in serial}) == 40  # the cases differ
    for a, b in zip(parallel, serial):
        assert a["error"] is None and a["name"] == b["name"]
        assert np.array_equal(a["theta1"], b["theta1"]) and np.array_equal(a["strain"], b["strain"])
        assert a["final"] == b["final"]


def test_a_failing_case_is_reported_and_the_others_returned(client):
    cases = sweep.monte_carlo(flexlink.scenario_dict(DEFAULT), perturb, n=3, seed=1)
    cases[1]["links"][0]["lenght"] = 0.7
    cases.append(str(ROOT / "no_such_scenario.yaml"))
    rows = sweep.simulate_many(cases, client=client)
    assert [r["error"] is None for r in rows] == [True, False, True, False]
    assert rows[1]["error"].startswith("InputError: scenario dict: links[0].lenght: unknown key")
    assert "no_such_scenario.yaml" in rows[3]["error"]
    assert rows[2]["final_theta"][0] == flexlink.simulate(cases[2]).q[-1, 0]


def dies_on_case_1(r):
    if "'default_1'" in r.summary:
        os._exit(3)  # the worker process dies, as on a crash in native code
    return {"final": float(r.q[-1, 0])}


def test_a_case_that_kills_its_worker_is_reported_and_the_others_returned(client):
    cases = sweep.monte_carlo(flexlink.scenario_dict(DEFAULT), perturb, n=4, seed=1)
    rows = sweep.simulate_many(cases, measure=dies_on_case_1, client=client)
    assert [r["error"] is None for r in rows] == [True, False, True, True]
    assert rows[1]["error"].startswith("KilledWorker")
    assert [rows[i]["final"] for i in (0, 2, 3)] == [flexlink.simulate(cases[i]).q[-1, 0] for i in (0, 2, 3)]


def test_a_fleet_diagnosis_reports_each_arm(client):
    nominal = str(RECORDINGS / "nominal_open.yaml")
    rows = sweep.diagnose_many([(nominal, str(RECORDINGS / "open_payload_mass.csv")),
                                (nominal, str(RECORDINGS / "no_such_recording.csv"))], client=client, threads=1)
    assert rows[0]["error"] is None and rows[0]["verdict"] == "missing: payload_mass"
    assert rows[0]["parameters"][0]["value"] == pytest.approx(0.015, rel=0.05)
    assert rows[1]["error"].startswith("InputError") and "no_such_recording.csv" in rows[1]["error"]
    assert "payload_mass" in sweep.table(rows, ["name", "recording", "verdict", "error"])


def test_the_monte_carlo_example_runs_small(tmp_path):
    p = subprocess.run([sys.executable, str(ROOT / "examples/python/03_monte_carlo.py"), "--cases", "8",
                        "--plot", str(tmp_path / "mc.png")], capture_output=True, text=True, cwd=ROOT)
    assert p.returncode == 0, p.stderr
    assert (tmp_path / "mc.png").stat().st_size > 1000
    assert "settling time" in p.stdout
