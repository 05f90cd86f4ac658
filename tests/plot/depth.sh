#!/bin/sh
# Logs drawn by depth (plot { data: LOG, strata, model }): the figure is
# read back from gnuplot's SVG - depth runs down the page (the depth
# axis's labels and the ROP curve's points go down as depth grows), ROP on
# a log scale (its points where log10 puts them), the layer tops as lines
# across every track at their depths, the layer names beside; the model's
# ROP in the script's data equals a1 W^a2 N^a3 of each layer computed here
# from the CSV; a metric log in m, m/h and kPa is drawn in ft, ft/hr and
# psi; a window; off-bottom rows (rop 0) left off the log scale; what
# such a figure cannot do is an error; drl plot and drl report on a
# depth-indexed CSV (depth, no t) draw it so; a log in kkgf and kN*m has
# WOB and torque tracks, and the model's torque is its Prot times the
# drill's torque_per_psi on W = wob / bit_load.  The logs are written by
# this script (its own power laws, not drl's).
. "$(dirname "$0")/../cli/lib.sh"
PY=/usr/bin/python3
if ! command -v gnuplot >/dev/null 2>&1; then
    bad "gnuplot missing (make deps installs gnuplot-nox)"
    exit 1
fi

# three layers, tops 0, 100 and 200 ft; W and N vary; lognormal ROP noise;
# two off-bottom rows (rpm, feed and rop 0) at 150 and 151 ft
"$PY" - "$T" <<'PYEOF'
import math, random, sys
d = sys.argv[1]
random.seed(7)
lay = [(0, 0.03, 0.6, 1.0, 9.5, 0.5), (100, 0.08, 0.55, 0.9, 12.0, 0.48),
       (200, 0.015, 0.65, 1.05, 8.0, 0.52)]
with open(d + "/well.csv", "w") as f, open(d + "/metric.csv", "w") as g:
    f.write("depth,feed,rpm,rop,prot\n")
    g.write("Depth_m,FeedP_kPa,RPM,ROP_mh\n")
    for i in range(301):
        x = float(i)
        L = [l for l in lay if l[0] <= x][-1]
        W = 1500 + 500 * math.sin(x / 17.0)
        N = 90 + 20 * math.cos(x / 23.0)
        R = L[1] * W ** L[2] * N ** L[3] * math.exp(random.gauss(0, 0.1))
        P = L[4] * W ** L[5] + 325 + 1.8443 * N
        if i in (150, 151):
            W = N = R = 0.0
        f.write("%.1f,%.1f,%.2f,%.3f,%.1f\n" % (x, W, N, R, P))
        # the same hole in metric, every 0.5 m
        if i <= 200:
            g.write("%.1f,%.2f,%.2f,%.4f\n" % (i * 0.5, W * 6.894757293168, N, R * 0.3048))
PYEOF
cat >"$T/well.drl" <<'EOF'
use "thesis"
data well { file: "well.csv", depth: "depth",
            columns: { feed: "feed", rpm: "rpm", rop: "rop", prot: "prot" } }
rock top_r = rock { name: "Top Shale", a1: 0.03, a2: 0.6, a3: 1.0, a6: 9.5, a7: 0.5,
                    a8: 0.006, a9: 0.6, a10: 0.0 }
rock mid_r = rock { name: "Middle Sandstone", a1: 0.08, a2: 0.55, a3: 0.9, a6: 12,
                    a7: 0.48, a8: 0.016, a9: 0.55, a10: -0.1 }
rock low_r = rock { name: "Lower Limestone", a1: 0.015, a2: 0.65, a3: 1.05, a6: 8,
                    a7: 0.52, a8: 0.003, a9: 0.65, a10: 0.05 }
strata s = table { 0 ft: top_r, 100 ft: mid_r, 200 ft: low_r }
model m = model { drill: ph120a, strata: s }
plot p { data: well, strata: s, model: m }
print p.layers, p.series
plot w { data: well, strata: s, window: depth 50 ft .. 150 ft, signals: ["rop", "rpm"] }
data metric { file: "metric.csv", depth: "Depth_m", time_unit: 1 m,
              columns: { feed: column("FeedP_kPa", scale = 1 kPa), rpm: "RPM",
                         rop: column("ROP_mh", scale = 1 m/h) } }
