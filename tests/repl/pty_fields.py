"""REPL tests through a pseudo-terminal: a signal shows a summary, TAB
completes a run's signals and a record's fields after 'name.', and an
input continued over several lines is one history entry.

Completion and history need libedit (DRL_EDITLINE=1); the summary runs
either way.  Every wait is for output, with a generous timeout: nothing
here depends on how fast the machine is.
"""
import os, pty, re, select, sys, time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import ptylib
from ptylib import DRL, Session, check

ptylib.WAIT = 20.0
EDIT = os.environ.get("DRL_EDITLINE") == "1"


s = Session()
check("prompt", s.read_until("drl> ") is not None)
s.send('use "thesis"\r')
check("use_returns_to_prompt", s.read_until("drl> ") is not None)
s.send("run r { drill: d75k, strata: bench, feed: 1000 psi, rpm: 60 rpm, "
       "until: time >= 5 s }\r")
out = s.read_until("drl> ")
check("run_summary", out is not None and "run r: " in out, repr(out))

# a bare signal shows its rows, min, mean, max and where the max is
s.send("r.prot\r")
out = s.read_until("drl> ")
check("signal_prints_a_summary",
      out is not None and re.search(r"r\.prot: \d+ rows, min [-0-9.e+]+ psi, "
                                    r"mean [-0-9.e+]+ psi, max [-0-9.e+]+ psi "
                                    r"\(at [-0-9.e+]+ ft, [-0-9.e+]+ s\)", out),
      repr(out))

if EDIT:
    # TAB after 'r.' completes the run's signals
    s.send("r.pr\t")
    out = s.read_until("r.prot")
    check("tab_completes_a_runs_signal", out is not None, repr(s.buf[-80:]))
    s.send("\r")
    out = s.read_until("drl> ")
    check("completed_signal_runs", out is not None and "r.prot: " in out, repr(out))

    # ... and a record's fields, however deep
    s.send("let rec = { alpha: 1, inner: { beta_value: 2 } }\r")
    s.read_until("drl> ")
    s.send("rec.inner.be\t")
    out = s.read_until("rec.inner.beta_value")
    check("tab_completes_a_records_field", out is not None, repr(s.buf[-80:]))
    s.send("\r")
    out = s.read_until("drl> ")
    check("completed_field_runs", out is not None and "\n2\r\n" in out, repr(out))

    # a 3-line input is one history entry: the up arrow recalls all of it
    s.send("let three = [11,\r")
    s.read_until("..[")
    s.send("  22,\r")
    s.read_until("..[")
    s.send("  33]\r")
    out = s.read_until("drl> ")
    check("three_line_input_runs", out is not None, repr(out))
    s.send("\x1b[A")  # up arrow
    out = s.read_until("33]")
    check("up_arrow_recalls_the_whole_input",
          out is not None and "let three = [11," in out and "22," in out,
          repr(out))
    s.send("\r")  # run it again: one input, redefining 'three' once
    out = s.read_until("drl> ")
    check("recalled_input_runs_as_one",
          out is not None and out.count("'three' redefined") == 1, repr(out))
    s.send("three\r")
    out = s.read_until("drl> ")
    check("recalled_input_holds_every_line",
          out is not None and "[11, 22, 33]" in out, repr(out))

s.send("\x04")
code = s.wait()
check("ctrl_d_leaves_with_0", code == 0, "exit %r" % code)

if EDIT:
    # the history file keeps the 3-line input as one entry: a new session
    # recalls it with one up arrow
    s = Session()
    s.read_until("drl> ")
    s.send("\x1b[A\x1b[A")  # the newest entries: 'three', then the input
    out = s.read_until("33]")
    check("history_file_keeps_the_multi_line_input",
          out is not None and "let three = [11," in out, repr(s.buf[-200:]))
    s.send("\x03")
    s.send("\x04")
    s.wait()

print("repl (fields, pty): %d passed, %d failed" % (ptylib.counts["passed"], ptylib.counts["failed"]))
sys.exit(1 if ptylib.counts["failed"] else 0)
