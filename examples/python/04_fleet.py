"""A fleet diagnosis on Dask: flexdiag over the proof recordings of data/recordings (one arm each), with a
table of what was found where. usage: python examples/python/04_fleet.py [--scheduler ADDRESS]"""
import argparse
import glob

import flexlink  # noqa: F401
from flexlink import sweep

a = argparse.ArgumentParser()
a.add_argument("--scheduler")
a.add_argument("--limit", type=int, default=0, help="only the first N recordings")
args = a.parse_args()
cases = [("data/recordings/nominal_open.yaml", f) for f in sorted(glob.glob("data/recordings/open_*.csv"))
         if not f.endswith("_input.csv")]
cases = cases[: args.limit] if args.limit else cases
client = None
if args.scheduler:
    from distributed import Client

    client = Client(args.scheduler)
rows = sweep.diagnose_many(cases, client=client, threads=1)
for r in rows:
    r["recording"] = r["recording"].split("/")[-1]
print(sweep.table(rows, ["recording", "verdict_line", "error"]))