plot mp { data: metric, strata: s }
EOF

# 1. drawn by gnuplot: read back from the SVG
expect_exit depth_plot 0 "$DRL" run "$T/well.drl" --out "$T/g"
grep -qx "3 6" "$T/out" && ok || { bad "the value: 3 layers, 6 series"; cat "$T/out"; }
if "$PY" - "$T/g" "$T/well.csv" <<'PYEOF'
import math, re, sys
d, csv = sys.argv[1], sys.argv[2]
svg = open(d + "/p.svg").read()
texts = re.findall(r'translate\(([0-9.]+),([0-9.]+)\)[^>]*>\s*<text>([^<]*)</text>', svg)
words = [t for _, _, t in texts]
for w in ["ROP (ft/hr)", "feed W (psi)", "N (rpm)", "Prot (psi)", "depth (ft)",
          "Top Shale", "Middle Sandstone", "Lower Limestone", "well", "model m"]:
    assert w in words, (w, words)
# the depth axis: its ticks and labels left of the first track, deeper
# lower down
ticks = re.findall(r"d='M88.00,([0-9.]+) L97.00,[^']*'/>\s*<g transform=\"translate\("
                   r"[0-9.]+,[0-9.]+\)[^>]*>\s*<text> ?([0-9]+)</text>", svg)
ax = sorted((float(y), float(t)) for y, t in ticks)
assert len(ax) >= 4 and [v for _, v in ax] == sorted(v for _, v in ax), ax
assert ax[0][1] == 0 and ax[-1][1] == 300, ax
y_of = lambda depth: ax[0][0] + (ax[-1][0] - ax[0][0]) * depth / 300.0
# the layer tops: one grey line across each of the 4 tracks at 100 and 200 ft
tops = re.findall(r"stroke='rgb\(108, 108, 108\)'\s+d='([^']*)'", svg)
assert len(tops) == 4, tops
for t in tops:
    ys = [float(v) for v in re.findall(r"[ML][0-9.]+,([0-9.]+)", t)]
    assert len(ys) == 4, t
    for want, got in zip([100, 100, 200, 200], ys):
        assert abs(y_of(want) - got) < 1.0, (want, got, y_of(want))
# names beside the last track, at their layers' middles
for name, mid in [("Top Shale", 50), ("Middle Sandstone", 150), ("Lower Limestone", 250)]:
    x, y, _ = [t for t in texts if t[2] == name][0]
    assert abs(float(y) - y_of(mid)) < 8, (name, y, y_of(mid))
# the log's ROP: the first curve in the log's colour, down the page in
# depth order, each point where a log10 scale puts it (ticks 10, 100, 1000)
rows = [l.split(",") for l in open(csv).read().split()[1:]]
rop = [(float(r[0]), float(r[3])) for r in rows if float(r[3]) > 0]
curve = re.findall(r"stroke='rgb\( 31,  95, 168\)'\s+d='([^']*)'", svg)[0]
pts = [(float(a), float(b)) for a, b in re.findall(r"([0-9.]+),([0-9.]+)", curve)][2:]
assert len(pts) == len(rop) == 299, (len(pts), len(rop))
assert all(b[1] > a[1] for a, b in zip(pts, pts[1:])), "ROP not drawn down the page"
# the ROP track's scale: its powers of ten along the top, left of the
# next track's
xt = sorted((math.log10(float(t)), float(x)) for x, y, t in texts
            if re.fullmatch(r"10+", t) and float(y) < 130 and float(x) < 240)
assert len(xt) >= 2, xt
(l0, x0), (l1, x1) = xt[0], xt[-1]
for (px, py), (dep, r) in zip(pts, rop):
    want = x0 + (x1 - x0) * (math.log10(r) - l0) / (l1 - l0)
    assert abs(px - want) < 0.6 and abs(py - y_of(dep)) < 0.6, (px, want, py, dep)
