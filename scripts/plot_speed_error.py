#!/usr/bin/env python3
"""Speed against error of the Table 1 collapses: wall time of each run against its runout's deviation from the Lube
et al. (2005) law and against its change from the run at the paper's resolution (docs/validation.md, "Speed
against error").

Reads the runs that `scripts/validate_paper.py --only fig5` left in results/validation/scaleS/ for every scale given
(defaults: the three scales of docs/validation.md). Make them first:

    python3 scripts/validate_paper.py --scale 0.4 --only fig5
    python3 scripts/validate_paper.py --scale 0.7 --only fig5
    python3 scripts/validate_paper.py --scale 1.0 --only fig5 --models muI,MC31
    python3 scripts/plot_speed_error.py            # docs/fig_speed_error.png and the table on stdout

Left panel: |Δd/d_i − Lube| / Lube (model and discretisation together; the law is a band of about ±10–15%,
reference §1). Right panel: |Δd/d_i − Δd/d_i(scale 1)| / Δd/d_i(scale 1), the change from the finest run, a
lower bound of the discretisation error at the coarser scales (the finest run is itself not converged). Wall times
are one OpenMP thread per run, as recorded in each summary.json. Needs Debian's python3-matplotlib.
"""
import argparse
import datetime
import json
import pathlib
import platform
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "scripts"))
from validate_paper import commit, lube, plt  # noqa: E402  (matplotlib, re-executed with Debian's python if needed)


def load(scale, model):
    """{a: (runout_normalised, wall seconds, material particles)} of the finished runs at one scale."""
    out = {}
    folder = ROOT / "results" / "validation" / f"scale{scale}"
    for s in sorted(folder.glob(f"t1_a*_{model}/summary.json")):
        a = float(s.parent.name.split("_a")[1].split("_")[0])
        j = json.loads(s.read_text())
        r = j.get("results", {}).get("runout_normalised")
        if r is not None and j.get("status") != "failed":
            out[a] = (r, j["wall_time"]["total"], j["particles"]["material"])
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scales", default="0.4,0.7,1", help="comma-separated --scale values; the last is the reference")
    ap.add_argument("--models", default="muI,MC31")
    ap.add_argument("--output", default=str(ROOT / "docs" / "fig_speed_error.png"))
    args = ap.parse_args()
    scales = args.scales.split(",")
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2))
    rows = []
    colours = {}
    for model, marker in zip(args.models.split(","), "os^v"):
        runs = {s: load(s, model) for s in scales}
        finest = runs[scales[-1]]
        for a in sorted(set().union(*[set(r) for r in runs.values()])):
            pts = [(s, *runs[s][a]) for s in scales if a in runs[s]]
            if len(pts) < 2:
                continue
            wall = [p[2] for p in pts]
            dev = [abs(p[1] / lube(a) - 1) * 100 for p in pts]
            colour = colours.setdefault(a, f"C{len(colours)}")
            axes[0].plot(wall, dev, marker + "-", ms=4, lw=0.8, color=colour, label=f"{model} a = {a:g}")
            if a in finest:
                ref = finest[a][0]
                chg = [(p[2], abs(p[1] / ref - 1) * 100) for p in pts if p[0] != scales[-1]]
                if chg:
                    axes[1].plot([c[0] for c in chg], [c[1] for c in chg], marker + "-", ms=4, lw=0.8,
                                 color=colour, label=f"{model} a = {a:g}")
            for s, r, w, n in pts:
                ref = finest.get(a, (float("nan"),))[0]
                rows.append(f"| {model} | {a:g} | {s} | {n} | {r:.3f} | {(r / lube(a) - 1) * 100:+.1f}% | "
                            f"{(r / ref - 1) * 100:+.1f}% | {w:.1f} |")
    for ax in axes:
        ax.set_xscale("log")
        ax.set_xlabel("wall time of the run [s] (one thread)")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("|Δd/d_i − Lube| / Lube [%]")
    axes[0].axhline(15, color="k", ls="--", lw=0.8)
    axes[0].text(axes[0].get_xlim()[0], 15.5, " ±15% (issue 4)", fontsize=7)
    axes[1].set_ylabel(f"|Δd/d_i − Δd/d_i(scale {scales[-1]})| / Δd/d_i(scale {scales[-1]}) [%]")
    axes[0].set_title("against the experiments (model + discretisation)", fontsize=9)
    axes[1].set_title(f"against the run at scale {scales[-1]} (discretisation)", fontsize=9)
    axes[0].legend(fontsize=6, ncol=2, title="circles μ(I), squares Mohr–Coulomb 31°", title_fontsize=6)
    cmd = "python3 scripts/plot_speed_error.py " + " ".join(sys.argv[1:])
    fig.text(0.01, 0.005, f"{cmd} — {platform.node()} — {datetime.date.today().isoformat()} — commit {commit()}",
             fontsize=5, color="gray")
    fig.tight_layout(rect=(0, 0.02, 1, 1))
    fig.savefig(args.output, dpi=130)
    print("| model | a | scale | particles | Δd/d_i | vs Lube | vs finest | wall [s] |")
    print("|---|---|---|---|---|---|---|---|")
    print("\n".join(rows))
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
