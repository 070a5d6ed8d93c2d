"""converge: the discretisation error of the column collapse — a resolution ladder, two time steps, ensembles.

    scripts/talus-tools converge                               # the full study -> docs/convergence.md
    scripts/talus-tools converge --resolutions 16,32,64 --jobs 1 --time-limit 3600    # a variant -> results/pages/
    scripts/talus-tools converge --table1 --models muI --resolutions 16,32,64 --dt-factors 1
    scripts/talus-tools converge --no-run                      # the page from the runs that exist

Runs `talus run examples/collapse/column_collapse.yaml` (He & Liang's flagship, a = 1.999, d_i = 0.083 m) for every
model (--models, the names of `validate --models`: muI, MC31, MC33, MC37, MC41), aspect ratio (--aspect, or Table 1's
six with --table1), resolution N (--resolutions: `scene.resolution`, particles across d_i), time-step factor f
(--dt-factors: `time.dt_max` = f × its default; f = 1 passes nothing) and ensemble member k (--seeds members: k = 0
is the regular lattice, k ≥ 1 the lattice displaced by `scene.perturbation` = P dx with `scene.seed` = k). The exact
line of each run is the first line of its log beside its folder, results/convergence[/TAG]/aA_MODEL/nN_dtF_MEMBER/;
a run whose summary.json says `finished` is reused unless --rerun. Runs start cheapest first, --jobs at once with
--threads OpenMP threads each; with --time-limit no run starts after that many seconds, and the page lists the
runs that were not made (the same command later makes them and reuses the rest).

For each (model, a, f) and each of Δd/d_i, the front where the deposit is 0.1 d_i thick, h_∞/d_i and the time to
rest it reports the ensemble mean ± standard
error at every N, the change from the next coarser N, the observed order of convergence from the three finest N,
the Richardson-extrapolated value with its uncertainty, the error of every N against it, the time-step effect and
the runout against Lube et al. (2005), so that the model's error and the discretisation error are stated apart. The
rules are written on the page (RULES below).

Where the page goes: at the defaults, docs/convergence.md (the generated part between the markers
`<!-- talus-tools converge -->` and `<!-- /talus-tools converge -->`, replaced in place; the text around it is
written by hand) and docs/convergence_runout.png, docs/convergence_error.png; any other option (ladder, time steps,
members, models, aspect ratios, perturbation, --set with its --tag) writes results/pages/convergence_VARIANT.md and
its figures, unless --page (untagged variants only) puts it into docs/ as well: the block
`<!-- talus-tools converge_VARIANT -->` of docs/convergence.md and docs/convergence_VARIANT_*.png.
"""
import json
import math
import statistics
import sys
import time

from . import common
from . import reference as ref
from . import runs
from .validate import MODELS, SCENE, select_models

NAME = "converge"
HELP = "convergence study of the column collapse: resolution ladder × time step × seeded ensembles -> docs/convergence.md"

RUNS = common.RESULTS / "convergence"
D_I = ref.TABLE1_WIDTH
FLAGSHIP_HEIGHT = 0.1663   # h_i of examples/collapse/column_collapse.yaml [m] (Table 1, a = 1.999)
FLAGSHIP_A = 1.999
DEFAULTS = {"resolutions": "16,32,64", "dt_factors": "1,0.25", "seeds": 3, "models": "muI,MC31",
            "aspect": None, "table1": False, "perturbation": 0.02, "tag": "", "sets": []}
THICKNESS = 0.1      # [d_i] the deposit thickness that defines the second front (above 16-across's dx, 0.0625 d_i)
FRONT = "front_at_thickness_normalised"
QUANTITIES = [("runout_normalised", "Δd/d_i", "runout"), (FRONT, f"Δd_{THICKNESS:g}/d_i", "front"),
              ("final_height_normalised", "h_∞/d_i", "height"), ("time_to_rest", "t_rest [s]", "time to rest")]
SIGNIFICANCE = 2.0   # a difference counts when it exceeds this many standard errors (about 95%)
BLOCK = NAME
TITLE = "Convergence: the column collapse against resolution and time step"

RULES = [
    "**Rules.** Each cell is the mean over the ensemble's members ± its standard error (sd / √n; with one member "
    "the standard error is not known and is shown as ?). A difference between two means counts as *significant* "
    f"when it exceeds {SIGNIFICANCE:g} standard errors of the difference (√(se₁² + se₂²)).",
    "",
    "*Observed order* from the three finest resolutions N/r², N/r, N (a geometric ladder, r = 2 here): "
    "p = ln(|f_{N/r} − f_{N/r²}| / |f_N − f_{N/r}|) / ln r, its standard error propagated linearly from the three "
    "standard errors (f_{N/r} enters both differences). p is *undefined* when the two differences differ in sign "
    "(not monotone) or either is not significant; a negative p means the differences grow (no convergence seen).",
    "",
    "*Extrapolated value* (Richardson), only where p is defined and positive by more than "
    f"{SIGNIFICANCE:g} of its standard errors (the differences shrink significantly): "
    "f_∞ = f_N + (f_N − f_{N/r}) / (r^p − 1); none where a level has a single member (its scatter unknown). "
    "Its uncertainty U = √(u_p² + u_s²): u_p, the larger change of f_∞ when p is replaced by 1 or by 2 (the order is "
    "not known better than that from three levels); u_s, the standard error of f_∞ at the observed p from those of "
    "f_N and f_{N/r}. Where no f_∞ is defined, the change from the next coarser resolution is the only measure, and "
    "it bounds the error of the coarser of the two from below (when the convergence is monotone), not that of the "
    "finer one (which is that change × 1 / (r^p − 1): the change itself at p = 1). f_∞ at p = 1 and p = 2 is listed "
    "beside it for reference.",
    "",
    f"*Two fronts.* Δd/d_i is Talus's runout: the outermost material particle's centre + dx/2 (a group of at most "
    f"three particles more than 2h ahead discarded), the tip of a tongue one particle thick. Δd_{THICKNESS:g}/d_i is "
    f"the front of the deposit where it is {THICKNESS:g} d_i thick: the last x at which the final profile "
    "(deposit_profile.csv) falls through that height, linearly between its bins, minus d_i, over d_i. The "
    f"threshold lies above the coarsest particle spacing of the ladder (d_i / 16 = 0.0625 d_i), so every resolution "
    "resolves it; the difference of the two fronts is the length of the thin tongue.",
    "",
    "*Model against discretisation error* (runout only): Lube et al. (2005) give Δd/d_i = 1.2 a (a ≲ 1.8) and "
    "1.9 a^(2/3) (a ≳ 2.8), the larger in between, a band of about ±15% between materials; the model error is "
    "f_∞ / Lube − 1, the discretisation error of resolution N is f_N / f_∞ − 1.",
]


