#!/bin/sh
# Figures through a real gnuplot (SVG and PNG, checked as XML and by the
# PNG header; the series and the rock layers by their labels), the same
# figures without gnuplot (the scripts written, their data blocks and
# layer rectangles counted, then rendered by gnuplot to prove them), the
# HTML report, drl plot and drl report on CSV logs, the demo's figures,
# and bad requests.
. "$(dirname "$0")/../cli/lib.sh"
PY=/usr/bin/python3
SRC=$(cd "$(dirname "$0")" && pwd)
if ! command -v gnuplot >/dev/null 2>&1; then
    bad "gnuplot missing (make deps installs gnuplot-nox)"
    exit 1
fi

# 1. the figures, drawn
mkdir -p "$T/g"
expect_exit figures_run 0 "$DRL" run "$SRC/figs.drl" --out "$T/g"
if "$PY" - "$T/g" <<'PYEOF'
import sys, struct, xml.etree.ElementTree as ET
d = sys.argv[1]
def texts(name):
    root = ET.parse("%s/%s.svg" % (d, name)).getroot()
    assert root.tag.endswith("svg"), root.tag
    return [t.text for t in root.iter() if t.tag.endswith("text") and t.text]
rocks = ["Bankston Fork Limestone", "Sandy Shale", "Anvil Rock Sandstone",
         "Lawson Shale", "Brereton Limestone"]
t = texts("overlay")
for w in ["tuned74", "untuned73", "R/N, tuned against untuned", "depth (ft)",
          "rn (in/rev)"] + rocks:
    assert w in t, (w, t)
t = texts("panels")
for w in ["feed, prot (psi)", "rn (in/rev)", "rpm (rpm)", "Sandy Shale", "Anvil Rock Sandstone"]:
    assert w in t, (w, t)
assert "Lawson Shale" not in t and "Bankston Fork Limestone" not in t
t = texts("in_time")
assert "time (s)" in t and not any(r in t for r in rocks)
t = " ".join(texts("feed_step"))
assert "ph120a_feed increase: rise" in t and "ph120a_feed decrease: settled (2 %)" in t, t
t = " ".join(texts("feed_bode"))
assert "feed_up_drill: -3 dB at" in t and "frequency (Hz)" in t, t
t = texts("fit")
assert "measured" in t and "simulated" in t and "measured - simulated" in t
t = texts("resid")
assert "acf" in t and "99 % band" in t and "feed_cmd" in t, t
t = texts("conv")
assert "tuned (best so far)" in t and "evaluation" in t
png = open(d + "/overlay.png", "rb").read(32)
assert png[:8] == b"\x89PNG\r\n\x1a\n"
w, h = struct.unpack(">II", png[16:24])
assert (w, h) == (900, 380), (w, h)
html = open(d + "/page.html").read()
assert html.count("<svg") == 7, html.count("<svg")
assert "Section 7.4 &lt;against&gt; 7.3" in html
assert 'src="http' not in html and 'href="http' not in html
assert html.count("<tr><td>tuned74</td>") == 1 and html.count("<tr><td>untuned73</td>") == 1
assert html.count("<tr><td>Sandy Shale</td>") == 2
PYEOF
then ok; else bad "figures: SVG, PNG and report"; fi

# 2. without gnuplot: the scripts, and what they hold
mkdir -p "$T/n"
DRL_GNUPLOT=/nonexistent/gnuplot "$DRL" run "$SRC/figs.drl" --out "$T/n" >"$T/out" 2>"$T/err"
[ $? -eq 0 ] && ok || { bad "no gnuplot: exit"; cat "$T/err"; }
expect_out() { if grep -qF -- "$2" "$T/out"; then ok; else bad "$1: stdout lacks '$2'"; cat "$T/out"; fi; }
expect_out no_gnuplot_says_so "plot overlay: gnuplot not found (/nonexistent/gnuplot): wrote $T/n/overlay.svg.gp; render it with 'gnuplot $T/n/overlay.svg.gp' (writes $T/n/overlay.svg)"
count() { grep -c -- "$1" "$2"; }
[ "$(count '^\$d[0-9]* << EOD' "$T/n/overlay.svg.gp")" -eq 2 ] && ok || bad "overlay: 2 data blocks"
[ "$(count '^set object [0-9]* rect' "$T/n/overlay.svg.gp")" -eq 5 ] && ok || bad "overlay: 5 layer bands"
[ "$(count '^\$d[0-9]* << EOD' "$T/n/panels.svg.gp")" -eq 4 ] && ok || bad "panels: 4 data blocks"
[ "$(grep '^set object [0-9]* rect' "$T/n/panels.svg.gp" | cut -d' ' -f3 | sort -u | wc -l)" -eq 2 ] && ok || bad "panels: 2 layer bands"
[ "$(count '^set multiplot layout 3,1' "$T/n/panels.svg.gp")" -eq 1 ] && ok || bad "panels: 3 panels"
[ "$(count '^\$d[0-9]* << EOD' "$T/n/overlay.png.gp")" -eq 2 ] && ok || bad "overlay png script"
grep -q "gnuplot was not found" "$T/n/page.html" && ok || bad "report says gnuplot is missing"
# the scripts are whole: gnuplot draws them as they are
(cd "$T/n" && gnuplot overlay.svg.gp && gnuplot panels.svg.gp) 2>"$T/err" && ok || { bad "scripts render"; cat "$T/err"; }
"$PY" -c "import xml.etree.ElementTree as E, sys; E.parse(sys.argv[1]); E.parse(sys.argv[2])" \
    "$T/n/overlay.svg" "$T/n/panels.svg" && ok || bad "rendered scripts are SVG"