# the window: 50 to 150 ft, two tracks, the one layer top inside it
w = open(d + "/w.svg").read()
wt = re.findall(r'translate\(([0-9.]+),([0-9.]+)\)[^>]*>\s*<text>([^<]*)</text>', w)
wa = sorted(float(t) for x, y, t in wt if float(x) < 88 and re.fullmatch(r" ?[0-9]+", t))
assert 50 <= wa[0] <= 60 and 140 <= wa[-1] <= 150, wa
assert "ROP (ft/hr)" in [t for *_, t in wt] and "N (rpm)" in [t for *_, t in wt]
assert "Prot (psi)" not in [t for *_, t in wt]
assert len(re.findall(r"stroke='rgb\(108, 108, 108\)'", w)) == 2
# the metric log: 100 m is 328 ft; its ROP in ft/hr, its feed in psi
m = open(d + "/mp.svg").read()
mt = re.findall(r'translate\(([0-9.]+),([0-9.]+)\)[^>]*>\s*<text>([^<]*)</text>', m)
ma = sorted(float(t) for x, y, t in mt if float(x) < 88 and re.fullmatch(r" ?[0-9]+", t))
assert ma[0] == 0 and 300 <= ma[-1] <= 350, ma
assert "feed W (psi)" in [t for *_, t in mt]
# its layer tops at 100 and 200 ft, not 100 and 200 m
assert len(re.findall(r"stroke='rgb\(108, 108, 108\)'", m)) == 3
PYEOF
then ok; else bad "depth figures read back from the SVG"; fi

# 2. without gnuplot: the script's data - the model's ROP is a1 W^a2 N^a3
# of the layer at each depth, the off-bottom rows left out
DRL_GNUPLOT=/nonexistent/gnuplot "$DRL" run "$T/well.drl" --out "$T/n" >"$T/out" 2>"$T/err"
[ $? -eq 0 ] && ok || { bad "no gnuplot: exit"; cat "$T/err"; }
if "$PY" - "$T/n/p.svg.gp" "$T/well.csv" <<'PYEOF'
import re, sys
gp, csv = open(sys.argv[1]).read(), sys.argv[2]
blocks = dict(re.findall(r"\$(d[0-9]+) << EOD\n(.*?)EOD\n", gp, re.S))
lay = [(0, 0.03, 0.6, 1.0), (100, 0.08, 0.55, 0.9), (200, 0.015, 0.65, 1.05)]
rows = [[float(v) for v in l.split(",")] for l in open(csv).read().split()[1:]]
# d1 the log's ROP, d2 the model's, then feed, rpm, prot and the model's prot
model = [l.split() for l in blocks["d2"].strip().split("\n")]
assert len(model) == 301, len(model)
n = 0
for (dep, v), r in zip(model, rows):
    assert float(dep) == r[0]
    if r[1] == 0:
        assert v == "NaN", (dep, v)
        continue
    L = [l for l in lay if l[0] <= r[0]][-1]
    want = L[1] * r[1] ** L[2] * r[2] ** L[3]
    assert abs(float(v) / want - 1) < 2e-6, (dep, v, want)
    n += 1
assert n == 299
# the depth axis reversed: deepest first in the range, on every track
lines = gp.split("\n")
assert lines.count("set yrange [300:0]") == 1 and lines.count("set logscale x2") == 1
assert gp.count("axes x2y1") == 6
w = open(sys.argv[1].replace("/p.svg.gp", "/w.svg.gp")).read().split("\n")
assert "set yrange [150:50]" in w, [l for l in w if "yrange" in l]
PYEOF
then ok; else bad "the model's ROP in the figure's data"; fi

# 3. what a figure by depth cannot honour is an error
printf 'use "thesis"\ndata well { file: "well.csv", depth: "depth", columns: { rop: "rop" } }\n%s\n' \
    'plot q { data: well, x: time }' >"$T/b1.drl"
expect_exit data_has_no_x 65 "$DRL" run "$T/b1.drl" --out "$T/g"
expect_err data_has_no_x "b1.drl:3:25: error: plot q: a data plot is drawn against depth, down the page; 'x' (time or depth) applies to plots of signals and to compare"
printf 'use "thesis"\ndata well { file: "well.csv", depth: "depth", columns: { rop: "rop" } }\n%s\n' \
    'plot q { data: well, signals: ["wob"] }' >"$T/b2.drl"
