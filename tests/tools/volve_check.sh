#!/bin/sh
# volve_check.sh - a development check on a real MWD log: the Volve F-7
# well's (Equinor's Volve data, CC BY-NC-SA), read where it is kept; its
# licence forbids copying it, or any part of it, into the project.  Not in
# make check: it runs only where the file is.  It reads the log with
# `data`, fits the layers and prints the layers found, the ln-ROP RMSE of
# one global law and of the layers, on all samples and held out, and the
# fit time.
#   [CRIT=holdout] [MIN="20 m"] sh tests/tools/volve_check.sh [LOG]   (DRL=build/drl)
DRL=${DRL:-build/drl}
LOG=${1:-/work/shared/real-logs/usrop_a1_volve_f7.csv}
MIN=${MIN:-10 m}
CRIT=${CRIT:-bic}   # or holdout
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
fit volve_fit { data: volve, drill: rig, min_thickness: $MIN, criterion: "$CRIT" }
print "layers found", len(volve_fit.layers)
print "ln-ROP RMSE global", volve_fit.rmse_before, "layered", volve_fit.rmse_after
print "held out global", volve_fit.holdout_before, "layered", volve_fit.holdout_after
print "cut", 100 * (1 - volve_fit.rmse_after / volve_fit.rmse_before), "% (held out",
      100 * (1 - volve_fit.holdout_after / volve_fit.holdout_before), "%)"
EOF
start=$(date +%s.%N)
"$DRL" fit "$T/volve.drl" --json "$T/volve.json" --out "$T/out" || exit $?
end=$(date +%s.%N)
echo "drl fit wall time (read, fit, report): $(echo "$end - $start" | bc) s"
if [ -x /usr/bin/python3 ]; then
    /usr/bin/python3 - "$T/volve.json" <<'PYEOF'
import json, sys
d = json.load(open(sys.argv[1]))
d = d["reports"][0] if "reports" in d else d
print("%-4s %10s %6s %8s %8s %8s" % ("", "top ft", "n", "a1", "a2", "a3"))
for i, l in enumerate(d["layers"], 1):
    a = l["a"]
    print("%-4d %10.1f %6s %8.4g %8.3f %8.3f" % (i, l["top"], l.get("n", ""), a["a1"], a["a2"], a["a3"]))
print("fit time (drl's own): %.3f s" % d["seconds"])
PYEOF
fi
