"""What the REPL's pty tests share: drl on a pseudo-terminal, reads that
wait for output (on the monotonic clock, each with a timeout), and the
pass/fail count.  A test sets ptylib.WAIT for a longer default wait."""
import os, pty, select, time

WAIT = 10.0
DRL = os.environ.get("DRL", "build/drl")
counts = {"passed": 0, "failed": 0}


def check(name, cond, detail=""):
    if cond:
        counts["passed"] += 1
    else:
        counts["failed"] += 1
        print("FAIL: %s %s" % (name, detail))


class Session:
    def __init__(self, args=()):
        self.pid, self.fd = pty.fork()
        if self.pid == 0:
            env = dict(os.environ, HOME=os.environ.get("TMPHOME", "/tmp"),
                       TERM="dumb")
            os.execve(DRL, [DRL] + list(args), env)
        self.buf = b""

    def read_until(self, text, timeout=None):
        end = time.monotonic() + (WAIT if timeout is None else timeout)
        want = text.encode()
        while want not in self.buf:
            left = end - time.monotonic()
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

    def interrupt(self, want="drl> "):
        """Ctrl-C until the prompt comes back: a SIGINT that lands while
        libedit is between reads (say, still completing) does not reach
        it, and a second Ctrl-C at an empty prompt is harmless."""
        for _ in range(5):
            self.send("\x03")
            out = self.read_until(want, timeout=2)
            if out is not None:
                return out
        return None

    def wait(self, timeout=None):
        end = time.monotonic() + (WAIT if timeout is None else timeout)
        while time.monotonic() < end:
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
