#!/usr/bin/env python3
"""Compares two `gimbal reproduce` summary.json files metric by metric.

    python3 tools/compare-summary.py OLD/summary.json NEW/summary.json [--bound 1e-4] [--added KEY]...

Walks both JSON trees and compares every number at the same path by relative deviation
|new - old| / |old|. Left out, being grid, timing or version quantities rather than convergent
metrics: the step (`dt`), step and evaluation counts (`schedule_checked`, `steps`, `rows`), times of
maxima (`*_time`), wall times (`timing`, `seconds`, `*_s`) and text. Prints the worst deviations
and exits 1 if one exceeds the bound (or the two files differ in shape). Used for the dt = 2e-4 s
re-baseline (docs/performance.md, "Step size").

`--added KEY` (repeatable) accepts a top-level section that only NEW has (a section a change adds on
purpose, e.g. `--added frequency`); it is reported, not compared. With `--bound 0` every number must
be equal, and `--text` also compares every string and boolean (the skipped keys stay skipped).
"""
import json
import sys

SKIP_KEYS = {"dt", "schedule_checked", "steps", "rows", "seconds", "timing", "gimbal_version", "version"}


def skipped(key):
    return key in SKIP_KEYS or key.endswith("_time") or key.endswith("_s")


def walk(old, new, path, out, shape, text=False):
    if isinstance(old, dict):
        if not isinstance(new, dict):
            shape.append(f"{path}: an object became {type(new).__name__}")
            return
        for k in sorted(set(old) | set(new)):
            if skipped(k):
                continue
            if k not in old or k not in new:
                shape.append(f"{path}.{k}: only in {'new' if k in new else 'old'}")
                continue
            walk(old[k], new[k], f"{path}.{k}", out, shape, text)
    elif isinstance(old, list):
        if not isinstance(new, list) or len(old) != len(new):
            shape.append(f"{path}: lists of different length")
            return
        for i, (a, b) in enumerate(zip(old, new)):
            walk(a, b, f"{path}[{i}]", out, shape, text)
    elif isinstance(old, (int, float)) and not isinstance(old, bool):
        if not isinstance(new, (int, float)) or isinstance(new, bool):
            shape.append(f"{path}: a number became {new!r}")
            return
        rel = 0.0 if old == new else abs(new - old) / abs(old) if old != 0 else float("inf")
        out.append((rel, path, old, new))
    elif text and old != new:
        shape.append(f"{path}: {old!r} became {new!r}")


def main():
    args = sys.argv[1:]
    bound = 1e-4
    if "--bound" in args:
        i = args.index("--bound")
        bound = float(args[i + 1])
        del args[i : i + 2]
    added = []
    while "--added" in args:
        i = args.index("--added")
        added.append(args[i + 1])
        del args[i : i + 2]
    text = "--text" in args
    if text:
        args.remove("--text")
    if len(args) != 2:
        sys.exit(__doc__)
    old, new = (json.load(open(p)) for p in args)
    for k in added:
        if k in old or k not in new:
            sys.exit(f"--added {k}: the section must be in NEW only")
        del new[k]
        print(f"added section `{k}` (in NEW only, not compared)")
    out, shape = [], []
    walk(old, new, "", out, shape, text)
    out.sort(reverse=True)
    for s in shape:
        print("shape:", s)
    print(f"{len(out)} numbers compared; worst relative deviations:")
    for rel, path, a, b in out[:8]:
        print(f"  {rel:.3e}  {path}  {a!r} -> {b!r}")
    over = [o for o in out if o[0] > bound]
    print(f"{len(over)} above the bound {bound:g}")
    sys.exit(1 if over or shape else 0)


if __name__ == "__main__":
    main()
