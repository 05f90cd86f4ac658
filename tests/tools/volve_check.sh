#!/bin/sh
# volve_check.sh - a development check on a real MWD log: the Volve F-7
# well's (Equinor's Volve data, CC BY-NC-SA), read where it is kept; its
# licence forbids copying it, or any part of it, into the project.  Not in
# make check: it runs only where the file is.  It reads the log with
# `data`, fits the layers and prints the layers found, the ln-ROP RMSE of
# one global law and of the layers, on all samples and held out, and the
# fit time.
#   [MIN="20 m"] sh tests/tools/volve_check.sh [LOG]   (DRL=build/drl)
DRL=${DRL:-build/drl}
LOG=${1:-/work/shared/real-logs/usrop_a1_volve_f7.csv}
MIN=${MIN:-10 m}
if [ ! -f "$LOG" ]; then
    echo "volve_check: no $LOG here; skipped"
    exit 0
fi
case $LOG in /*) ;; *) LOG=$(pwd)/$LOG ;; esac
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
# the log's own names; WOB in kkgf (tonnes-force as the logger writes it),
# torque in kN.m, ROP in m/h, depth in m; off-bottom rows left out
cat >"$T/volve.drl" <<EOF
use "thesis"
data volve { file: "$LOG", depth: "Measured Depth m", depth_unit: 1 m,
  columns: { wob: column("Weight on Bit kkgf", scale = 1 kkgf),
             torque: column("Average Surface Torque kN.m", scale = 1 kN*m),
             rop: column("Rate of Penetration m/h", scale = 1 m/h),
             rpm: "Average Rotary Speed rpm" },
  where: rpm > 10 rpm and wob > 0.5 klbf and rop > 0.1 m/h }
# an offshore rig, not a blasthole drill: its torque (about 4 kN*m at
# 200 rpm) is below the P&H 120A's c0 + c1 N, so Prot = Pdist here
drill rig = drill { feed: ph120a_feed, rotary: ph120a_rotary, c0: 0 psi, c1: 0 psi/rpm }
fit by_holdout { data: volve, drill: rig, min_thickness: $MIN, criterion: "holdout" }
fit by_bic { data: volve, drill: rig, min_thickness: $MIN, criterion: "bic" }
EOF
start=$(date +%s.%N)
"$DRL" fit "$T/volve.drl" --json "$T/volve.json" --out "$T/out" || exit $?
end=$(date +%s.%N)
echo "drl fit wall time (read, fit, report): $(echo "$end - $start" | bc) s"
if [ -x /usr/bin/python3 ]; then
    /usr/bin/python3 - "$T/volve.json" <<'PYEOF'
import json, sys
j = json.load(open(sys.argv[1]))
for d in j["reports"] if "reports" in j else [j]:
    print("%s: %d layers by %s; ln-ROP RMSE %.4f -> %.4f (%.1f %%), held out %.4f -> %.4f (%.1f %%); fit %.3f s"
          % (d["name"], len(d["layers"]), d["criterion"], d["rmse_before"], d["rmse_after"],
             100 * (1 - d["rmse_after"] / d["rmse_before"]), d["holdout_before"], d["holdout_after"],
             100 * (1 - d["holdout_after"] / d["holdout_before"]), d["seconds"]))
    print("  %-4s %10s %6s %10s %8s %8s" % ("", "top ft", "n", "a1", "a2", "a3"))
    for i, l in enumerate(d["layers"], 1):
        a = l["a"]
        print("  %-4d %10.1f %6s %10.4g %8.3f %8.3f" % (i, l["top"], l.get("n", ""), a["a1"], a["a2"], a["a3"]))
PYEOF
fi