# ---------------------------------------------------------------------------------------------------------------------
# The runs
# ---------------------------------------------------------------------------------------------------------------------

def _floats(text, what, error):
    try:
        out = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        error(f"{what}: expected comma-separated numbers, got {text!r}")
    if not out:
        error(f"{what}: empty")
    return out


def model_key(label):
    return next(k for k, (lab, _) in MODELS.items() if lab == label)


def column(a):
    """(a as Table 1 prints it, h_i [m]) of an aspect ratio: Table 1's height when a is one of its six (within
    0.005), else a × d_i."""
    for ta, h, _ in ref.TABLE1:
        if abs(ta - a) < 0.005:
            return ta, h
    return a, a * D_I


class Case:
    """One run: model, aspect ratio, resolution N, time-step factor f, member k (0 = the lattice)."""

    def __init__(self, model, a, n, f, k, study):
        self.label, self.sets_model = MODELS[model]
        self.model, self.n, self.f, self.k = model, n, f, k
        self.a, self.h = column(a)
        self.study = study
        member = "lattice" if k == 0 else f"p{study.perturbation:g}_s{k}"
        self.series = (model, self.a, f)
        self.out = study.runs / f"a{self.a:.3f}_{model}" / f"n{n}_dt{f:g}_{member}"
        self.log = self.out.parent / (self.out.name + ".log")

    def sets(self):
        s = dict(self.sets_model)
        if abs(self.h - FLAGSHIP_HEIGHT) > 1e-12:
            s["scene.column.height"] = self.h
        s["scene.resolution"] = self.n
        if self.f != 1:
            s["time.dt_max"] = f"{self.f * self.study.dt_max:.6g}"
        if self.k:
            s["scene.perturbation"] = self.study.perturbation
            s["scene.seed"] = self.k
        s.update(self.study.extra_sets)
        return s

    def command(self):
        return common.talus_command(SCENE, self.out, self.sets())

    def cost(self):
        """A rough relative cost, for the order of the runs: particles × steps ~ N² a × N / f^0.7."""
        return self.n ** 3 * max(self.a, 0.5) / self.f ** 0.7


class Study:
    def __init__(self, args, error):
        self.args = args
        self.resolutions = sorted({int(x) for x in _floats(args.resolutions, "--resolutions", error)})
        self.dt_factors = _floats(args.dt_factors, "--dt-factors", error)
        if any(f <= 0 for f in self.dt_factors):
            error("--dt-factors: every factor must be positive")
        if args.seeds < 1:
            error("--seeds: at least one member")
        self.models = [model_key(label) for label, _ in select_models(args.models)]
        if args.table1:
            self.aspects = [a for a, _, _ in ref.TABLE1]
        elif args.aspect:
            self.aspects = [column(a)[0] for a in _floats(args.aspect, "--aspect", error)]
        else:
            self.aspects = [FLAGSHIP_A]
        self.perturbation = args.perturbation
        self.extra_sets = common.parse_sets(args.sets, error)
        if self.extra_sets and not args.tag:
            error("--set needs --tag, so that its runs are not mixed with (or reused as) runs without it")
        if args.page and args.tag:
            error("--page is for untagged runs: a tagged run's page goes to results/pages/")
        self.runs = RUNS / args.tag if args.tag else RUNS
        self.variant = self.suffix() != ""
        self.committed = args.page or not self.variant
        self.dt_max = None
        self.cases = [Case(m, a, n, f, k, self) for m in self.models for a in self.aspects for f in self.dt_factors
                      for n in self.resolutions for k in range(args.seeds)]

    def suffix(self):
        """The variant's name: empty at the defaults."""
        a, d = self.args, DEFAULTS
        out = ""
        if self.resolutions != sorted(int(x) for x in d["resolutions"].split(",")):
            out += "_res" + "-".join(str(n) for n in self.resolutions)
        if self.dt_factors != [float(x) for x in d["dt_factors"].split(",")]:
            out += "_dt" + "-".join(f"{f:g}" for f in self.dt_factors)
        if a.seeds != d["seeds"]:
            out += f"_seeds{a.seeds}"
        if set(self.models) != set(d["models"].split(",")):
            out += "_models" + "-".join(self.models)
        if a.table1:
            out += "_table1"
        elif self.aspects != [FLAGSHIP_A]:
            out += "_a" + "-".join(f"{x:g}" for x in self.aspects)
        if a.perturbation != d["perturbation"]:
            out += f"_p{a.perturbation:g}"
        if a.tag:
            out += f"_{a.tag}"
        return out

    def title(self):
        return (f"N = {', '.join(str(n) for n in self.resolutions)}; dt_max × {', '.join(f'{f:g}' for f in self.dt_factors)}"
                f"; {self.args.seeds} member(s); {', '.join(MODELS[m][0] for m in self.models)}; a = "
                f"{', '.join(f'{a:g}' for a in self.aspects)}" + (f"; {self.args.tag}" if self.args.tag else ""))

    def figure(self, what):
        """(path, link) of a figure."""
        name = f"convergence{'' if self.committed and not self.variant else self.suffix()}_{what}.png"
        return common.page_dir(self.committed) / name, name


