"""The command line of talus_tools: `python3 -m talus_tools SUBCOMMAND ...` (or scripts/talus-tools)."""
import argparse
import sys

from . import __doc__ as PACKAGE_DOC
from . import bench, convergence, dam_break, ensemble, plots, reference, table2_resolution, validate

RAW = argparse.RawDescriptionHelpFormatter


def _reference_arguments(ap):
    ap.add_argument("--lube", type=float, metavar="A", help="print Lube et al.'s Δd/d_i at aspect ratio A and exit")


def _reference_main(args, ap):
    if args.lube is not None:
        print(f"{reference.lube_runout(args.lube):.6g}")
        return
    sys.stdout.write(reference.summary_text())


def _selftest_arguments(ap):
    ap.add_argument("-v", "--verbose", action="store_true")


def _selftest_main(args, ap):
    from . import selftest
    sys.exit(0 if selftest.run(verbosity=2 if args.verbose else 1) else 1)


# (name, help, description, add_arguments, main) of each subcommand; a dict in place of the functions is a group of
# sub-subcommands (bench, plot).
COMMANDS = [
    (validate.NAME, validate.HELP, validate.__doc__, validate.add_arguments, validate.main),
    (table2_resolution.NAME, table2_resolution.HELP, table2_resolution.__doc__, table2_resolution.add_arguments,
     table2_resolution.main),
    (ensemble.NAME, ensemble.HELP, ensemble.__doc__, ensemble.add_arguments, ensemble.main),
    (convergence.NAME, convergence.HELP, convergence.__doc__, convergence.add_arguments, convergence.main),
    ("bench", bench.HELP, bench.__doc__, {name: (h, bench.__doc__, add, main)
                                          for name, (h, add, main) in bench.SUBCOMMANDS.items()}, None),
    ("plot", "figures from finished runs: dam-break, bagnold, speed-error, runout", plots.__doc__, {
        "dam-break": ("dam-break fronts against Martin & Moyce (1952) and Koshizuka & Oka (1996)", dam_break.__doc__,
                      dam_break.plot_arguments, dam_break.plot_main),
        "bagnold": ("the inclined μ(I) layer against the Bagnold profile", plots.BAGNOLD_DOC,
                    plots.bagnold_arguments, plots.bagnold_main),
        "speed-error": ("Table 1: wall time against the runout's error, at several resolutions",
                        plots.SPEED_ERROR_DOC, plots.speed_error_arguments, plots.speed_error_main),
        "runout": ("Table 1 runouts of several validate runs against Lube et al. (2005)", plots.RUNOUT_DOC,
                   plots.runout_arguments, plots.runout_main),
    }, None),
    ("dam-break-delay", "is the dam-break front's lead over the experiments a speed or a delay?",
     dam_break.DELAY_DOC, dam_break.delay_arguments, dam_break.delay_main),
    ("reference", "print the reference data and laws with their literature sources", reference.__doc__,
     _reference_arguments, _reference_main),
    ("selftest", "check the reference laws, the page routing and every subcommand's --help", None,
     _selftest_arguments, _selftest_main),
]


def _add(sub, name, help_, description, add_arguments, main):
    p = sub.add_parser(name, help=help_, description=description or help_, formatter_class=RAW)
    add_arguments(p)
    p.set_defaults(func=main, parser=p)
    return p


def build_parser():
    ap = argparse.ArgumentParser(prog="talus-tools", description=PACKAGE_DOC, formatter_class=RAW)
    sub = ap.add_subparsers(dest="command", required=True, metavar="SUBCOMMAND")
    for name, help_, description, add_arguments, main in COMMANDS:
        if isinstance(add_arguments, dict):
            group = sub.add_parser(name, help=help_, description=description, formatter_class=RAW)
            inner = group.add_subparsers(dest="what", required=True, metavar="WHAT")
            for what, (h, doc, add, fn) in add_arguments.items():
                _add(inner, what, h, doc, add, fn)
        else:
            _add(sub, name, help_, description, add_arguments, main)
    return ap


def subcommand_paths():
    """Every runnable subcommand as its argv prefix, e.g. ['validate'], ['bench', 'collapse']."""
    out = []
    for name, _, _, add_arguments, _ in COMMANDS:
        if isinstance(add_arguments, dict):
            out += [[name, what] for what in add_arguments]
        else:
            out.append([name])
    return out


def main(argv=None):
    ap = build_parser()
    args = ap.parse_args(argv)
    args.func(args, args.parser)


if __name__ == "__main__":
    main()
