#!/usr/bin/env python3
"""layers.py - the layout stays true: no upward include, no loop of calls.

The layers, bottom up: src (the core library), lang (the language), cli
(the command line).  A file may include its own layer or one below; an
object file may call into its own layer or one below; and no two files
call each other, directly or round a longer loop (calls are read off the
object files with nm: a file calls another when it uses a symbol the
other defines).

usage: layers.py ROOT [OBJ...]   (ROOT holds src/ lang/ cli/)
Exit 0 when the layout holds, 1 with one line per breach otherwise.
"""
import os
import re
import subprocess
import sys

LAYERS = ["src", "lang", "cli"]
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)


def layer_of(rel):
    top = rel.split("/", 1)[0]
    return LAYERS.index(top) if top in LAYERS else None


def sources(root):
    for top in LAYERS:
        for d, _, files in os.walk(os.path.join(root, top)):
            for f in sorted(files):
                if f.endswith((".c", ".h")):
                    yield os.path.relpath(os.path.join(d, f), root)


def resolve(root, rel, inc):
    """Where the compiler finds a quoted include: beside the file, then
    in each layer's folder (the -I flags of the Makefile)."""
    tries = [os.path.join(os.path.dirname(rel), inc)] + \
            [os.path.join(top, inc) for top in LAYERS]
    for t in tries:
        t = os.path.normpath(t)
        if os.path.isfile(os.path.join(root, t)):
            return t
    return None


def check_includes(root):
    bad = []
    for rel in sources(root):
        with open(os.path.join(root, rel), encoding="utf-8") as fh:
            text = fh.read()
        for m in INCLUDE.finditer(text):
            target = resolve(root, rel, m.group(1))
            line = text.count("\n", 0, m.start()) + 1
            if target is None:
                bad.append(f"{rel}:{line}: includes \"{m.group(1)}\", "
                           "which is in no layer")
                continue
            if layer_of(target) > layer_of(rel):
                bad.append(f"{rel}:{line}: includes {target}: "
                           f"{LAYERS[layer_of(rel)]} must not include "
                           f"{LAYERS[layer_of(target)]} (a layer above)")
    return bad


def symbols(obj):
    out = subprocess.run(["nm", "--defined-only", "-g", obj],
                         capture_output=True, text=True, check=True).stdout
    defined = {l.split()[-1] for l in out.splitlines() if len(l.split()) == 3}
    out = subprocess.run(["nm", "-u", obj], capture_output=True, text=True,
                         check=True).stdout
    used = {l.split()[-1] for l in out.splitlines() if l.split()}
    return defined, used


def source_of(root, obj):
    """build/…/lang/eval.o -> lang/eval.c: the object tree mirrors the
    source tree below the build folder."""
    parts = os.path.normpath(obj).split(os.sep)
    for i in range(len(parts) - 1, -1, -1):
        if parts[i] in LAYERS:
            rel = os.path.join(*parts[i:])[:-2] + ".c"
            if os.path.isfile(os.path.join(root, rel)):
                return rel
    return None


def loops(graph):
    """Strongly connected components of more than one file (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    sys.setrecursionlimit(10000)
    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def check_calls(root, objs):
    bad = []
    owner, uses = {}, {}
    for o in objs:
        rel = source_of(root, o)
        if rel is None:
            bad.append(f"{o}: no source file in a layer for this object")
            continue
        defined, used = symbols(o)
        for s in defined:
            owner[s] = rel
        uses[rel] = used
    graph = {}
    for rel, used in uses.items():
        for s in sorted(used):
            callee = owner.get(s)
            if callee is None or callee == rel:
                continue
            graph.setdefault(rel, set()).add(callee)
            if layer_of(callee) > layer_of(rel):
                bad.append(f"{rel}: calls {s} in {callee}: "
                           f"{LAYERS[layer_of(rel)]} must not call "
                           f"{LAYERS[layer_of(callee)]} (a layer above)")
    for comp in loops(graph):
        bad.append("a loop of calls between " + ", ".join(comp) +
                   ": each reaches the others")
    return bad


def main(argv):
    if len(argv) < 2:
        print(__doc__.strip().splitlines()[-2], file=sys.stderr)
        return 64
    root, objs = argv[1], argv[2:]
    bad = check_includes(root) + check_calls(root, objs)
    for b in bad:
        print("layers: " + b)
    nfiles = sum(1 for _ in sources(root))
    print(f"layers: {nfiles} files, {len(objs)} objects: "
          f"{'the layout holds' if not bad else str(len(bad)) + ' breaches'}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
