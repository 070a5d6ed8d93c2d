"""matplotlib.pyplot (Agg) for the scripts in scripts/: Debian's python3-matplotlib, installed when it is missing.

    from talus_pyplot import plt
    from talus_pyplot import footer   # command, machine and date under a figure

Order: the running interpreter's matplotlib; else Debian's /usr/bin/python3 if it has it (the script is re-executed
with it, e.g. from a pyenv python); else `scripts/install-deps.sh --docs` (apt-get, as root or through sudo) and the
script is re-executed once. Only Debian packages are installed, never pip.
"""
import datetime
import os
import pathlib
import subprocess
import sys
import textwrap

from talus_machine import machine

_DEBIAN = "/usr/bin/python3"
_INSTALL = pathlib.Path(__file__).resolve().parent / "install-deps.sh"


def _pyplot():
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        return plt
    except ImportError:
        pass
    has = lambda exe: subprocess.run([exe, "-c", "import matplotlib"], capture_output=True).returncode == 0
    if sys.executable != _DEBIAN and os.path.exists(_DEBIAN) and has(_DEBIAN):
        os.execv(_DEBIAN, [_DEBIAN] + sys.argv)
    if os.environ.get("TALUS_PYPLOT_INSTALLED"):
        sys.exit("matplotlib is still missing after scripts/install-deps.sh --docs; install python3-matplotlib")
    print("matplotlib missing: running scripts/install-deps.sh --docs (Debian's python3-matplotlib)", file=sys.stderr)
    if subprocess.run(["bash", str(_INSTALL), "--docs"]).returncode != 0:
        sys.exit("scripts/install-deps.sh --docs failed; install python3-matplotlib and run again")
    os.environ["TALUS_PYPLOT_INSTALLED"] = "1"
    exe = _DEBIAN if os.path.exists(_DEBIAN) else sys.executable
    os.execv(exe, [exe] + sys.argv)


plt = _pyplot()


def footer(fig, command=None, bottom=0.22, width=150):
    """Write the command that made the figure (default: this script's command line), the machine and the date
    under it (wrapped at `width` characters), and make room for them."""
    command = command or "/usr/bin/python3 " + " ".join(sys.argv)
    text = (textwrap.fill(command, width, subsequent_indent="  ") + f"\n{machine()}\n"
            f"{datetime.datetime.now().astimezone().strftime('%Y-%m-%d %H:%M %Z')}")
    fig.text(0.01, 0.005, text, fontsize=6, family="monospace", va="bottom")
    fig.subplots_adjust(bottom=bottom)
