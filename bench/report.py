#!/usr/bin/env python3
"""Turns Google Benchmark JSON files and timed CLI runs into a Markdown section of BENCHMARKS.md.

Usage: report.py RESULTS_DIR FABKIT_BINARY REPETITIONS
Targets are the project's figures (BENCHMARKS.md head); ratio = median / target (below 1 is within target).
"""
import json
import os
import platform
import statistics
import subprocess
import sys
import time

results_dir, fabkit, reps = sys.argv[1], sys.argv[2], int(sys.argv[3])
root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
data = os.path.join(root, "data", "meshes")

# (benchmark name prefix, label, target in ms or None)
TARGETS = {
    "read_bench/off": ("read bunny00 OFF", 150),
    "read_bench/obj": ("read bunny00 OBJ", 150),
    "read_bench/ply_binary": ("read bunny00 binary PLY", 50),
    "read_bench/stl_binary": ("read bunny00 binary STL", 50),
    "read_bench/ply_ascii": ("read bunny00 ascii PLY", None),
    "read_bench/stl_ascii": ("read bunny00 ascii STL", None),
    "write_bench/threemf": ("write bunny00 3MF", None),
    "write_bench/glb": ("write bunny00 GLB", None),
    "BM_CrossFieldFull/10": ("cross-field bunny00 (curvature+solve+singularities)", 3000),
    "BM_FaceCurvature": ("principal curvatures bunny00", None),
    "precompute/bunny00": ("heat geodesic precompute bunny00", 2000),
    "query/bunny00": ("heat geodesic query bunny00", 50),
    "homogenize/30/6/iterations:1": ("P2-tet homogenization, cross lattice, ~67k tets", 4700),
    "homogenize/36/7/iterations:1": ("P2-tet homogenization, cross lattice, ~110k tets", 9500),
    "enumerate/iterations:1": ("texture topology enumeration (all 1 205, thesis §5.3)", 30000),
    "svd32_closed_form": ("3×2 SVD, closed form (core/triangle_strain.h), 1024 matrices", None),
    "svd32_eigen_jacobi": ("3×2 SVD, Eigen::JacobiSVD, 1024 matrices", None),
    "project_strain_closed_form": ("strain projection, closed form, 1024 matrices", None),
    "project_strain_eigen_jacobi": ("strain projection through Eigen::JacobiSVD, 1024 matrices", None),
    "rigid_fit_kabsch/40": ("rigid fit, 40 pairs (core/rigid_fit.h)", None),
    "rigid_fit_eigen_umeyama/40": ("rigid fit, 40 pairs, Eigen::umeyama", None),
    "rigid_fit_kabsch/400": ("rigid fit, 400 pairs (core/rigid_fit.h)", None),
    "rigid_fit_eigen_umeyama/400": ("rigid fit, 400 pairs, Eigen::umeyama", None),
    "sink_set/100000": ("joinery sink-set search, 100k tries, 120 slices / 400 arcs", 300),
    "homogenize_cubic/30/6/iterations:1": ("P2-tet homogenization, octant solver, cross lattice, ~67k tets", 2100),
    "homogenize_cubic/36/8/iterations:1": ("P2-tet homogenization, octant solver, cross lattice, ~140k tets", 9500),
}


def cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def blas():
    """The BLAS fabkit's CHOLMOD runs with, as fabkit itself reports it."""
    out = subprocess.run([fabkit, "info", "--json", "--no-self-intersections",
                          os.path.join(data, "sphere.off")], capture_output=True, text=True).stdout
    try:
        return json.loads(out)["report"]["fabkit"]["blas"]
    except (ValueError, KeyError):
        return "unknown"


rows = []
for name in sorted(os.listdir(results_dir)):
    with open(os.path.join(results_dir, name)) as f:
        doc = json.load(f)
    for b in doc["benchmarks"]:
        # Single-iteration benchmarks (heavy ones) have no aggregates: take the lone run.
        if b.get("aggregate_name", "median") != "median" or (b.get("run_type") == "iteration" and b.get("repetitions", 1) > 1):
            continue
        run = b["run_name"]
        label, target = TARGETS.get(run, (run, None))
        ms = b["real_time"] * {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[b["time_unit"]]
        extra = {k: b[k] for k in ("tets", "dofs", "peak_MiB", "factor_s") if k in b}
        if extra:
            label += " (" + ", ".join(f"{k} {v:.4g}" for k, v in extra.items()) + ")"
        rows.append((label, ms, target))


def timed(args, n):
    times = []
    for _ in range(n):
        t = time.perf_counter()
        subprocess.run([fabkit] + args, check=True, capture_output=True)
        times.append((time.perf_counter() - t) * 1000)
    return statistics.median(times)


rows.append(("fabkit info bunny00 (end to end, incl. self-intersections)",
             timed(["info", os.path.join(data, "bunny00.off"), "--json"], reps), None))
rows.append(("fabkit repair cow (end to end)",
             timed(["repair", "-q", os.path.join(data, "cow.off"), "-o", "/tmp/fabkit-bench-cow.off"], reps), None))
rows.append(("fabkit texture enumerate (end to end, 1 205 topologies)",
             timed(["texture", "enumerate", "-q", "-o", "/tmp/fabkit-bench-enum"], reps), 30000))
rows.append(("fabkit joinery hand --method waffle (end to end)",
             timed(["joinery", "-q", os.path.join(data, "hand.off"), "--method", "waffle", "-o",
                    "/tmp/fabkit-bench-waffle-hand"], reps), None))
rows.append(("fabkit joinery bunny00 --method waffle (end to end)",
             timed(["joinery", "-q", os.path.join(data, "bunny00.off"), "--method", "waffle", "-o",
                    "/tmp/fabkit-bench-waffle-bunny"], reps), None))
rows.append(("fabkit repair lion (end to end)",
             timed(["repair", "-q", os.path.join(data, "lion.off"), "-o", "/tmp/fabkit-bench-lion.off"], reps), None))

commit = subprocess.run(["git", "-C", root, "rev-parse", "--short=12", "HEAD"], capture_output=True,
                        text=True).stdout.strip()
print()
print(f"## {time.strftime('%Y-%m-%d %H:%M')} · commit {commit} · {cpu_model()} · {os.cpu_count()} cores")
print(f"BLAS: {blas()} · median of {reps} runs · load average before the run "
      f"{os.environ.get('LOAD_BEFORE', '?')} (other work on the 2 cores inflates wall times)")
print()
print("| benchmark | median ms | target ms | median / target |")
print("|---|---:|---:|---:|")
for label, ms, target in rows:
    ratio = f"{ms / target:.3f}" if target else "—"
    tgt = f"{target}" if target else "—"
    print(f"| {label} | {ms:.2f} | {tgt} | {ratio} |")
