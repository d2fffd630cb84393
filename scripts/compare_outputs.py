#!/usr/bin/env python3
"""Compares two output trees of fabkit runs: every file byte for byte, except report.json, compared
as JSON after dropping what no two runs repeat (keys naming seconds, peak memory, the git commit and
the command line). A number of report.json that differs by less than 1e-9 relative is listed as
NEAR with the largest such difference, not counted as a difference: the FlexMolds extraction
simulation integrates hundreds of steps, so a change of arithmetic order in the last bit of an
input (a normal) moves the last digits of its stretch figures while every file stays the same. Prints each difference; exit 0 when none."""
import json
import os
import sys

VOLATILE = ("seconds", "peak_memory_mib", "git_commit", "command_line")


def strip(value):
    if isinstance(value, dict):
        return {k: strip(v) for k, v in value.items() if not any(word in k for word in VOLATILE)}
    if isinstance(value, list):
        return [strip(v) for v in value]
    return value


def files(root):
    out = set()
    for folder, _, names in os.walk(root):
        for name in names:
            out.add(os.path.relpath(os.path.join(folder, name), root))
    return out


NEAR = []  # (path, a, b) of numbers equal to 1e-9 relative


def first_difference(a, b, path=""):
    if isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool) and a != b:
        if abs(a - b) <= 1e-9 * max(abs(a), abs(b)):
            NEAR.append((path, a, b))
            return None
        return f"{path}: {a!r} != {b!r}"
    if type(a) is not type(b):
        return f"{path}: {a!r} != {b!r}"
    if isinstance(a, dict):
        for k in sorted(set(a) | set(b)):
            if k not in a or k not in b:
                return f"{path}/{k}: only in {'new' if k not in a else 'base'}"
            d = first_difference(a[k], b[k], f"{path}/{k}")
            if d:
                return d
        return None
    if isinstance(a, list):
        if len(a) != len(b):
            return f"{path}: {len(a)} != {len(b)} entries"
        for i, (x, y) in enumerate(zip(a, b)):
            d = first_difference(x, y, f"{path}[{i}]")
            if d:
                return d
        return None
    return None if a == b else f"{path}: {a!r} != {b!r}"


def main(base, new):
    fa, fb = files(base), files(new)
    problems = [f"only in base: {f}" for f in sorted(fa - fb)] + [f"only in new: {f}" for f in sorted(fb - fa)]
    same = 0
    for f in sorted(fa & fb):
        pa, pb = os.path.join(base, f), os.path.join(new, f)
        if os.path.basename(f) == "report.json":
            with open(pa) as a, open(pb) as b:
                d = first_difference(strip(json.load(a)), strip(json.load(b)))
            if d:
                problems.append(f"{f}: {d}")
            else:
                same += 1
        else:
            with open(pa, "rb") as a, open(pb, "rb") as b:
                if a.read() != b.read():
                    problems.append(f"{f}: bytes differ")
                else:
                    same += 1
    for p in problems:
        print("DIFFERENT " + p)
    for path, a, b in NEAR:
        print(f"NEAR {path}: {a!r} vs {b!r} (within 1e-9 relative)")
    if NEAR:
        worst = max(abs(a - b) / max(abs(a), abs(b)) for _, a, b in NEAR)
        print(f"compare_outputs: largest relative difference of a NEAR number: {worst:.2e}")
    print(f"compare_outputs: {same} files identical, {len(problems)} differences, {len(NEAR)} numbers within 1e-9")
    return 1 if problems else 0


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit("usage: compare_outputs.py BASE_DIR NEW_DIR")
    sys.exit(main(sys.argv[1], sys.argv[2]))
