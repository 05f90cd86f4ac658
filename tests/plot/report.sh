#!/bin/sh
# The HTML report's provenance, settings and size (tests/plot/run.sh
# calls it; it also runs alone: DRL=build/drl sh tests/plot/report.sh):
# the time written (SOURCE_DATE_EPOCH honoured, two pages of one script
# the same byte for byte), drl's version as drl --version says it, the
# script's SHA-256 as hashlib computes it (also for scripts of the
# lengths where SHA-256's padding changes), each run's drill, controller,
# rpm and strata; the Table 11 gains as stdlib/thesis.drl declares them;
# a log read back with no settings; the page's size; its SVGs still XML
# with every series' and layer's label, and drawing what the figure
# files draw.
. "$(dirname "$0")/../cli/lib.sh"
PY=/usr/bin/python3
SRC=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$SRC/../.." && pwd)
# the scripts run from their folder (the page names them as given)
case $DRL in */*) DRL=$(cd "$(dirname "$DRL")" && pwd)/$(basename "$DRL") ;; esac
if ! command -v gnuplot >/dev/null 2>&1; then
    bad "gnuplot missing (make deps installs gnuplot-nox)"
    exit 1
fi

# the two Section 7.4 runs of the demo (cli/main.c, cmd_demo), reported
cat >"$T/sec74.drl" <<'DRL'
use "thesis"
run tuned_7_4 { drill: ph120a, strata: bench, controller: tuned, rpm: 130 rpm,
                from: 0.1 ft, until: depth >= 5 ft }
run untuned_7_3 { drill: ph120a, strata: bench, controller: untuned,
                  rpm: 130 rpm, from: 0.1 ft, until: depth >= 5 ft }
report sec74 { runs: [tuned_7_4, untuned_7_3], title: "Section 7.4" }
DRL
mkdir -p "$T/r"
(cd "$T" && SOURCE_DATE_EPOCH=0 "$DRL" run sec74.drl --out r >"$T/out" 2>"$T/err")
[ $? -eq 0 ] && ok || { bad "sec74 report: exit"; cat "$T/err"; }
cp "$T/r/sec74.html" "$T/first.html"
(cd "$T" && SOURCE_DATE_EPOCH=0 "$DRL" run sec74.drl --out r >"$T/out" 2>"$T/err")
[ $? -eq 0 ] && ok || { bad "sec74 report again: exit"; cat "$T/err"; }
cmp -s "$T/first.html" "$T/r/sec74.html" && ok || bad "SOURCE_DATE_EPOCH: two pages of one script differ"

version=$("$DRL" --version | sed -n 's/^drl //p')
[ -n "$version" ] && ok || bad "drl --version says no version"

# 1-2. provenance and settings, read back from the page; the gains and
# presets from stdlib/thesis.drl itself
"$PY" - "$T/r/sec74.html" "$T/sec74.drl" "$version" "$ROOT" <<'PYEOF' && ok || bad "provenance and settings of the Section 7.4 runs"
import hashlib, re, sys
page, script, version, root = sys.argv[1:]
h = open(page, encoding="utf-8").read()
def cell(id_):
    m = re.search(r'id="%s">(.*?)</' % id_, h)
    assert m, id_
    return re.sub(r"<[^>]*>", "", m.group(1))
assert cell("written") == "1970-01-01T00:00:00Z", cell("written")
assert "<td>SOURCE_DATE_EPOCH</td>" in h
assert cell("drl-version") == version, (cell("drl-version"), version)
# the one version: the Makefile's library version and src/drl.h's
so = re.search(r"^SO_VERSION = (\S+)$", open(root + "/Makefile").read(), re.M).group(1)
dv = re.search(r'#define DRL_VERSION "([^"]+)"', open(root + "/src/drl.h").read()).group(1)
assert so == dv == version, (so, dv, version)
assert cell("script") == "sec74.drl", cell("script")
want = hashlib.sha256(open(script, "rb").read()).hexdigest()
assert re.search(r'id="script-sha256"><code>([0-9a-f]{64})</code>', h).group(1) == want

# each run's line of provenance
for run, ctl in [("tuned_7_4", "tuned"), ("untuned_7_3", "untuned")]:
    row = '<tr><th scope="row">%s</th><td>ph120a</td><td>%s</td><td>130 rpm</td>' \
          '<td>bench</td><td>0.1 ft</td><td>depth &ge; 5 ft, time limit 3600 s</td></tr>' % (run, ctl)
    assert row in h, row

# stdlib/thesis.drl: piv NAME = piv(k = v, ...), controller NAME = rn_prot {...}
lib = open(root + "/stdlib/thesis.drl").read()
def args(text):
    return {k: float(v) for k, v in re.findall(r"(\w+) = (-?[0-9.]+)", text)}
piv = {m.group(1): args(m.group(2))
       for m in re.finditer(r"^piv (\w+) = piv\(([^)]*)\)", lib, re.M | re.S)}
ctl = {m.group(1): dict(re.findall(r"(\w+): (\w+)", m.group(2)))
       for m in re.finditer(r"^controller (\w+) = rn_prot \{([^}]*)\}", lib, re.M | re.S)}
pre = re.search(r"presets thesis_presets = presets \{([^}]*)\}", lib).group(1)
pre = {k: v for k, v in re.findall(r"(\w+): ([0-9.]+ [a-z/]+)", pre)}
assert {"tuned", "untuned"} <= set(ctl), ctl
cols = ["loop", "K", "Kp", "Ki", "Kv", "tau", "ts", "out", "int", "preload", "aw"]
for run, c in [("tuned_7_4", "tuned"), ("untuned_7_3", "untuned")]:
    t = re.search(r'<table class="gains" id="gains-%s">(.*?)</table>' % run, h, re.S).group(1)
    rows = {}
    for r in re.findall(r"<tr><td>(.*?)</td></tr>", t):
        f = r.split("</td><td>")
        rows[f[0]] = dict(zip(cols, f))
    for loop, key in [("R/N", "rn"), ("Prot", "prot")]:
        decl = piv[ctl[c][key]]
        for name, col in [("kp", "Kp"), ("ki", "Ki"), ("kv", "Kv")]:
            assert float(rows[loop][col]) == decl[name], (run, loop, name, rows[loop], decl)
        if "imin" in decl:
            assert float(rows[loop]["int"].split(" &ndash; ")[0]) == decl["imin"]
        if "preload" in decl:
            assert float(rows[loop]["preload"]) == decl["preload"]
    s = re.search(r'<table class="settings" id="settings-%s">(.*?)</table>' % run, h, re.S).group(1)
    logic = "section_7_4" if ctl[c]["logic"] == "section_7_4" else "plain"
    assert "<td>%s, logic %s, bumpless no</td>" % (c, logic) in s, s
    assert ("RNmax %s, RNset %s, PRmax %s, PRset %s" % (pre["rn_max"], pre["rn_set"],
            pre["pr_max"], pre["pr_set"])) in s, (s, pre)
    assert "<td>ph120a_feed, switched (thesis), deadband 250 psi</td>" in s, s
    assert "<td>plant 0.0025 s, log 0.01 s</td>" in s, s
    assert re.search(r"<td>0\.100 ft to 5\.0\d\d ft in 7\d\.\d\d s</td>", s), s
PYEOF

# 3. the page's size.  Before the figures were thinned and compacted a
# page of these two runs and five figures was 677750 bytes; the bound is
# 40 % of it (this change made it 162391): room for more on the figures,
# none for a return to a megabyte.
size=$(wc -c <"$T/r/sec74.html")
[ "$size" -lt 271100 ] && ok || bad "sec74 page is $size bytes, over 271100 (40 % of 677750)"

# its SVGs: XML, every series' and layer's label, and the drawing of
# the figure files beside the page (the inline paths are the same
# points to 0.05 unit)
"$PY" - "$T/r" <<'PYEOF' && ok || bad "the page's SVGs"
import re, sys, xml.etree.ElementTree as ET
d = sys.argv[1]
h = open(d + "/sec74.html", encoding="utf-8").read()
svgs = re.findall(r"<svg.*?</svg>", h, re.S)
sigs = ["feed", "prot", "rn", "rpm", "rop"]
assert len(svgs) == len(sigs), len(svgs)
rocks = ["Bankston Fork Limestone", "Sandy Shale", "Anvil Rock Sandstone",
         "Lawson Shale", "Brereton Limestone"]
def paths(root):
    out = []
    for e in root.iter():
        if e.tag.endswith("path") and e.get("d") and not e.get("id"):
            out.append(e.get("d"))
    return out
def points(dat):
    pts, cur, cmd = [], (0.0, 0.0), None
    for tok in re.findall(r"[MLml]|-?(?:\d+\.?\d*|\.\d+)", dat):
        if tok in "MLml":
            cmd = tok
            continue
        pts.append(float(tok))
    return pts
def absolute(dat):
    out, x, y, cmd, nums = [], 0.0, 0.0, None, []
    toks = re.findall(r"[MLml]|-?(?:\d+\.?\d*|\.\d+)(?:e-?\d+)?", dat)
    i = 0
    while i < len(toks):
        t = toks[i]
        if t in "MLml":
            cmd = t
            i += 1
            continue
        a, b = float(toks[i]), float(toks[i + 1])
        i += 2
        if cmd in "ml":
            x, y = x + a, y + b
        else:
            x, y = a, b
        out.append((x, y))
        if cmd == "M": cmd = "L"
        if cmd == "m": cmd = "l"
    return out
for s, sig in zip(svgs, sigs):
    root = ET.fromstring(s)
    t = [e.text for e in root.iter() if e.tag.endswith("text") and e.text]
    for w in ["tuned_7_4", "untuned_7_3"] + rocks:
        assert w in t, (sig, w, t)
    assert not any(e.tag.endswith("defs") for e in root.iter()), sig
    orig = paths(ET.parse("%s/sec74_%s.svg" % (d, sig)).getroot())
    mine = paths(root)
    assert len(orig) == len(mine) and len(orig) > 10, (sig, len(orig), len(mine))
    for a, b in zip(orig, mine):
        pa, pb = absolute(a), absolute(b)
        assert len(pa) == len(pb), (sig, a[:80], b[:80])
        for (x0, y0), (x1, y1) in zip(pa, pb):
            assert abs(x0 - x1) <= 0.0501 and abs(y0 - y1) <= 0.0501, (sig, x0, y0, x1, y1)
PYEOF

# a log read back: its run has no settings, and the page says so
printf 'let l = load_log("r/tuned_7_4.csv", strata = bench)\nreport logrep { runs: [l], signals: ["rn"] }\n' >"$T/log.drl"
(cd "$T" && printf 'use "thesis"\n' | cat - log.drl >log2.drl && "$DRL" run log2.drl --out r >"$T/out" 2>"$T/err")
[ $? -eq 0 ] && ok || { bad "load_log report: exit"; cat "$T/err"; }
grep -qF '<tr><td class="none">no settings: a log read back (r/tuned_7_4.csv) does not record them</td></tr>' "$T/r/logrep.html" \
    && ok || bad "a load_log run says it has no settings"
grep -qF '<tr><th scope="row">tuned_7_4</th><td>(a log read back: r/tuned_7_4.csv)</td>' "$T/r/logrep.html" \
    && ok || bad "a load_log run's provenance names its log"
! grep -q 'class="gains"' "$T/r/logrep.html" && ok || bad "a load_log run has no gains table"

# a bad SOURCE_DATE_EPOCH: a located error, exit 65
(cd "$T" && SOURCE_DATE_EPOCH=yesterday "$DRL" run log2.drl --out r >"$T/out" 2>"$T/err")
[ $? -eq 65 ] && ok || bad "a bad SOURCE_DATE_EPOCH: exit 65"
expect_err bad_epoch "log2.drl:3:1: error: report: SOURCE_DATE_EPOCH is 'yesterday', not a whole number of seconds since 1970-01-01"

# SHA-256 where its padding changes (55, 56, 64 bytes ...) and over many
# blocks: scripts of those lengths, their hash against hashlib's
printf 't,depth,rn\n0,0.1,0.2\n0.01,0.1,0.3\n0.02,0.11,0.4\n' >"$T/l.csv"
"$PY" - "$T" <<'PYEOF' || bad "could not write the scripts of given lengths"
import sys
d = sys.argv[1]
body = 'report h{runs:[load_log("l.csv")],signals:["rn"]}\n'
for n in [55, 56, 57, 63, 64, 65, 119, 120, 128, 1000, 5000]:
    pad = n - len(body)
    text = ("#" + "x" * (pad - 2) + "\n" if pad >= 2 else "") + body
    assert len(text) == n, (n, len(text))
    open("%s/h%d.drl" % (d, n), "w").write(text)
PYEOF
for n in 55 56 57 63 64 65 119 120 128 1000 5000; do
    (cd "$T" && "$DRL" run "h$n.drl" --out r >"$T/out" 2>"$T/err") || { bad "h$n.drl: exit"; cat "$T/err"; continue; }
    "$PY" - "$T/h$n.drl" "$T/r/h.html" <<'PYEOF' && ok || bad "SHA-256 of a $n-byte script"
import hashlib, re, sys
text = open(sys.argv[1], "rb").read()
h = open(sys.argv[2]).read()
got = re.search(r'id="script-sha256"><code>([0-9a-f]{64})</code>', h).group(1)
assert got == hashlib.sha256(text).hexdigest(), (len(text), got)
PYEOF
done

# drl report FILE...: the page names what it read, each by its hash (the
# FILEs given, the library they use, the logs), as sha256sum would
printf 't,depth,feed_cmd,feed,rpm_cmd,rpm,rop,prot,rn,mode,mse\n0,0.1,900,900,130,100,50,1500,0.2,0,1\n0.01,0.1,950,950,130,101,60,1600,0.3,0,1\n0.02,0.11,990,990,130,102,70,1700,0.4,1,1\n' >"$T/given.csv"
(cd "$T" && "$DRL" report "$SRC/../../examples/thesis-7-4.drl" given.csv --out rf >"$T/out" 2>"$T/err") ||
    { bad "report of a script and a log: exit"; cat "$T/err"; }
"$PY" - "$T/rf/drl_report.html" "$SRC/../../examples/thesis-7-4.drl" "$T/given.csv" <<'PYEOF' && ok || bad "report names each file it read by its SHA-256"
import hashlib, os, re, sys
h = open(sys.argv[1]).read()
rows = re.findall(r'<tr class="(?:source|log)"><th>(?:uses|reads)</th><td>([^<]*) <code>([0-9a-f]{64})</code>', h)
got = {os.path.realpath(p.strip()): d for p, d in rows}
for f in sys.argv[2:]:
    want = hashlib.sha256(open(f, "rb").read()).hexdigest()
    assert got.get(os.path.realpath(f)) == want, (f, got)
# the standard library the runs rest on is there too
assert any(p.endswith("stdlib/thesis.drl") for p in got), got
PYEOF

echo "report tests: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
