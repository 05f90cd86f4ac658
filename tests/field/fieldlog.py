"""fieldlog.py - what the field suites' log checks (run.sh, enip.sh) share:
a field run's two logs read in pandas and checked for their shape, and the
questions the checks ask of them.  load() sets the module's log and ev,
which the functions read."""
import pandas as pd

COLUMNS = ["t", "depth", "feed_cmd", "feed", "rpm_cmd", "rpm", "rop", "prot",
           "rn", "mode", "mse", "ctl_feed", "safe", "fresh", "written", "late_ms"]
log = ev = None


def load(log_path, ev_path):
    global log, ev
    log = pd.read_csv(log_path)
    ev = pd.read_csv(ev_path)
    assert list(log.columns) == COLUMNS, list(log.columns)
    assert log.t.is_monotonic_increasing
    return log, ev


def first(kind, text=""):
    e = ev[(ev.event == kind) & ev.detail.str.contains(text, regex=False)]
    assert len(e), "no %s event with '%s':\n%s" % (kind, text, ev.to_string())
    return float(e.t.iloc[0])


def missed(t0, t1):
    """run time in (t0, t1] the controller did not run: its overruns"""
    o = ev[(ev.event == "overrun") & (ev.t > t0) & (ev.t <= t1)]
    return 0.02 * o.detail.str.extract(r"(\d+)")[0].astype(float).sum()


def tripped_within(fresh, trip, bound):
    """the trip within bound of the last fresh data, in the periods the
    controller ran: none of them after the bound and before the trip"""
    ran = log[(log.t > fresh + bound + 1e-9) & (log.t < trip - 1e-9)]
    assert ran.empty, ("periods run past the bound before the trip", fresh, trip, ran.t.tolist()[:5])
    m = missed(fresh, trip)
    assert trip - fresh <= bound + m + 1e-9, (fresh, trip, m)
    if trip - fresh > bound + 1e-9:
        print("note: trip %.3f s after the last fresh data, %.2f s of it periods the "
              "controller missed (bound %.3f s in the periods it ran)" % (trip - fresh, m, bound))