expect_exit data_lacks_signal 65 "$DRL" run "$T/b2.drl" --out "$T/g"
expect_err data_lacks_signal "b2.drl:3:32: error: plot q: the log has no 'wob'"
printf 'use "thesis"\ndata well { file: "well.csv", depth: "depth", columns: { rop: "rop" } }\n%s\n' \
    'plot q { data: well, window: time 0 s .. 5 s }' >"$T/b3.drl"
expect_exit data_time_window 65 "$DRL" run "$T/b3.drl" --out "$T/g"
expect_err data_time_window "error: plot q: a log drawn by depth takes 'window' as depth a .. b"
printf 'use "thesis"\ndata well { file: "well.csv", depth: "depth", columns: { rop: "rop" } }\n%s\n' \
    'plot q { data: well, key: "right" }' >"$T/b4.drl"
expect_exit data_key_right 65 "$DRL" run "$T/b4.drl" --out "$T/g"
expect_err data_key_right "error: plot q: a log by depth has its key above each track: 'key' is \"above\" or \"none\""
printf 'use "thesis"\nrun a { drill: ph120a, strata: bench, feed: 1000 psi, rpm: 100 rpm, until: time >= 1 s }\n%s\n' \
    'plot q { y: a.feed, model: a }' >"$T/b5.drl"
expect_exit model_only_with_data 65 "$DRL" run "$T/b5.drl" --out "$T/g"
expect_err model_only_with_data "error: plot q: 'model' applies to a plot of a data log (data: LOG), not to a y plot (compare takes its own)"
# a model on a log with no rpm cannot give its ROP: said, not drawn
printf 'use "thesis"\ndata well { file: "well.csv", depth: "depth", columns: { rop: "rop", feed: "feed" } }\n%s\n%s\n' \
    'model m = model { drill: ph120a, strata: bench }' 'plot q { data: well, model: m }' >"$T/b6.drl"
expect_exit model_needs_rpm 65 "$DRL" run "$T/b6.drl" --out "$T/g"
expect_err model_needs_rpm "b6.drl:4:29: error: plot q: the model on the log: the log has no 'rpm' channel"
# a time log without a depth channel has no depth to draw by
printf 't,rop\n0,10\n1,11\n2,12\n' >"$T/t.csv"
printf 'use "thesis"\ndata tl { file: "t.csv", time: "t", columns: { rop: "rop" } }\n%s\n' \
    'plot q { data: tl }' >"$T/b7.drl"
expect_exit time_log_no_depth 65 "$DRL" run "$T/b7.drl" --out "$T/g"
expect_err time_log_no_depth "error: plot: the log tl is indexed by time and has no depth column: it cannot be drawn by depth"

# 4. drl plot and drl report on a depth-indexed CSV (depth, no t): drawn
# by depth, the layers of --strata across
cat >"$T/layers.drl" <<'EOF2'
rock top_r = rock { name: "Top Shale", a1: 0.03, a2: 0.6, a3: 1.0, a6: 9.5, a7: 0.5,
                    a8: 0.006, a9: 0.6, a10: 0.0 }
rock mid_r = rock { name: "Middle Sandstone", a1: 0.08, a2: 0.55, a3: 0.9, a6: 12,
                    a7: 0.48, a8: 0.016, a9: 0.55, a10: -0.1 }
strata s = table { 0 ft: top_r, 100 ft: mid_r }
EOF2
expect_exit cli_depth_plot 0 "$DRL" plot "$T/well.csv" --strata "$T/layers.drl:s" --out "$T/c"
expect_exit cli_depth_tracks 0 "$DRL" plot "$T/well.csv" --y rop,rpm --name two --out "$T/c"
if "$PY" - "$T/c" <<'PYEOF'
import re, sys
d = sys.argv[1]
svg = open(d + "/drl_plot.svg").read()
words = re.findall(r"<text>([^<]*)</text>", svg)
for w in ["ROP (ft/hr)", "feed W (psi)", "N (rpm)", "Prot (psi)", "depth (ft)",
          "Top Shale", "Middle Sandstone"]:
    assert w in words, (w, words)
