#!/bin/sh
# Inputs that once cost hours or gigabytes, or leaked: the --set limit,
# Ctrl-C in a long simulated run, and data logs that are no text file (a
# device, a FIFO, a folder, a sparse file of NULs, a line past the limit).
. "$(dirname "$0")/lib.sh"

# ---- --set: at most 32, the 33rd named as such, nothing leaked
i=1
: >"$T/lets.drl"
sets=""
while [ $i -le 33 ]; do
    echo "let n$i = 1" >>"$T/lets.drl"
    [ $i -le 32 ] && sets="$sets --set n$i=2"
    i=$((i + 1))
done
printf 'print n1 + n2 + n3 + n4 + n5 + n6 + n7 + n8 + n9 + n10 + n11 + n12 + n13 + n14 + n15 + n16 + n17 + n18 + n19 + n20 + n21 + n22 + n23 + n24 + n25 + n26 + n27 + n28 + n29 + n30 + n31 + n32 + n33\n' >>"$T/lets.drl"
# shellcheck disable=SC2086 # the options split on blanks, by design
expect_exit set_32_is_0 0 "$DRL" run $sets "$T/lets.drl"
if grep -qx 65 "$T/out"; then ok; else bad "32 --set override 32 lets (65 expected)"; cat "$T/out"; fi
# shellcheck disable=SC2086
expect_exit set_33_is_64 64 "$DRL" run $sets --set n33=2 "$T/lets.drl"
expect_err set_33_names_the_limit "at most 32 --set options, got another: 'n33=2'"
# under LeakSanitizer (the ASan build) the 32 names once leaked here
if grep -q Sanitizer "$T/err"; then bad "the 33rd --set leaks"; cat "$T/err"; else ok; fi
expect_exit set_without_equals_is_64 64 "$DRL" run --set n1 "$T/lets.drl"
expect_err set_without_equals_says_so "--set expects NAME=VALUE, got 'n1'"

# ---- Ctrl-C stops a long simulated run, even at the coarsest log (a
# row every 1e6 plant steps: Ctrl-C is seen at each row), and exits 130
cat >"$T/long.drl" <<'DRL'
use "thesis"
run long { drill: d75k, strata: bench, feed: 0 psi, rpm: 60 rpm,
           until: depth >= 100 ft, limit: 1e6 s, log: 2500 s }
DRL
"$DRL" run "$T/long.drl" >"$T/out" 2>"$T/err" &
pid=$!
# in the run (0.3 s of its CPU time), not still starting, when interrupted
wait_cpu "$pid" 30
kill -INT "$pid"
# a cap, not a measure: unstopped, the run goes on for 4e8 steps
n=0
while kill -0 "$pid" 2>/dev/null && [ $n -lt 300 ]; do
    sleep 0.1
    n=$((n + 1))
done
kill -0 "$pid" 2>/dev/null && kill -KILL "$pid"
wait "$pid"
got=$?
if [ "$got" -eq 130 ]; then ok; else bad "ctrl_c_exits_130: exit $got"; cat "$T/err"; fi
expect_err ctrl_c_says_where "run long: interrupted at t ="
# far past the bound of 1e6 s: refused before anything runs
sed 's/limit: 1e6 s/limit: 1e9 s/' "$T/long.drl" >"$T/longer.drl"
expect_exit limit_1e9_is_65 65 timeout 20 "$DRL" run "$T/longer.drl"
expect_err limit_1e9_names_the_bound "longer.drl:3:43: error: run: 'limit' is 1e+09 s: it must be more than 0 and at most 1e+06 s"

# ---- data logs that are no text file
# data NAME PATH: a script reading PATH as its log
data() {
    printf 'data log { file: "%s", time: "t", columns: { feed: "f" } }\n' "$2" >"$T/$1.drl"
}
# the memory bound: 300 MB of address space, or, for a sanitizer build
# (it reserves terabytes of address space), 300 MB resident
LIMIT_KB=300000
# shellcheck disable=SC3045 # dash and bash have ulimit -v; a shell without it takes the else
# (not exec'd: a sanitizer's abort is told to /dev/null, not here)
if (ulimit -v $LIMIT_KB && "$DRL" help >/dev/null 2>&1; exit $?) 2>/dev/null; then
    bounded() { (ulimit -v $LIMIT_KB && exec timeout 20 "$@"); }
else
    bounded() {
        ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}hard_rss_limit_mb=$((LIMIT_KB / 1000))" \
            timeout 20 "$@"
    }
fi

data zero /dev/zero
expect_exit dev_zero_is_66 66 bounded "$DRL" run "$T/zero.drl"
expect_err dev_zero_is_refused "cannot read '/dev/zero': not a regular file"

mkfifo "$T/fifo"
data fifo "$T/fifo"
# with no writer, opening a FIFO once blocked for good
expect_exit fifo_is_66 66 bounded "$DRL" run "$T/fifo.drl"
expect_err fifo_is_refused "cannot read '$T/fifo': not a regular file"

data folder "$T"
expect_exit folder_is_66 66 bounded "$DRL" run "$T/folder.drl"
expect_err folder_is_refused "cannot read '$T': not a regular file"

# 2 GB of NULs and no newline: once read whole (2.3 GB, 21 s)
truncate -s 2G "$T/sparse.csv"
data sparse "$T/sparse.csv"
expect_exit sparse_2g_is_65 65 bounded "$DRL" run "$T/sparse.drl"
expect_err sparse_2g_stops_at_the_limit "$T/sparse.csv:1: a line longer than 65536 bytes"
rm -f "$T/sparse.csv"

# a line of 70 000 bytes on line 4
{
    printf 't,f\n0,1\n1,2\n2,'
    head -c 69998 /dev/zero | tr '\0' '7'
    printf '\n3,4\n'
} >"$T/long.csv"
data longline "$T/long.csv"
expect_exit long_line_is_65 65 bounded "$DRL" run "$T/longline.drl"
expect_err long_line_names_its_line "$T/long.csv:4: a line longer than 65536 bytes"

# a NUL byte, no final newline, CRLF, nothing at all
printf 't,f\n0,1\n1,\0002\n' >"$T/nul.csv"
data nul "$T/nul.csv"
expect_exit nul_is_65 65 "$DRL" run "$T/nul.drl"
expect_err nul_is_located "$T/nul.csv:3:3: a NUL byte: not a text log"
printf 't,f\r\n0,1\r\n1,2\r\n2,3' >"$T/crlf.csv"
data crlf "$T/crlf.csv"
expect_exit crlf_no_final_newline_is_0 0 "$DRL" run "$T/crlf.drl"
if grep -q "data log: 3 rows of $T/crlf.csv" "$T/out"; then ok; else bad "CRLF with no final newline reads 3 rows"; cat "$T/out"; fi
: >"$T/empty.csv"
data empty "$T/empty.csv"
expect_exit empty_is_65 65 "$DRL" run "$T/empty.drl"
expect_err empty_says_so "$T/empty.csv: the log is empty (no header row)"

# --data reads through the same checks
expect_exit data_option_dev_zero_is_66 66 bounded "$DRL" run "$T/crlf.drl" --data /dev/zero
expect_err data_option_dev_zero_is_refused "cannot read '/dev/zero': not a regular file"

echo "cli inputs: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
