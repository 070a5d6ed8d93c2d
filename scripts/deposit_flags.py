#!/usr/bin/python3
"""Free-surface flags and pressure inside the resting deposits of finished Table 2 runs.

The density criterion of He & Liang (eq. 24, rho_sum < beta rho0, beta = 0.99) pins every flagged particle to p = 0.
For the final frame of each run (results/validation/scaleS_TAG/t2_3 = 5 steps, t2_4 = 10 steps, from
`validate_paper.py --only table2 --releases 5,10 --tag TAG`) this script measures, by depth below the deposit's
surface (the highest material particle of each dx-wide column):

- the fraction of the material particles flagged as free surface;
- the fraction whose summation density lies below 0.9 rho0 and between 0.9 and 0.99 rho0;
- the median pressure against the overburden rho0 |g| (depth + dx/2) of the particles there.

    /usr/bin/python3 scripts/deposit_flags.py --scale 0.8 --tags k8a8_1.25e-4_p0.02s1,k8a8_1.25e-4_p0.02s1_buried

Writes docs/deposit_flags.md (table, command, machine, date). Needs numpy.
"""
import argparse
import datetime
import pathlib
import sys

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from deposit_creep import read_vtu  # noqa: E402
from profile_scatter import RUNS, RELEASES, D_I  # noqa: E402
from talus_machine import machine  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parent.parent
BANDS = [(0, 1.5), (1.5, 3), (3, 6), (6, 12), (12, 1e9)]  # depth below the surface, in dx


def last_frame(run):
    frames = sorted((run / "frames").glob("particles_*.vtu"))
    if not frames:
        sys.exit(f"{run}: no frames (a finished Table 2 run writes frames/particles_*.vtu)")
    return frames[-1]


def measure(path, dx, rho0=1600.0, g=9.81):
    _, a = read_vtu(path)
    m = a["kind"] == 0
    x, y = a["Points"][m, 0], a["Points"][m, 1]
    fs, rs, p = a["free_surface"][m] > 0, a["summation_density"][m] / rho0, a["pressure"][m]
    col = np.floor((x - x.min()) / dx).astype(int)
    top = np.full(col.max() + 1, -np.inf)
    np.maximum.at(top, col, y)
    depth = (top[col] - y) / dx
    rows = []
    for lo, hi in BANDS:
        s = (depth >= lo) & (depth < hi)
        if not s.any():
            rows.append(None)
            continue
        over = rho0 * g * (depth[s] + 0.5) * dx
        rows.append((int(s.sum()), fs[s].mean(), (rs[s] < 0.9).mean(), ((rs[s] >= 0.9) & (rs[s] < 0.99)).mean(),
                     float(np.median(p[s] / over))))
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scale", type=float, default=0.8)
    ap.add_argument("--tags", required=True, help="comma-separated run tags (results/validation/scaleS_TAG)")
    ap.add_argument("--out", default=str(ROOT / "docs" / "deposit_flags.md"))
    args = ap.parse_args()
    n_across = max(8, int(round(32 * args.scale)))
    dx = D_I / n_across
    cmd = "/usr/bin/python3 scripts/deposit_flags.py " + " ".join(sys.argv[1:])
    out = ["# Free-surface flags inside the resting Table 2 deposits", "", f"Command: `{cmd}`  ",
           f"Machine: {machine()}; date {datetime.date.today().isoformat()}.", "",
           f"{n_across} particles across d_i = {D_I} m (dx = {dx * 1e3:.3f} mm); the final frame of each run (the "
           "last stage at rest). Depth: below the highest material particle of the particle's dx-wide column. "
           "'flagged': free-surface particles (p = 0). ρ*: summation density. p / overburden: median of "
           "p / (ρ0 |g| (depth + dx/2)) (1 where the pressure carries the weight).", "",
           "| run | release | depth [dx] | particles | flagged | ρ* < 0.9 ρ0 | 0.9 ≤ ρ*/ρ0 < 0.99 | p / overburden |",
           "|---|---|---|---|---|---|---|---|"]
    for tag in [t for t in args.tags.split(",") if t]:
        for rel, case in RELEASES.items():
            run = RUNS / f"scale{args.scale:g}_{tag}" / case
            if not run.exists():
                sys.exit(f"{run}: missing (run scripts/validate_paper.py --scale {args.scale:g} --only table2 "
                         f"--releases 5,10 --tag {tag} first)")
            for (lo, hi), r in zip(BANDS, measure(last_frame(run), dx)):
                if r is None:
                    continue
                band = f"{lo:g}–{hi:g}" if hi < 1e8 else f"≥ {lo:g}"
                out.append(f"| {tag} | {rel} | {band} | {r[0]} | {r[1] * 100:.1f}% | {r[2] * 100:.1f}% | "
                           f"{r[3] * 100:.1f}% | {r[4]:.2f} |")
    pathlib.Path(args.out).write_text("\n".join(out) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
