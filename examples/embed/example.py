"""example.py - run a .drl script from Python (python/drl.py over libdrl)
and show a run's signals as a pandas DataFrame, units in its attrs.

    PYTHONPATH=/usr/local/share/drl/python python3 example.py script.drl [NAME=VALUE]...
"""
import sys

import drl

sets = dict(a.split("=", 1) for a in sys.argv[2:])
try:
    res = drl.run(sys.argv[1], set=sets)
except drl.DrlError as e:
    print("error at %s:%d:%d: %s" % (e.file, e.line, e.col, e.message), file=sys.stderr)
    sys.exit(e.status)
for line in res.output:
    print("|", line)
for name, r in res.runs.items():
    df = r.frame()
    print("run %s: %d rows, columns %s" % (name, len(df), " ".join(df.columns)))
    print("  peak prot %.0f %s (logged rows), %.0f %s (every step)"
          % (df["prot"].max(), df.attrs["units"]["prot"], r.peak("prot"), r.unit("prot")))
    print(df[["t", "depth", "feed", "prot", "rn"]].tail(3).to_string(index=False))
sys.exit(res.status)
