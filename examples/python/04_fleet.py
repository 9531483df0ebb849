"""A fleet diagnosis on Dask: flexdiag over the open-loop proof recordings of data/recordings (one arm each), with
a table of what was found where. usage: python examples/python/04_fleet.py [--limit N] [--scheduler ADDRESS]"""
import argparse
import glob

from flexlink import sweep


def main():
    a = argparse.ArgumentParser()
    a.add_argument("--scheduler", help="a running dask scheduler; default: a LocalCluster of 2 workers")
    a.add_argument("--limit", type=int, default=0, help="only the first N recordings")
    args = a.parse_args()
    # each arm's nominal model: the unmodelled-mode recording is of the 5-mode arm, its model keeps 3 modes
    # (data/recordings/make_recordings.sh)
    nominal = {"open_unmodelled_mode.csv": "data/recordings/nominal_open_3modes.yaml"}
    cases = [(nominal.get(f.split("/")[-1], "data/recordings/nominal_open.yaml"), f)
             for f in sorted(glob.glob("data/recordings/open_*.csv")) if not f.endswith("_input.csv")]
    cases = cases[: args.limit] if args.limit else cases
    client = None
    if args.scheduler:
        from distributed import Client

        client = Client(args.scheduler)
    rows = sweep.diagnose_many(cases, client=client, threads=1)  # one fitting thread per worker process
    for r in rows:
        r["recording"] = r["recording"].split("/")[-1]
        r["run_time"] = round(r.get("run_time") or 0.0, 1)
    print(sweep.table(rows, ["recording", "verdict_line", "run_time", "error"]))


if __name__ == "__main__":  # the worker processes import this file: start the cluster only here
    main()
