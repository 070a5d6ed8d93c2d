#!/usr/bin/env python3
"""How far apart are two deposit profiles of the *same* slow release? The noise floor of Table 2's profile metric.

Issue 5 asks the 5-step and 10-step final profiles to agree to within two particle spacings everywhere (the largest
height difference, bin by bin, as scripts/validate_paper.py measures it). This script reads finished Table 2 runs
(results/validation/scaleS_TAG/t2_3 = 5 steps, t2_4 = 10 steps, made by `validate_paper.py --only table2 --releases
5,10 --tag TAG`) and measures the same metric between runs of one release that differ only in an incidental number
(the CFL number: a different sequence of time steps, i.e. another realisation of the same disordered pile), between
time steps, and between the 5- and 10-step releases, also on the means over the realisations. Writes
docs/profile_scatter.md.

    python3 scripts/profile_scatter.py --scale 0.8 --realisations k8a8_1e-3,k8a8_1e-3_cfl0.25,k8a8_1e-3_cfl0.35 \
        --steps k8a8_1e-3,k8a8_5e-4,k8a8_2.5e-4,k8a8_1.25e-4
"""
import argparse, csv, datetime, itertools, os, pathlib, platform, statistics, sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
RUNS = ROOT / "results" / "validation"
RELEASES = {"5 steps": "t2_3", "10 steps": "t2_4"}
D_I = 0.048  # Table 2's half-width


def profile(tag, scale, case):
    p = RUNS / f"scale{scale:g}_{tag}" / case / "deposit_profile.csv"
    if not p.exists():
        sys.exit(f"{p}: missing (run scripts/validate_paper.py --scale {scale:g} --only table2 --releases 5,10 "
                 f"--tag {tag} first)")
    return {round(float(r["x"]), 6): float(r["height"]) for r in csv.DictReader(open(p)) if float(r["x"]) >= 0}


def difference(a, b):
    """largest height difference over the bins of either profile (a bin missing from one counts as 0), and where"""
    keys = set(a) | set(b)
    k = max(keys, key=lambda x: abs(a.get(x, 0.0) - b.get(x, 0.0)))
    return abs(a.get(k, 0.0) - b.get(k, 0.0)), k


def body_difference(a, b, dx):
    """the same, over the bins more than 3 dx behind the shorter of the two toes (the body of the piles)"""
    toe = min(max((x for x, h in p.items() if h > 0), default=0.0) for p in (a, b))
    keys = [x for x in set(a) | set(b) if x < toe - 3 * dx]
    if not keys:
        return float("nan"), float("nan")
    k = max(keys, key=lambda x: abs(a.get(x, 0.0) - b.get(x, 0.0)))
    return abs(a.get(k, 0.0) - b.get(k, 0.0)), k


def height_at(points, x):
    """height at x of a profile given as points [(x, h)] sorted by x, linearly between them (nan outside)"""
    return next((h0 + (h1 - h0) * (x - x0) / (x1 - x0) for (x0, h0), (x1, h1) in zip(points, points[1:])
                 if x0 <= x <= x1), float("nan"))


def mean_sd(values, fmt="{:.3f}"):
    """'mean ± sd' of the values that are not nan ('–' if none, the value alone if one)"""
    v = [x for x in values if x == x]
    if not v:
        return "–"
    if len(v) == 1:
        return fmt.format(v[0])
    return (fmt + " ± " + fmt).format(statistics.mean(v), statistics.stdev(v))


def mean(profiles):
    keys = set().union(*profiles)
    return {k: sum(p.get(k, 0.0) for p in profiles) / len(profiles) for k in keys}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scale", type=float, default=0.8)
    ap.add_argument("--realisations", default="", help="comma-separated tags of runs that differ only incidentally")
    ap.add_argument("--steps", default="", help="comma-separated tags of runs at different time steps")
    ap.add_argument("--out", default=str(ROOT / "docs" / "profile_scatter.md"))
    args = ap.parse_args()
    n_across = max(8, int(round(32 * args.scale)))
    dx = D_I / n_across
    real = [t for t in args.realisations.split(",") if t]
    steps = [t for t in args.steps.split(",") if t]
    P = {(t, r): profile(t, args.scale, c) for t in set(real + steps) for r, c in RELEASES.items()}
    one = lambda d: f"{d[0] / dx:.2f} dx at x = {d[1] / D_I:.2f} d_i"
    fmt = lambda a, b: f"{one(difference(a, b))} | {one(body_difference(a, b, dx))}"
    out = ["# The noise floor of the slow-release profile metric", "",
           f"Command: `python3 scripts/profile_scatter.py {' '.join(sys.argv[1:])}`  ",
           f"Machine: {platform.node()}, {os.cpu_count()} cores; date {datetime.date.today().isoformat()}; reads the "
           f"runs of `docs/validation_table2_scale{args.scale:g}_TAG.md` (results/validation/scale{args.scale:g}_TAG).",
           "", f"{n_across} particles across d_i = {D_I} m, dx = {dx * 1e3:.3f} mm. The metric is issue 5's: the "
           "largest height difference between two final profiles, bin by bin (target for 5 against 10 steps: 2 dx); "
           "'body': the same over the bins more than 3 dx behind the shorter toe.", ""]
    if len(real) > 1:
        out += ["## One release, realisations that differ only incidentally", "",
                "| release | run A | run B | largest difference | body |", "|---|---|---|---|---|"]
        for r in RELEASES:
            for a, b in itertools.combinations(real, 2):
                out.append(f"| {r} | {a} | {b} | {fmt(P[(a, r)], P[(b, r)])} |")
        out.append("")
    out += ["## 5 against 10 steps", "", "| runs | largest difference | body |", "|---|---|---|"]
    for t in dict.fromkeys(real + steps):
        out.append(f"| {t} | {fmt(P[(t, '5 steps')], P[(t, '10 steps')])} |")
    if len(real) > 1:
        m5, m10 = mean([P[(t, "5 steps")] for t in real]), mean([P[(t, "10 steps")] for t in real])
        out.append(f"| mean of the {len(real)} realisations ({', '.join(real)}) | {fmt(m5, m10)} |")
        out += ["", "Each realisation against the mean of its release:", "", "| release | run | largest difference | body |",
                "|---|---|---|---|"]
        for r, m in (("5 steps", m5), ("10 steps", m10)):
            for t in real:
                out.append(f"| {r} | {t} | {fmt(P[(t, r)], m)} |")
    if len(steps) > 1:
        out += ["", "## One release across the time steps", "", "| release | run A | run B | largest difference | body |",
                "|---|---|---|---|---|"]
        for r in RELEASES:
            for a, b in itertools.combinations(steps, 2):
                out.append(f"| {r} | {a} | {b} | {fmt(P[(a, r)], P[(b, r)])} |")
    pathlib.Path(args.out).write_text("\n".join(out) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
