#!/usr/bin/env python3
"""Fails when the project's includes form a cycle inside a folder (docs/layout in README).

A unit is a source file's path without its extension (engine/json_input for json_input.hpp and
json_input.cpp); a folder named after a unit holds that unit's private parts (models/simulator/
belongs to the unit models/simulator, whose pimpl lives there). Unit A depends on unit B when any file of A includes B's header with a
project path ("engine/json_input.hpp"). Every strongly connected component of that graph with
more than one unit inside one folder is a cycle: printed with the include lines that close it,
and the exit status is 1. Cycles that cross folders are reported too (the layers allow none).
Usage: scripts/check-include-cycles.py [ROOT]   (default: the repository root)
"""
import os
import re
import sys

ROOT = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), ".."))
FOLDERS = ["engine", "models", "learning", "experiments", "python"]
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"')
EXTS = (".hpp", ".cpp", ".h", ".cc")


def units():
    out = {}
    for top in FOLDERS:
        base = os.path.join(ROOT, top)
        for d, dirs, files in os.walk(base):
            dirs[:] = [x for x in dirs if not x.startswith(".") and x != "build"]
            for f in files:
                if f.endswith(EXTS):
                    path = os.path.relpath(os.path.join(d, f), ROOT)
                    out.setdefault(os.path.splitext(path)[0], []).append(path)
    # Fold a folder's files into the unit the folder is named after.
    for u in sorted(out, key=len, reverse=True):
        owner = os.path.dirname(u)
        while owner and owner not in out:
            owner = os.path.dirname(owner)
        if owner and owner != u and owner in out and u in out:
            out[owner].extend(out.pop(u))
    return out


def unit_of(name, edges):
    while name and name not in edges:
        name = os.path.dirname(name)
    return name


def graph(unit_files):
    edges = {u: {} for u in unit_files}
    for u, files in unit_files.items():
        for f in files:
            with open(os.path.join(ROOT, f), encoding="utf-8", errors="replace") as text:
                for n, line in enumerate(text, 1):
                    m = INCLUDE.match(line)
                    if not m:
                        continue
                    target = unit_of(os.path.splitext(os.path.normpath(m.group(1)))[0], edges)
                    if target in edges and target != u:
                        edges[u].setdefault(target, "%s:%d" % (f, n))
    return edges


def components(edges):
    index, low, stack, on, out = {}, {}, [], set(), []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in edges[v]:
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
            out.append(comp)

    sys.setrecursionlimit(10000)
    for v in sorted(edges):
        if v not in index:
            visit(v)
    return [c for c in out if len(c) > 1]


def main():
    edges = graph(units())
    cycles = components(edges)
    for comp in cycles:
        members = sorted(comp)
        folders = sorted({os.path.dirname(m) for m in members})
        where = "inside " + folders[0] if len(folders) == 1 else "across " + ", ".join(folders)
        print("include cycle %s: %s" % (where, " <-> ".join(members)))
        for a in members:
            for b, at in sorted(edges[a].items()):
                if b in comp:
                    print("  %s includes %s.hpp" % (at, b))
    if cycles:
        return 1
    print("check-include-cycles: no include cycle among %d units" % len(edges))
    return 0


if __name__ == "__main__":
    sys.exit(main())