ticks = re.findall(r"d='M88.00,([0-9.]+) L97.00,[^']*'/>\s*<g transform=\"translate\("
                   r"[0-9.]+,[0-9.]+\)[^>]*>\s*<text> ?([0-9]+)</text>", svg)
ax = sorted((float(y), float(t)) for y, t in ticks)
assert [v for _, v in ax] == sorted(v for _, v in ax) and ax[-1][1] == 300, ax
# one top inside the log (100 ft), across each of the 4 tracks
assert len(re.findall(r"stroke='rgb\(108, 108, 108\)'", svg)) == 4
two = re.findall(r"<text>([^<]*)</text>", open(d + "/two.svg").read())
assert "ROP (ft/hr)" in two and "N (rpm)" in two and "Prot (psi)" not in two, two
PYEOF
then ok; else bad "drl plot on a depth log"; fi
expect_exit cli_depth_no_time 65 "$DRL" plot "$T/well.csv" --x time --out "$T/c"
expect_err cli_depth_no_time "a depth log has no time: it is drawn by depth"
printf 't,depth,feed,rpm,rop,prot\n0,0,1500,90,100,900\n1,0.1,1500,90,100,900\n2,0.2,1500,90,100,900\n' >"$T/timed.csv"
expect_exit cli_depth_and_time 65 "$DRL" plot "$T/well.csv" "$T/timed.csv" --out "$T/c"
expect_err cli_depth_and_time "a depth log (no time) is drawn by depth on tracks of its own: plot it apart from runs in time"
expect_exit cli_depth_report 0 "$DRL" report "$T/well.csv" --strata "$T/layers.drl:s" --out "$T/r"
if "$PY" - "$T/r/drl_report.html" "$T/well.csv" <<'PYEOF'
import re, sys
h = open(sys.argv[1]).read()
rows = [[float(v) for v in l.split(",")] for l in open(sys.argv[2]).read().split()[1:]]
assert h.count("<svg") == 1 and "ROP (ft/hr)" in h and "Middle Sandstone" in h
row = re.search(r"<tr><td>well</td>(.*?)</tr>", h).group(1)
cells = re.findall(r"<td>(.*?)</td>", row)
# depth, time (none), switches, peak feed, prot, rn (none), rop
assert cells[0] == "300.000" and cells[1] == "&ndash;" and cells[5] == "&ndash;", cells
assert float(cells[3]) == round(max(r[1] for r in rows)), cells
assert abs(float(cells[6]) - max(r[3] for r in rows)) < 0.06, cells
PYEOF
then ok; else bad "drl report on a depth log"; fi

# 5. weight on bit and torque, as a metric logger writes them (kkgf, kN*m,
# m/h, m): their tracks in lbf and ft*lbf, and the model's torque is its
# Prot times the drill's torque_per_psi, W the log's wob over bit_load
"$PY" - "$T/mwd.csv" <<'PYEOF'
import math, random, sys
random.seed(11)
with open(sys.argv[1], "w") as f:
    f.write("Depth m,WOB kkgf,Torque kN.m,RPM,ROP m/h\n")
    for i in range(241):
        dm = i * 0.25
        W = 1500 + 400 * math.sin(dm / 5.0)       # psi
        N = 100 + 15 * math.cos(dm / 7.0)
        wob = W * 50.0 * 4.4482216152605 / 9806.65  # 50 lbf/psi, in tonnes-force
        prot = 9.5 * W ** 0.5 + 325 + 1.8443 * N
        tq = prot * 8.0 * 1.3558179483314004 / 1000  # 8 ft*lbf/psi, in kN*m
        rop = 0.03 * W ** 0.6 * N * math.exp(random.gauss(0, 0.1)) * 0.3048
        f.write("%.2f,%.4f,%.4f,%.2f,%.4f\n" % (dm, wob, tq, N, rop))
