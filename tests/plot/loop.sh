#!/bin/sh
# The loop figures through a real gnuplot: Bode of L (plot { loop }) with
# the 0 dB and -180 deg lines and the margins' key entries, its gain
# crossover and -180 deg crossing as marks; the Nyquist plot with the -1
# point, the unit circle and the 1/Ms circle; the same figures' scripts
# without gnuplot; and the refusals (signal-only fields, x).
. "$(dirname "$0")/../cli/lib.sh"
PY=/usr/bin/python3
SRC=$(cd "$(dirname "$0")" && pwd)
if ! command -v gnuplot >/dev/null 2>&1; then
    bad "gnuplot missing (make deps installs gnuplot-nox)"
    exit 1
fi

# 1. drawn: the key entries name the margins the script itself reads
mkdir -p "$T/g"
expect_exit loop_figures_run 0 "$DRL" run "$SRC/loop.drl" --out "$T/g"
if "$PY" - "$T/g" "$T/out" <<'PYEOF'
import sys, xml.etree.ElementTree as ET
d, out = sys.argv[1], open(sys.argv[2]).read().split()
def texts(name):
    root = ET.parse("%s/%s.svg" % (d, name)).getroot()
    return [t.text for t in root.iter() if t.tag.endswith("text") and t.text]
# the Sandy Shale R/N row's margins, as margins() gives them
i = out.index("pm")
pm, fc, gm, f180 = float(out[i + 1]), float(out[i + 3]), float(out[i + 6]), float(out[i + 8])
want_pm = "PM %.0f deg at %.2g Hz" % (pm, fc)
want_gm = "GM %.1f dB at %.2g Hz" % (gm, f180)
t = texts("shale")
for w in ["0 dB", "-180 deg", want_pm, want_gm, "gain crossover", "-180 deg crossing",
          "magnitude of L (dB)", "phase of L (degrees)", "frequency (Hz)"]:
    assert w in t, (w, t)
assert any(x.startswith("sec7_4 Sandy Shale R/N, Ms ") for x in t), t
assert any(x.startswith("sec7_4 Sandy Shale Prot, Ms ") for x in t), t
# a run: its loops in control, one a layer (Prot in the limestones)
t = texts("active")
for w in ["Bankston Fork Limestone Prot", "Sandy Shale R/N", "Anvil Rock Sandstone R/N",
          "Lawson Shale R/N", "Brereton Limestone Prot"]:
    assert any(w in x for x in t), (w, t)
assert not any("Sandy Shale Prot" in x for x in t), t
assert sum(x.startswith("PM ") for x in t) >= 5, t
t = texts("nyq")
for w in ["the -1 point", "unit circle", "Re L", "Im L", want_pm, want_gm]:
    assert w in t, (w, t)
assert any(x.startswith("1/Ms circle, Ms ") for x in t), t
png = open(d + "/shale.png", "rb").read(8)
assert png == b"\x89PNG\r\n\x1a\n"
PYEOF
then ok; else bad "loop figures: SVG texts"; fi

# 2. without gnuplot: the scripts hold the -1 point, the reference lines
# and the marks at the crossovers
mkdir -p "$T/n"
DRL_GNUPLOT=/nonexistent/gnuplot "$DRL" run "$SRC/loop.drl" --out "$T/n" >"$T/out" 2>"$T/err"
[ $? -eq 0 ] && ok || { bad "no gnuplot: exit"; cat "$T/err"; }
grep -q "the -1 point" "$T/n/nyq.svg.gp" && ok || bad "nyquist script: the -1 point"
grep -q "unit circle" "$T/n/nyq.svg.gp" && ok || bad "nyquist script: the unit circle"
grep -q "0 dB" "$T/n/shale.svg.gp" && ok || bad "bode script: the 0 dB line"
grep -q "PM [0-9]* deg at" "$T/n/shale.svg.gp" && ok || bad "bode script: the PM mark"
grep -q "GM [0-9.]* dB at" "$T/n/shale.svg.gp" && ok || bad "bode script: the GM mark"
# three loops, twice: the Nyquist curve, the unit and the Ms circles
[ "$(grep -c '^\$d[0-9]* << EOD' "$T/n/nyq.svg.gp")" -eq 3 ] && ok || bad "nyquist: 3 data blocks"
(cd "$T/n" && gnuplot shale.svg.gp && gnuplot nyq.svg.gp) 2>"$T/err" && ok || { bad "scripts render"; cat "$T/err"; }

# 3. refusals: what a loop figure cannot honour
cat >"$T/w.drl" <<'DRL'
use "thesis"
run r { drill: ph120a, strata: bench, controller: tuned, rpm: 130 rpm, from: 0.1 ft, until: depth >= 1 ft }
plot b { loop: r, window: depth 0 ft .. 1 ft }
DRL
expect_exit loop_refuses_window 65 "$DRL" run "$T/w.drl" --out "$T/g"
expect_err loop_refuses_window "'window' applies to a plot of signals (y, or runs with signals), not to a loop plot"
cat >"$T/x.drl" <<'DRL'
use "thesis"
run r { drill: ph120a, strata: bench, controller: tuned, rpm: 130 rpm, from: 0.1 ft, until: depth >= 1 ft }
plot b { nyquist: r, x: depth }
DRL
expect_exit nyquist_refuses_x 65 "$DRL" run "$T/x.drl" --out "$T/g"
expect_err nyquist_refuses_x "a nyquist plot is drawn against Re L"
cat >"$T/o.drl" <<'DRL'
use "thesis"
run o { drill: d75k, strata: bench, feed: 1000 psi, rpm: 60 rpm, until: time >= 2 s }
plot b { loop: o }
DRL
expect_exit loop_of_open_loop_run 65 "$DRL" run "$T/o.drl" --out "$T/g"
expect_err loop_of_open_loop_run "plot: 'loop': run o is open loop"

echo "loop plot tests: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
