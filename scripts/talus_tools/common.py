"""What every subcommand shares: the tree's paths, the talus executable, the machine / date / commit stamp of pages and
figures, where a page goes (docs/ or results/pages/), matplotlib, and running `talus run`.

Pages and figures record the command that made them, the machine and the date (and the Talus commit). A run at the
defaults of its subcommand writes the committed page in docs/; a run with a --tag, a --set or another variant writes
to the ignored results/pages/, so that it never replaces what docs/ shows.
"""
import concurrent.futures
import datetime
import json
import os
import pathlib
import platform
import shlex
import subprocess
import sys
import textwrap

SCRIPTS = pathlib.Path(__file__).resolve().parent.parent
ROOT = SCRIPTS.parent
DOCS = ROOT / "docs"
RESULTS = ROOT / "results"
PAGES = RESULTS / "pages"          # pages and figures of tagged or variant runs (ignored by git)
VALIDATION_RUNS = RESULTS / "validation"
EXAMPLES = ROOT / "examples"
DEBIAN_PYTHON = "/usr/bin/python3"
WRAPPER = "scripts/talus-tools"    # how the pages spell the command (from the repository root)


def talus_exe():
    """The talus executable: $TALUS_EXE, else build/bin/talus of this tree."""
    return pathlib.Path(os.environ.get("TALUS_EXE", ROOT / "build" / "bin" / "talus"))


def machine():
    """Host, CPU model (from /proc/cpuinfo), core count and platform string."""
    cpu = platform.processor() or platform.machine() or "unknown"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return f"{platform.node()}, {cpu}, {os.cpu_count()} cores, {platform.platform()}"


def commit():
    """The short hash of the tree's HEAD ('unknown' outside git)."""
    try:
        out = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"], capture_output=True,
                             text=True).stdout.strip()
        return out or "unknown"
    except OSError:
        return "unknown"


def today():
    return datetime.date.today().isoformat()


def now():
    return datetime.datetime.now().astimezone().strftime("%Y-%m-%d %H:%M %Z")


def command_line(argv=None):
    """The command as the pages record it: `scripts/talus-tools SUBCOMMAND ...` with this run's arguments."""
    return " ".join([WRAPPER] + [shlex.quote(a) for a in (sys.argv[1:] if argv is None else argv)])


def stamp_lines(command):
    """The two header lines of a Markdown page: its command, and machine, date and commit."""
    return [f"Command: `{command}`  ", f"Machine: {machine()}; date {today()}; Talus commit {commit()}.", ""]


# ---------------------------------------------------------------------------------------------------------------------
# Where pages go
# ---------------------------------------------------------------------------------------------------------------------

def page_dir(committed):
    """docs/ for the committed page of a run at its subcommand's defaults, results/pages/ for every other run."""
    return DOCS if committed else PAGES


def page_path(name, committed, out=None):
    """The path of a page or figure NAME, its folder created: `out` when given, else docs/NAME or
    results/pages/NAME."""
    p = pathlib.Path(out) if out else page_dir(committed) / name
    p.parent.mkdir(parents=True, exist_ok=True)
    return p


def write_block(page, block, lines, title):
    """Write `lines` into the Markdown page between the markers of `block`, replacing what is between them, or
    append the block at the end when the page has no such markers (creating the page with `title`). The rest of the
    page — hand-written text, other blocks — is left as it is, so a generated part can sit in a written page."""
    begin, end = f"<!-- talus-tools {block} -->", f"<!-- /talus-tools {block} -->"
    page.parent.mkdir(parents=True, exist_ok=True)
    text = page.read_text() if page.exists() else f"# {title}\n"
    body = "\n".join([begin] + lines + [end])
    i, j = text.find(begin), text.find(end)
    if i >= 0 and j > i:
        text = text[:i] + body + text[j + len(end):]
    else:
        text = text.rstrip("\n") + "\n\n" + body + "\n"
    page.write_text(text)


def demote(lines, levels=1):
    """Markdown lines with every heading `levels` levels lower (for a generated part placed inside a written page)."""
    return ["#" * levels + x if x.startswith("#") else x for x in lines]


# ---------------------------------------------------------------------------------------------------------------------
# matplotlib (Agg), Debian's python3-matplotlib, installed when missing
# ---------------------------------------------------------------------------------------------------------------------

