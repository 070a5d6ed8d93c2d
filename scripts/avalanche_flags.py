#!/usr/bin/python3
"""How much of the material that flows in a slow release is pinned to p = 0 by the free-surface flags.

A free-surface particle carries the Dirichlet value p = 0 in the pressure equation (He & Liang eq. 24, ρ* < β ρ0);
the friction law sees at least ρ0 |g| dx / 2 there (`stress.surface_pressure: half_layer`). A layer whose particles
are mostly flagged has no lateral pressure gradient to spread it on a flat bed, and a uniform yield stress
μ ρ0 |g| dx / 2 (8.7 Pa at 26 across, MC 31°) in place of its frictional strength. Each part of the 10-step release
(a = 0.28, 7.3 dx high) is half as thick as a part of the 5-step one (a = 0.5), so its avalanche is a thinner layer.

For finished Table 2 runs (results/validation/scaleS_TAG/t2_3 = 5 steps, t2_4 = 10 steps) this script measures

- in every written frame but the first, the particles moving faster than 2 cm/s beyond the column's footprint
  (x > d_i: the avalanches on the flank and at the toe), and the fraction of them that are flagged;
- in the final frame, the toe: the particles within 0.25 d_i behind the front of the connected deposit (the
  run's own front_position), their number, flagged fraction, highest particle and median speed.

- after every stage (its deposit_profile_stage_K.csv and release_stages.csv), the mean slope of the last 0.25 d_i
  before the toe (the front) and the least-squares slope of the profile from 0.3 d_i to 0.4 d_i behind the toe
  (the flank): where the blunt front of the 10-step pile (docs/validation.md, "Why the 10-step pile is short")
  comes from.

Rows are pooled over the tags given as one ensemble (mean ± sd over the runs).

    /usr/bin/python3 scripts/avalanche_flags.py --scale 0.8 \\
        --ensemble "paper's flags=k8a8_1.25e-4_p0.02s1,k8a8_1.25e-4_p0.02s2" --out docs/avalanche_flags.md

Writes a Markdown page (table, command, machine, date). Needs numpy.
"""
import argparse
import csv
import datetime
import math
import pathlib
import sys

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from deposit_creep import read_vtu  # noqa: E402
from profile_scatter import RUNS, RELEASES, D_I, height_at, mean_sd  # noqa: E402
from talus_machine import machine  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parent.parent
FLOWING = 0.02  # m/s: faster than this counts as flowing
TOE = 0.25      # d_i behind the front


def frames(run):
    fr = sorted((run / "frames").glob("particles_*.vtu"))
    if len(fr) < 2:
        sys.exit(f"{run}: fewer than two frames (a finished Table 2 run writes frames/particles_*.vtu)")
    return fr


def front(run):
    rows = list(csv.DictReader(open(run / "diagnostics.csv")))
    return float(rows[-1]["front_position"])


def measure(run, dx):
    """(flowing particles summed over frames, flagged fraction of them, toe count, toe flagged fraction,
    toe height [dx], toe median speed [mm/s])"""
    moving = flagged = 0
    fr = frames(run)
    for path in fr[1:]:
        _, a = read_vtu(path)
        m = a["kind"] == 0
        x = a["Points"][m, 0]
        v = np.linalg.norm(a["velocity"][m, :2], axis=1)
        f = (v > FLOWING) & (x > D_I)
        moving += int(f.sum())
        flagged += int((a["free_surface"][m][f] > 0).sum())
    _, a = read_vtu(fr[-1])
    m = a["kind"] == 0
    x, y = a["Points"][m, 0], a["Points"][m, 1]
    xf = front(run)
    t = (x > xf - TOE * D_I) & (x <= xf + 1e-9)
    v = np.linalg.norm(a["velocity"][m, :2], axis=1)
    return (moving, flagged / moving if moving else float("nan"), int(t.sum()),
            float((a["free_surface"][m][t] > 0).mean()), float(y[t].max() / dx), float(np.median(v[t]) * 1e3))


