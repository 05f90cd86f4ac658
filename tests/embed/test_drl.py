"""The Python module (python/drl.py) against a staged install: run with
Debian's python3 (numpy, pandas), under pytest when it is there.  The
environment names the stage (STAGE), the drl program to compare with
(DRL) and the scratch folder (TMP)."""
import csv
import os
import re
import subprocess

import numpy as np
import pandas as pd

import drl

STAGE = os.environ["STAGE"]
DRL = os.environ["DRL"]
TMP = os.environ["TMP"]
STDLIB = os.path.join(STAGE, "usr", "share", "drl", "stdlib")

SCRIPT = """use "thesis"
let n = 80 rpm
run r { drill: ph120a, strata: bench, controller: tuned, rpm: n, from: 0.1 ft,
        until: depth >= 1 ft or time >= 60 s }
print "peak", peak(r.prot)
"""


def script(name, text):
    p = os.path.join(TMP, name)
    with open(p, "w") as f:
        f.write(text)
    return p


def drl_run(path, *args):
    env = dict(os.environ, DRL_STDLIB=STDLIB)
    out = subprocess.run([DRL, "run", path] + list(args), capture_output=True,
                         text=True, env=env)
    assert out.returncode == 0, out.stderr
    return out.stdout


def summary_peak(stdout, run, signal):
    m = re.search(r"run %s: .*peak %s ([0-9.]+) psi" % (run, signal), stdout)
    assert m, stdout
    return m.group(1)


def test_module_loads_the_staged_library():
    drl.run(text="let a = 1 ft")
    assert drl._lib._name.startswith(STAGE), drl._lib._name


def test_frame_columns_are_the_csv_log_columns():
    p = script("a.drl", SCRIPT)
    out = os.path.join(TMP, "logs")
    drl_run(p, "--out", out)
    with open(os.path.join(out, "r.csv")) as f:
        header = next(csv.reader(f))
    df = drl.run(p).runs["r"].frame()
    assert isinstance(df, pd.DataFrame)
    assert list(df.columns) == header


def test_frame_units_are_in_attrs():
    df = drl.run(script("a.drl", SCRIPT)).runs["r"].frame()
    u = df.attrs["units"]
    assert set(u) == set(df.columns)
    assert (u["t"], u["depth"], u["prot"], u["rpm"], u["rop"], u["rn"]) == \
        ("s", "ft", "psi", "rpm", "ft/hr", "in/rev")


def test_signal_is_a_numpy_array_equal_to_the_csv_log():
    p = script("a.drl", SCRIPT)
    out = os.path.join(TMP, "logs2")
    drl_run(p, "--out", out)
    log = pd.read_csv(os.path.join(out, "r.csv"))
    r = drl.run(p).runs["r"]
    a = r.signal("prot")
    assert isinstance(a, np.ndarray) and a.dtype == np.float64
    assert len(a) == len(log)
    # the CSV prints prot to 3 decimals
    assert np.max(np.abs(a - log["prot"].to_numpy())) <= 0.0005 + 1e-9


def test_peak_prot_equals_drls_summary():
    p = script("a.drl", SCRIPT)
    want = summary_peak(drl_run(p), "r", "prot")
    r = drl.run(p).runs["r"]
    assert "%.0f" % r.peak("prot") == want
    assert "%.0f" % r.frame()["prot"].max() == want


def test_set_overrides_a_let_as_drl_run_set_does():
    p = script("a.drl", SCRIPT)
    want = summary_peak(drl_run(p, "--set", "n=100 rpm"), "r", "prot")
    res = drl.run(p, set={"n": "100 rpm"})
    assert "%.0f" % res.runs["r"].peak("prot") == want
    assert want != summary_peak(drl_run(p), "r", "prot")
    assert abs(res.runs["r"].signal("rpm_cmd")[-1] - 100) < 1e-9


def test_output_lines_are_the_scripts_own():
    p = script("a.drl", SCRIPT)
    res = drl.run(p)
    assert res.status == 0
    assert res.output == drl_run(p).splitlines()


def test_a_text_runs_as_a_file_does():
    p = script("a.drl", SCRIPT)
    a = drl.run(p).runs["r"].signal("depth")
    b = drl.run(text=SCRIPT).runs["r"].signal("depth")
    assert np.array_equal(a, b)


def test_runs_come_in_the_order_they_ran():
    two = SCRIPT + "run q { drill: ph120a, strata: bench, controller: tuned, rpm: 60 rpm,\n" \
                   "        until: depth >= 0.5 ft or time >= 60 s }\n"
    assert list(drl.run(text=two).runs) == ["r", "q"]


def test_a_loops_runs_are_named_as_its_logs_are():
    loop = 'use "thesis"\nfor n in [60 rpm, 90 rpm] {\n  run s { drill: ph120a, strata: bench,' \
           ' controller: tuned, rpm: n, until: depth >= 0.3 ft }\n}\n'
    runs = drl.run(text=loop).runs
    assert list(runs) == ["s_1", "s_2"]
    assert runs["s_1"].signal("rpm_cmd")[-1] == 60 and runs["s_2"].signal("rpm_cmd")[-1] == 90


def test_a_script_error_raises_drlerror_at_its_line_and_column():
    p = script("bad.drl", 'use "thesis"\nlet n = 80 rpm\nlet x = n + 3 ft\n')
    try:
        drl.run(p)
    except drl.DrlError as e:
        assert (e.file, e.line, e.col, e.status) == (p, 3, 11, 65)
        assert "unit mismatch" in e.message
        assert str(e).startswith("%s:3:11: " % p)
    else:
        raise AssertionError("no DrlError")


def test_a_missing_file_raises_drlerror_66():
    try:
        drl.run(os.path.join(TMP, "nope.drl"))
    except drl.DrlError as e:
        assert e.status == 66
    else:
        raise AssertionError("no DrlError")


def test_a_failed_assert_is_a_result_with_status_1():
    res = drl.run(text="assert 1 ft > 2 ft\n")
    assert res.status == 1 and res.runs == {}


if __name__ == "__main__":
    import sys
    passed = failed = 0
    for k, f in sorted(globals().items()):
        if k.startswith("test_") and callable(f):
            try:
                f()
                passed += 1
            except Exception as e:  # noqa: BLE001 - a test's failure, reported
                failed += 1
                print("FAIL: %s: %r" % (k, e))
    print("embed python: %d passed, %d failed" % (passed, failed))
    sys.exit(1 if failed else 0)
