#!/usr/bin/python3
"""The first part of a slow release, collapsed alone, against the resolution.

Table 2's releases begin with a sudden symmetric collapse of their first part: a = 1 for the 5-step release (26 rows
at 26 particles across d_i), a = 0.4688 for the 10-step one (12 rows). Every later part of the 10-step release is
thinner still (a = 0.2812, 7 rows). This script collapses such a part alone, with the settings of the Table 2
ensemble (docs/validation.md, "Table 2 as an ensemble": Mohr–Coulomb 31°, the paper's β = 0.99, divergence + density
source, dt_max 1.25e-4 s, the coupled step K = 8 with Anderson depth 8, seeded perturbation 0.02 dx), at several
resolutions and seeds, and reports the runout against Lube et al.'s Δd/d_i = 1.2 a (reference README §1; a ≲ 1.8)
and the slope of the front (the last 0.1 and 0.25 d_i before the toe).

    /usr/bin/python3 scripts/slump_resolution.py --parts 0.4688,1 --resolutions 26,32,40,52 --seeds 1,2,3,4 --jobs 2

Runs go to results/slump/a{A}_n{N}_s{S}/ (an existing finished run is read, not re-run); writes
docs/slump_resolution.md and docs/slump_resolution.png (command, machine, date on both). Needs numpy, matplotlib.
"""
import argparse
import concurrent.futures
import csv
import datetime
import json
import math
import os
import pathlib
import statistics
import subprocess
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from profile_scatter import height_at, mean_sd  # noqa: E402
from talus_machine import machine  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parent.parent
TALUS = pathlib.Path(os.environ.get("TALUS_EXE", ROOT / "build" / "bin" / "talus"))
RUNS = ROOT / "results" / "slump"
D_I = 0.048  # Table 2's half-width [m]
# the settings of the Table 2 ensemble (validate_paper.py's slow_case + the ensemble's --set keys)
SETS = {"scene.column.width": D_I, "scene.release": "symmetric", "scene.end_time": 40.0, "output.interval": 0.5,
        "projection.source": "mixed", "time.dt_max": 1.25e-4, "rheology.type": "mohr_coulomb",
        "rheology.friction_angle": 31, "stress.pressure_iterations": 8, "stress.pressure_anderson_depth": 8,
        "scene.perturbation": 0.02}


def run_dir(a, n, seed):
    return RUNS / f"a{a:g}_n{n}_s{seed}"


