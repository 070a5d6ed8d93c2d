#!/usr/bin/python3
"""Dam-break front Z = front/a against T = t sqrt(2 g / a): Talus runs against Martin & Moyce (1952) and Koshizuka &
Oka (1996) (../shared/reference/README.md section 5), with the shallow-water (Ritter) bound Z = 1 + 2T.

Usage (Debian python3-matplotlib):
    /usr/bin/python3 scripts/plot_dam_break.py RESULT_DIR [RESULT_DIR ...] [-o docs/dam_break.png] [--command "..."]

Each RESULT_DIR is a `talus run examples/verification/dam_break.yaml --output RESULT_DIR` folder (diagnostics.csv with
time_normalised and front_normalised, summary.json). The figure footer records the command, machine and date.
"""
import argparse
import os
import sys

from talus_pyplot import footer, plt  # noqa: E402  (Debian's matplotlib, installed when missing)

from dam_break_data import KOSHIZUKA_OKA, MARTIN_MOYCE_1125, MARTIN_MOYCE_225, load_front  # noqa: E402


def load(run_dir):
    T, Z, s = load_front(run_dir)
    if s is None:
        sys.exit(f"plot_dam_break: {run_dir} has no readable summary.json")
    res = s["modules"]["scene"]["parameters"].get("resolution", "?")
    shift = s["modules"].get("shifting", {}).get("parameters", {})
    model = shift.get("model", "?") if shift.get("enabled", False) else "off"
    label = f"Talus ISPH, {res} across, shifting {model}"
    err = s["results"].get("front_error_max")
    if err is not None:
        label += f", max |error| 1<T<3: {100 * err:.0f}%"
    if s["status"] == "failed":
        label += " (diverged)"
    return T, Z, label, s


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+", help="talus result directories of the dam_break scene (DIR or DIR=NOTE)")
    ap.add_argument("-o", "--output", default="docs/dam_break.png")
    ap.add_argument("--command", default=None, help="command line to print in the footer (default: this script's)")
    a = ap.parse_args()

    fig, ax = plt.subplots(figsize=(7.5, 5.6))
    T = [0, 3.5]
    ax.plot(T, [1 + 2 * t for t in T], "k:", lw=1, label="shallow water (Ritter), Z = 1 + 2T")
    ax.plot(*MARTIN_MOYCE_225, "s", mfc="none", color="tab:blue", label="Martin & Moyce 1952, a = 2.25 in")
    ax.plot(*MARTIN_MOYCE_1125, "^", mfc="none", color="tab:green", label="Martin & Moyce 1952, a = 1.125 in")
    ax.plot(*KOSHIZUKA_OKA, "o", color="tab:red", label="Koshizuka & Oka 1996, a = 0.146 m")
    ax.axvspan(1, 3, color="0.93", zorder=0, label="assessed range 1 < T < 3 (target ±10%)")
    for run in a.runs:
        run, _, extra = run.partition("=")  # DIR=NOTE appends NOTE to the legend entry
        t, z, label, _ = load(run)
        if extra:
            label += f" ({extra})"
        ax.plot(t, z, "-", lw=1.6, label=label)
    ax.set_xlim(0, 3.5)
    ax.set_ylim(0.9, 5.5)
    ax.set_xlabel("T = t sqrt(2 g / a)")
    ax.set_ylabel("Z = front position / a")
    ax.set_title("Dam break, water column a wide and 2a high (n² = 2)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7.5, loc="upper left")
    footer(fig, a.command)
    os.makedirs(os.path.dirname(os.path.abspath(a.output)), exist_ok=True)
    fig.savefig(a.output, dpi=130)
    print("wrote", a.output)


if __name__ == "__main__":
    main()
