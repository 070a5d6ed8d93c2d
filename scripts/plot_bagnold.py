#!/usr/bin/python3
"""Velocity profile of inclined_layer runs against the Bagnold solution (../shared/reference/README.md §3).

    python3 scripts/plot_bagnold.py RESULT_DIR [RESULT_DIR ...] [-o docs/bagnold_profile.png]

Each RESULT_DIR is a `talus run examples/validation/bagnold_layer.yaml ...` output (velocity_profile.csv and
summary.json); the reference is computed from the run's own scene and rheology parameters. Prints the relative L2
error of each profile over the bins inside the layer (z < h).
"""
import argparse
import csv
import json
import math
import os

from talus_pyplot import footer, plt  # noqa: E402  (Debian's matplotlib, installed when missing)


def load(d):
    s = json.load(open(os.path.join(d, "summary.json")))
    sc = s["modules"]["scene"]["parameters"]
    rh = s["modules"]["rheology"]["parameters"]
    h, th, g = sc["depth"], math.radians(sc["angle"]), sc["gravity"]
    ms, m2 = math.tan(math.radians(rh["friction_angle_static"])), math.tan(math.radians(rh["friction_angle_limit"]))
    I = rh["I0"] * (math.tan(th) - ms) / (m2 - math.tan(th))
    phi = math.sqrt(sc["density"] / rh["grain_density"])  # sqrt(phi) if I uses the grain density
    ref = lambda z: phi * 2 / 3 * I / rh["grain_diameter"] * math.sqrt(g * math.cos(th)) * (h**1.5 - max(h - z, 0) ** 1.5)
    rows = [r for r in csv.DictReader(open(os.path.join(d, "velocity_profile.csv"))) if float(r["z"]) < h]
    z = [float(r["z"]) for r in rows]
    u = [float(r["u"]) for r in rows]
    err = math.sqrt(sum((a - ref(b)) ** 2 for a, b in zip(u, z)) / sum(ref(b) ** 2 for b in z))
    return dict(h=h, z=z, u=u, ref=ref, err=err, n=sc["resolution"], t=s["simulated_time"])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dirs", nargs="+")
    ap.add_argument("-o", "--output", default="docs/bagnold_profile.png")
    ap.add_argument("--labels", nargs="*", help="one label per directory (default: resolution and time)")
    ap.add_argument("--command", help="the commands that made the runs, for the figure's footer (default: this one)")
    a = ap.parse_args()
    fig, ax = plt.subplots(figsize=(5, 4.8))
    runs = [load(d) for d in a.dirs]
    h = runs[0]["h"]
    zz = [h * k / 200 for k in range(201)]
    ax.plot([runs[0]["ref"](z) for z in zz], [z / h for z in zz], "k-", lw=1.5, label="Bagnold (μ(I), §3)")
    for i, (d, r) in enumerate(zip(a.dirs, runs)):
        lab = a.labels[i] if a.labels and i < len(a.labels) else f"{r['n']} over h, t = {r['t']:.2g} s"
        ax.plot(r["u"], [z / r["h"] for z in r["z"]], "o" if i == 0 else "s", ms=4, mfc="none",
                label=f"{lab}: rel. L2 {100 * r['err']:.1f}%")
        print(f"{d}: {r['n']} particles over the depth, t = {r['t']:.3g} s, relative L2 error {r['err']:.4f}")
    ax.set_xlabel("u [m/s]")
    ax.set_ylabel("z / h")
    ax.set_ylim(0, 1)
    ax.set_xlim(left=0)
    ax.legend(fontsize=8, loc="upper left")
    ax.set_title("Steady μ(I) flow down a 25° incline (ISPH)", fontsize=10)
    fig.tight_layout()
    footer(fig, a.command, bottom=0.22, width=95)
    fig.savefig(a.output, dpi=130)
    print("wrote", a.output)


if __name__ == "__main__":
    main()