def default_dt_max(study):
    """time.dt_max's default [s]: as a finished run at factor 1 recorded it, else as `talus params time` states it."""
    import subprocess
    for c in study.cases:
        s = common.load_summary(c.out) if c.f == 1 else None
        if runs.finished(s) and "time.dt_max" not in study.extra_sets:
            return runs.module_parameter(s, "time", "dt_max")
    out = subprocess.run([str(common.talus_exe()), "params", "time"], capture_output=True, text=True).stdout
    for line in out.splitlines():
        k, _, v = line.strip().partition(":")
        if k == "dt_max":
            return float(v.split("#")[0])
    sys.exit("talus params time: no dt_max")


def run_cases(study):
    """Run the study's cases cheapest first (finished ones reused); {out: summary or None} of every case."""
    args = study.args
    order = sorted(study.cases, key=lambda c: (c.cost(), c.k, c.model))
    deadline = time.monotonic() + args.time_limit if args.time_limit else None
    total = len(order)
    done = [0]

    def one(c):
        s = common.load_summary(c.out)
        if runs.finished(s) and not args.rerun:
            return s
        if args.no_run or (deadline is not None and time.monotonic() > deadline):
            return s
        done[0] += 1
        print(f"converge: run {done[0]} ({c.out.relative_to(common.ROOT)}) ...", flush=True)
        s = common.run_case(c.command(), c.out, c.log, threads=args.threads, rerun=True)
        r = (s or {}).get("results", {})
        print(f"converge:   {(s or {}).get('status', 'no summary')}, Δd/d_i = {r.get('runout_normalised')}, wall "
              f"{((s or {}).get('wall_time') or {}).get('total', float('nan')):.1f} s", flush=True)
        return s

    res = common.run_many(one, order, args.jobs)
    print(f"converge: {done[0]} run(s) made, {sum(runs.finished(s) for s in res)} of {total} finished", flush=True)
    return {c.out: s for c, s in zip(order, res)}


# ---------------------------------------------------------------------------------------------------------------------
# Statistics
# ---------------------------------------------------------------------------------------------------------------------

NAN = float("nan")


def isnum(x):
    return x is not None and x == x


def mean_se(values):
    """(mean, standard error, n) of the values (se nan for fewer than two; mean nan for none)."""
    v = [x for x in values if isnum(x)]
    if not v:
        return NAN, NAN, 0
    if len(v) == 1:
        return v[0], NAN, 1
    return statistics.fmean(v), statistics.stdev(v) / math.sqrt(len(v)), len(v)


def quad(*xs):
    return math.sqrt(sum(x * x for x in xs))


def order_analysis(levels):
    """The observed order and extrapolation from the three finest levels [(N, mean, se)] (coarse to fine).
    Returns a dict: p, p_se, verdict (text), finf, U, finf1, finf2 (nan where undefined)."""
    out = {"p": NAN, "p_se": NAN, "finf": NAN, "U": NAN, "finf1": NAN, "finf2": NAN, "verdict": ""}
    if len(levels) < 2:
        out["verdict"] = "fewer than two resolutions"
        return out
    (n1, m1, s1), (n2, m2, s2) = levels[-2], levels[-1]
    r = n2 / n1
    d2 = m2 - m1
    ext = lambda p: m2 + d2 / (r ** p - 1)
    out["finf1"], out["finf2"] = ext(1), ext(2)
    if len(levels) < 3:
        out["verdict"] = "two resolutions: no observed order"
        return out
    (n0, m0, s0) = levels[-3]
    if abs(n1 / n0 - r) > 1e-9:
        out["verdict"] = "ladder not geometric"
        return out
    d1 = m1 - m0
    se1, se2 = quad(s0, s1), quad(s1, s2)
    known = isnum(se1) and isnum(se2)
    if d1 == 0 or d2 == 0:
        out["verdict"] = "a difference is zero"
        return out
    if (d1 > 0) != (d2 > 0):
        out["verdict"] = "not monotone"
        return out
    if known and (abs(d1) < SIGNIFICANCE * se1 or abs(d2) < SIGNIFICANCE * se2):
        which = [w for w, d, s in (("coarse", d1, se1), ("fine", d2, se2)) if abs(d) < SIGNIFICANCE * s]
        out["verdict"] = ("not significant: " + " and ".join(which) + f" difference within {SIGNIFICANCE:g} se")
        return out
    lr = math.log(r)
    p = math.log(abs(d1) / abs(d2)) / lr
    out["p"] = p
    if known:
        out["p_se"] = math.sqrt((s1 * (1 / d1 + 1 / d2)) ** 2 + (s0 / d1) ** 2 + (s2 / d2) ** 2) / lr
    if p <= 0:
        out["verdict"] = "differences grow" + ("" if known else " (a level with one member: significance not judged)")
        return out
    if not known:
        out["verdict"] = "a level with one member: significance not judged, no extrapolation"
        return out
    if p < SIGNIFICANCE * out["p_se"]:
        out["verdict"] = f"differences do not shrink significantly (p < {SIGNIFICANCE:g} se)"
        return out
    g = r ** p - 1
    finf = ext(p)
    u_p = max(abs(finf - out["finf1"]), abs(finf - out["finf2"]))
    u_s = quad(s2 * (g + 1) / g, s1 / g)
    out["finf"], out["U"] = finf, quad(u_p, u_s)
    out["verdict"] = "converging"
    return out


