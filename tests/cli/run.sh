#!/bin/sh
# CLI tests: exit codes, located error messages, and the CSV log read back
# by pandas.  Prints "N passed, M failed" and exits non-zero on a failure.
. "$(dirname "$0")/lib.sh"

# with no command, drl reads a session from standard input (here: none)
expect_exit no_command_reads_stdin_as_a_session 0 "$DRL" </dev/null
if [ ! -s "$T/out" ]; then ok; else bad "no_command_piped_prints_no_prompt"; fi
expect_exit unknown_command_is_64 64 "$DRL" frobnicate
expect_err unknown_command_names_it "unknown command 'frobnicate'"
expect_exit help_is_0 0 "$DRL" --help
expect_exit scenario_unknown_section_is_64 64 "$DRL" scenario 7.9
expect_err scenario_unknown_section_says_expected "expected 7.1, 7.2, 7.3 or 7.4"
expect_exit scenario_bad_every_is_64 64 "$DRL" scenario 7.4 --every 0

# stratdata tables: a good one, then located errors
cat >"$T/good.txt" <<'TXT'
# depth A1 A2 A3 A4 A5 A6 A7 A8 A9 A10
0  0.001178  0.9 1.085  1.443  0.6364 5.046  0.791  0.000235  0.9 0.085
1  0.49012 0.4889 0.6191 2.8638 1.6986 14.525 0.664  0.098  0.4889 -0.3809
999 0.029  0.614  1.028  2.3376 1.1594 11.756 0.707  0.0058 0.614  0.028
TXT
expect_exit strata_good_table_is_0 0 "$DRL" strata "$T/good.txt"
if [ "$(grep -c '^[0-9]' "$T/out")" -eq 3 ]; then ok; else bad "strata lists 3 layers"; fi
sed 's/0.4889 0.6191/0.4889 O.6191/' "$T/good.txt" >"$T/typo.txt"
expect_exit strata_typo_is_65 65 "$DRL" strata "$T/typo.txt"
expect_err strata_typo_is_located "$T/typo.txt:3:19: expected a number, found 'O.6191'"
printf '0 1 2 3\n' >"$T/short.txt"
expect_exit strata_short_row_is_65 65 "$DRL" strata "$T/short.txt"
expect_err strata_short_row_is_located "$T/short.txt:1: expected 11 numbers (depth, A1..A10), found 4"
printf '1 1 1 1 1 1 1 1 1 1 1\n0 1 1 1 1 1 1 1 1 1 1\n' >"$T/order.txt"
expect_exit strata_out_of_order_is_65 65 "$DRL" strata "$T/order.txt"
expect_err strata_out_of_order_is_located "$T/order.txt:2:1: stratigraphy: layer 2: top 0 ft is not below"
: >"$T/empty.txt"
expect_exit strata_empty_is_65 65 "$DRL" strata "$T/empty.txt"
expect_err strata_empty_says_so "no layers in the table"
printf '0 -1 1 1 1 1 1 1 1 1 1\n' >"$T/neg.txt"
expect_exit strata_negative_coefficient_is_65 65 "$DRL" strata "$T/neg.txt"
expect_err strata_negative_coefficient_points_at_it "$T/neg.txt:1:3: layer 1: coefficient A1 must not be negative, got -1"
printf '0 0x10 1 1 1 1 1 1 1 1 1\n' >"$T/hex.txt"
expect_exit strata_hex_is_65 65 "$DRL" strata "$T/hex.txt"
expect_err strata_hex_is_not_a_number "$T/hex.txt:1:3: expected a number, found '0x10'"
printf '\357\273\2770 1 1 1 1 1 1 1 1 1 1\r\n' >"$T/bom.txt"
expect_exit strata_bom_and_crlf_are_read 0 "$DRL" strata "$T/bom.txt"
expect_exit strata_missing_file_is_66 66 "$DRL" strata "$T/nope.txt"
printf '0 1\0002\n' >"$T/bin.txt"
expect_exit strata_binary_is_65 65 "$DRL" strata "$T/bin.txt"

