"""bench: wall-time benchmarks of the flagship collapse and of the dam break.

    scripts/talus-tools bench collapse      # the flagship (He & Liang Table 1, a = 1.999, μ(I)) to rest at 64 across
    scripts/talus-tools bench dam-break     # steps per second of the dam break at ~2k, 8k and 32k particles
    scripts/talus-tools bench distributed   # strong scaling: a 131k-particle collapse on MPI processes x threads

`bench collapse`: wall time of the whole process (set-up, run to rest, output without VTK), median of several runs,
for each setting given (--variants: ';'-separated, each a ','-separated list of --set overrides, "default" = none)
and each OpenMP thread count. `bench dam-break`: steps per second and particle-steps per second, median of several
runs of a fixed number of steps, for each pressure solver (a pressure_solver type, optionally ':' and '+'-separated
options, each an eigen preconditioner name or a key=value of the pressure_solver block: eigen:incomplete_cholesky,
eigen:blocks=2). Both print per-stage wall times.

--talus LABEL=PATH (repeatable) benchmarks several executables in one run, their runs interleaved (run 1 of each,
then run 2 of each, ...), e.g. before and after a change on the same machine at the same time.

At the defaults each writes its tables into docs/performance.md, between the markers
`<!-- talus-tools bench collapse -->` ... `<!-- /talus-tools bench collapse -->` (or `bench dam-break`), replaced in
place, appended when the page has none; any other option writes a page of its own to results/pages/ (--output to
choose). Run on an otherwise idle machine: OpenMP threads and other processes share the
cores.
"""
import json
import os
import pathlib
import statistics
import subprocess
import tempfile
import time

from . import common

NAME = "bench"
HELP = "wall-time benchmarks: `bench collapse` (the flagship to rest), `bench dam-break` (steps per second)"

COLLAPSE_SCENE = common.EXAMPLES / "collapse" / "column_collapse.yaml"
DAM_BREAK_SCENE = common.EXAMPLES / "verification" / "dam_break.yaml"
COLLAPSE_DEFAULTS = {"runs": 3, "threads": "2,1", "resolution": 64, "variants": "default", "talus": []}
DISTRIBUTED_DEFAULTS = {"runs": 3, "steps": 100, "resolution": 256, "layouts": "1x1,2x1,1x2", "talus": []}
DAM_BREAK_DEFAULTS = {"runs": 3, "steps": 60, "threads": 2, "resolutions": "32,64,128",
                      "solvers": "eigen,eigen:blocks=2,belos", "talus": []}


def executables(specs, error):
    """[(label, path)] of --talus LABEL=PATH options; the tree's talus (label '') when none is given."""
    if not specs:
        return [("", str(common.require_talus()))]
    out = []
    for s in specs:
        label, sep, path = s.partition("=")
        if not sep or not label or not path:
            error(f"--talus {s}: expected LABEL=PATH")
        if not pathlib.Path(path).exists():
            error(f"--talus {s}: {path} does not exist")
        out.append((label, path))
    return out


def executable_and_page_arguments(ap):
    """--talus (the executables to benchmark) and --output (where the page goes), as every benchmark takes them."""
    ap.add_argument("--talus", action="append", default=[], metavar="LABEL=PATH",
                    help="an executable to benchmark (repeatable; default: build/bin/talus)")
    ap.add_argument("--output", default=None, help="a page of its own (default: the block in docs/performance.md at "
                                                   "the defaults, results/pages/ else)")