def fmt(x, d=3):
    return f"{x:.{d}f}" if isnum(x) else "–"


def pm(m, s, d=3):
    if not isnum(m):
        return "–"
    return f"{m:.{d}f} ± {s:.{d}f}" if isnum(s) else f"{m:.{d}f} ± ?"


# ---------------------------------------------------------------------------------------------------------------------
# The page
# ---------------------------------------------------------------------------------------------------------------------

def thickness_front(run_dir, thickness=THICKNESS):
    """(x − d_i) / d_i at the last x where the final profile falls from at least `thickness` d_i below it (linear
    between bins; nan without a profile or a crossing)."""
    rows = sorted(runs.half_profile(runs.read_profile(run_dir / "deposit_profile.csv")))
    ht, out = thickness * D_I, NAN
    for (x0, h0), (x1, h1) in zip(rows, rows[1:]):
        if h0 >= ht > h1:
            out = (x0 + (x1 - x0) * (h0 - ht) / (h0 - h1)) / D_I - 1
    return out


def collect(study, results):
    """{series: {N: {"members": [summaries], "stats": {key: (mean, se, n)}, ...}}} over the finished runs."""
    data = {}
    for c in study.cases:
        s = results.get(c.out)
        cell = data.setdefault(c.series, {}).setdefault(c.n, {"members": [], "missing": [], "unfinished": []})
        if runs.finished(s):
            s.setdefault("results", {})[FRONT] = thickness_front(c.out)
            cell["members"].append(s)
        elif s is None:
            cell["missing"].append(c)
        else:
            cell["unfinished"].append((c, s))
    for series in data.values():
        for cell in series.values():
            ms = cell["members"]
            cell["stats"] = {k: mean_se([(m.get("results") or {}).get(k) for m in ms]) for k, _, _ in QUANTITIES}
            cell["particles"] = ms[0]["particles"]["material"] if ms else None
            cell["steps"] = statistics.fmean(m["steps"] for m in ms) if ms else NAN
            cell["wall"] = statistics.fmean(m["wall_time"]["total"] for m in ms) if ms else NAN
    return data


def levels_of(series, key):
    return [(n, *cell["stats"][key][:2]) for n, cell in sorted(series.items()) if cell["stats"][key][2] > 0]


def series_name(study, series):
    model, a, f = series
    return f"{MODELS[model][0]}, a = {a:g}, dt_max = {f:g} × {study.dt_max:g} s"


