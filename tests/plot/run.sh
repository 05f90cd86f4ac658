#!/bin/sh
# Figures through a real gnuplot (SVG and PNG, checked as XML and by the
# PNG header; the series and the rock layers by their labels), the same
# figures without gnuplot (the scripts written, their data blocks and
# layer rectangles counted, then rendered by gnuplot to prove them), the
# HTML report, drl plot and drl report on CSV logs, the demo's figures,
# bad requests, hostile text (nothing run, nothing injected) and a full
# disk (exit 74).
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
          "penetration per revolution R/N (in/rev)", "RNset 0.5 in/rev",
          "RNmax 0.6 in/rev", "tuned74 mode switch"] + rocks:
    assert w in t, (w, t)
t = texts("panels")
for w in ["feed, Prot (psi)",
          "penetration per revolution R/N (in/rev)", "rotary speed (rpm)",
          "Sandy Shale", "Anvil Rock Sandstone"]:
    assert w in t, (w, t)
assert "Lawson Shale" not in t and "Bankston Fork Limestone" not in t
t = texts("in_time")
assert "time (s)" in t and not any(r in t for r in rocks)
t = " ".join(texts("feed_step"))
assert "ph120a_feed increase: gain" in t and "settled within 2 %" in t, t
assert "end of the rise (90 %)" in t, t
t = " ".join(texts("feed_bode"))
assert "feed_up_drill (-3 dB at" in t and "frequency (Hz)" in t, t
assert "magnitude (dB)" in t and "phase (degrees)" in t and "-3 dB point" in t, t
t = texts("fit")
assert "measured" in t and "simulated" in t and "measured - simulated" in t
t = texts("resid")
assert "acf" in t and "99 % band" in t and "feed_cmd" in t, t
t = texts("conv")
assert "tuned (best so far)" in t and "evaluation" in t
png = open(d + "/overlay.png", "rb").read(32)
assert png[:8] == b"\x89PNG\r\n\x1a\n"
w, h = struct.unpack(">II", png[16:24])
# the PNG at 100 dpi has the SVG's own size: one layout for both
sv = ET.parse(d + "/overlay.svg").getroot()
assert "0 0 %d %d" % (w, h) == sv.get("viewBox") and w == 900, (w, h, sv.get("viewBox"))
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
[ "$(count '^set tmargin at screen' "$T/n/panels.svg.gp")" -eq 3 ] && ok || bad "panels: 3 panels"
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
# a title with a newline and a tab: the generated script carries them as
# escapes, not as a string broken across lines
expect_exit cli_plot_title_with_a_newline 0 "$DRL" plot "$T/g/tuned74.csv" --out "$T/c" \
    --name nl --title "$(printf 'first line\nsecond\tpart')"
"$PY" - "$T/c/nl.svg" <<'PYEOF' && ok || bad "cli plot: a title with a newline"
import sys, xml.etree.ElementTree as ET
t = " ".join(e.text or "" for e in ET.parse(sys.argv[1]).getroot().iter() if e.tag.endswith("text"))
assert "first line second part" in t, t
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
    "$PY" "$SRC/pdfcheck.py" "$T/d/sec74_$s.pdf" >/dev/null 2>"$T/err" && ok ||
        { bad "demo figure sec74_$s.pdf is whole"; cat "$T/err"; }
done

# the README's figures are there, and are what the demo draws now: the
# same texts (title, key, axes, layers), so a stale copy is caught
for fig in $(sed -n 's/^!\[.*\](\(docs\/figures\/[^)]*\.svg\))$/\1/p' README.md); do
    if [ -s "$fig" ] && [ -s "$T/d/$(basename "$fig")" ] && "$PY" - "$fig" "$T/d/$(basename "$fig")" <<'PYEOF'
import sys, xml.etree.ElementTree as E
def texts(f):
    return sorted(t.text for t in E.parse(f).getroot().iter() if t.tag.endswith("text") and t.text)
a, b = texts(sys.argv[1]), texts(sys.argv[2])
assert a == b, (set(a) ^ set(b))
PYEOF
    then ok; else bad "README figure '$fig' is what make demo draws as $T/d/$(basename "$fig")"; fi
done
[ "$(grep -c '^!\[.*\](docs/figures/.*\.svg)$' README.md)" -ge 2 ] && ok || bad "README shows its figures"

