#!/usr/bin/env python3
"""End-to-end elastic-texture pipeline benchmark: for each pattern, inflate + mesh +
homogenize at the default resolution and at a 2x finer one, each run in its own process so that its
peak memory (wait4 rusage) is its own. Prints one markdown section for BENCHMARKS.md.

Usage: texture_pipeline.py FABKIT REPETITIONS PATTERN.json [PATTERN.json ...]
"""
import json
import os
import statistics
import subprocess
import sys
import tempfile


def run(fabkit, pattern, resolution):
    out = tempfile.mkdtemp(prefix="fabkit-bench-")
    args = [fabkit, "texture", "homogenize", pattern, "-q", "-o", out + "/r"]
    if resolution:
        args += ["--resolution", str(resolution)]
    proc = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(proc.pid, 0)
    err = proc.stderr.read().decode()
    if status != 0:
        sys.exit(f"{' '.join(args)} failed: {err}")
    with open(out + "/r/report.json") as f:
        report = json.load(f)
    stages = {s["name"]: s["seconds"] for s in report["stages"]}
    return report, stages, usage.ru_maxrss / 1024.0


def rel_diff(a, b):
    num = sum((a[i][j] - b[i][j]) ** 2 for i in range(6) for j in range(6)) ** 0.5
    den = sum(b[i][j] ** 2 for i in range(6) for j in range(6)) ** 0.5
    return num / den


def main():
    fabkit, reps, patterns = sys.argv[1], int(sys.argv[2]), sys.argv[3:]
    rows = []
    for pattern in patterns:
        name = os.path.splitext(os.path.basename(pattern))[0]
        results = {}
        for level in ("default", "2x finer"):
            resolution = 0 if level == "default" else 2 * results["default"][0]["results"]["stats"]["cell"]["resolution"]
            runs = [run(fabkit, pattern, resolution) for _ in range(reps if level == "default" else max(1, reps // 2))]
            walls = [sum(s.values()) for _, s, _ in runs]
            median = statistics.median(walls)
            report, stages, peak = min(runs, key=lambda r: abs(sum(r[1].values()) - median))
            results[level] = (report, stages, peak, median, len(runs))
        ref = results["2x finer"][0]["results"]["stats"]["C"]
        for level, (report, stages, peak, median, n) in results.items():
            st = report["results"]["stats"]
            c = st["C"]
            sec = st["seconds"]
            diff = rel_diff(c, ref) if level == "default" else 0.0
            rows.append(
                f"| {name} | {level} | {st['cell']['resolution']} | {st['tets']} | {st['dofs']} | "
                f"{st['volume_fraction']:.5f} | {c[0][0]:.4f} | {c[0][1]:.4f} | {c[3][3]:.4f} | "
                f"{'%.2f %%' % (100 * diff) if level == 'default' else '—'} | {sec['mesh']:.3f} | "
                f"{sec['setup']:.3f} | {sec['factor']:.3f} | {sec['solve']:.3f} | {median:.3f} | {peak:.0f} | {n} |")
    print("| pattern | mesh | resolution | tets | dofs (octant) | volume fraction | C11 MPa | C12 MPa | C44 MPa | "
          "‖ΔC‖/‖C‖ vs 2× finer | mesh s | setup s | factor s | solve s | wall s (median) | peak MiB | runs |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    print("\n".join(rows))


if __name__ == "__main__":
    main()