def page(study, data, command):
    args = study.args
    md = ([] if study.committed else [f"# {TITLE}", ""]) + [f"## {study.title()}", ""] + common.stamp_lines(command)
    md[-1:] = [f"{args.jobs} run(s) at once, {args.threads} OpenMP thread(s) each; wall times are of this machine as "
               "shared at the time (upper bounds).", ""]
    others = "member 1" if args.seeds == 2 else f"members 1–{args.seeds - 1}"
    members = ("member 0 the regular lattice" + (f", {others} the lattice displaced by up to "
                                                  f"{study.perturbation:g} dx per axis (`scene.perturbation`, "
                                                  "`scene.seed` = the member)" if args.seeds > 1 else ""))
    md += [f"Scene: `examples/collapse/column_collapse.yaml` (d_i = {D_I} m, rough bed, Coulomb back wall and gate), "
           f"models {', '.join(MODELS[m][0] for m in study.models)}; resolutions N = "
           f"{', '.join(str(n) for n in study.resolutions)} particles across d_i; `time.dt_max` = "
           f"{', '.join(f'{f:g}' for f in study.dt_factors)} × its default {study.dt_max:g} s (the CFL limit "
           f"0.3 h / max|v| binds below it); {args.seeds} member(s) per cell: {members}."
           + (" Extra settings: " + ", ".join(f"`{k}={v}`" for k, v in study.extra_sets.items()) + "."
              if study.extra_sets else "")
           + f" Runs: `{study.runs.relative_to(common.ROOT)}/`.", ""] + RULES + [""]

    verdicts = []
    for series, cells in data.items():
        model, a, f = series
        md += [f"### {series_name(study, series)}", "",
               "| N | members | " + " | ".join(f"{lab}" for _, lab, _ in QUANTITIES) +
               " | change of Δd/d_i from N/2 | ratio to the previous change | particles | steps | wall [s] |",
               "|---|---|" + "---|" * len(QUANTITIES) + "---|---|---|---|---|"]
        prev, prev_d = None, None
        for n, cell in sorted(cells.items()):
            st = cell["stats"]
            m, s, k = st["runout_normalised"]
            change, ratio = "", ""
            if prev is not None and k and prev[2]:
                d, sd = m - prev[0], quad(s, prev[1])
                change = f"{d:+.3f} ± {sd:.3f}" if isnum(sd) else f"{d:+.3f} ± ?"
                if prev_d is not None and prev_d != 0:
                    ratio = f"{abs(d) / abs(prev_d):.2f}"
                prev_d = d
            prev = (m, s, k) if k else None
            planned = len(cell["members"]) + len(cell["missing"]) + len(cell["unfinished"])
            md.append(f"| {n} | {k}/{planned} | " + " | ".join(pm(*st[q][:2], 3) for q, _, _ in QUANTITIES) +
                      f" | {change} | {ratio} | {cell['particles'] or '–'} | {fmt(cell['steps'], 0)} | "
                      f"{fmt(cell['wall'], 1)} |")
        md += ["", "| quantity | observed order p | verdict | f_∞ (Richardson) ± U | f_∞ at p = 1 | f_∞ at p = 2 | "
               "error of each N against f_∞ |", "|---|---|---|---|---|---|---|"]
        for key, lab, _ in QUANTITIES:
            lv = levels_of(cells, key)
            o = order_analysis(lv)
            verdicts.append((series, key, o, lv))
            p = (f"{o['p']:.2f} ± {o['p_se']:.2f}" if isnum(o["p_se"]) else f"{o['p']:.2f} ± ?") if isnum(o["p"]) \
                else "undefined"
            errs = "; ".join(f"{n}: {(mm / o['finf'] - 1) * 100:+.1f}%" for n, mm, _ in lv) if isnum(o["finf"]) else "–"
            md.append(f"| {lab} | {p} | {o['verdict']} | {pm(o['finf'], o['U'])} | {fmt(o['finf1'])} | "
                      f"{fmt(o['finf2'])} | {errs} |")
        md.append("")

    # the time step
    if len(study.dt_factors) > 1:
        f0 = study.dt_factors[0]
        md += [f"### The time step: dt_max = f × {study.dt_max:g} s against f = {f0:g}", "",
               "Change of the ensemble mean, in % of the mean at f = " + f"{f0:g}" +
               ", and in standard errors of the difference.", "",
               "| model | a | N | f | " + " | ".join(lab for _, lab, _ in QUANTITIES) + " |",
               "|---|---|---|---|" + "---|" * len(QUANTITIES)]
        for m in study.models:
            for a in study.aspects:
                a = column(a)[0]
                base = data.get((m, a, f0), {})
                for n in study.resolutions:
                    for f in study.dt_factors[1:]:
                        other = data.get((m, a, f), {})
                        if not (base.get(n, {}).get("members") and other.get(n, {}).get("members")):
                            continue
                        cells = []
                        for q, _, _ in QUANTITIES:
                            (m0, s0, k0), (m1, s1, k1) = base[n]["stats"][q], other[n]["stats"][q]
                            if not (k0 and k1):
                                cells.append("–")
                                continue
                            se = quad(s0, s1)
                            cells.append(f"{(m1 / m0 - 1) * 100:+.1f}% ({(m1 - m0) / se:+.1f} se)" if isnum(se) and se > 0
                                         else f"{(m1 / m0 - 1) * 100:+.1f}% (? se)")
                        md.append(f"| {MODELS[m][0]} | {a:g} | {n} | {f:g} | " + " | ".join(cells) + " |")
        md.append("")
        fs = sorted(study.dt_factors, reverse=True)
        if len(fs) >= 3:
            md += ["Convergence in the time step at fixed N: the same rules with the levels dt_max × "
                   + ", ".join(f"{f:g}" for f in fs) + " in place of the resolutions (the order p_t is that of "
                   "dt_max; f_0 the value extrapolated to dt → 0).", "",
                   "| model | a | N | quantity | " + " | ".join(f"f = {f:g}" for f in fs) +
                   " | order p_t | verdict | f_0 ± U |", "|---|---|---|---|" + "---|" * len(fs) + "---|---|---|"]
            for m in study.models:
                for a in study.aspects:
                    a = column(a)[0]
                    for n in study.resolutions:
                        cells = [data.get((m, a, f), {}).get(n) for f in fs]
                        if any(c is None or not c["members"] for c in cells):
                            continue
                        for q, lab, _ in QUANTITIES:
                            lv = [(1 / f, *c["stats"][q][:2]) for f, c in zip(fs, cells)]
                            o = order_analysis(lv)
                            pt = ((f"{o['p']:.2f} ± {o['p_se']:.2f}" if isnum(o["p_se"]) else f"{o['p']:.2f} ± ?")
                                  if isnum(o["p"]) else "undefined")
                            md.append(f"| {MODELS[m][0]} | {a:g} | {n} | {lab} | " +
                                      " | ".join(pm(mm, s) for _, mm, s in lv) +
                                      f" | {pt} | {o['verdict']} | {pm(o['finf'], o['U'])} |")
            md.append("")

    # model error against discretisation error
    md += ["### The runout against Lube et al. (2005): model error and discretisation error", "",
           "Lube et al.'s runout is the farthest extent of the deposit; the table gives it against both fronts.", "",
           "| model | a | dt factor | front | Lube Δd/d_i | finest N | at the finest N | f_∞ ± U | model error "
           "f_∞/Lube − 1 | discretisation error of the finest N | at the finest N against Lube |",
           "|---|---|---|---|---|---|---|---|---|---|---|"]
    labels = {k: lab for k, lab, _ in QUANTITIES}
    for series, key, o, lv in sorted(verdicts, key=lambda v: (v[0][0], v[0][1], study.dt_factors.index(v[0][2]),
                                                                v[1] != "runout_normalised")):
        if key not in ("runout_normalised", FRONT) or not lv:
            continue
        model, a, f = series
        lube = ref.lube_runout(a)
        n, mm, _ = lv[-1]
        if isnum(o["finf"]):
            me = f"{(o['finf'] / lube - 1) * 100:+.1f} ± {o['U'] / lube * 100:.1f}%"
            de = f"{(mm / o['finf'] - 1) * 100:+.1f}%"
        else:
            me = "not separable (no f_∞)"
            de = "–"
            if len(lv) > 1:
                ch, se = mm / lv[-2][1] - 1, quad(lv[-1][2], lv[-2][2]) / lv[-2][1]
                de = (f"unknown; the change from N/2 is {ch * 100:+.1f}%" +
                      (f" ± {se * 100:.1f}%" + (" (within the scatter)" if abs(ch) < SIGNIFICANCE * se else "")
                       if isnum(se) else ""))
        md.append(f"| {MODELS[model][0]} | {a:g} | {f:g} | {labels[key]} | {lube:.3f} | {n} | {mm:.3f} | "
                  f"{pm(o['finf'], o['U'])} | "
                  f"{me} | {de} | {(mm / lube - 1) * 100:+.1f}% |")
    md.append("")

    md += speed_table(study, data, verdicts)

    # what is missing
    missing = [(c, None) for cells in data.values() for cell in cells.values() for c in cell["missing"]]
    missing += [x for cells in data.values() for cell in cells.values() for x in cell["unfinished"]]
    if missing:
        md += [f"Not in the tables ({len(missing)} of {len(study.cases)} runs; the same command makes the missing "
               "ones and reuses the rest):", ""]
        for c, s in sorted(missing, key=lambda x: (x[0].series, x[0].n, x[0].k)):
            what = "not run" if s is None else f"{s.get('status')}: {str(s.get('reason', ''))[:80]}"
            md.append(f"- {MODELS[c.model][0]}, a = {c.a:g}, dt factor {c.f:g}, N = {c.n}, member {c.k}: {what}")
        md.append("")
    return md, verdicts


