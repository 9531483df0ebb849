"""Simulate a scenario from Python: numpy arrays of the result, and a plot of the hub angle and tip strain."""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

import flexlink

r = flexlink.simulate(flexlink.load_scenario("data/scenarios/deluca_panzer_2008.yaml"))
print(r.summary)
print("t", r.t.shape, "q", r.q.shape, "(theta1, delta1_1..3)", "u", r.u.shape, "sensors", list(r.sensors))
print(f"final hub angle {r.q[-1, 0]:.6f} rad, peak strain {abs(r.sensors['strain_base']).max():.3e}")

fig, ax = plt.subplots(2, 1, sharex=True, figsize=(6, 4))
ax[0].plot(r.t, r.q[:, 0])
ax[0].set_ylabel("theta1 [rad]")
ax[1].plot(r.t, r.sensors["strain_base"])
ax[1].set_ylabel("strain at the base")
ax[1].set_xlabel("t [s]")
fig.savefig(sys.argv[1] if len(sys.argv) > 1 else "01_simulate.png", dpi=100)
