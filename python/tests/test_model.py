"""Modes, transfer functions, plants, linearize and the planners from Python equal the apps' output."""
import io
import csv

import numpy as np
import pytest

import flexlink
from conftest import ROOT, read_csv, run_app

DLP = ROOT / "data/scenarios/deluca_panzer_2008.yaml"
FOREARM = ROOT / "data/scenarios/two_link_flexible_forearm.yaml"


def app_table(*args):
    p = run_app("flexmodes", *args)
    assert p.returncode == 0, p.stderr
    rows = list(csv.reader(io.StringIO(p.stdout)))
    return rows[0], rows[1:]


def test_frequencies_equal_flexmodes():
    names, rows = app_table(DLP)
    f = flexlink.frequencies(flexlink.load_scenario(DLP))
    assert list(f) == names
    for k, n in enumerate(names):
        assert np.array_equal(f[n], [float(r[k]) for r in rows]), n
    np.testing.assert_allclose(f["freq_hz"], [4.05, 12.34, 22.87], rtol=5e-3)  # De Luca-Panzer (seed 003)


def test_arm_frequencies_and_shapes_equal_flexmodes():
    names, rows = app_table(FOREARM, "--arm", "free")
    f = flexlink.arm_frequencies(flexlink.load_scenario(FOREARM))
    for k, n in enumerate(names):
        assert np.array_equal(f[n], [float(r[k]) for r in rows]), n
    names, rows = app_table(DLP, "--shapes", "11", "--derivative", "2")
    s = flexlink.mode_shapes(flexlink.load_scenario(DLP), points=11, derivative=2)
    for k, n in enumerate(names):
        assert np.array_equal(s[n], [float(r[k]) for r in rows]), n


def test_transfer_function_equals_flexmodes():
    names, rows = app_table(DLP, "--transfer", "tip")
    tf = flexlink.transfer_function(flexlink.load_scenario(DLP), "tip")
    poles = [complex(float(r[1]), float(r[2])) for r in rows if r[0] == "pole"]
    zeros = [complex(float(r[1]), float(r[2])) for r in rows if r[0] == "zero"]
    gain = [float(r[1]) for r in rows if r[0] == "gain"]
    assert np.array_equal(tf.poles, poles) and np.array_equal(tf.zeros, zeros) and [tf.gain] == gain
    # the lightly damped pair of mode 1 at 25.46 rad/s (4.052 Hz)
    assert np.min(np.abs(np.abs(tf.poles) - 25.4617)) < 1e-3


def test_plant_and_linearize():
    s = flexlink.load_scenario(FOREARM)
    p = flexlink.plant(s)
    n = p.dofs
    rng = np.random.default_rng(3)
    q, qd, u = rng.normal(size=n) * 0.1, rng.normal(size=n) * 0.1, rng.normal(size=p.joints)
    H = p.inertia_matrix(q)
    assert np.allclose(H, H.T) and np.all(np.linalg.eigvalsh(H) > 0)
    # H q̈ = Bᵀu − c − g − Kq − Dq̇ (6.77): two torques at the same state differ by H⁻¹Bᵀ Δu
    a0 = p.forward_dynamics(q, qd, np.zeros(p.joints))
    a1 = p.forward_dynamics(q, qd, u)
    lin = flexlink.linearize(p, flexlink.static_equilibrium(p, np.zeros(p.joints)))
    np.testing.assert_allclose(H @ (a1 - a0), lin.Bt @ u, rtol=0, atol=1e-10 * np.max(np.abs(lin.Bt @ u)))
    assert lin.A.shape == (2 * n, 2 * n) and lin.B.shape == (2 * n, p.joints)
    # the linearisation's undamped frequencies are flexmodes --arm free's (rigid-body zeros left out)
    M = np.linalg.solve(lin.H, lin.K)
    w = np.sort(np.sqrt(np.abs(np.linalg.eigvals(M).real)))
    f_free = flexlink.arm_frequencies(s)["omega_rad_s"]
    np.testing.assert_allclose(w[-f_free.size:], f_free, rtol=1e-9)
    with pytest.raises(flexlink.InputError, match="^link 3 out of range 1..2"):
        p.point_position(3, 0.1, q)


def test_plan_equals_flextraj(tmp_path):
    p = run_app("flextraj", DLP, "-o", tmp_path / "traj.csv", "--quiet")
    assert p.returncode == 0, p.stderr
    want = read_csv(tmp_path / "traj.csv")
    table, report = flexlink.plan(flexlink.load_scenario(DLP))
    assert list(table) == list(want)
    for n in want:
        assert np.array_equal(table[n], want[n]), n
    assert report["duration"] == pytest.approx(2.0) and "summary" in report
    with pytest.raises(flexlink.InputError, match="no trajectory section to plan"):
        flexlink.plan(flexlink.load_scenario(ROOT / "data/scenarios/default.yaml"))


def test_every_scenario_function_takes_a_path_a_dict_or_a_scenario():
    d = flexlink.scenario_dict(DLP)
    by_path, by_dict = flexlink.frequencies(DLP), flexlink.frequencies(d)
    assert all(np.array_equal(by_path[k], by_dict[k]) for k in by_path)
    assert np.array_equal(flexlink.transfer_function(DLP, "hub").poles, flexlink.transfer_function(d, "hub").poles)
    p = flexlink.plant(DLP)
    q = np.array([0.3, 0.01, -0.002, 0.0005])
    # the unconstrained modes leave the hub clamped to the link (φ'(0) = 0): the encoder reads θ
    assert p.joint_angle(1, q) == pytest.approx(0.3, abs=1e-15)
    assert p.curvature(1, 0.0, np.zeros(4)) == 0.0 and p.curvature(1, 0.0, q) != 0.0
    with pytest.raises(flexlink.InputError, match="^joint 2 out of range 1..1"):
        p.joint_angle(2, q)
