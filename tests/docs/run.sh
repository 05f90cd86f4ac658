#!/bin/sh
# Doc tests: every ```drl block of lang/reference.md, README.md and
# docs/explain.md runs,
# and prints
# exactly the ```output block that follows it ("FILE" stands for the
# block's own file, "DOCDIR" for its folder, where the logs a block reads
# are; "T" for a tune's or a fit's wall time).  Also every .EX block of man/drl.5.
DRL=${DRL:-build/drl}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
pass=0
fail=0

# split the reference, the README and the explain page into $T/NNN.drl
# and $T/NNN.out
cat lang/reference.md README.md docs/explain.md | awk -v dir="$T" '
/^```drl$/    { n++; f = sprintf("%s/%03d.drl", dir, n); mode = 1; next }
/^```output$/ { o = sprintf("%s/%03d.out", dir, n); mode = 2; printf "" > o; next }
/^```$/       { mode = 0; next }
mode == 1     { print > f }
mode == 2     { print > o }
'

# the logs the reference's blocks read, beside them
cp tests/golden/ok/inc/fit_layers.csv "$T/"
for f in "$T"/*.drl; do
    exp="${f%.drl}.out"
    rm -rf "$T/o" && mkdir "$T/o"
    set --
    grep -q '^driver\|^plot\|^report' "$f" && set -- --out "$T/o"
    "$DRL" run "$f" "$@" >"$T/raw" 2>"$T/err"
    rc=$?
    # T stands for a tune's wall time, the one figure that varies; DIR
    # for the --out folder (a field run names its logs)
    sed "s/simulations) in [0-9.]* s:/simulations) in T s:/; s/^  fitted in [0-9.]* s$/  fitted in T s/; s|$T/o|DIR|g" "$T/raw" >"$T/got"
    if [ -f "$exp" ]; then
        sed "s|FILE|$f|g; s|DOCDIR|$T|g" "$exp" >"$T/want"
        if [ $rc -eq 0 ] && cmp -s "$T/want" "$T/got"; then
            pass=$((pass + 1))
        else
            fail=$((fail + 1))
            echo "FAIL: reference block $(basename "$f") (exit $rc)"
            diff "$T/want" "$T/got" | head -5
            head -5 "$T/err"
        fi
    elif [ $rc -eq 0 ]; then
        pass=$((pass + 1))
    else
        fail=$((fail + 1))
        echo "FAIL: reference block $(basename "$f") (exit $rc)"
        head -5 "$T/err"
    fi
done

# man/drl.5: each .EX/.EE example must check
awk -v dir="$T" '
/^\.EX$/ { n++; f = sprintf("%s/man%03d.drl", dir, n); m = 1; next }
/^\.EE$/ { m = 0; next }
m == 1   { gsub(/\\-/, "-"); gsub(/\\e/, "\\"); print > f }
' man/drl.5
for f in "$T"/man*.drl; do
    [ -f "$f" ] || continue
    if "$DRL" check "$f" >/dev/null 2>"$T/err"; then
        pass=$((pass + 1))
    else
        fail=$((fail + 1))
        echo "FAIL: man/drl.5 example $(basename "$f")"
        head -5 "$T/err"
    fi
done
echo "docs: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