# 3. drl plot and drl report on CSV logs
mkdir -p "$T/c"
expect_exit cli_plot 0 "$DRL" plot "$T/g/tuned74.csv" "$T/g/untuned73.csv" --strata bench \
    --y rn,prot --out "$T/c" --name cli --title "from the logs"
"$PY" - "$T/c/cli.svg" <<'PYEOF' && ok || bad "cli plot: series and layers"
import sys, xml.etree.ElementTree as ET
t = [e.text for e in ET.parse(sys.argv[1]).getroot().iter() if e.tag.endswith("text")]
for w in ["tuned74 rn", "untuned73 rn", "tuned74 prot", "untuned73 prot", "Lawson Shale", "from the logs"]:
    assert w in t, (w, t)
PYEOF
expect_exit cli_report 0 "$DRL" report "$T/g/tuned74.csv" "$T/g/untuned73.csv" --out "$T/c" --name logs
grep -c "<svg" "$T/c/logs.html" | grep -qx 5 && ok || bad "cli report: 5 figures"
expect_exit cli_report_script 0 "$DRL" report examples/thesis-7-4.drl --out "$T/c" --name script
grep -q "<tr><td>sec7_3</td>" "$T/c/script.html" && ok || bad "report of a script's runs"

# 4. the demo's figures
expect_exit demo_figures 0 "$DRL" demo --figures "$T/d"
grep -qF "the Section 7.4 figures, tuned against untuned, in $T/d/:" "$T/out" && ok || bad "demo names its folder"
for s in feed prot rn rpm rop; do
    [ -s "$T/d/sec74_$s.svg" ] && ok || bad "demo figure sec74_$s.svg"
done

# the README's figure is there, and is what the demo draws
fig=$(sed -n 's/^!\[.*\](\(docs\/figures\/[^)]*\.svg\))$/\1/p' README.md | head -n 1)
if [ -n "$fig" ] && [ -s "$fig" ] && [ -s "$T/d/$(basename "$fig")" ] &&
   "$PY" -c "import xml.etree.ElementTree as E, sys; E.parse(sys.argv[1])" "$fig"; then
    ok
else
    bad "README figure '$fig' (make demo draws it as $T/d/$(basename "$fig"))"
fi

# 5. bad requests: clear errors, distinct exit codes
printf 't,depth,feed\n0,0.1,0\n0.01,0.1,10\n0.02,0.1,20\n' >"$T/noprot.csv"
expect_exit missing_column 65 "$DRL" plot "$T/noprot.csv" --y prot --out "$T/c"
expect_err missing_column "error: plot drl_plot: the log $T/noprot.csv has no column 'prot'"
printf 't,depth,feed\n' >"$T/empty.csv"
expect_exit empty_log 65 "$DRL" plot "$T/empty.csv" --y feed --out "$T/c"
expect_err empty_log "load_log: $T/empty.csv"
expect_exit unknown_signal 65 "$DRL" plot "$T/g/tuned74.csv" --y torque --out "$T/c"
expect_err unknown_signal "plot: no signal 'torque'"
expect_exit no_such_log 66 "$DRL" plot "$T/none.csv"
expect_exit bad_x 64 "$DRL" plot "$T/g/tuned74.csv" --x angle
expect_exit bad_option 64 "$DRL" report "$T/g/tuned74.csv" --y feed
expect_exit no_files 64 "$DRL" plot
expect_exit bad_demo 64 "$DRL" demo --figure x

echo "plot tests: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
