#!/usr/bin/python3
"""Table 1 runouts in plane strain and with the side walls of a quasi-2D channel, against the Lube et al. (2005) laws:
docs/fig5_side_walls.png (docs/granular.md, "Side walls of a quasi-2D channel").

The runs are those of scripts/validate_paper.py at the paper's resolution, read from results/validation/:
    python3 scripts/validate_paper.py --scale 1.0 --only fig5 --models muI,MC31                      # scale1
    python3 scripts/validate_paper.py --scale 1.0 --only fig5 --models muI,MC31 \\
        --set stress.side_wall_width=0.2 --set stress.side_wall_friction_angle=20 --tag sw20_20      # scale1_sw20_20
    python3 scripts/validate_paper.py --scale 1.0 --only fig5 --models muI \\
        --set stress.side_wall_width=0.1 --set stress.side_wall_friction_angle=20 --tag sw10_20      # scale1_sw10_20
    python3 scripts/validate_paper.py --scale 1.0 --only fig5 --models muI --set boundary.friction_pressure=wall_line \\
        --set stress.side_wall_width=0.2 --set stress.side_wall_friction_angle=20 --tag wl_sw20      # scale1_wl_sw20
Usage (Debian python3-matplotlib): /usr/bin/python3 scripts/plot_side_walls.py [-o docs/fig5_side_walls.png]
A missing run is left out of the figure (and named on stderr).
"""
import argparse
import datetime
import json
import pathlib
import platform
import subprocess
import sys

from talus_pyplot import plt  # noqa: E402  (Debian's matplotlib, installed when missing)

ROOT = pathlib.Path(__file__).resolve().parent.parent
RUNS = ROOT / "results" / "validation"
ASPECT = [0.596, 1.999, 4.762, 7.030, 9.893, 14.833]  # Table 1
SERIES = [  # folder, model, label, style
    ("scale1", "muI", "μ(I), plane strain (the paper's model)", "o-"),
    ("scale1_sw20_20", "muI", "μ(I), side walls W = 0.2 m, φ_w = 20°", "o--"),
    ("scale1_sw10_20", "muI", "μ(I), side walls W = 0.1 m, φ_w = 20°", "o:"),
    ("scale1_wl_sw20", "muI", "μ(I), side walls W = 0.2 m + wall-line bed friction", "^-."),
    ("scale1", "MC31", "Mohr–Coulomb 31°, plane strain", "s-"),
    ("scale1_sw20_20", "MC31", "Mohr–Coulomb 31°, side walls W = 0.2 m", "s--"),
]


def runout(folder, model, a):
    f = RUNS / folder / f"t1_a{a:.3f}_{model}" / "summary.json"
    try:
        return json.loads(f.read_text())["results"]["runout_normalised"]
    except (OSError, KeyError, ValueError):
        print(f"plot_side_walls: no result in {f}", file=sys.stderr)
        return None


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("-o", "--output", default=str(ROOT / "docs" / "fig5_side_walls.png"))
    a = ap.parse_args()
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    aa = [x / 20 for x in range(6, 320)]
    ax.plot([x for x in aa if x < 2.8], [1.2 * x for x in aa if x < 2.8], "k--", lw=0.8, label="Lube 1.2 a")
    ax.plot([x for x in aa if x > 1.8], [1.9 * x ** (2 / 3) for x in aa if x > 1.8], "k:", lw=0.8,
            label="Lube 1.9 a$^{2/3}$")
    ax.fill_between([x for x in aa if x > 1.8], [0.85 * 1.9 * x ** (2 / 3) for x in aa if x > 1.8],
                    [1.15 * 1.9 * x ** (2 / 3) for x in aa if x > 1.8], color="0.9", label="±15% of 1.9 a$^{2/3}$")
    for folder, model, label, style in SERIES:
        pts = [(x, runout(folder, model, x)) for x in ASPECT]
        pts = [(x, y) for x, y in pts if y is not None]
        if pts:
            ax.plot(*zip(*pts), style, ms=4, color="tab:blue" if model == "muI" else "tab:red", label=label)
    ax.set_xlabel("a = h_i / d_i")
    ax.set_ylabel("Δd / d_i")
    ax.set_xlim(0, 16)
    ax.set_ylim(0, 20)
    ax.legend(fontsize=7, loc="upper left")
    try:
        rev = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"], capture_output=True,
                             text=True).stdout.strip()
    except OSError:
        rev = "unknown"
    fig.text(0.01, 0.005, f"/usr/bin/python3 scripts/plot_side_walls.py (runs: see its header) — {platform.node()} — "
             f"{datetime.date.today().isoformat()} — commit {rev}", fontsize=6, color="gray")
    fig.tight_layout()
    fig.savefig(a.output, dpi=130)
    print("wrote", a.output)


if __name__ == "__main__":
    main()
