"""REPL transcript tests through a real pseudo-terminal.

Runs build/drl with no arguments on a pty (so it is interactive), types
lines, and checks prompts, continuation, auto-printing, error recovery,
Ctrl-C stopping a long run, and Ctrl-D leaving.  Every read has a timeout.
"""
import os, pty, select, sys, time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import ptylib
from ptylib import DRL, Session, check



s = Session()
out = s.read_until("drl> ")
check("banner_and_prompt", out is not None and "drl 0.1.0" in out, repr(out))

s.send('use "thesis"\r')
check("use_returns_to_prompt", s.read_until("drl> ") is not None)

s.send("2 ft + 6 in\r")
out = s.read_until("drl> ")
check("expression_prints_with_unit", out is not None and "2.5 ft" in out, repr(out))

s.send("let speeds = [60 rpm,\r")
out = s.read_until("..[  ")
check("open_bracket_continues_with_its_prompt", out is not None, repr(out))
s.send("  90 rpm]\r")
check("continuation_completes", s.read_until("drl> ") is not None)
s.send("speeds\r")
out = s.read_until("drl> ")
check("continued_definition_holds", out is not None and "[60 rpm, 90 rpm]" in out,
      repr(out))

s.send("let y = 1 +\r")
out = s.read_until("..")
check("trailing_operator_continues", out is not None, repr(out))
s.send("2\r")
s.read_until("drl> ")
s.send("y\r")
out = s.read_until("drl> ")
check("trailing_operator_value", out is not None and "3" in out, repr(out))

s.send("1 psi + 1 ft\r")
out = s.read_until("drl> ")
check("error_is_located_and_session_goes_on",
      out is not None and "<stdin>:" in out and "unit mismatch" in out, repr(out))

s.send("let y = 5\r")
out = s.read_until("drl> ")
check("redefinition_is_announced", out is not None and "'y' redefined" in out,
      repr(out))

s.send("run long { drill: d75k, strata: bench, feed: 1000 psi, rpm: 60 rpm, "
       "until: time >= 1e6 s, log: 100 s }\r")
time.sleep(1.0)
s.send("\x03")  # Ctrl-C
out = s.read_until("drl> ", timeout=15)
check("ctrl_c_stops_a_long_run", out is not None and "interrupted at t =" in out,
      repr(out)[-200:] if out else "no prompt came back")

s.send(":runs\r")
out = s.read_until("drl> ")
check("session_survives_interrupt", out is not None, repr(out))

s.send(":help peak\r")
out = s.read_until("drl> ")
check("help_topic", out is not None and "peak(signal, [window])" in out, repr(out))

if os.environ.get("DRL_EDITLINE") == "1":
    s.send("first_de\t")  # libedit completes names
    out = s.read_until("first_depth ", timeout=5)
    check("tab_completes_a_builtin", out is not None, repr(s.buf[-80:]))
    s.interrupt()  # drop the line

s.send("print(1 +\r")  # half a statement, then Ctrl-C at the prompt
got = [s.read_until("..( ", timeout=5)]
got.append(s.interrupt())
s.send("print(40 + 2)\r")
out = s.read_until("drl> ", timeout=5)
check("ctrl_c_at_prompt_drops_the_line_and_keeps_the_session",
      out is not None and "42" in out, repr((got, out, s.buf[-120:])))

s.send("\x04")  # Ctrl-D
code = s.wait()
check("ctrl_d_leaves_with_0", code == 0, "exit %r" % code)

# drl tune on a terminal: a progress bar on stderr; Ctrl-C stops the
# search, keeps the best point and still reports it
import tempfile
tmp = tempfile.mkdtemp()
script = os.path.join(tmp, "tune.drl")
with open("examples/tune-7-4.drl") as f, open(script, "w") as g:
    # the example up to its prints and asserts (an interrupted search
    # need not meet them)
    # a random global search: it never stops on its own before the Ctrl-C
    g.write(f.read().split("\nprint ")[0].replace(
        "evals: evals, seed: 1",
        'global: "GN_CRS2_LM", global_evals: evals, evals: 10, seed: 1') + "\n")
os.environ["DRL_STDLIB"] = os.path.abspath("stdlib")
report = os.path.join(tmp, "report.json")
t = Session(["tune", "--set", "evals=1000000", "--json", report, script])
# a wide terminal: the bar line is cut to the width, its hint last
import fcntl, struct, termios
fcntl.ioctl(t.fd, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 160, 0, 0))
out = t.read_until("(Ctrl-C: stop, keep the best)", timeout=20)
check("tune_draws_a_progress_bar",
      out is not None and "tune t74 (global) [" in out and "best " in out, repr(out))
time.sleep(0.3)
t.send("\x03")
out = t.read_until("; the best point so far is kept\r\n", timeout=20)
out = out and out + (t.read_until("so far is kept", timeout=20) or "")
check("tune_ctrl_c_keeps_the_best_point",
      out is not None and "interrupted" in out and "controller t74 = rn_prot" in out
      and "S17" in out, repr(out)[-300:] if out else repr(t.buf[-300:]))
code = t.wait(timeout=30)
# it finishes the script, and exits 130 as every interrupted command does
check("tune_interrupted_finishes_the_script_and_exits_130", code == 130,
      "exit %r" % code)
import json
try:
    rep = json.load(open(report))["tunes"][0]
    ok = (rep["interrupted"] is True and 1 <= rep["evaluations"] < 1000000
          and rep["cost"]["after"]["total"] <= rep["cost"]["before"]["total"])
except (OSError, ValueError, KeyError, IndexError) as e:
    ok, rep = False, repr(e)
check("tune_interrupted_writes_its_json_report", ok, repr(rep)[:300])
for p in (script, report):
    if os.path.exists(p):
        os.remove(p)
os.rmdir(tmp)

print("repl: %d passed, %d failed" % (ptylib.counts["passed"], ptylib.counts["failed"]))
sys.exit(1 if ptylib.counts["failed"] else 0)