# the CSV log: exact header, and pandas reads it back
expect_exit scenario_csv_is_0 0 "$DRL" scenario 7.4 --csv "$T/run.csv" --every 40
if [ "$(head -n 1 "$T/run.csv")" = "t,depth,feed_cmd,feed,rpm_cmd,rpm,rop,prot,rn,mode,mse" ]; then ok; else bad "csv header"; fi
expect_exit scenario_csv_to_unwritable_is_74 74 "$DRL" scenario 7.4 --csv "$T/no/such/dir/x.csv"
PY=/usr/bin/python3
if "$PY" -c 'import pandas' 2>/dev/null; then
    if "$PY" - "$T/run.csv" <<'PYEOF'
import sys, pandas as pd
d = pd.read_csv(sys.argv[1])
cols = ["t","depth","feed_cmd","feed","rpm_cmd","rpm","rop","prot","rn","mode","mse"]
assert list(d.columns) == cols, d.columns
assert len(d) > 100, len(d)
assert all(str(d[c].dtype).startswith(("float", "int")) for c in cols)
assert d["t"].is_monotonic_increasing
assert abs(d["t"].diff().dropna().median() - 0.1) < 1e-9     # every 40th 400 Hz step
assert d["depth"].iloc[0] == 0.1 and d["depth"].iloc[-1] >= 5.0
assert set(d["mode"].unique()) == {0, 1}
assert not d.isna().any().any()
PYEOF
    then ok; else bad "pandas reads the run log"; fi
else
    bad "pandas missing (make deps installs python3-pandas)"
fi

# output that cannot be written is an i/o error, not success
if [ -w /dev/full ]; then
    "$DRL" demo >/dev/full 2>"$T/err"
    if [ $? -eq 74 ]; then ok; else bad "demo_to_full_disk_is_74"; fi
    expect_err full_disk_is_reported "standard output: write error"
fi

# drl run / check / help
expect_exit run_without_file_is_64 64 "$DRL" run
expect_exit run_unknown_option_is_64 64 "$DRL" run examples/thesis-7-4.drl --frob
expect_exit run_missing_script_is_66 66 "$DRL" run "$T/none.drl"
expect_err run_missing_script_says_so "cannot read '$T/none.drl': No such file or directory"
: >"$T/afile"
expect_exit run_out_under_a_file_is_74 74 "$DRL" run examples/thesis-7-4.drl --out "$T/afile/dir"
expect_err run_out_under_a_file_names_it "'$T/afile' is not a folder"
expect_exit run_bad_set_is_64 64 "$DRL" run examples/thesis-7-4.drl --set novalue
expect_exit check_example_is_0 0 "$DRL" check examples/thesis-7-1.drl
if grep -qx "examples/thesis-7-1.drl: ok" "$T/out"; then ok; else bad "check prints FILE: ok"; fi
expect_exit help_builtin_is_0 0 "$DRL" help first_depth
if grep -q "first_depth(signal, level, from = 0 ft)" "$T/out"; then ok; else bad "help shows the signature"; fi
expect_exit help_unknown_builtin_is_64 64 "$DRL" help nosuch
expect_exit plc_bad_port_is_64 64 "$DRL" plc --port 70000
expect_err plc_bad_port_says_the_range "--port expects 1 to 65535, got '70000'"
expect_exit plc_unknown_option_is_64 64 "$DRL" plc --frob

# the demo prints the layer table beside the thesis
expect_exit demo_is_0 0 "$DRL" demo
for layer in "Bankston Fork Limestone" "Sandy Shale" "Anvil Rock Sandstone" "Lawson Shale" "Brereton Limestone"; do
    if grep -q "^$layer" "$T/out"; then ok; else bad "demo shows $layer"; fi
done

echo "cli: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