PYEOF
cat >"$T/mwd.drl" <<'EOF2'
use "thesis"
data mwd { file: "mwd.csv", depth: "Depth m", time_unit: 1 m,
           columns: { wob: column("WOB kkgf", scale = 1 kkgf),
                      torque: column("Torque kN.m", scale = 1 kN*m),
                      rpm: "RPM", rop: column("ROP m/h", scale = 1 m/h) } }
rock one = rock { name: "One", a1: 0.03, a2: 0.6, a3: 1.0, a6: 9.5, a7: 0.5,
                  a8: 0.006, a9: 0.6, a10: 0.0 }
drill rig = drill { feed: ph120a_feed, rotary: ph120a_rotary,
                    bit_load: 50 lbf/psi, torque_per_psi: 8 ft*lbf/psi }
model m = model { drill: rig, strata: layers(1000 ft, [one]) }
plot q { data: mwd, model: m }
EOF2
expect_exit wob_torque_plot 0 "$DRL" run "$T/mwd.drl" --out "$T/g"
grep -q "<text>WOB (lbf)</text>" "$T/g/q.svg" && grep -q "<text>torque (ft\*lbf)</text>" "$T/g/q.svg" &&
    ! grep -q "<text>Prot (psi)</text>" "$T/g/q.svg" && ok || bad "wob and torque tracks"
DRL_GNUPLOT=/nonexistent/gnuplot "$DRL" run "$T/mwd.drl" --out "$T/n" >"$T/out" 2>"$T/err"
if "$PY" - "$T/n/q.svg.gp" "$T/mwd.csv" <<'PYEOF'
import re, sys
gp = open(sys.argv[1]).read()
blocks = re.findall(r"\$(d[0-9]+) << EOD\n(.*?)EOD\n", gp, re.S)
# rop, model rop, wob, rpm, torque, model torque
assert len(blocks) == 6, [b for b, _ in blocks]
rows = [[float(v) for v in l.split(",")] for l in open(sys.argv[2]).read().split("\n")[1:] if l]
def pts(i): return [[float(v) for v in l.split()] for l in blocks[i][1].strip().split("\n")]
wob, rpm, tq, mtq = pts(2), pts(3), pts(4), pts(5)
# the log's rows in ft, lbf and ft*lbf, between which the grid samples
ft = [r[0] / 0.3048 for r in rows]
def at(d, k, f):
    i = max(j for j in range(len(ft)) if ft[j] <= d + 1e-9)
    if i == len(ft) - 1: return rows[i][k] * f
    u = (d - ft[i]) / (ft[i + 1] - ft[i])
    return (rows[i][k] + u * (rows[i + 1][k] - rows[i][k])) * f
assert 235 <= len(wob) <= 245 and len(wob) == len(tq) == len(mtq), len(wob)
for (d, w), (_, n), (_, q), (_, mq) in zip(wob, rpm, tq, mtq):
    assert abs(w / at(d, 1, 9806.65 / 4.4482216152605) - 1) < 1e-4, (d, w)
    assert abs(q / at(d, 2, 1000 / 1.3558179483314004) - 1) < 1e-4, (d, q)
    # the model's: Prot of the log's W = wob / bit_load and N, times torque_per_psi
    want = (9.5 * (w / 50.0) ** 0.5 + 325 + 1.8443 * n) * 8.0
    assert abs(mq / want - 1) < 1e-5, (d, mq, want)
PYEOF
then ok; else bad "wob, torque and the model's torque in the figure's data"; fi
# a drl-named depth log with wob and torque, read back by drl plot
printf 'depth,wob,torque,rpm,rop\n0,30000,9000,100,80\n1,31000,9100,101,82\n2,32000,9200,102,85\n3,31000,9150,100,81\n' >"$T/wt.csv"
expect_exit cli_wob_torque 0 "$DRL" plot "$T/wt.csv" --name wt --out "$T/c"
grep -q "<text>WOB (lbf)</text>" "$T/c/wt.svg" && grep -q "<text>torque (ft\*lbf)</text>" "$T/c/wt.svg" &&
    ok || bad "drl plot: a depth log's wob and torque tracks"

echo "depth plot tests: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