def stage_slopes(run):
    """[(stage, front slope [deg], flank slope [deg], runout [d_i])] after every stage of a run"""
    rows = []
    for r in csv.DictReader(open(run / "release_stages.csv")):
        k, L = int(r["stage"]), 1 + float(r["runout_normalised"])
        prof = sorted((float(q["x"]) / D_I, float(q["height"]) / D_I)
                      for q in csv.DictReader(open(run / f"deposit_profile_stage_{k}.csv")) if float(q["x"]) >= 0)
        ht = height_at(prof, L - TOE)
        pts = np.array([(x, h) for x, h in prof if 0.3 <= x <= L - 0.4 and h > 0])
        flank = -np.polyfit(pts[:, 0], pts[:, 1], 1)[0] if len(pts) > 3 else float("nan")
        rows.append((k, math.degrees(math.atan(ht / TOE)), math.degrees(math.atan(flank)), L - 1))
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scale", type=float, default=0.8)
    ap.add_argument("--ensemble", action="append", required=True, help='"NAME=TAG1,TAG2,..." (repeatable)')
    ap.add_argument("--out", default=str(ROOT / "docs" / "avalanche_flags.md"))
    args = ap.parse_args()
    ensembles = []
    for spec in args.ensemble:
        name, _, tags = spec.partition("=")
        tags = [t for t in tags.split(",") if t]
        if not tags:
            sys.exit(f"--ensemble {spec!r}: expected NAME=TAG1,TAG2,...")
        ensembles.append((name, tags))
    n_across = max(8, int(round(32 * args.scale)))
    dx = D_I / n_across
    cmd = "/usr/bin/python3 scripts/avalanche_flags.py " + " ".join(
        f'"{a}"' if " " in a or "'" in a else a for a in sys.argv[1:])
    out = ["# Free-surface flags in the avalanches of the slow releases", "", f"Command: `{cmd}`  ",
           f"Machine: {machine()}; date {datetime.date.today().isoformat()}.", "",
           f"{n_across} particles across d_i = {D_I} m (dx = {dx * 1e3:.3f} mm). 'flowing': material faster than "
           f"{FLOWING * 100:g} cm/s beyond the footprint (x > d_i), summed over the written frames after the first "
           f"(every 0.5 s); 'flagged': free-surface particles (Dirichlet p = 0). Toe: the final frame's particles "
           f"within {TOE:g} d_i behind the connected front. Mean ± sd over the runs of each ensemble.", "",
           "| ensemble | release | runs | flowing particles (frames) | flagged of them | toe particles | toe flagged "
           "| toe height [dx] | toe median speed [mm/s] |",
           "|---|---|---|---|---|---|---|---|---|"]
    for name, tags in ensembles:
        for rel, case in RELEASES.items():
            rows = []
            for tag in tags:
                run = RUNS / f"scale{args.scale:g}_{tag}" / case
                if not run.exists():
                    sys.exit(f"{run}: missing (run scripts/validate_paper.py --scale {args.scale:g} --only table2 "
                             f"--releases 5,10 --tag {tag} first)")
                rows.append(measure(run, dx))
            col = list(zip(*rows))
            out.append(f"| {name} | {rel} | {len(rows)} | {mean_sd(col[0], '{:.0f}')} | "
                       f"{mean_sd([100 * v for v in col[1]], '{:.0f}')}% | {mean_sd(col[2], '{:.1f}')} | "
                       f"{mean_sd([100 * v for v in col[3]], '{:.0f}')}% | {mean_sd(col[4], '{:.1f}')} | "
                       f"{mean_sd(col[5], '{:.1f}')} |")
    out += ["", "## The front and the flank after every stage", "",
            f"Front: mean slope of the last {TOE:g} d_i before the toe; flank: least-squares slope of the profile "
            f"from 0.3 d_i to 0.4 d_i behind the toe (stage deposits as recorded at rest). Mean ± sd over the runs.",
            "", "| ensemble | release | stage | runout [d_i] | front | flank |", "|---|---|---|---|---|---|"]
    for name, tags in ensembles:
        for rel, case in RELEASES.items():
            per = {}
            for tag in tags:
                for k, fr, fl, ro in stage_slopes(RUNS / f"scale{args.scale:g}_{tag}" / case):
                    per.setdefault(k, []).append((fr, fl, ro))
            for k in sorted(per):
                fr, fl, ro = ([v for v in c if v == v] for c in zip(*per[k]))
                out.append(f"| {name} | {rel} | {k} | {mean_sd(ro, '{:.3f}')} | {mean_sd(fr, '{:.1f}')}° | "
                           f"{mean_sd(fl, '{:.1f}')}° |")
    pathlib.Path(args.out).write_text("\n".join(out) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
