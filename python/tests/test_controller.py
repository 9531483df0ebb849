"""Controllers written in Python: the built-in joint PD's result to 1e-12, an LQR designed in reset(), and
the errors a wrong law gets."""
import time

import numpy as np
import pytest

import flexlink
from conftest import ROOT

DEFAULT = ROOT / "data/scenarios/default.yaml"


class PythonPd(flexlink.Controller):
    """(6.85) as JointPd evaluates it: kp (θ_d − θ) + kd (0 − θ̇) + 0 (no gravity compensation)."""

    def __init__(self, kp, kd, setpoint, rate):
        self.kp, self.kd, self.setpoint, self._rate = np.asarray(kp), np.asarray(kd), np.asarray(setpoint), rate
        self.calls = 0

    def rate(self):
        return self._rate

    def update(self, m):
        self.calls += 1
        return self.kp * (self.setpoint - m.joint_angle) + self.kd * (0.0 - m.joint_rate) + 0.0


def assert_same(a, b, tol=1e-12):
    assert a.columns == b.columns
    for name in a.columns:
        span = max(np.ptp(a.table[name]), 1e-300)
        assert np.max(np.abs(a.table[name] - b.table[name])) <= tol * span, name


def test_a_sampled_python_pd_gives_the_builtin_result():
    builtin = flexlink.simulate(DEFAULT)
    pd = PythonPd([1.0], [0.5], [0.5], 1000.0)
    t0 = time.perf_counter()
    mine = flexlink.simulate(DEFAULT, controller=pd)
    elapsed = time.perf_counter() - t0
    assert_same(builtin, mine)
    assert pd.calls == 6001  # one update per sample, t = 0 … 6 s at 1 kHz
    print(f"python PD sampled at 1 kHz: {pd.calls} calls, {elapsed * 1e3:.1f} ms for the whole run")


def test_a_continuous_python_pd_gives_the_builtin_result():
    d = flexlink.scenario_dict(DEFAULT)
    del d["controller"]["rate"]
    d["simulate"]["duration"] = 1.0
    builtin = flexlink.simulate(d)
    pd = PythonPd([1.0], [0.5], [0.5], 0.0)
    mine = flexlink.simulate(d, controller=pd)
    assert_same(builtin, mine)
    assert pd.calls > 1000  # evaluated in the right-hand side


class Lqr(flexlink.Controller):
    """u = u_d − F Δx on linearize()'s (A, B) about the target, F from the continuous Riccati equation (scipy-free:
    the stable invariant subspace of the Hamiltonian)."""

    def __init__(self, theta_d):
        self.theta_d = theta_d

    def rate(self):
        return 1000.0

    def reads(self):
        return {"full_state": True}

    def reset(self, plant):
        q_d = flexlink.static_equilibrium(plant, np.array([self.theta_d]))
        lin = flexlink.linearize(plant, q_d)
        n = lin.A.shape[0]
        k = n // 2
        # the weights of the C++ test (test_controller.cpp): the modal deflections are ~1e-3, so weigh them up
        Q = np.diag([10.0] + [1e6] * (k - 1) + [1e-2] * k)
        R = np.eye(1)
        Hm = np.block([[lin.A, -lin.B @ np.linalg.solve(R, lin.B.T)], [-Q, -lin.A.T]])
        w, v = np.linalg.eig(Hm)
        s = v[:, w.real < 0]
        P = np.real(s[n:] @ np.linalg.inv(s[:n]))
        self.F = np.linalg.solve(R, lin.B.T @ P)
        self.x_d = np.concatenate([lin.q_d, np.zeros(lin.q_d.size)])
        self.u_d = lin.u_d

    def update(self, m):
        return self.u_d - self.F @ (np.concatenate([m.q, m.qd]) - self.x_d)


def test_an_lqr_written_in_python_damps_the_vibration_faster_than_the_pd():
    from flexlink.sweep import settling_time

    # at rest at the set point with the first mode deflected: how soon is δ_1 within 2 % of its start?
    d = flexlink.scenario_dict(DEFAULT)
    d["initial"] = {"theta": [0.5], "delta": [0.005, 0.0, 0.0]}
    d["simulate"]["duration"] = 3.0
    pd = flexlink.simulate(d)
    lqr = flexlink.simulate(d, controller=Lqr(0.5))
    # measured 1.334 s (PD) and 0.345 s (LQR): 3.9x; asserted at 2.9x
    assert settling_time(lqr, "delta1_1", final=0.0) < 0.35 * settling_time(pd, "delta1_1", final=0.0)
    # the joint's Coulomb friction (0.002 N m) holds the hub 0.0099 rad short: no integral action in an LQR
    assert abs(lqr.q[-1, 0] - 0.5) < 0.015


def test_wrong_laws_get_one_line_errors_naming_the_controller():
    class Wrong(PythonPd):
        def __init__(self, out):
            super().__init__([1.0], [0.5], [0.5], 1000.0)
            self.out = out

        def update(self, m):
            return self.out

    with pytest.raises(flexlink.InputError, match=r"^controller 'Wrong': update\(\) returned an array of shape \(2,\); expected \(1,\), one torque per joint$"):
        flexlink.simulate(DEFAULT, controller=Wrong(np.zeros(2)))
    with pytest.raises(flexlink.InputError, match=r"shape \(1, 1\); expected \(1,\)"):
        flexlink.simulate(DEFAULT, controller=Wrong(np.zeros((1, 1))))
    with pytest.raises(flexlink.InputError, match=r"returned 3 torques; expected 1"):
        flexlink.simulate(DEFAULT, controller=Wrong([0.0, 0.0, 0.0]))
    with pytest.raises(flexlink.InputError, match=r"must return the joint torques as an array of shape \(1,\), got str"):
        flexlink.simulate(DEFAULT, controller=Wrong("zero"))

    class Unmeasured(PythonPd):
        def reads(self):
            return {"sensors": ["tip_camera"]}

    with pytest.raises(flexlink.InputError, match=r"^controller 'Unmeasured': .*tip_camera"):
        flexlink.simulate(DEFAULT, controller=Unmeasured([1.0], [0.5], [0.5], 1000.0))
    with pytest.raises(flexlink.InputError, match=r"^controller 'PythonPd': .*rate"):
        flexlink.simulate(DEFAULT, controller=PythonPd([1.0], [0.5], [0.5], -1.0))

    class Typo(PythonPd):
        def reads(self):
            return {"joint_angle": True}

    with pytest.raises(flexlink.InputError, match=r"reads\(\): unknown key 'joint_angle'"):
        flexlink.simulate(DEFAULT, controller=Typo([1.0], [0.5], [0.5], 1000.0))


def test_an_exception_in_update_reaches_the_caller_as_itself():
    class Raises(PythonPd):
        def update(self, m):
            if m.t > 0.1:
                raise ZeroDivisionError("my bug")
            return super().update(m)

    for rate in (1000.0, 0.0):  # sampled, and inside the integrator's right-hand side
        with pytest.raises(ZeroDivisionError, match="my bug"):
            flexlink.simulate(DEFAULT, controller=Raises([1.0], [0.5], [0.5], rate))
