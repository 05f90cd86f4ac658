#!/usr/bin/env python3
"""gen_large.py OUT - large seeds for the fuzz targets, written as files in
OUT/lang, OUT/meas and OUT/strata.  They are generated, not kept in git:
the checked-in seeds are small, so the fuzzer never grew an input past
6.8 KB and missed the lexer's recursion on a line of 60 000 bad
characters.  Each stays under FUZZ_MAX_INPUT (tests/fuzz/fuzz.h, 1 MB)."""
import os
import sys

MAX = 1024 * 1024


def lang():
    s = {}
    s["dollar_60k"] = "$" * 60000 + "\n"
    s["bad_lines"] = "$\n" * 30000
    s["minus_100k"] = "let x = " + "-" * 100000 + "1\n"
    s["not_100k"] = "let x = " + "not " * 100000 + "true\n"
    s["paren_100k"] = "let x = " + "(" * 100000 + "1" + ")" * 100000 + "\n"
    s["bracket_100k"] = "let x = " + "[" * 100000 + "]" * 100000 + "\n"
    s["brace_100k"] = "for i in [1] " + "{" * 100000 + "\n"
    s["close_100k"] = "]" * 100000 + "\n"
    s["dots_100k"] = "let a = {b: 1}\nlet x = a" + ".b" * 100000 + "\n"
    s["calls_100k"] = "let x = abs" + "(1)" * 100000 + "\n"
    s["plus_100k"] = "let x = 1" + "+1" * 100000 + "\n"
    s["caret_100k"] = "let x = 1" + "^1" * 100000 + "\n"
    s["list_100k"] = "let x = [" + "1, " * 100000 + "1]\nprint x[100000]\n"
    rec = ", ".join("f%d: %d" % (i, i) for i in range(50000))
    s["record_50k"] = "let r = {" + rec + "}\nprint r.f49999\n"
    s["record_50k_dup"] = "let r = {" + rec + ", f7: 0}\n"
    s["string_1m"] = 'let s = "' + "a" * (MAX - 20) + '"\n'
    s["number_1m"] = "let n = " + "1" * (MAX - 20) + "\n"
    s["fraction_1m"] = "let n = 1." + "5" * (MAX - 20) + "\n"
    s["name_1m"] = "let " + "q" * (MAX - 20) + " = 1\n"
    s["unit_1m"] = "let n = 1 " + "psi/" * ((MAX - 20) // 4) + "s\n"
    s["lets_20k"] = "".join("let v%d = %d\n" % (i, i) for i in range(20000))
    chain = "let v0 = [1]\n" + "".join(
        "let v%d = [v%d]\n" % (i + 1, i) for i in range(20000))
    s["nested_values_20k"] = chain + "print v20000\nprint v20000 == v20000\n"
    # once a timeout of the fuzzer: typed into the REPL, each line names
    # an unknown name, and each suggestion scanned all 10 000 names
    s["unknown_names_10k"] = "".join(
        "let v%d = %d\n" % (i, i) for i in range(10000)) + "".join(
        "let w%d = [u%d]\n" % (i, i) for i in range(10000))
    loops = "let l = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]\n"
    for i in range(5):
        loops += "  " * i + "for v%d in l {\n" % i
    loops += "  " * 5 + "let s = v0 + v4\n" + "  " * 5 + "assert s > 0\n"
    for i in reversed(range(5)):
        loops += "  " * i + "}\n"
    s["loops_10e5"] = loops
    return s


def meas():
    s = {}
    rows = "".join("%g,%d,%d,%d,%g\n" % (i * 0.01, 1000, 990 + i % 7,
                                        60 + i % 3, i * 0.001)
                   for i in range(20000))
    s["long_log"] = "\x00t,feed_cmd,feed,rpm,d\n" + rows
    s["wide_header"] = "\x00t,feed_cmd,feed,rpm,d," + ",".join(
        "c%d" % i for i in range(50000)) + "\n0,1,2,3,4\n"
    s["long_cell"] = "\x00t,feed_cmd,feed,rpm,d\n0,1,2,3," + "9" * 500000 + "\n"
    s["long_quote"] = '\x00t,feed_cmd,feed,rpm,d\n0,"' + "x" * 500000 + "\n"
    s["many_seps"] = "\x00t,feed_cmd,feed,rpm,d\n" + "," * 500000 + "\n"
    return s


def strata():
    row = "0 1 1 1 1 1 1 1 1 1 1\n"
    s = {}
    s["many_rows"] = "".join("%d 1 1 1 1 1 1 1 1 1 1\n" % i for i in range(100))
    s["long_number"] = "0 " + "1" * 500000 + " 1 1 1 1 1 1 1 1 1\n"
    s["long_comment"] = "#" + "c" * 500000 + "\n" + row
    s["blank_lines"] = "\n" * 500000 + row
    s["long_spaces"] = " " * 500000 + row
    return s


def main():
    out = sys.argv[1]
    for sub, gen in (("lang", lang), ("meas", meas), ("strata", strata)):
        d = os.path.join(out, sub)
        os.makedirs(d, exist_ok=True)
        for name, text in gen().items():
            data = text.encode("latin-1")
            assert len(data) <= MAX, (name, len(data))
            with open(os.path.join(d, name), "wb") as f:
                f.write(data)


main()