def run(a, n, seed):
    out = run_dir(a, n, seed)
    summary = out / "summary.json"
    if summary.exists() and json.load(open(summary)).get("status") == "finished":
        return out
    sets = dict(SETS, **{"scene.resolution": n, "scene.seed": seed, "scene.release_schedule": f"[{a:g}]"})
    cmd = [str(TALUS), "run", str(ROOT / "examples" / "collapse" / "column_collapse.yaml"), "--plain", "--quiet",
           "--overwrite", "--output", str(out)]
    for k, v in sets.items():
        cmd += ["--set", f"{k}={v}"]
    env = dict(os.environ, OMP_NUM_THREADS="1")
    subprocess.run(cmd, env=env, check=False, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return out


def measure(out):
    s = json.load(open(out / "summary.json"))
    if s.get("status") != "finished":
        return None
    r = s["results"]
    L = 1 + r["runout_normalised"]
    prof = sorted((float(q["x"]) / D_I, float(q["height"]) / D_I)
                  for q in csv.DictReader(open(out / "deposit_profile.csv")) if float(q["x"]) >= 0)
    return {"runout": r["runout_normalised"], "front01": math.degrees(math.atan(height_at(prof, L - 0.1) / 0.1)),
            "front025": math.degrees(math.atan(height_at(prof, L - 0.25) / 0.25)), "wall": s["wall_time"]["total"]}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--parts", default="0.4688,1", help="aspect ratios of the parts, comma-separated")
    ap.add_argument("--resolutions", default="26,32,40,52", help="particles across d_i, comma-separated")
    ap.add_argument("--seeds", default="1,2,3,4")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", default=str(ROOT / "docs" / "slump_resolution.md"))
    args = ap.parse_args()
    parts = [float(x) for x in args.parts.split(",")]
    res = [int(x) for x in args.resolutions.split(",")]
    seeds = [int(x) for x in args.seeds.split(",")]
    if not TALUS.exists():
        sys.exit(f"{TALUS}: no talus executable (build first, or set TALUS_EXE)")
    jobs = [(a, n, s) for a in parts for n in res for s in seeds]
    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as ex:
        outs = dict(zip(jobs, ex.map(lambda j: run(*j), jobs)))
    cmd = "/usr/bin/python3 scripts/slump_resolution.py " + " ".join(sys.argv[1:])
    md = ["# The first part of a slow release, collapsed alone, against the resolution", "",
          f"Command: `{cmd}`  ", f"Machine: {machine()}; date {datetime.date.today().isoformat()}.", "",
          "A symmetric column of half-width d_i = 0.048 m and aspect ratio a, released at once on a horizontal bed "
          "(Table 2's first parts: a = 1 for 5 steps, 0.4688 for 10 steps), with the Table 2 ensemble's settings "
          "(Mohr–Coulomb 31°, β = 0.99, mixed source, dt_max 1.25e-4 s, K = 8, Anderson 8, perturbation 0.02 dx, "
          "seeds as listed). Lube: Δd/d_i = 1.2 a. Front: the mean slope of the last 0.1 / 0.25 d_i before the toe. "
          "Mean ± sd over the seeds; wall: median seconds on one core per run.", "",
          "| a | particles across d_i | rows in the part | runs | Δd/d_i | against Lube 1.2 a | front, last 0.1 d_i "
          "| front, last 0.25 d_i | wall [s] |", "|---|---|---|---|---|---|---|---|---|"]
    data = {}
    for a in parts:
        for n in res:
            m = [measure(outs[(a, n, s)]) for s in seeds]
            failed = sum(x is None for x in m)
            m = [x for x in m if x is not None]
            data[(a, n)] = m
            if not m:
                md.append(f"| {a:g} | {n} | {round(a * n)} | 0 of {len(seeds)} finished | | | | | |")
                continue
            ro = [x["runout"] for x in m]
            dev = 100 * (statistics.mean(ro) / (1.2 * a) - 1)
            md.append(f"| {a:g} | {n} | {round(a * n)} | {len(m)}{f' ({failed} failed)' if failed else ''} | "
                      f"{mean_sd(ro)} | {dev:+.1f}% | {mean_sd([x['front01'] for x in m], '{:.1f}')}° | "
                      f"{mean_sd([x['front025'] for x in m], '{:.1f}')}° | "
                      f"{statistics.median(x['wall'] for x in m):.0f} |")
    pathlib.Path(args.out).write_text("\n".join(md) + "\n")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib missing: no figure")
        print(f"wrote {args.out}")
        return
    fig, axs = plt.subplots(1, 2, figsize=(10, 4))
    for a in parts:
        xs = [n for n in res if data[(a, n)]]
        for ax, key, scale in ((axs[0], "runout", 1.2 * a), (axs[1], "front025", 1.0)):
            vals = [[x[key] / scale for x in data[(a, n)]] for n in xs]
            line = ax.errorbar(xs, [statistics.mean(v) for v in vals],
                               yerr=[statistics.stdev(v) if len(v) > 1 else 0 for v in vals], marker="o", capsize=3,
                               label=f"a = {a:g} ({'10' if a < 0.7 else '5'}-step first part)")
            for n, v in zip(xs, vals):
                ax.plot([n] * len(v), v, ".", color=line[0].get_color(), alpha=0.4)
    axs[0].axhline(1.0, color="k", lw=0.8, ls="--", label="Lube 1.2 a")
    axs[0].set_ylabel("Δd/d_i over Lube's 1.2 a")
    axs[1].axhline(31, color="k", lw=0.8, ls="--", label="friction angle 31°")
    axs[1].set_ylabel("front slope, last 0.25 d_i [°]")
    for ax in axs:
        ax.set_xlabel("particles across d_i")
        ax.legend(fontsize=8)
    fig.suptitle("First part of a slow release, collapsed alone (mean ± sd over seeds)", fontsize=10)
    fig.text(0.01, 0.01, f"{cmd} | {machine()} | {datetime.date.today().isoformat()}", fontsize=6)
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    png = pathlib.Path(args.out).with_suffix(".png")
    fig.savefig(png, dpi=120)
    print(f"wrote {args.out} and {png}")


if __name__ == "__main__":
    main()
