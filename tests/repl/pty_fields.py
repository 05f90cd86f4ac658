"""REPL tests through a pseudo-terminal: a signal shows a summary, TAB
completes a run's signals and a record's fields after 'name.', and an
input continued over several lines is one history entry.

Completion and history need libedit (DRL_EDITLINE=1); the summary runs
either way.  Every wait is for output, with a generous timeout: nothing
here depends on how fast the machine is.
"""
import os, pty, re, select, sys, time

DRL = os.environ.get("DRL", "build/drl")
EDIT = os.environ.get("DRL_EDITLINE") == "1"
WAIT = 20.0
passed = failed = 0


def check(name, cond, detail=""):
    global passed, failed
    if cond:
        passed += 1
    else:
        failed += 1
        print("FAIL: %s %s" % (name, detail))


class Session:
    def __init__(self, args=()):
        self.pid, self.fd = pty.fork()
        if self.pid == 0:
            env = dict(os.environ, HOME=os.environ.get("TMPHOME", "/tmp"),
                       TERM="dumb")
            os.execve(DRL, [DRL] + list(args), env)
        self.buf = b""

    def read_until(self, text, timeout=WAIT):
        end = time.time() + timeout
        want = text.encode()
        while want not in self.buf:
            left = end - time.time()
            if left <= 0:
                return None
            r, _, _ = select.select([self.fd], [], [], left)
            if not r:
                return None
            try:
                chunk = os.read(self.fd, 4096)
            except OSError:
                return None
            if not chunk:
                return None
            self.buf += chunk
        i = self.buf.index(want) + len(want)
        got, self.buf = self.buf[:i], self.buf[i:]
        return got.decode(errors="replace")

    def send(self, text):
        os.write(self.fd, text.encode())

    def wait(self, timeout=WAIT):
        end = time.time() + timeout
        while time.time() < end:
            pid, status = os.waitpid(self.pid, os.WNOHANG)
            if pid:
                return os.waitstatus_to_exitcode(status)
            try:  # drain so the child never blocks on a full pty
                r, _, _ = select.select([self.fd], [], [], 0.05)
                if r:
                    os.read(self.fd, 4096)
            except OSError:
                pass
        os.kill(self.pid, 9)
        return None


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

print("repl (fields, pty): %d passed, %d failed" % (passed, failed))
sys.exit(1 if failed else 0)