def pyplot():
    """matplotlib.pyplot with the Agg backend. When the running interpreter lacks matplotlib, the command is
    re-executed with Debian's /usr/bin/python3 if that has it; else `scripts/install-deps.sh --docs` installs Debian's
    python3-matplotlib (apt-get, as root or through sudo) and the command is re-executed once. Never pip."""
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        return plt
    except ImportError:
        pass
    argv = ["-m", "talus_tools"] + sys.argv[1:]
    env = dict(os.environ, PYTHONPATH=str(SCRIPTS) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    has = lambda exe: subprocess.run([exe, "-c", "import matplotlib"], capture_output=True).returncode == 0
    if sys.executable != DEBIAN_PYTHON and os.path.exists(DEBIAN_PYTHON) and has(DEBIAN_PYTHON):
        os.execve(DEBIAN_PYTHON, [DEBIAN_PYTHON] + argv, env)
    if os.environ.get("TALUS_TOOLS_DEPS_INSTALLED"):
        sys.exit("matplotlib is still missing after scripts/install-deps.sh --docs; install python3-matplotlib")
    print("matplotlib missing: running scripts/install-deps.sh --docs (Debian's python3-matplotlib)", file=sys.stderr)
    if subprocess.run(["bash", str(SCRIPTS / "install-deps.sh"), "--docs"]).returncode != 0:
        sys.exit("scripts/install-deps.sh --docs failed; install python3-matplotlib and run again")
    env["TALUS_TOOLS_DEPS_INSTALLED"] = "1"
    exe = DEBIAN_PYTHON if os.path.exists(DEBIAN_PYTHON) else sys.executable
    os.execve(exe, [exe] + argv, env)


def footer(fig, command, bottom=0.22, width=150):
    """Write the command that made the figure, the machine, the date and the commit under it (the command wrapped at
    `width` characters) and make room for them."""
    text = (textwrap.fill(command, width, subsequent_indent="  ") + f"\n{machine()}\n{now()}, Talus commit {commit()}")
    fig.text(0.01, 0.005, text, fontsize=6, family="monospace", va="bottom")
    fig.subplots_adjust(bottom=bottom)


def stamp(fig, command):
    """Grey lines under a figure drawn with tight_layout: command, host, date, commit, wrapped to the figure's width.
    Returns the fraction of the figure's height they take: pass it as tight_layout(rect=(0, bottom, 1, 1))."""
    width, height = fig.get_size_inches()
    text = textwrap.fill(f"{command} — {platform.node()} — {today()} — commit {commit()}", int(width * 22),
                         subsequent_indent="  ")
    fig.text(0.01, 0.005, text, fontsize=5.5, color="gray", va="bottom")
    return (text.count("\n") + 1) * 0.095 / height + 0.01


# ---------------------------------------------------------------------------------------------------------------------
# Options of `talus run`
# ---------------------------------------------------------------------------------------------------------------------

# Keys that moved when schemes, shifting and body forces became modules: old key -> new spelling. The scripts pass
# only the new spellings; a --set with an old key is passed on unchanged (the executable decides), with a note.
RENAMED_KEYS = {
    "stress.pressure_iterations": "scheme.type=isph_coupled + scheme.iterations=N",
    "stress.pressure_anderson_depth": "scheme.anderson_depth",
    "stress.pressure_iteration_form": "scheme.form",
    "stress.pressure_iteration_viscous_term": "scheme.viscous_term",
    "stress.pressure_iteration_tolerance": "scheme.tolerance",
    "shifting.enabled": "shifting.type=none (for false)",
    "shifting.model": "shifting.type",
    "stress.side_wall_width": "body_force.type=side_wall_friction + body_force.width",
    "stress.side_wall_friction_angle": "body_force.type=side_wall_friction + body_force.friction_angle",
}
REMOVED_VALUES = {("projection.source", "density_invariant"): "projection.source: density_invariant was removed"}


def parse_sets(items, error):
    """{KEY: VALUE} of repeated --set KEY=VALUE options, in order; `error(message)` on a malformed one. Old keys of
    the redesign get a note on stderr."""
    sets = {}
    for kv in items:
        k, sep, v = kv.partition("=")
        if not sep or not k:
            error(f"--set {kv}: expected KEY=VALUE")
        if k in RENAMED_KEYS:
            print(f"note: --set {k} is an old key; after the core redesign it is {RENAMED_KEYS[k]}", file=sys.stderr)
        if (k, v) in REMOVED_VALUES:
            print(f"note: {REMOVED_VALUES[(k, v)]}", file=sys.stderr)
        sets[k] = v
    return sets


def variant_options(sets, tag, page):
    """The tail of a page's command: its --set options, --tag and --page (for a variant written into docs/)."""
    parts = []
    for k, v in sets.items():
        parts += ["--set", f"{k}={v}"]
    if tag:
        parts += ["--tag", tag]
    if page:
        parts.append("--page")
    return parts


def talus_command(scene, out, sets, flags=("--plain", "--overwrite")):
    """The `talus run SCENE --output OUT --set K=V ...` argument list."""
    cmd = [str(talus_exe()), "run", str(scene), *flags, "--output", str(out)]
    for k, v in sets.items():
        cmd += ["--set", f"{k}={v}"]
    return cmd


def run_talus(cmd, threads=1, log=None):
    """Run a talus command with OMP_NUM_THREADS=threads, its output to `log` (a path; its first line the command as
    a shell line) or discarded; the return code."""
    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    if log is None:
        return subprocess.run(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL).returncode
    pathlib.Path(log).parent.mkdir(parents=True, exist_ok=True)
    with open(log, "w") as f:
        f.write(f"$ OMP_NUM_THREADS={threads} {shlex.join(str(c) for c in cmd)}\n")
        f.flush()
        return subprocess.run(cmd, env=env, stdout=f, stderr=subprocess.STDOUT).returncode


def load_summary(out):
    """OUT/summary.json of a run folder as a dict, or None when it is missing or unreadable."""
    try:
        return json.loads((pathlib.Path(out) / "summary.json").read_text())
    except (OSError, ValueError):
        return None


def run_case(cmd, out, log, threads=1, rerun=False, reuse=lambda summary: summary is not None):
    """Run the talus command `cmd`, whose output folder is `out`, with its output to `log`, unless `out` holds a
    summary.json that `reuse(summary)` accepts (default: any) and not `rerun`. Returns the run's summary (None when
    it wrote none)."""
    s = load_summary(out)
    if s is not None and reuse(s) and not rerun:
        return s
    run_talus(cmd, threads=threads, log=log)
    return load_summary(out)


def run_many(run, items, jobs):
    """[run(item) for item in items], `jobs` of them at once (threads, each waiting on its own talus process), in
    the order given: with jobs = 1 one after the other."""
    with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, jobs)) as ex:
        return list(ex.map(run, items))


def require_talus():
    exe = talus_exe()
    if not exe.exists():
        sys.exit(f"{exe}: no talus executable (build it with scripts/build.sh, or set TALUS_EXE)")
    return exe
