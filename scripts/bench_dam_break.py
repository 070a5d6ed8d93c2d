#!/usr/bin/env python3
"""Benchmark: steps per second and particle-steps per second of the dam break at ~2k, 8k and 32k material particles,
for each pressure solver, median of several runs. Writes docs/benchmarks.md.

    python3 scripts/bench_dam_break.py [--runs 5] [--steps 300] [--threads 2] [--solvers eigen,eigen:diagonal,belos]

A solver is a pressure_solver type, optionally followed by a colon and '+'-separated options, each an eigen
preconditioner name or a key=value of the pressure_solver block (eigen:incomplete_cholesky, eigen:blocks=1).

Run it on an otherwise idle machine: OpenMP threads and other processes share the two cores.
"""
import argparse, json, os, statistics, subprocess, tempfile, datetime, pathlib

from talus_machine import machine

ROOT = pathlib.Path(__file__).resolve().parent.parent
TALUS = ROOT / "build" / "bin" / "talus"
SCENE = ROOT / "examples" / "verification" / "dam_break.yaml"


def run(resolution, solver, steps, threads):
    """solver: a pressure_solver type, optionally ':' and '+'-separated options, each a preconditioner name or a
    key=value of the solver block (eigen:incomplete_cholesky, eigen:blocks=1)."""
    solver, _, options = solver.partition(":")
    with tempfile.TemporaryDirectory() as tmp:
        out = pathlib.Path(tmp) / "run"
        cmd = [str(TALUS), "run", str(SCENE), "--quiet", "--output", str(out),
               "--set", f"scene.resolution={resolution}", "--set", f"pressure_solver.type={solver}",
               "--set", f"time.max_steps={steps}", "--set", "output.vtk=false"]
        for opt in filter(None, options.split("+")):
            key, eq, value = opt.partition("=")
            cmd += ["--set", f"pressure_solver.{key}={value}" if eq else f"pressure_solver.preconditioner={opt}"]
        env = dict(os.environ, OMP_NUM_THREADS=str(threads))
        subprocess.run(cmd, check=True, env=env, stdout=subprocess.DEVNULL)
        return json.loads((out / "summary.json").read_text())


def stage_table(rows, headers, label, digits):
    """Markdown table of the per-stage wall times in rows[i]["stages"]: `headers` name the leading columns,
    `label(row)` gives their cells, every stage a column with `digits` decimals."""
    keys = sorted({k for r in rows for k in r["stages"]})
    lines = ["| " + " | ".join(headers + keys) + " |", "|" + "---|" * (len(headers) + len(keys))]
    for r in rows:
        lines.append("| " + " | ".join(label(r) + [f"{r['stages'].get(k, 0):.{digits}f}" for k in keys]) + " |")
    return lines


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--resolutions", default="32,64,128", help="particles across the column (2n^2 material)")
    ap.add_argument("--solvers", default="eigen,belos")
    ap.add_argument("--output", default=str(ROOT / "docs" / "benchmarks.md"))
    a = ap.parse_args()
    rows = []
    for n in [int(x) for x in a.resolutions.split(",")]:
        for solver in a.solvers.split(","):
            sps, psps, mat, tot, stages, iters = [], [], 0, 0, {}, []
            for _ in range(a.runs):
                s = run(n, solver, a.steps, a.threads)
                wall = s["wall_time"]["total"]
                sps.append(s["steps"] / wall)
                mat = s["particles"]["material"]
                tot = s["particles"]["total"]
                psps.append(s["steps"] * mat / wall)
                iters.append(s["pressure_solver"]["mean_iterations"])
                for k, v in s["wall_time"]["stages"].items():
                    stages.setdefault(k, []).append(v / s["steps"] * 1e3)
            rows.append(dict(n=n, solver=solver, material=mat, total=tot, sps=statistics.median(sps),
                             sps_min=min(sps), sps_max=max(sps), psps=statistics.median(psps),
                             iters=statistics.median(iters),
                             stages={k: statistics.median(v) for k, v in stages.items()}))
            r = rows[-1]
            print(f"n={n} {solver}: {r['material']} material / {r['total']} total particles, "
                  f"{r['sps']:.1f} steps/s, {r['psps']:.3g} particle-steps/s")
    cmd = "python3 scripts/bench_dam_break.py " + " ".join(
        f"--{k} {v}" for k, v in [("runs", a.runs), ("steps", a.steps), ("threads", a.threads), ("solvers", a.solvers)])
    lines = [
        "# Benchmarks: dam break, steps per second",
        "",
        f"Command: `{cmd}`  ",
        f"Machine: {machine()}  ",
        f"Date: {datetime.date.today().isoformat()}  ",
        f"Build: Release (`scripts/build.sh`), OMP_NUM_THREADS={a.threads}. Each figure is the median of {a.runs} runs of "
        f"{a.steps} steps (no VTK output; the first step includes set-up). Particle-steps count material particles; "
        "the total (with dummy wall particles) is given beside them.",
        "",
        "| material (total) particles | solver | steps/s (min–max) | particle-steps/s | mean PPE iterations |",
        "|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(f"| {r['material']} ({r['total']}) | {r['solver']} | {r['sps']:.1f} ({r['sps_min']:.1f}–{r['sps_max']:.1f}) "
                     f"| {r['psps']:.3g} | {r['iters']:.1f} |")
    lines += ["", "Per-stage wall time per step (ms, median):", ""]
    lines += stage_table(rows, ["particles", "solver"], lambda r: [str(r["material"]), r["solver"]], 2)
    pathlib.Path(a.output).write_text("\n".join(lines) + "\n")
    print("wrote", a.output)


if __name__ == "__main__":
    main()
