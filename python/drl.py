"""drl - run .drl scripts from Python through libdrl (man 3 drl).

    import drl
    res = drl.run("script.drl", set={"n": "90 rpm"})
    r = res.runs["r"]
    r.signal("prot")          # numpy array, in r.unit("prot") (psi)
    r.peak("prot")            # over every plant step, as the summary line
    df = r.frame()            # pandas DataFrame, df.attrs["units"]

A script error raises drl.DrlError (.file, .line, .col, .message).  The
module is ctypes over libdrl.so.0: no compiled extension.  It loads the
library beside its installed folder (PREFIX/lib, this file being in
PREFIX/share/drl/python), else $DRL_LIB, else libdrl.so.0 from the loader's
path; `use "thesis"` looks in $DRL_STDLIB, else PREFIX/share/drl/stdlib.
"""
import ctypes
import os

__all__ = ["run", "DrlError", "Result", "Run"]

_HERE = os.path.dirname(os.path.abspath(__file__))
_PREFIX = os.path.normpath(os.path.join(_HERE, "..", "..", ".."))


class _Diag(ctypes.Structure):
    _fields_ = [("file", ctypes.c_char_p), ("line", ctypes.c_int),
                ("col", ctypes.c_int), ("msg", ctypes.c_char * 256),
                ("src_line", ctypes.c_void_p), ("src_len", ctypes.c_int)]


_OUT = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_char_p)
_lib = None


def _load():
    global _lib
    if _lib is not None:
        return _lib
    cands = [os.environ.get("DRL_LIB"), os.path.join(_PREFIX, "lib", "libdrl.so.0"),
             "libdrl.so.0"]
    err = None
    for c in cands:
        if not c or (os.sep in c and not os.path.exists(c)):
            continue
        try:
            lib = ctypes.CDLL(c)
            break
        except OSError as e:
            err = e
    else:
        raise OSError("drl: cannot load libdrl.so.0 (%s); set DRL_LIB or LD_LIBRARY_PATH" % err)
    P, S, I, L, D = ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int, ctypes.c_long, ctypes.c_double
    sig = {
        "drl_script_new_std": (P, [S]),
        "drl_script_free": (None, [P]),
        "drl_script_set": (I, [P, S, S]),
        "drl_script_set_out": (None, [P, _OUT, P]),
        "drl_script_run_file": (I, [P, S]),
        "drl_script_run_text": (I, [P, S, S]),
        "drl_script_ndiags": (I, [P]),
        "drl_script_diag": (ctypes.POINTER(_Diag), [P, I]),
        "drl_script_nruns": (I, [P]),
        "drl_script_run_name": (S, [P, I]),
        "drl_script_run_signal": (L, [P, S, S, ctypes.POINTER(D), ctypes.c_size_t]),
        "drl_script_run_extremes": (I, [P, S, S, ctypes.POINTER(D), ctypes.POINTER(D)]),
        "drl_signal_name": (S, [I]),
        "drl_signal_unit": (S, [S]),
    }
    for name, (res, args) in sig.items():
        f = getattr(lib, name)
        f.restype, f.argtypes = res, args
    _lib = lib
    return lib


class DrlError(Exception):
    """A script that did not run: where (file, line, col; 0 when not tied
    to a place) and what (message); status is drl's exit code (65 a
    script error, 66 a file not read, 70 internal, 74 i/o)."""

    def __init__(self, file, line, col, message, status, diags=()):
        self.file, self.line, self.col, self.message = file, line, col, message
        self.status, self.diags = status, list(diags)
        super().__init__("%s:%d:%d: %s" % (file, line, col, message))


