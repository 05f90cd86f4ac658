#!/bin/sh
# docs/scale-out.md's sweep: the command it shows runs and prints exactly
# the output shown under it (its 1000 cases: the figures the page quotes)
DRL=${DRL:-build/drl}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
pass=0 fail=0
# the indented command (continued with '\'), a blank line, the output
awk -v dir="$T" '
/^    drl sweep examples\/sweep-lost-constants.drl --cases 1000/ { mode = 1 }
mode == 1 { sub(/^    /, ""); print > (dir "/cmd"); if (!/\\$/) mode = 2; next }
mode == 2 && /^$/ { if (got) exit; next }
mode == 2 { sub(/^    /, ""); print > (dir "/want"); got = 1 }
' docs/scale-out.md
if [ -s "$T/cmd" ] && [ -s "$T/want" ]; then pass=$((pass + 1))
else fail=$((fail + 1)); echo "FAIL: docs/scale-out.md has no sweep command and output"; fi
sed -i "s|^drl |\"\$DRL\" |; s|--out sweep-out|--out \"\$T/o\"|" "$T/cmd"
sed -i "s|sweep-out/|$T/o/|" "$T/want"
DRL=$DRL T=$T sh "$T/cmd" >"$T/got" 2>"$T/err"
rc=$?
if [ $rc -eq 0 ] && cmp -s "$T/want" "$T/got"; then pass=$((pass + 1))
else
    fail=$((fail + 1))
    echo "FAIL: docs/scale-out.md's sweep (exit $rc) prints another output:"
    diff "$T/want" "$T/got" | head -20
    head -5 "$T/err"
fi
echo "docs/scale-out: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
