"""Your own controller in Python: an LQR designed in reset() on linearize()'s (A, B), plugged into simulate,
against the scenario's joint PD. Prints the cost of a Python update() call."""
import time

import numpy as np

import flexlink
from flexlink.sweep import settling_time


class Lqr(flexlink.Controller):
    def __init__(self, theta_d, rate=1000.0):
        self.theta_d, self._rate = theta_d, rate

    def rate(self):
        return self._rate  # sampled with zero-order hold

    def reads(self):
        return {"full_state": True}  # a simulation has q, q̇; a real arm would need an observer

    def reset(self, plant):
        lin = flexlink.linearize(plant, flexlink.static_equilibrium(plant, np.array([self.theta_d])))
        n = lin.A.shape[0]
        Q = np.diag([10.0] + [1e6] * (n // 2 - 1) + [1e-2] * (n // 2))  # deflections are ~1e-3: weigh them up
        Hm = np.block([[lin.A, -lin.B @ lin.B.T], [-Q, -lin.A.T]])      # R = 1
        w, v = np.linalg.eig(Hm)
        s = v[:, w.real < 0]                                               # the stable invariant subspace
        self.F = lin.B.T @ np.real(s[n:] @ np.linalg.inv(s[:n]))
        self.x_d, self.u_d = np.concatenate([lin.q_d, np.zeros(n // 2)]), lin.u_d

    def update(self, m):
        return self.u_d - self.F @ (np.concatenate([m.q, m.qd]) - self.x_d)


d = flexlink.scenario_dict("data/scenarios/default.yaml")
d["initial"] = {"theta": [0.5], "delta": [0.005, 0.0, 0.0]}  # at the set point, first mode deflected
d["simulate"]["duration"] = 3.0
pd = flexlink.simulate(d)
t0 = time.perf_counter()
lqr = flexlink.simulate(d, controller=Lqr(0.5))
wall = time.perf_counter() - t0
for name, r in (("joint PD", pd), ("LQR (Python)", lqr)):
    print(f"{name:13s} delta1_1 within 2 % after {settling_time(r, 'delta1_1', final=0.0):.3f} s")
print(f"3001 Python update() calls in a {wall * 1e3:.0f} ms run")