# 5. bad requests: clear errors, distinct exit codes
printf 't,depth,feed\n0,0.1,0\n0.01,0.1,10\n0.02,0.1,20\n' >"$T/noprot.csv"
expect_exit missing_column 65 "$DRL" plot "$T/noprot.csv" --y prot --out "$T/c"
expect_err missing_column "drl: plot: plot drl_plot: the log $T/noprot.csv has no column 'prot'"
printf 't,depth,feed\n' >"$T/empty.csv"
expect_exit empty_log 65 "$DRL" plot "$T/empty.csv" --y feed --out "$T/c"
expect_err empty_log "drl: plot: $T/empty.csv: 0 data rows"
expect_exit unknown_signal 65 "$DRL" plot "$T/g/tuned74.csv" --y torc --out "$T/c"
expect_err unknown_signal "plot: no signal 'torc'"
# torque is a depth log's signal: a run in time has none
expect_exit torque_of_a_run 65 "$DRL" plot "$T/g/tuned74.csv" --y torque --out "$T/c"
expect_err torque_of_a_run "plot drl_plot: run tuned74 has no 'torque': it is a signal of a depth log read back"
expect_exit no_such_log 66 "$DRL" plot "$T/none.csv"
expect_exit bad_x 64 "$DRL" plot "$T/g/tuned74.csv" --x angle
expect_exit bad_option 64 "$DRL" report "$T/g/tuned74.csv" --y feed
expect_exit no_files 64 "$DRL" plot
expect_exit bad_demo 64 "$DRL" demo --figure x

# 6. hostile text: a title, a run's name (from its log's file name) and a
# rock's name holding commands for gnuplot's backquotes, $(...), @macros,
# backslashes, quotes, a newline and HTML; drawn by gnuplot, written as
# scripts and then drawn, and plotted at the REPL: nothing is run, the
# figures are whole, the texts are there (a backquote as U+2018)
DRLA=$(cd "$(dirname "$DRL")" && pwd)/$(basename "$DRL")
H=$T/h
mkdir -p "$H/out" "$H/gp"
evil="r\`touch F3\`\$(touch F4)@GPVAL_TERM'q\"b\\s"
cp "$T/g/tuned74.csv" "$H/$evil.csv"
cat >"$H/evil.drl" <<'EOF'
use "thesis"
rock evilrock = rock { name: "R `touch F5` <script>x</script>", a1: 0.5, a2: 0.5,
                   a3: 0.6, a6: 14, a7: 0.66, a8: 0.1, a9: 0.5, a10: -0.4 }
strata hs = table { 0 ft: evilrock, 4 ft: anvil_rock }
let a = load_log("r`touch F3`$(touch F4)@GPVAL_TERM'q\"b\\s.csv", strata = hs)
let b = load_log("b.csv")
plot evil { y: [a.rn, b.rn], x: depth,
            title: "T `touch F1` $(touch F2) @GPVAL_TERM \\ 'q' \"d\"\nN <b>x</b>" }
report evilpage { runs: [a, b], title: "P `touch F6` <script>y</script>" }
EOF
cp "$T/g/tuned74.csv" "$H/b.csv"
ran() { find "$T" -name 'F[0-9]' | head -n 3; }
(cd "$H" && "$DRLA" run evil.drl --out out) >"$T/out" 2>"$T/err" && ok || { bad "hostile: exit"; cat "$T/err"; }
[ -z "$(ran)" ] && ok || bad "hostile: gnuplot ran a command: $(ran)"
(cd "$H" && DRL_GNUPLOT=/nonexistent/gnuplot "$DRLA" run evil.drl --out gp) >"$T/out" 2>"$T/err" &&
    ok || { bad "hostile, no gnuplot: exit"; cat "$T/err"; }
