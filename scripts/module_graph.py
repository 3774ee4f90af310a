#!/usr/bin/env python3
"""The crate's module graph: every `crate::` / `super::` reference outside test modules, and the
cycles (strongly connected components) among the modules. Exit status 1 when there is a cycle.

    python3 scripts/module_graph.py [--edges]
"""
import collections
import os
import re
import sys

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "src")


def modules():
    mods = {}
    for dp, _, files in os.walk(ROOT):
        for f in files:
            if f.endswith(".rs"):
                p = os.path.join(dp, f)
                m = os.path.relpath(p, ROOT)[:-3].replace(os.sep, "::")
                m = re.sub(r"(::)?mod$", "", m)
                if m in ("lib", "main", ""):
                    continue
                src = open(p).read()
                mods[m] = src.split("#[cfg(test)]")[0]  # test modules may import anything
    return mods


def strip_comments(src):
    return re.sub(r"//[^\n]*", "", src)


def edges(mods):
    out = collections.defaultdict(set)
    for m, src in mods.items():
        src = strip_comments(src)
        refs = [u.split("::") for u in re.findall(r"crate::((?:[a-z_0-9]+::)*[a-z_0-9]+)", src)]
        parent = m.split("::")[:-1]
        refs += [parent + u.split("::") for u in re.findall(r"super::((?:[a-z_0-9]+::)*[a-z_0-9]+)", src)]
        for parts in refs:
            for k in range(len(parts), 0, -1):
                cand = "::".join(parts[:k])
                if cand in mods:
                    # A module's own children and parent are its own concern (mod.rs re-exports).
                    if cand != m and not cand.startswith(m + "::") and not m.startswith(cand + "::"):
                        out[m].add(cand)
                    break
    return out


def sccs(nodes, e):
    index, low, stack, on, comps, counter = {}, {}, [], set(), [], [0]
    sys.setrecursionlimit(10000)

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in e.get(v, ()):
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
            comps.append(comp)

    for v in sorted(nodes):
        if v not in index:
            visit(v)
    return comps


def main():
    mods = modules()
    e = edges(mods)
    if "--edges" in sys.argv:
        for m in sorted(e):
            print(f"{m} -> {', '.join(sorted(e[m]))}")
    cycles = [sorted(c) for c in sccs(mods, e) if len(c) > 1]
    for c in cycles:
        inner = [(a, b) for a in c for b in sorted(e.get(a, ())) if b in c]
        print("cycle among:", ", ".join(c))
        for a, b in inner:
            print(f"  {a} -> {b}")
    print(f"{len(mods)} modules, {sum(len(v) for v in e.values())} edges, {len(cycles)} cycles")
    return 1 if cycles else 0


if __name__ == "__main__":
    sys.exit(main())
