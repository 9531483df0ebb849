"""Monte Carlo of the joint PD of default.yaml on Dask: ±20 % stiffness, ±50 % payload, Coulomb friction
0-4 mN m; the distribution of its settling time and residual vibration, plotted.
usage: python examples/python/03_monte_carlo.py [--cases N] [--plot FILE] [--scheduler ADDRESS]"""
import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import flexlink
from flexlink import sweep


def perturb(d, rng):
    d["links"][0]["flexural_rigidity"] *= rng.uniform(0.8, 1.2)
    d["payload"]["mass"] *= rng.uniform(0.5, 1.5)
    d["joints"][0]["friction"]["coulomb"] = rng.uniform(0.0, 0.004)


def measure(r):
    return {"settling_time": sweep.settling_time(r, "theta1", band=0.02, final=0.5),
            "residual_strain": sweep.residual_vibration(r, "strain_base", after=3.0),
            "final_theta": float(r.q[-1, 0])}


if __name__ == "__main__":
    a = argparse.ArgumentParser()
    a.add_argument("--cases", type=int, default=200)
    a.add_argument("--plot", default="03_monte_carlo.png")
    a.add_argument("--scheduler", help="a running dask scheduler; default: a LocalCluster of 2 workers")
    args = a.parse_args()
    client = None
    if args.scheduler:
        from distributed import Client

        client = Client(args.scheduler)
    cases = sweep.monte_carlo(flexlink.scenario_dict("data/scenarios/default.yaml"), perturb, n=args.cases, seed=2026)
    rows = sweep.simulate_many(cases, measure=measure, client=client)
    ok = [r for r in rows if r["error"] is None]
    ts = np.array([r["settling_time"] for r in ok])
    rs = np.array([r["residual_strain"] for r in ok])
    never = np.isnan(ts)
    print(f"{len(ok)} of {len(rows)} cases ran; {never.sum()} do not settle within 2 % of 0.5 rad in the 6 s")
    if (~never).any():
        print(f"settling time: median {np.median(ts[~never]):.3f} s, 5-95 % {np.percentile(ts[~never], 5):.3f}-"
              f"{np.percentile(ts[~never], 95):.3f} s")
    print(f"residual strain after 3 s: median {np.median(rs):.3g}, 95 % {np.percentile(rs, 95):.3g}")
    fig, ax = plt.subplots(1, 2, figsize=(8, 3))
    ax[0].hist(ts[~never], bins=20)
    ax[0].set_xlabel("settling time (2 %) [s]")
    ax[0].set_ylabel("cases")
    ax[1].hist(rs, bins=20)
    ax[1].set_xlabel("residual strain p-p after 3 s")
    fig.tight_layout()
    fig.savefig(args.plot, dpi=100)