class Run:
    """One simulated run: its logged signals (numpy arrays, each in its
    unit) and each signal's extremes over every plant step."""

    def __init__(self, name, data, units, extremes):
        self.name, self._data, self.units, self._ext = name, data, units, extremes

    @property
    def signals(self):
        return list(self._data)

    def signal(self, name):
        return self._data[name]

    def unit(self, name):
        return self.units[name]

    def peak(self, name):
        return self._ext[name][1]

    def trough(self, name):
        return self._ext[name][0]

    def frame(self):
        import pandas as pd
        df = pd.DataFrame(self._data)
        df.attrs["units"] = dict(self.units)
        df.attrs["run"] = self.name
        return df

    def __repr__(self):
        n = len(next(iter(self._data.values()))) if self._data else 0
        return "<drl.Run %s: %d rows>" % (self.name, n)


class Result:
    """What a script did: runs by name in the order they ran, its output
    lines (print, run summaries, asserts) and its status (0 ran, 1 an
    assert failed, 3 an interlock, 130 stopped)."""

    def __init__(self, runs, output, status):
        self.runs, self.output, self.status = runs, output, status

    def __repr__(self):
        return "<drl.Result status %d, runs %s>" % (self.status, list(self.runs))


_ERRORS = (65, 66, 70, 74)


def run(path=None, text=None, set=None, stdlib=None, name="<text>"):
    """Run a script file (path) or a text; set: {let name: value as
    source text}.  Returns a Result; raises DrlError when it did not run."""
    import numpy as np
    if (path is None) == (text is None):
        raise TypeError("drl.run: give a path or text=, one of them")
    lib = _load()
    if stdlib is None:
        stdlib = os.environ.get("DRL_STDLIB") or os.path.join(_PREFIX, "share", "drl", "stdlib")
    s = lib.drl_script_new_std(stdlib.encode())
    if not s:
        raise MemoryError("drl: no memory for a script")
    output = []
    cb = _OUT(lambda ctx, line: output.append(line.decode(errors="replace")))
    try:
        lib.drl_script_set_out(s, cb, None)
        for k, v in (set or {}).items():
            if lib.drl_script_set(s, str(k).encode(), str(v).encode()):
                raise DrlError("", 0, 0, "too many set values", 64)
        # the script keeps pointers to the name (its diagnostics' file)
        # and the text: they live until it is freed
        if path is not None:
            bname = os.fspath(path).encode()
            st = lib.drl_script_run_file(s, bname)
        else:
            bname, btext = name.encode(), text.encode()
            st = lib.drl_script_run_text(s, bname, btext)
        diags = []
        for i in range(lib.drl_script_ndiags(s)):
            d = lib.drl_script_diag(s, i).contents
            diags.append(((d.file or b"").decode(), d.line, d.col,
                          d.msg.decode(errors="replace")))
        if st in _ERRORS:
            f, ln, col, msg = diags[0] if diags else ("", 0, 0, "status %d" % st)
            raise DrlError(f, ln, col, msg, st, diags)
        names, units, i = [], {}, 0
        while lib.drl_signal_name(i):
            n = lib.drl_signal_name(i).decode()
            names.append(n)
            units[n] = lib.drl_signal_unit(n.encode()).decode()
            i += 1
        runs = {}
        for i in range(lib.drl_script_nruns(s)):
            rn = lib.drl_script_run_name(s, i)
            data, ext = {}, {}
            for n in names:
                cnt = lib.drl_script_run_signal(s, rn, n.encode(), None, 0)
                a = np.empty(max(cnt, 0), dtype=np.float64)
                lib.drl_script_run_signal(s, rn, n.encode(),
                                          a.ctypes.data_as(ctypes.POINTER(ctypes.c_double)),
                                          a.size)
                data[n] = a
                lo, hi = ctypes.c_double(), ctypes.c_double()
                lib.drl_script_run_extremes(s, rn, n.encode(), ctypes.byref(lo), ctypes.byref(hi))
                ext[n] = (lo.value, hi.value)
            runs[rn.decode()] = Run(rn.decode(), data, units, ext)
        return Result(runs, output, st)
    finally:
        lib.drl_script_free(s)
