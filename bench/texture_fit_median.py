#!/usr/bin/env python3
"""Fits to isotropic targets: `fabkit texture lookup` (nearest entry of the library, then the
two-level fit of fit_two_level.h to the exact target) for N targets inside the coverage, each half a
grid step from an entry (E up by half a step, nu down by half a step), entries taken from the
softest up, spaced evenly through the library. One process per target, one at a time, so each
fit has the two cores. Prints one markdown table and the median seconds for BENCHMARKS.md.

Usage: texture_fit_median.py FABKIT LIBRARY_DIR [N=10]
"""
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time


def main():
    fabkit, lib_dir = sys.argv[1], sys.argv[2]
    n = int(sys.argv[3]) if len(sys.argv) > 3 else 10
    with open(os.path.join(lib_dir, "library.json")) as f:
        lib = json.load(f)
    entries = sorted(lib["entries"], key=lambda e: e["E"])
    step_e, step_nu = lib["grid_step"]["log10_E"], lib["grid_step"]["nu"]
    picks = [entries[round(k * (len(entries) - 1) / max(1, n - 1))] for k in range(min(n, len(entries)))]
    rows = []
    for e in picks:
        target_e = e["E"] * 10 ** (0.5 * step_e)
        target_nu = e["nu"] - 0.5 * step_nu
        out = tempfile.mkdtemp(prefix="fabkit-fit-")
        args = [fabkit, "texture", "lookup", lib_dir, "-q", "--seeds", "1", "--E", f"{target_e:.6g}MPa",
                "--nu", f"{target_nu:.6g}", "-o", out + "/l"]
        t0 = time.monotonic()
        proc = subprocess.run(args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        wall = time.monotonic() - t0
        if proc.returncode not in (0, 3):
            sys.exit(f"{' '.join(args)} failed ({proc.returncode}): {proc.stderr}")
        with open(out + "/l/report.json") as f:
            st = json.load(f)["results"]["stats"]
        fit = st.get("fit", {})
        rows.append((target_e, target_nu, e["topology"], wall, fit))
        print(f"target E {target_e:.4g} nu {target_nu:.3f}: {wall:.1f} s, exit {proc.returncode}",
              file=sys.stderr, flush=True)
    print("| target E (MPa) | ν | topology | s | reached | relative error | A | cells evaluated |")
    print("|---:|---:|---:|---:|---|---:|---:|---:|")
    for te, tn, topo, wall, fit in rows:
        print(f"| {te:.4g} | {tn:.3f} | {topo} | {wall:.1f} | {'yes' if fit.get('reached') else 'no'} | "
              f"{100 * fit.get('relative_error', float('nan')):.2f} % | {fit.get('anisotropy', float('nan')):.3f} | "
              f"{fit.get('gradient_evaluations', 0) + fit.get('fine_evaluations', 0)} |")
    print(f"\nmedian {statistics.median(r[3] for r in rows):.1f} s over {len(rows)} targets")


if __name__ == "__main__":
    main()