! grep -l '`' "$H"/gp/*.gp && ok || bad "hostile: a backquote in a script"
(cd "$H" && gnuplot gp/evil.svg.gp) 2>"$T/err" && ok || { bad "hostile script renders"; cat "$T/err"; }
[ -z "$(ran)" ] && ok || bad "hostile script: gnuplot ran a command: $(ran)"
if "$PY" - "$H" "$evil" <<'PYEOF'
import sys, xml.etree.ElementTree as ET
d, evil = sys.argv[1], sys.argv[2]
q = "\u2018"
title = "T %stouch F1%s $(touch F2) @GPVAL_TERM \\ 'q' \"d\" N <b>x</b>" % (q, q)
for svg in ["out/evil.svg", "gp/evil.svg", "out/evilpage_rn.svg"]:
    t = [e.text for e in ET.parse("%s/%s" % (d, svg)).getroot().iter()
         if e.tag.endswith("text") and e.text]
    for w in [evil.replace("`", q), "R %stouch F5%s <script>x</script>" % (q, q)]:
        assert w in t, (svg, w, t)
    if "evilpage" not in svg:
        assert title in t, (svg, title, t)
html = open(d + "/out/evilpage.html", encoding="utf-8").read()
assert "<script" not in html.lower(), "markup injected"
assert "<title>P `touch F6` &lt;script&gt;y&lt;/script&gt;</title>" in html
assert "<td>R `touch F5` &lt;script&gt;x&lt;/script&gt;</td>" in html
assert "<tr><td>r`touch F3`$(touch F4)@GPVAL_TERM&#39;q&quot;b\\s</td>" in html
assert html.count("<svg") == 5, html.count("<svg")
PYEOF
then ok; else bad "hostile: figures and page"; fi
(cd "$H" && printf 'let a = load_log("%s")\n:plot rn\n' "r\`touch F3\`\$(touch F4)@GPVAL_TERM'q\\\"b\\\\s.csv" |
    "$DRLA") >"$T/out" 2>&1
[ -z "$(ran)" ] && ok || bad "REPL :plot: gnuplot ran a command: $(ran)"
grep -q "touch F3" "$T/out" && ok || { bad "REPL :plot: the run's name in the key"; cat "$T/out"; }

# 7. a full disk is an error naming the file (74), never a lost figure:
# the image, the PNG, the script without gnuplot, the report's page and
# its figures, drl plot, drl report and the demo's figures
F=$T/f
mkdir -p "$F"
printf 'let a = load_log("%s")\nplot full { y: [a.rn], x: depth }\n' "$T/g/tuned74.csv" >"$T/full.drl"
printf 'let a = load_log("%s")\nplot fullpng { y: [a.rn], format: "png" }\n' "$T/g/tuned74.csv" >"$T/fullpng.drl"
printf 'let a = load_log("%s")\nreport fullrep { runs: [a] }\n' "$T/g/tuned74.csv" >"$T/fullrep.drl"
for l in full.svg fullpng.png full.svg.gp fullrep.html fullrep_prot.svg cli.svg rep.html; do
    ln -s /dev/full "$F/$l"
done
nospace="No space left on device"
expect_exit full_svg 74 "$DRL" run "$T/full.drl" --out "$F"
expect_err full_svg "$T/full.drl:2:1: error: plot full: cannot write '$F/full.svg': $nospace"
expect_exit full_png 74 "$DRL" run "$T/fullpng.drl" --out "$F"
expect_err full_png "error: plot fullpng: cannot write '$F/fullpng.png': $nospace"
DRL_GNUPLOT=/nonexistent/gnuplot expect_exit full_script 74 "$DRL" run "$T/full.drl" --out "$F"
expect_err full_script "error: plot full: cannot write '$F/full.svg.gp': $nospace"
rm "$F/fullrep_prot.svg"
expect_exit full_report 74 "$DRL" run "$T/fullrep.drl" --out "$F"
expect_err full_report "$T/fullrep.drl:2:1: error: report fullrep: cannot write '$F/fullrep.html': $nospace"
ln -sf /dev/full "$F/fullrep_prot.svg"
expect_exit full_report_figure 74 "$DRL" run "$T/fullrep.drl" --out "$F"
expect_err full_report_figure "error: plot fullrep_prot: cannot write '$F/fullrep_prot.svg': $nospace"
expect_exit full_cli_plot 74 "$DRL" plot "$T/g/tuned74.csv" --out "$F" --name cli
expect_err full_cli_plot "drl: plot: plot cli: cannot write '$F/cli.svg': $nospace"
expect_exit full_cli_report 74 "$DRL" report "$T/g/tuned74.csv" --out "$F" --name rep
expect_err full_cli_report "drl: report: report rep: cannot write '$F/rep.html': $nospace"
mkdir -p "$T/df"
ln -s /dev/full "$T/df/sec74_rn.svg"
expect_exit full_demo 74 "$DRL" demo --figures "$T/df"
expect_err full_demo "drl: demo: plot sec74_rn: cannot write '$T/df/sec74_rn.svg': $nospace"
# a page's figure that is a device, not a file, is left out, not read for ever
printf 'let a = load_log("%s")\nreport dev { runs: [a], signals: ["rn"], plots: [{ file: "/dev/zero" }] }\n' \
    "$T/g/tuned74.csv" >"$T/dev.drl"
mkdir -p "$T/dv"
expect_exit report_device 0 timeout 60 "$DRL" run "$T/dev.drl" --out "$T/dv"
grep -qF "report dev: $T/dv/dev.html (1 run, 1 figure inline)" "$T/out" && ok || { bad "report_device: 1 figure"; cat "$T/out"; }
expect_exit out_not_a_folder 74 "$DRL" run "$T/full.drl" --out /dev/null
expect_err out_not_a_folder "drl: run: --out /dev/null: it is a file, not a folder"

# 8. figures a thesis would print: the key off the data, the presets and
# the mode switches drawn, neighbouring layers apart, words on the axes,
# PDF and EPS that are whole, PNG at a resolution; and what a figure
# cannot honour is an error
P=$T/thesis
mkdir -p "$P/g" "$P/n"
cat >"$P/t.drl" <<'EOF'
use "thesis"
rock silt = rock { name: "Siltstone", a1: 0.5, a2: 0.5, a3: 0.6, a6: 14, a7: 0.66,
                   a8: 0.1, a9: 0.5, a10: -0.4 }
rock mud = rock { name: "Mudstone", a1: 0.5, a2: 0.5, a3: 0.6, a6: 14, a7: 0.66,
                  a8: 0.1, a9: 0.5, a10: -0.4 }
strata sm = table { 0 ft: silt, 1 ft: mud, 2 ft: silt, 3 ft: mud }
run t74 { drill: ph120a, strata: bench, controller: tuned, rpm: 130 rpm,
            from: 0.1 ft, until: depth >= 5 ft }
run u73 { drill: ph120a, strata: bench, controller: untuned, rpm: 130 rpm,
              from: 0.1 ft, until: depth >= 5 ft }
run sm_run { drill: ph120a, strata: sm, controller: tuned, rpm: 130 rpm,
             from: 0.1 ft, until: depth >= 4 ft }
plot prot { y: [t74.prot, u73.prot], x: depth, labels: ["tuned (Table 11)", "untuned"],
            format: ["svg", "pdf", "eps", "png"], dpi: 150 }
plot rn { y: [t74.rn, u73.rn], x: depth, limits: false, switches: false }
plot silt_mud { y: [sm_run.rn], x: depth }
plot both { y: [t74.feed, t74.prot, u73.feed, u73.prot], x: depth, key: "right" }
plot st { step: ph120a_feed, format: ["svg", "pdf"] }
plot bo { bode: [feed_up_drill, rot_up_drill] }
EOF
expect_exit thesis_figures 0 "$DRL" run "$P/t.drl" --out "$P/g"
cp "$T/out" "$P/summary"
DRL_GNUPLOT=/nonexistent/gnuplot expect_exit thesis_scripts 0 "$DRL" run "$P/t.drl" --out "$P/n"
for f in prot.pdf st.pdf; do
    "$PY" "$SRC/pdfcheck.py" "$P/g/$f" >/dev/null 2>"$T/err" && ok || { bad "pdf_is_whole: $f"; cat "$T/err"; }
done
"$PY" "$SRC/pdfcheck.py" "$P/g/prot.eps" >/dev/null 2>"$T/err" && ok || { bad "eps_is_whole"; cat "$T/err"; }
# a cut PDF is caught by the same check
head -c 3000 "$P/g/prot.pdf" >"$P/cut.pdf"
! "$PY" "$SRC/pdfcheck.py" "$P/cut.pdf" 2>/dev/null && ok || bad "pdfcheck takes a cut PDF"
if command -v gs >/dev/null 2>&1; then
    # an independent reader draws it: ghostscript, where it is installed
    gs -q -dNOPAUSE -dBATCH -dSAFER -sDEVICE=png16m -r50 -sOutputFile="$P/gs.png" \
        "$P/g/prot.pdf" 2>"$T/err" && [ -s "$P/gs.png" ] && ok || { bad "gs renders the PDF"; cat "$T/err"; }
else
    echo "skip: ghostscript is not installed; the PDF is checked by its structure alone"
fi
if "$PY" - "$P" <<'PYEOF'
import sys, re, struct, xml.etree.ElementTree as ET
d = sys.argv[1]
def texts(name):
    root = ET.parse("%s/g/%s.svg" % (d, name)).getroot()
    return [t.text for t in root.iter() if t.tag.endswith("text") and t.text], root
t, root = texts("prot")
for w in ["tuned (Table 11)", "untuned", "PRset 2800 psi", "PRmax 3200 psi",
          "t74 mode switch", "u73 mode switch", "rotation pressure Prot (psi)"]:
    assert w in t, (w, t)
# the PNG at 150 dpi: one and a half times the SVG's size
vb = [int(v) for v in root.get("viewBox").split()]
w, h = struct.unpack(">II", open(d + "/g/prot.png", "rb").read(32)[16:24])
assert (w, h) == (round(vb[2] * 1.5), round(vb[3] * 1.5)), (w, h, vb)
t, _ = texts("rn")
assert "RNset 0.5 in/rev" not in t and not any("mode switch" in x for x in t), t
t, _ = texts("both")
assert "feed, Prot (psi)" in t, t
t, _ = texts("st")
assert any(x.startswith("ph120a_feed increase: gain 0.6") for x in t), t
t, _ = texts("bo")
assert "phase (degrees)" in t and "-3 dB point" in t, t

gp = open(d + "/n/prot.svg.gp").read()
# the key sits above the plot's top border, at its left edge
top = float(re.search(r"set tmargin at screen ([0-9.]+)", gp).group(1))
kx, ky = map(float, re.search(r"set key at screen ([0-9.]+), screen ([0-9.]+)", gp).groups())
left = float(re.search(r"set lmargin at screen ([0-9.]+)", gp).group(1))
assert ky > top and abs(kx - left) < 1e-9, (ky, top, kx, left)
# one dotted line per mode switch each run made, in its colour
summary = open(d + "/summary").read()
for run, colour in [("t74", "#1f5fa8"), ("u73", "#c0392b")]:
    m = re.search(r"^run %s: .*? (\d+) mode switch" % run, summary, re.M)
    n = int(m.group(1)) if m else 0
    got = len(re.findall(r'nohead dt 3 lw 1.5 lc rgb "%s"' % colour, gp))
    assert got == n, (run, n, got)
    assert n > 0, run
# the presets as lines across, drawn as series (the y range takes them)
assert re.search(r"\] 3200 with lines dt 4 .* title 'PRmax 3200 psi'", gp)
assert re.search(r"\] 2800 with lines dt 2 .* title 'PRset 2800 psi'", gp)
# Siltstone over Mudstone: two fills, alternating, each rock its own
gl = open(d + "/n/silt_mud.svg.gp").read()
panel = gl.split("\nplot ")[0]
fills = re.findall(r'rect from ([0-9.e+-]+), graph 0 .*? fc rgb "(#[0-9a-f]{6})"', panel)
assert len(fills) == 4, fills
c = [f for _, f in fills]
assert c[0] == c[2] and c[1] == c[3] and c[0] != c[1], c
assert "'Siltstone' at first" in gl and "'Mudstone' at first" in gl
PYEOF
then ok; else bad "thesis figures: key, presets, switches, layers, sizes"; fi

# what a figure cannot honour is an error, never a figure that ignores it
cat >"$P/bad.drl" <<'EOF'
use "thesis"
run a { drill: ph120a, strata: bench, controller: tuned, rpm: 130 rpm, until: depth >= 0.5 ft }
plot p1 { y: [a.rn, a.prot], labels: ["only one"] }
EOF
expect_exit labels_count 65 "$DRL" run "$P/bad.drl" --out "$P/g"
expect_err labels_count "bad.drl:3:38: error: plot p1: 'labels' is a list of 2 strings, one for each series of 'y' in order"
printf 'use "thesis"\nplot s { step: ph120a_feed, x: depth }\n' >"$P/bad2.drl"
expect_exit step_has_no_x 65 "$DRL" run "$P/bad2.drl" --out "$P/g"
expect_err step_has_no_x "bad2.drl:2:32: error: plot s: a step plot is drawn against time; 'x' (time or depth) applies to plots of signals and to compare"
printf 'use "thesis"\nplot b { bode: ph120a_feed, window: depth 0 ft .. 1 ft }\n' >"$P/bad3.drl"
expect_exit bode_has_no_window 65 "$DRL" run "$P/bad3.drl" --out "$P/g"
expect_err bode_has_no_window "error: plot b: 'window' applies to a plot of signals (y, or runs with signals), not to a bode plot"
printf 'use "thesis"\nplot b { bode: ph120a_feed, format: "tiff" }\n' >"$P/bad4.drl"
expect_exit format_unknown 65 "$DRL" run "$P/bad4.drl" --out "$P/g"
expect_err format_unknown "error: plot: 'format' is \"svg\", \"png\", \"pdf\" or \"eps\", or a list of them"
printf 'use "thesis"\nplot b { bode: ph120a_feed, dpi: 300 }\n' >"$P/bad5.drl"
expect_exit dpi_without_png 65 "$DRL" run "$P/bad5.drl" --out "$P/g"
expect_err dpi_without_png "error: plot: 'dpi' sets a PNG's resolution, and no \"png\" is in 'format' (SVG, PDF and EPS are vector)"
printf 'use "thesis"\nplot b { bode: ph120a_feed, key: "middle" }\n' >"$P/bad6.drl"
expect_exit key_unknown 65 "$DRL" run "$P/bad6.drl" --out "$P/g"
expect_err key_unknown "error: plot: 'key' is \"above\" (the default), \"right\", \"best\" (an inside corner with no data) or \"none\""
# compare against depth on a log that has no depth: refused, not drawn
# against time under a depth label
"$PY" - "$P/nodepth.csv" <<'PYEOF'
import sys, math
with open(sys.argv[1], "w") as f:
    f.write("t,feed_cmd,feed,rpm_cmd,rpm\n")
    for i in range(600):
        t = i * 0.02
        u = 60 if t < 4 else 90
        y = 60 if t < 4 else 90 - 30 * math.exp(-(t - 4) / 0.9)
        f.write("%.2f,1500,1500,%d,%.4f\n" % (t, u, 0.9 * y))
PYEOF
cat >"$P/cmp.drl" <<'EOF'
use "thesis"
drill rig = drill { feed: single(lag1(gain = 1, tau = 0.8 s)),
                    rotary: single(lag1(gain = 1, tau = 1 s)) }
model declared = model { drill: rig, strata: bench, from: 0.1 ft }
data log { file: "nodepth.csv", time: "t",
           columns: { feed_cmd: "feed_cmd", feed: "feed", rpm_cmd: "rpm_cmd", rpm: "rpm" } }
plot in_time { compare: { model: declared, data: log, channel: "rpm" } }
plot on_depth { compare: { model: declared, data: log, channel: "rpm" }, x: depth }
EOF
expect_exit compare_depth_without_depth 65 "$DRL" run "$P/cmp.drl" --out "$P/g"
expect_err compare_depth_without_depth "cmp.drl:8:77: error: plot: compare: the log is indexed by time and has no depth column; it cannot be drawn against depth"
[ -s "$P/g/in_time.svg" ] && grep -q "time (s)" "$P/g/in_time.svg" && ok || bad "compare in time is drawn"
[ ! -e "$P/g/on_depth.svg" ] && ok || bad "compare on depth: no figure"

# drl plot: several formats, a resolution, the key's place
expect_exit cli_formats 0 "$DRL" plot "$T/g/tuned74.csv" --strata bench --format svg,pdf,eps --out "$P/c"
for f in svg pdf eps; do [ -s "$P/c/drl_plot.$f" ] && ok || bad "cli_formats: drl_plot.$f"; done
"$PY" "$SRC/pdfcheck.py" "$P/c/drl_plot.pdf" >/dev/null && ok || bad "cli_formats: the PDF is whole"
expect_exit cli_dpi 0 "$DRL" plot "$T/g/tuned74.csv" --format png --dpi 200 --key right --name hi --out "$P/c"
"$PY" -c "import struct,sys; w,h=struct.unpack('>II',open(sys.argv[1],'rb').read(24)[16:24]); sys.exit(w!=1800)" \
    "$P/c/hi.png" && ok || bad "cli_dpi: 1800 pixels wide at 200 dpi"
expect_exit cli_bad_format 64 "$DRL" plot "$T/g/tuned74.csv" --format svg,tiff --out "$P/c"
expect_err cli_bad_format "drl: plot: --format is svg, png, pdf, eps, several with commas (svg,pdf) or both (svg,png), got 'svg,tiff'"
expect_exit cli_bad_dpi 64 "$DRL" plot "$T/g/tuned74.csv" --format png --dpi 9000 --out "$P/c"
expect_err cli_bad_dpi "drl: plot: --dpi is a whole number from 30 to 1200, got '9000'"
expect_exit cli_name_is_a_word 64 "$DRL" plot "$T/g/tuned74.csv" --name print --out "$P/c"
expect_err cli_name_is_a_word "drl: plot: --name 'print' is a word of the language ('drl help print'); pick another"
expect_exit cli_bad_key 64 "$DRL" plot "$T/g/tuned74.csv" --key bset --out "$P/c"
expect_err cli_bad_key "drl: plot: --key is above, right, best or none, got 'bset'; did you mean 'best'?"

echo "plot tests: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
