#!/usr/bin/env python3
"""End-to-end FlexMolds benchmark: `fabkit flexmold MODEL` at the defaults, each
run in its own process so its peak memory (wait4 rusage) is its own. Prints one markdown table for
BENCHMARKS.md: median wall time over the repetitions, per-stage seconds, the quality figures of
the median run, and the ratio to the target (thesis Table 4.1 anchors: bunny 12 min; the
targets set for this project: hand 30 s, bunny00 3 min, 4 GB).

Usage: flexmold_pipeline.py FABKIT REPETITIONS MODEL.off [MODEL.off ...] [-- EXTRA ARGS]
"""
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile

TARGET_SECONDS = {"hand": 30.0, "bunny00": 180.0}
TARGET_MIB = 4096.0


def run(fabkit, model, extra):
    out = tempfile.mkdtemp(prefix="fabkit-bench-")
    args = [fabkit, "-q", "flexmold", model, "-o", out + "/r"] + extra
    with tempfile.TemporaryFile() as errfile:
        proc = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=errfile)
        _, status, usage = os.wait4(proc.pid, 0)
        errfile.seek(0)
        err = errfile.read().decode()
    code = os.waitstatus_to_exitcode(status)
    if code != 0:
        sys.exit(f"{' '.join(args)} failed (exit {code}): {err}")
    with open(out + "/r/report.json") as f:
        report = json.load(f)
    shutil.rmtree(out)
    return report, float(report["total_seconds"]), usage.ru_maxrss / 1024.0


def main():
    argv = sys.argv[1:]
    extra = []
    if "--" in argv:
        extra = argv[argv.index("--") + 1:]
        argv = argv[: argv.index("--")]
    fabkit, reps, models = argv[0], int(argv[1]), argv[2:]
    print("| model | sim. vertices | patches (initial → merged) | pieces | cut mm (/D) | max stretch | vents | "
          "simulations (aborted, stuck) | removals | Hausdorff mm | patches s | cuts s | mold s | total s (median) | "
          "target s | ratio | peak MiB |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for model in models:
        name = os.path.splitext(os.path.basename(model))[0]
        runs = [run(fabkit, model, extra) for _ in range(reps)]
        median = statistics.median(r[1] for r in runs)
        report, total, _ = min(runs, key=lambda r: abs(r[1] - median))
        peak = max(r[2] for r in runs)
        s = report["results"]["stats"]
        mesh = report["results"]["simulation_mesh"]
        stages = {st["name"]: st["seconds"] for st in report["stages"]}
        target = TARGET_SECONDS.get(name)
        ratio = f"{median / target:.2f}" if target else "–"
        print(f"| {name} | {mesh['vertices']} | {s['initial_patches']} → {s['merged_patches']} | {s['final_pieces']} | "
              f"{s['cut_length_mm']:.0f} ({s['cut_length_over_diagonal']:.2f}) | {s['max_stretch']:.3f} | {s['air_vents']} | "
              f"{s['simulations']} ({s['simulations_aborted']}, {s.get('simulations_stuck', '–')}) | {s['removals']} | "
              f"{s['inner_surface_hausdorff_mm']:.3g} | {stages.get('patches', 0):.1f} | {stages.get('cuts', 0):.1f} | "
              f"{stages.get('mold', 0):.1f} | {median:.1f} | {target if target else '–'} | {ratio} | {peak:.0f} |")
    print()
    print(f"{reps} run(s) each; memory target {TARGET_MIB:.0f} MiB. Extra arguments: {' '.join(extra) or 'none'}.")


if __name__ == "__main__":
    main()