def speed_rows(study, data, verdicts):
    """Per model, dt factor and N: (wall [s], steps, error against f_inf [%] or nan, change from N/2 [%] or nan,
    error against Lube [%]) of the runout, for the speed-against-error table and figure."""
    finf = {series: o for series, key, o, _ in verdicts if key == "runout_normalised"}
    rows = []
    for series, cells in data.items():
        model, a, f = series
        lube, o, prev = ref.lube_runout(a), finf.get(series), None
        for n, cell in sorted(cells.items()):
            m, _, k = cell["stats"]["runout_normalised"]
            if not k:
                prev = None
                continue
            e_inf = (m / o["finf"] - 1) * 100 if o and isnum(o["finf"]) else NAN
            change = (m / prev - 1) * 100 if prev else NAN
            rows.append((series, n, cell["wall"], cell["steps"], e_inf, change, (m / lube - 1) * 100))
            prev = m
    return rows


def speed_table(study, data, verdicts):
    rows = speed_rows(study, data, verdicts)
    if not rows:
        return []
    md = ["### Speed against error", "",
          "Wall time of one run (the ensemble's mean, on this machine as it was shared; it grows about as N³: N² "
          "particles over a number of steps proportional to N once the CFL limit binds) against the runout's error: against f_∞ where the ladder gives one, "
          "otherwise the change from N/2 (a lower bound of the error while the changes shrink), and against Lube "
          "et al. (2005). Pick the cheapest N whose error is below the one wanted.", "",
          "| model | a | dt factor | N | wall [s] | steps | error against f_∞ | change from N/2 | against Lube |",
          "|---|---|---|---|---|---|---|---|---|"]
    pct = lambda x: f"{x:+.1f}%" if isnum(x) else "–"
    for (model, a, f), n, wall, steps, e_inf, change, e_lube in rows:
        md.append(f"| {MODELS[model][0]} | {a:g} | {f:g} | {n} | {fmt(wall, 1)} | {fmt(steps, 0)} | {pct(e_inf)} | "
                  f"{pct(change)} | {pct(e_lube)} |")
    return md + [""]


def speed_figure(study, data, verdicts, command, md, plt, style):
    rows = speed_rows(study, data, verdicts)
    if not rows:
        return
    models = [m for m in study.models if any(r[0][0] == m for r in rows)]
    fig, axes = plt.subplots(1, len(models), figsize=(6.5 * len(models), 5.2), squeeze=False)
    for ax, model in zip(axes[0], models):
        for series in data:
            if series[0] != model:
                continue
            c, mk, ls = style(series)
            rs = [r for r in rows if r[0] == series]
            label = series_name(study, series)
            for idx, what, face in ((4, "against f_∞", c), (5, "change from N/2", "none")):
                pts = [(r[2], abs(r[idx]), r[1]) for r in rs if isnum(r[idx]) and isnum(r[2])]
                if pts:
                    ax.plot([p[0] for p in pts], [max(p[1], 1e-2) for p in pts], color=c, marker=mk, mfc=face,
                            ls=ls, lw=1, ms=6, label=f"{what}, {label}")
            pts = [(r[2], abs(r[6]), r[1]) for r in rs if isnum(r[2])]
            ax.plot([p[0] for p in pts], [p[1] for p in pts], color=c, marker="x", ls=":", lw=0.8, ms=6,
                    label=f"against Lube, {label}")
            for x, y, n in pts:
                ax.annotate(f"N={n}", (x, y), fontsize=6, xytext=(3, 3), textcoords="offset points")
        ax.axhline(ref.LUBE_BAND * 100, color="0.6", ls="--", lw=0.8)
        ax.text(ax.get_xlim()[0], ref.LUBE_BAND * 100, " Lube's ±15% band", fontsize=6, va="bottom")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("wall time of one run [s]")
        ax.set_ylabel("|error of Δd/d_i| [%]")
        ax.set_title(f"{MODELS[model][0]}: speed against error (filled: against f_∞; open: change from N/2; "
                     "×: against Lube)", fontsize=7)
        ax.legend(fontsize=5)
    fig.tight_layout(rect=(0, common.stamp(fig, command), 1, 1))
    path, link = study.figure("speed")
    fig.savefig(path, dpi=130)
    plt.close(fig)
    md += [f"![wall time against the runout's error, per model]({link})", ""]