def run_summary(exe, scene, sets, threads, processes=1):
    """Run `exe run scene --set ...` quietly in a temporary folder, on `processes` MPI processes (mpiexec) when more
    than one; (summary.json, process wall time [s])."""
    with tempfile.TemporaryDirectory() as tmp:
        out = pathlib.Path(tmp) / "run"
        cmd = [exe, "run", str(scene), "--quiet", "--output", str(out)]
        if processes > 1:
            cmd = ["mpiexec", "-n", str(processes), "--oversubscribe", "-x", f"OMP_NUM_THREADS={threads}"] + cmd
        for k, v in sets:
            cmd += ["--set", f"{k}={v}"]
        env = dict(os.environ, OMP_NUM_THREADS=str(threads), OMPI_ALLOW_RUN_AS_ROOT="1",
                   OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
        t0 = time.monotonic()
        subprocess.run(cmd, check=True, env=env, stdout=subprocess.DEVNULL)
        wall = time.monotonic() - t0
        return json.loads((out / "summary.json").read_text()), wall


def stage_table(rows, headers, label, digits):
    """Markdown table of the per-stage wall times in rows[i]["stages"]: `headers` name the leading columns,
    `label(row)` gives their cells, every stage a column with `digits` decimals."""
    keys = sorted({k for r in rows for k in r["stages"]})
    lines = ["| " + " | ".join(headers + keys) + " |", "|" + "---|" * (len(headers) + len(keys))]
    for r in rows:
        lines.append("| " + " | ".join(label(r) + [f"{r['stages'].get(k, 0):.{digits}f}" for k in keys]) + " |")
    return lines


def write_page(args, defaults, name, title, lines):
    """At the defaults, the benchmark's block in docs/performance.md (between `<!-- talus-tools bench NAME -->`
    markers: replaced in place, appended when the page has none); otherwise, or with --output, a page of its own
    (results/pages/benchmarks_NAME_DATE-TIME.md)."""
    committed = all(getattr(args, k) == v for k, v in defaults.items())
    if committed and not args.output:
        page = common.DOCS / "performance.md"
        common.write_block(page, f"bench {name}", lines, "Performance")
        print(f"wrote bench {name} in {page}")
        return
    out = common.page_path(f"benchmarks_{name}_{time.strftime('%Y%m%d-%H%M%S')}.md", False, args.output)
    out.write_text("\n".join([f"# {title}", ""] + lines) + "\n")
    print("wrote", out)


# ---------------------------------------------------------------------------------------------------------------------
# bench collapse
# ---------------------------------------------------------------------------------------------------------------------

def collapse_arguments(ap):
    d = COLLAPSE_DEFAULTS
    ap.add_argument("--runs", type=int, default=d["runs"])
    ap.add_argument("--threads", default=d["threads"], help="comma-separated OpenMP thread counts")
    ap.add_argument("--resolution", type=int, default=d["resolution"], help="particles across the column")
    ap.add_argument("--variants", default=d["variants"],
                    help='";"-separated settings, each a ","-separated list of --set KEY=VALUE ("default" = none), '
                         'e.g. "default;pressure_solver.preconditioner=incomplete_cholesky"')
    executable_and_page_arguments(ap)


def collapse_main(args, ap):
    exes = executables(args.talus, ap.error)
    variants = []
    for vtext in args.variants.split(";"):
        items = [] if vtext.strip() in ("", "default") else [v.strip() for v in vtext.split(",")]
        variants.append((vtext, list(common.parse_sets(items, ap.error).items())))
    threads = [int(t) for t in args.threads.split(",")]
    keys = [(lab, exe, vt, sets, th) for lab, exe in exes for vt, sets in variants for th in threads]
    walls = {(lab, vt, th): [] for lab, _, vt, _, th in keys}
    sums = {(lab, vt, th): [] for lab, _, vt, _, th in keys}
    for _ in range(args.runs):
        for lab, exe, vt, sets, th in keys:
            s, wall = run_summary(exe, COLLAPSE_SCENE, [("scene.resolution", args.resolution),
                                                        ("output.vtk", "false")] + sets, th)
            walls[(lab, vt, th)].append(wall)
            sums[(lab, vt, th)].append(s)
            print(f"{lab + ': ' if lab else ''}{vt} threads={th}: {wall:.1f} s, {s['steps']} steps, "
                  f"runout {s['results']['runout_normalised']:.3f}", flush=True)
    rows = []
    for (lab, vt, th), w in walls.items():
        ss = sums[(lab, vt, th)]
        s = ss[sorted(range(len(w)), key=lambda i: w[i])[len(w) // 2]]  # the median run
        stages = {k: statistics.median(x["wall_time"]["stages"].get(k, 0.0) for x in ss)
                  for k in s["wall_time"]["stages"]}
        rows.append(dict(exe=lab, variant=vt, threads=th, wall=statistics.median(w), wmin=min(w), wmax=max(w),
                         steps=s["steps"], material=s["particles"]["material"], t=s["simulated_time"],
                         runouts=[x["results"]["runout_normalised"] for x in ss],
                         ppe=s["pressure_solver"]["mean_iterations"],
                         visc=s.get("implicit_stress", {}).get("mean_iterations", 0.0), stages=stages))
    cmd = common.command_line()
    lead = ["executable"] if args.talus else []
    lines = [*common.stamp_lines(cmd),
             f"Build: Release. Scene: examples/collapse/column_collapse.yaml at {args.resolution} across; wall time of "
             "the whole process (set-up, run to rest, output without VTK), median of "
             f"{args.runs} runs (min–max)" + (", the executables' runs interleaved" if args.talus else "") + ".",
             "" if not args.talus else "Executables: " + "; ".join(f"{lab} = `{exe}`" for lab, exe in exes) + ".",
             "",
             "| " + " | ".join(lead + ["settings", "threads", "material particles", "steps", "simulated time [s]",
                                      "wall [s] (min–max)", "particle-steps/s", "runout Δd/d_i of each run",
                                      "PPE it.", "viscous it. (2 comp.)"]) + " |",
             "|" + "---|" * (len(lead) + 10)]
    for r in rows:
        cells = ([r["exe"]] if args.talus else []) + [
            r["variant"], str(r["threads"]), str(r["material"]), str(r["steps"]), f"{r['t']:.3f}",
            f"{r['wall']:.1f} ({r['wmin']:.1f}–{r['wmax']:.1f})", f"{r['steps'] * r['material'] / r['wall']:.3g}",
            " / ".join(f"{x:.3f}" for x in r["runouts"]), f"{r['ppe']:.1f}", f"{r['visc']:.1f}"]
        lines.append("| " + " | ".join(cells) + " |")
    lines += ["", "Per-stage wall time (s, median; nested stages: predictor ⊃ implicit_stress, "
              "pressure_solve ⊃ preconditioner_setup + solver_iterations):", ""]
    lines += stage_table(rows, lead + ["settings", "threads"],
                         lambda r: ([r["exe"]] if args.talus else []) + [r["variant"], str(r["threads"])], 1)
    write_page(args, COLLAPSE_DEFAULTS, "collapse", "Benchmark: the flagship collapse (a = 1.999, μ(I)) to rest",
               lines)


# ---------------------------------------------------------------------------------------------------------------------
# bench dam-break
# ---------------------------------------------------------------------------------------------------------------------

def dam_break_arguments(ap):
    d = DAM_BREAK_DEFAULTS
    ap.add_argument("--runs", type=int, default=d["runs"])
    ap.add_argument("--steps", type=int, default=d["steps"])
    ap.add_argument("--threads", type=int, default=d["threads"])
    ap.add_argument("--resolutions", default=d["resolutions"], help="particles across the column (2n² material)")
    ap.add_argument("--solvers", default=d["solvers"],
                    help="comma-separated pressure solvers, each TYPE[:OPTION+OPTION...], e.g. eigen:blocks=2")
    executable_and_page_arguments(ap)


def solver_sets(solver):
    """The --set options of a solver spec TYPE[:OPTION+OPTION...]."""
    kind, _, options = solver.partition(":")
    sets = [("pressure_solver.type", kind)]
    for opt in filter(None, options.split("+")):
        key, eq, value = opt.partition("=")
        sets.append((f"pressure_solver.{key}", value) if eq else ("pressure_solver.preconditioner", opt))
    return sets


def dam_break_main(args, ap):
    exes = executables(args.talus, ap.error)
    keys = [(lab, exe, n, solver) for lab, exe in exes for n in [int(x) for x in args.resolutions.split(",")]
            for solver in args.solvers.split(",")]
    acc = {(lab, n, solver): {"sps": [], "psps": [], "iters": [], "stages": {}} for lab, _, n, solver in keys}
    for _ in range(args.runs):
        for lab, exe, n, solver in keys:
            s, _ = run_summary(exe, DAM_BREAK_SCENE, [("scene.resolution", n), ("time.max_steps", args.steps),
                                                      ("output.vtk", "false")] + solver_sets(solver), args.threads)
            a = acc[(lab, n, solver)]
            wall = s["wall_time"]["total"]
            a["sps"].append(s["steps"] / wall)
            a["psps"].append(s["steps"] * s["particles"]["material"] / wall)
            a["iters"].append(s["pressure_solver"]["mean_iterations"])
            a["material"], a["total"] = s["particles"]["material"], s["particles"]["total"]
            for k, v in s["wall_time"]["stages"].items():
                a["stages"].setdefault(k, []).append(v / s["steps"] * 1e3)
    rows = []
    for (lab, n, solver), a in acc.items():
        rows.append(dict(exe=lab, n=n, solver=solver, material=a["material"], total=a["total"],
                         sps=statistics.median(a["sps"]), sps_min=min(a["sps"]), sps_max=max(a["sps"]),
                         psps=statistics.median(a["psps"]), iters=statistics.median(a["iters"]),
                         stages={k: statistics.median(v) for k, v in a["stages"].items()}))
        r = rows[-1]
        print(f"{lab + ': ' if lab else ''}n={n} {solver}: {r['material']} material / {r['total']} total particles, "
              f"{r['sps']:.1f} steps/s, {r['psps']:.3g} particle-steps/s")
    cmd = common.command_line()
    lead = ["executable"] if args.talus else []
    lines = [*common.stamp_lines(cmd),
             f"Build: Release (`scripts/build.sh`), OMP_NUM_THREADS={args.threads}. Each figure is the median of "
             f"{args.runs} runs of {args.steps} steps (no VTK output; the first step includes set-up)"
             + (", the executables' runs interleaved" if args.talus else "") + ". Particle-steps count material "
             "particles; the total (with dummy wall particles) is given beside them.",
             "" if not args.talus else "Executables: " + "; ".join(f"{lab} = `{exe}`" for lab, exe in exes) + ".",
             "",
             "| " + " | ".join(lead + ["material (total) particles", "solver", "steps/s (min–max)",
                                      "particle-steps/s", "mean PPE iterations"]) + " |",
             "|" + "---|" * (len(lead) + 5)]
    for r in rows:
        cells = ([r["exe"]] if args.talus else []) + [
            f"{r['material']} ({r['total']})", r["solver"], f"{r['sps']:.1f} ({r['sps_min']:.1f}–{r['sps_max']:.1f})",
            f"{r['psps']:.3g}", f"{r['iters']:.1f}"]
        lines.append("| " + " | ".join(cells) + " |")
    lines += ["", "Per-stage wall time per step (ms, median):", ""]
    lines += stage_table(rows, lead + ["particles", "solver"],
                         lambda r: ([r["exe"]] if args.talus else []) + [str(r["material"]), r["solver"]], 2)
    write_page(args, DAM_BREAK_DEFAULTS, "dam-break", "Benchmark: the dam break, steps per second", lines)


# ---------------------------------------------------------------------------------------------------------------------
# bench distributed
# ---------------------------------------------------------------------------------------------------------------------

def distributed_arguments(ap):
    d = DISTRIBUTED_DEFAULTS
    ap.add_argument("--runs", type=int, default=d["runs"])
    ap.add_argument("--steps", type=int, default=d["steps"], help="time steps per run (time.max_steps)")
    ap.add_argument("--resolution", type=int, default=d["resolution"],
                    help="particles across the column (256: 131,072 material particles at a = 1.999)")
    ap.add_argument("--layouts", default=d["layouts"], help="comma-separated PROCESSESxTHREADS")
    executable_and_page_arguments(ap)


def distributed_main(args, ap):
    exes = executables(args.talus, ap.error)
    layouts = []
    for text in args.layouts.split(","):
        p, sep, t = text.strip().partition("x")
        if not sep or not p.isdigit() or not t.isdigit():
            ap.error(f"--layouts {text}: expected PROCESSESxTHREADS, e.g. 2x1")
        layouts.append((int(p), int(t)))
    sets = [("scene.resolution", args.resolution), ("time.max_steps", args.steps), ("output.vtk", "false"),
            ("output.interval", 0), ("pressure_solver.type", "belos"), ("pressure_solver.preconditioner", "MueLu")]
    runs = {(lab, lay): [] for lab, _ in exes for lay in layouts}
    for _ in range(args.runs):
        for lab, exe in exes:
            for lay in layouts:
                s, wall = run_summary(exe, COLLAPSE_SCENE, sets, lay[1], lay[0])
                runs[(lab, lay)].append((wall, s))
                print(f"{lab + ': ' if lab else ''}{lay[0]} process(es) x {lay[1]} thread(s): {wall:.1f} s, "
                      f"{s['steps']} steps", flush=True)
    rows = []
    for (lab, lay), rs in runs.items():
        rs = sorted(rs, key=lambda r: r[0])
        wall, s = rs[len(rs) // 2]
        dist = s.get("distribution", {})
        ranks = dist.get("ranks", [])
        steps = max(s["steps"], 1)
        rows.append(dict(exe=lab, p=lay[0], t=lay[1], wall=wall, wmin=rs[0][0], wmax=rs[-1][0], steps=s["steps"],
                         total=s["particles"]["total"], ppe=s["pressure_solver"]["mean_iterations"],
                         visc=s.get("implicit_stress", {}).get("mean_iterations", 0.0),
                         ghosts=statistics.mean(r["mean_ghosts_per_owned"] for r in ranks) if ranks else 0.0,
                         kb=statistics.mean(r["ghost_refresh_bytes_received"] for r in ranks) / steps / 1e3
                         if ranks else 0.0,
                         refreshes=statistics.mean(r["ghost_refreshes"] for r in ranks) / steps if ranks else 0.0,
                         halo=max(r["wall_time"]["ghost_refresh"] for r in ranks) if ranks else 0.0,
                         gather=max(r["wall_time"]["gathered_view"] for r in ranks) if ranks else 0.0,
                         stages={k: v for k, v in s["wall_time"]["stages"].items()}))
    base = {r["exe"]: r["wall"] for r in rows if r["p"] == 1 and r["t"] == 1}
    cmd = common.command_line()
    lead = ["executable"] if args.talus else []
    lines = [*common.stamp_lines(cmd),
             f"Build: Release. Scene: examples/collapse/column_collapse.yaml at {args.resolution} across "
             f"(`pressure_solver: belos` + MueLu), {args.steps} steps from the gate's removal; wall time of the whole "
             f"`talus run` (set-up included), median of {args.runs} runs (min–max). Processes through `mpiexec -n P "
             "--oversubscribe`, OpenMP threads inside each.",
             "",
             "| " + " | ".join(lead + ["processes × threads", "particles", "wall [s] (min–max)", "speed-up vs 1 × 1",
                                      "PPE it.", "viscous it. (2 comp.)", "ghosts per owned", "ghost kB per step "
                                      "and process", "refreshes per step", "ghost refresh [s]", "gathered view [s]"])
             + " |", "|" + "---|" * (len(lead) + 11)]
    for r in rows:
        b = base.get(r["exe"])
        cells = ([r["exe"]] if args.talus else []) + [
            f"{r['p']} × {r['t']}", str(r["total"]), f"{r['wall']:.1f} ({r['wmin']:.1f}–{r['wmax']:.1f})",
            f"{b / r['wall']:.2f}" if b else "–", f"{r['ppe']:.2f}", f"{r['visc']:.2f}", f"{r['ghosts']:.4f}",
            f"{r['kb']:.0f}", f"{r['refreshes']:.1f}", f"{r['halo']:.2f}", f"{r['gather']:.2f}"]
        lines.append("| " + " | ".join(cells) + " |")
    lines += ["", "Per-stage wall time (s, the median run; rank 0's on several processes):", ""]
    lines += stage_table(rows, lead + ["processes × threads"],
                         lambda r: ([r["exe"]] if args.talus else []) + [f"{r['p']} × {r['t']}"], 1)
    write_page(args, DISTRIBUTED_DEFAULTS, "distributed", "Benchmark: strong scaling over MPI processes", lines)


SUBCOMMANDS = {
    "distributed": ("strong scaling of a 131k-particle collapse over MPI processes and threads",
                    distributed_arguments, distributed_main),
    "collapse": ("the flagship collapse to rest: wall time, median of several runs", collapse_arguments,
                 collapse_main),
    "dam-break": ("the dam break: steps per second for each pressure solver", dam_break_arguments, dam_break_main),
}