def figures(study, data, verdicts, command, md):
    plt = common.pyplot()
    colours = {}
    markers = ["o", "s", "^", "D", "v"]
    lines = ["-", "--", ":", "-."]
    style = lambda series: (colours.setdefault(series[:2], f"C{len(colours)}"),
                            markers[study.dt_factors.index(series[2]) % len(markers)],
                            lines[study.dt_factors.index(series[2]) % len(lines)])
    order = {(s, k): (o, lv) for s, k, o, lv in verdicts}

    fig, axes = plt.subplots(2, 2, figsize=(11, 8.4), squeeze=False)
    for ax, (key, lab, _) in zip(axes.flat, QUANTITIES):
        for series in data:
            o, lv = order[(series, key)]
            if not lv:
                continue
            c, mk, ls = style(series)
            x = [1 / n for n, _, _ in lv]
            ax.errorbar(x, [m for _, m, _ in lv], yerr=[s if isnum(s) else 0 for _, _, s in lv], color=c, marker=mk,
                        ls=ls, ms=4, capsize=2, lw=1, label=series_name(study, series).replace(" s", " s", 1))
            if isnum(o["finf"]):
                ax.errorbar([0], [o["finf"]], yerr=[o["U"]], color=c, marker="*", ms=9, capsize=3, ls="none")
                ax.plot([0, x[-1]], [o["finf"], lv[-1][1]], color=c, ls=":", lw=0.8)
        if key == "runout_normalised":
            for a in sorted({s[1] for s in data}):
                lube = ref.lube_runout(a)
                ax.axhline(lube, color="k", ls="--", lw=0.8)
                ax.axhspan((1 - ref.LUBE_BAND) * lube, (1 + ref.LUBE_BAND) * lube, color="0.92", zorder=0)
                ax.text(0.001, lube, f" Lube, a = {a:g}", fontsize=6, va="bottom")
        ax.set_xlabel("1 / N (N: particles across d_i)")
        ax.set_ylabel(lab)
        ax.set_xlim(left=-0.002)
        ax.set_title(f"{lab}: ensemble mean ± se; ★ f_∞ ± U", fontsize=8)
    axes[0][0].legend(fontsize=7)
    fig.tight_layout(rect=(0, common.stamp(fig, command), 1, 1))
    path, link = study.figure("runout")
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=130)
    plt.close(fig)
    md += [f"![runout, height and time to rest against 1/N]({link})", ""]

    fig, axes = plt.subplots(2, 2, figsize=(11, 8.4), squeeze=False)
    for ax, (key, lab, _) in zip(axes.flat, QUANTITIES):
        anchor = None
        for series, cells in data.items():
            o, lv = order[(series, key)]
            c, mk, ls = style(series)
            xs = [n for (n, _, _), _ in zip(lv[1:], lv)]
            ys = [abs(m - pm_) for (_, m, _), (_, pm_, _) in zip(lv[1:], lv)]
            es = [quad(s, ps) if isnum(quad(s, ps)) else 0 for (_, _, s), (_, _, ps) in zip(lv[1:], lv)]
            if xs:
                ax.errorbar(xs, ys, yerr=[[min(e, y * 0.9) for e, y in zip(es, ys)], es], color=c, marker=mk,
                            ls=ls, ms=4, capsize=2, lw=1, label=f"|f_N − f_N/2|, {series_name(study, series)}")
                anchor = anchor or (xs[0], ys[0])
            if isnum(o["finf"]):
                ax.plot([n for n, _, _ in lv], [abs(m - o["finf"]) for _, m, _ in lv], color=c, marker=mk,
                        mfc="none", ls="none", ms=6, label=f"|f_N − f_∞|, {series_name(study, series)}")
        if anchor:
            n0, y0 = anchor
            nn = [n0, max(study.resolutions)]
            for p, st in ((1, "k--"), (2, "k:")):
                ax.plot(nn, [y0 * (n / n0) ** -p for n in nn], st, lw=0.8, label=f"slope −{p}")
        ax.set_xscale("log", base=2)
        ax.set_yscale("log")
        ax.set_xlabel("N (particles across d_i)")
        ax.set_ylabel(f"{lab}: change / error")
        ax.set_title(f"{lab}: |change from N/2| ± se (filled; lower bars cut at 0.1×), |error against f_∞| "
                     "(open)", fontsize=7)
    axes[0][0].legend(fontsize=6)
    fig.tight_layout(rect=(0, common.stamp(fig, command), 1, 1))
    path, link = study.figure("error")
    fig.savefig(path, dpi=130)
    plt.close(fig)
    md += [f"![changes and errors against N, log-log]({link})", ""]
    speed_figure(study, data, verdicts, command, md, plt, style)


def configuration(summary):
    """The configuration a case is matched on by `talus run` (output.error_estimates; configuration() in
    framework/src/estimates.cpp):
    every module's name and parameters but the output block and the scene's perturbation and seed."""
    out = {}
    for block, m in summary["modules"].items():
        if block == "output":
            continue
        e = {"parameters": dict(m.get("parameters", {}))}
        if "name" in m:
            e["name"] = m["name"]
        if block == "scene":
            e["parameters"].pop("perturbation", None)
            e["parameters"].pop("seed", None)
        out[block] = e
    return out


def estimates(study, data, verdicts, command):
    """The study's error estimate of the runout for each case (model, a, time step, N) it ran, for `talus run`'s
    summary (output.error_estimates)."""
    order = {series: o for series, key, o, _ in verdicts if key == "runout_normalised"}
    cases = []
    for series, cells in data.items():
        model, a, f = series
        o, prev = order.get(series), None
        for n, cell in sorted(cells.items()):
            m, se, k = cell["stats"]["runout_normalised"]
            if not k:
                prev = None
                continue
            fin = lambda x: x if isnum(x) else None
            cases.append({
                "configuration": configuration(cell["members"][0]),
                "case": f"{MODELS[model][0]}, a = {a:g}, N = {n}, dt_max × {f:g}",
                "quantity": "runout_normalised", "members": k, "mean": m, "se": fin(se),
                "change": fin(m / prev - 1) if prev else None,
                "f_inf": fin(o["finf"]) if o else None, "U": fin(o["U"]) if o else None,
                "observed_order": fin(o["p"]) if o else None, "verdict": o["verdict"] if o else "",
                "lube": ref.lube_runout(a)})
            prev = m
    return {"study": {"command": command, "commit": common.commit(), "date": common.today(),
                      "machine": common.machine(), "page": "docs/convergence.md" if study.committed else ""},
            "cases": cases}


def command_of(study):
    """The command that makes this page (only the options that differ from the defaults, and --page)."""
    a = study.args
    parts = [common.WRAPPER, NAME]
    for opt, key in (("--resolutions", "resolutions"), ("--dt-factors", "dt_factors"), ("--models", "models")):
        if getattr(a, key) != DEFAULTS[key]:
            parts += [opt, getattr(a, key)]
    if a.seeds != DEFAULTS["seeds"]:
        parts += ["--seeds", str(a.seeds)]
    if a.table1:
        parts.append("--table1")
    elif a.aspect:
        parts += ["--aspect", a.aspect]
    if a.perturbation != DEFAULTS["perturbation"]:
        parts += ["--perturbation", f"{a.perturbation:g}"]
    parts += common.variant_options(study.extra_sets, a.tag, a.page and study.variant)
    return " ".join(parts)


def add_arguments(ap):
    ap.add_argument("--resolutions", default=DEFAULTS["resolutions"],
                    help="particles across d_i (scene.resolution), a geometric ladder (default %(default)s)")
    ap.add_argument("--dt-factors", default=DEFAULTS["dt_factors"],
                    help="time.dt_max as factors of its default; the first is the reference of the time-step "
                         "comparison (default %(default)s)")
    ap.add_argument("--seeds", type=int, default=DEFAULTS["seeds"],
                    help="ensemble members per cell: member 0 the lattice, k >= 1 perturbed with scene.seed = k "
                         "(default %(default)s)")
    ap.add_argument("--perturbation", type=float, default=DEFAULTS["perturbation"],
                    help="scene.perturbation of the members k >= 1, in particle spacings (default %(default)s)")
    ap.add_argument("--models", default=DEFAULTS["models"],
                    help="comma-separated, as validate --models: " + ", ".join(MODELS) + " (default %(default)s)")
    ap.add_argument("--aspect", default=None,
                    help=f"comma-separated aspect ratios h_i/d_i (default the flagship's, {FLAGSHIP_A}); one of "
                         "Table 1's takes its printed height")
    ap.add_argument("--table1", action="store_true", help="Table 1's six aspect ratios (instead of --aspect)")
    ap.add_argument("--jobs", type=int, default=1, help="runs at once (default 1)")
    ap.add_argument("--threads", type=int, default=1, help="OpenMP threads per run (default 1)")
    ap.add_argument("--rerun", action="store_true", help="rerun cases that already have finished results")
    ap.add_argument("--time-limit", type=float, default=None, metavar="SECONDS",
                    help="start no run after this many seconds; the page lists what is missing")
    ap.add_argument("--no-run", action="store_true", help="run nothing: the page from the finished runs")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", dest="sets",
                    help="extra `talus run --set` for every run (repeatable; needs --tag)")
    ap.add_argument("--tag", default="", help="suffix of the run folder (results/convergence/TAG/) and of the page")
    ap.add_argument("--page", action="store_true",
                    help="write an untagged variant's page and figures into docs/ (docs/convergence.md)")


def main(args, ap):
    study = Study(args, ap.error)
    common.require_talus()
    study.dt_max = default_dt_max(study)
    results = run_cases(study)
    data = collect(study, results)
    command = command_of(study)
    md, verdicts = page(study, data, command)
    figures(study, data, verdicts, command, md)
    est = estimates(study, data, verdicts, command)
    est_path = common.page_path(f"convergence{'' if study.committed and not study.variant else study.suffix()}"
                                "_estimates.json", study.committed)
    est_path.write_text(json.dumps(est, indent=1) + "\n")
    print("wrote", est_path, f"({len(est['cases'])} cases)")
    if study.committed:
        path = common.DOCS / "convergence.md"
        block = BLOCK + study.suffix()
        common.write_block(path, block, md, TITLE)
        print(f"wrote the {block} block in {path}")
    else:
        path = common.page_path(f"convergence{study.suffix()}.md", False)
        path.write_text("\n".join(md) + "\n")
        print("wrote", path)
