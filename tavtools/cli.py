"""The `tav` command line: every parser and option of every sub-command, and main (fmpy's
command-line habits: argparse, sub-commands, a positional file, long options with dashes,
`--start-values NAME VALUE ...`; one clear line and a non-zero exit on any error).

What each command does is in tavtools.commands. Errors that a command raises are printed by
main as `tav COMMAND: error: ...` (exit 1); the argument errors of simulate, plot, sweep, info,
map and vh are one line too (exit 2), those of build, run and ssp argparse's usage and line.
"""

from __future__ import annotations

import argparse
import sys
from typing import Optional, Sequence

from . import interrupt
from .limits import LIMITS

#: set by _load() (the parsers name them): main imports them with the signal handlers in place
commands = DEFAULT_NATIVE_SSP = DEFAULT_NATIVE_TAV = DEFAULT_PROPULSION = DEFAULT_SSP = None
DEFAULT_TAV = EXPERIMENT = None

#: the co-simulation masters of `tav ssp run`
IMPORTERS = ("libcosim", "fmpy")


class _Version(argparse.Action):
    """--version: the version of tavmodel (imported only when asked: `tav ssp run` must not
    import tavmodel, see tavtools.ssp)."""

    def __init__(
        self,
        option_strings,
        dest=argparse.SUPPRESS,
        default=argparse.SUPPRESS,
        help="show the version and exit",
    ):
        super().__init__(option_strings, dest=dest, default=default, nargs=0, help=help)

    def __call__(self, parser, namespace, values, option_string=None):
        import tavmodel

        print(f"{parser.prog} {tavmodel.__version__}")
        parser.exit()


def _one_line_errors(p: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Argument errors of this sub-parser as one line (argparse prints usage first)."""

    def error(message):
        print(f"{p.prog}: error: {message}", file=sys.stderr)
        sys.exit(2)

    p.error = error
    return p


def _limit_flag(p: argparse.ArgumentParser, names: Sequence[str]) -> None:
    """--limit, listing the bounds this command checks (tavtools.limits)."""
    shown = ", ".join(f"{n} ({LIMITS[n].default:g})" for n in names)
    p.add_argument(
        "--limit",
        action="append",
        metavar="NAME=VALUE",
        default=[],
        help=f"raise a bound (repeatable); this command checks: {shown}; see "
        f"docs/untrusted-input.md",
    )


def _progress_flags(p: argparse.ArgumentParser) -> None:
    g = p.add_mutually_exclusive_group()
    g.add_argument(
        "--progress",
        dest="progress",
        action="store_const",
        const=True,
        default=None,
        help="always show a progress bar (default: on long runs, on a terminal)",
    )
    g.add_argument("--no-progress", dest="progress", action="store_const", const=False)


def _master_flag(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--master",
        choices=("c", "fmpy"),
        default="c",
        help="what steps the FMU: c, the compiled master loop (default; fmpy's loop in C, the "
        "same rows bit for bit) or fmpy, fmpy's own simulate_fmu loop",
    )


def _mission_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("mission", nargs="?", help="mission file (TOML); flags override it")
    p.add_argument(
        "--fmu",
        default=str(commands.DEFAULT_FMU),
        help="the FMU (default build/TAV.fmu, built if missing)",
    )
    p.add_argument("--planet", help="0 (non-dimensional), Earth, Mars, Venus or Titan")
    p.add_argument(
        "--dynamics",
        # a literal: the ssp run path must not import tavmodel (an FMU's bundled copy would
        # meet this one in the shared module cache); tests/tools/test_cli.py checks it against codes
        help="1, 2, 3, 4 or 5 (the FMU's dynamics parameter; 4 and 5 in planet mode only, "
        "with --start-values rotation R atmosphere A; 5 also latitude_0, longitude_0, "
        "heading_0, gravity and the bank angle input sigma)",
    )
    p.add_argument("--stop-time", help="stop time (s in planet mode, tau when planet = 0)")
    p.add_argument("--output-interval", help="communication step and output interval")
    p.add_argument(
        "--start-values",
        nargs="+",
        metavar="NAME VALUE",
        default=[],
        help="FMU parameters: name value pairs (like fmpy simulate)",
    )
    p.add_argument("--eta", help="hold the thrust-to-weight input eta over the whole flight")
    p.add_argument("--Lambda", help="hold the lift-to-drag input Lambda over the whole flight")
    p.add_argument(
        "--sigma", help="hold the bank angle input sigma [rad] over the whole flight (dynamics 5)"
    )


def _build_parser(sub) -> None:
    b = sub.add_parser("build", help="build the TAV FMU (build/TAV.fmu)")
    b.add_argument(
        "--output",
        "-o",
        default=None,
        help="FMU file to write (default build/TAV.fmu, with --fmi3 build/fmi3/TAV.fmu)",
    )
    b.add_argument(
        "--fmi3",
        action="store_true",
        help="build the FMI 3.0 Co-Simulation FMU instead of the FMI 2.0 one",
    )
    b.add_argument(
        "--native",
        action="store_true",
        help="build the native C FMU (Co-Simulation and Model Exchange; "
        "build/native/TAV.fmu, with --fmi3 build/native/fmi3/TAV.fmu) for Linux, Windows and "
        "macOS, cross-compiled by zig cc",
    )
    b.add_argument(
        "--platforms",
        nargs="+",
        metavar="PLATFORM",
        default=None,
        help="with --native: build only these (default all: x86_64-linux, aarch64-linux "
        "(FMI 3.0 only), x86_64-windows, x86_64-darwin, aarch64-darwin)",
    )
    b.set_defaults(func=_build)


def _build(args) -> None:
    """tav build; --native: tavtools.build_native (docs/native.md)."""
    if args.native:
        from .build_native import tav_build_native

        return tav_build_native(args)
    if args.platforms is not None:
        raise ValueError(
            "--platforms needs --native (the pythonfmu FMUs are built for this machine only)"
        )
    return commands.tav_build(args)


def _run_parser(sub) -> None:
    r = sub.add_parser(
        "run",
        help="build the FMU if needed and fly the default Earth "
        "boost-glide mission; writes a CSV and a PNG plot",
    )
    r.add_argument("--fmu", default=str(commands.DEFAULT_FMU))
    r.add_argument("--rebuild", action="store_true", help="rebuild the FMU first")
    r.add_argument("--output-dir", default="results")
    _master_flag(r)
    _limit_flag(r, ["unpacked_mb", "entries", "ratio"])
    r.set_defaults(func=commands.tav_run)


def _ssp_parser(sub) -> None:
    p = sub.add_parser(
        "ssp",
        help="system co-simulation: build and run the BoostGlide "
        "SSP package (TAV.fmu + Propulsion.fmu)",
    )
    ssp = p.add_subparsers(dest="ssp_command", required=True)
    b = ssp.add_parser("build", help=f"write {DEFAULT_SSP} (builds the FMUs if missing)")
    b.add_argument(
        "--output",
        "-o",
        default=None,
        help=f"SSP file to write (default {DEFAULT_SSP}, with --native {DEFAULT_NATIVE_SSP})",
    )
    b.add_argument(
        "--tav",
        default=None,
        help=f"TAV.fmu to pack (built if missing; default {DEFAULT_TAV}, with --native "
        f"{DEFAULT_NATIVE_TAV})",
    )
    b.add_argument(
        "--native",
        action="store_true",
        help="pack the native C TAV.fmu (built with `tav build --native` if missing): "
        "the package then needs Python only for Propulsion.fmu",
    )
    b.add_argument(
        "--propulsion",
        default=str(DEFAULT_PROPULSION),
        help="Propulsion.fmu to pack (built if missing)",
    )
    b.add_argument("--rebuild", action="store_true", help="rebuild both FMUs first")
    b.add_argument(
        "--set",
        action="append",
        metavar="COMPONENT.NAME=VALUE",
        help="override a parameter value of the .ssv files (repeatable), e.g. "
        "--set Propulsion.t_cutoff=5",
    )
    b.add_argument(
        "--stop-time",
        type=float,
        help=f"DefaultExperiment stopTime (default {EXPERIMENT['stopTime']})",
    )
    b.add_argument(
        "--step-size",
        type=float,
        help=f"the OSP FixedStepAlgorithm baseStepSize (default {EXPERIMENT['stepSize']})",
    )
    _limit_flag(b, ["unpacked_mb", "entries", "ratio"])
    b.set_defaults(func=commands.tav_ssp_build)
    r = ssp.add_parser("run", help="run an SSP package; writes DIR/<name>_<importer>.csv and .png")
    r.add_argument("ssp", metavar="FILE.ssp", help="SSP 1.0 package, e.g. build/BoostGlide.ssp")
    r.add_argument(
        "--importer",
        choices=IMPORTERS,
        default=None,
        help="co-simulation master: OSP libcosim (libcosimpy, run in a child "
        "process) or fmpy's SSP module (default: libcosim where libcosimpy is installed, "
        "else fmpy)",
    )
    r.add_argument(
        "--output-dir",
        default="results",
        help="where <name>_<importer>.csv and .png go (default: results)",
    )
    r.add_argument("--stop-time", type=float, help="default: the SSD's DefaultExperiment")
    r.add_argument(
        "--step-size", type=float, help="default: the SSD's osp:FixedStepAlgorithm baseStepSize"
    )
    _progress_flags(r)
    _limit_flag(r, ["steps", "unpacked_mb", "entries", "ratio"])
    r.set_defaults(func=commands.tav_ssp_run)


def _simulate_parser(sub) -> None:
    s = _one_line_errors(
        sub.add_parser(
            "simulate", help="run a mission (TOML file and/or flags) through the FMU; CSV out"
        )
    )
    _mission_arguments(s)
    s.add_argument("-o", "--output-file", help="CSV to write (default results/<mission>.csv)")
    s.add_argument("--plot", metavar="PNG", help="also write the trajectory plot")
    s.add_argument("--x", choices=("tau", "t"), default="tau", help="plot against tau or t")
    _master_flag(s)
    _progress_flags(s)
    _limit_flag(s, ["rows", "title", "input_mb", "unpacked_mb", "entries", "ratio"])
    s.set_defaults(func=commands.tav_simulate)


def _plot_parser(sub) -> None:
    p = _one_line_errors(
        sub.add_parser("plot", help="plot trajectories from CSV tables, or the upsilon-mu corridor")
    )
    p.add_argument(
        "tables", nargs="*", help="CSV tables from tav simulate or tav sweep --trajectories"
    )
    p.add_argument("--kind", choices=("trajectory", "corridor"), default="trajectory")
    p.add_argument("-o", "--output", help="PNG to write (default: beside the first table)")
    p.add_argument("--x", choices=("tau", "t"), default="tau", help="trajectory time axis")
    p.add_argument(
        "--planets",
        nargs="+",
        default=["Earth", "Mars", "Venus", "Titan"],
        help="corridor: planets overlaid",
    )
    p.add_argument(
        "--Lambda",
        nargs="+",
        type=float,
        default=[1.0, 2.0, 4.0, 8.0],
        help="corridor: L/D of the equilibrium lines V.8",
    )
    p.add_argument("--title")
    _limit_flag(p, ["rows", "title", "input_mb"])
    p.set_defaults(func=commands.tav_plot)


def _sweep_parser(sub) -> None:
    w = _one_line_errors(
        sub.add_parser("sweep", help="many missions in parallel on Dask; one summary table")
    )
    _mission_arguments(w)
    w.add_argument(
        "--grid",
        action="append",
        metavar="NAME=V1,V2,...",
        help="values of a mission key, FMU parameter or input (repeatable; adds to or "
        "replaces the file's [sweep])",
    )
    w.add_argument(
        "--mode",
        choices=("product", "zip"),
        help="combine the lists (default product, or the file's)",
    )
    w.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="a Dask scheduler, e.g. tcp://host:8786 (default: local cluster)",
    )
    w.add_argument(
        "--scheduler-timeout",
        type=float,
        default=10.0,
        metavar="SECONDS",
        help="how long to wait for --scheduler (default 10)",
    )
    w.add_argument(
        "--workers",
        type=int,
        default=2,
        help="local cluster processes (default 2; at most the limit workers, the machine's cores)",
    )
    w.add_argument("--serial", action="store_true", help="no Dask: run the points one by one")
    w.add_argument("-o", "--output-file", help="summary CSV (default results/<mission>_sweep.csv)")
    w.add_argument(
        "--resume",
        metavar="CSV",
        help="a partial summary of this sweep (Ctrl-C): fly only the points it lacks; the "
        "finished rows are kept unchanged (it may be the -o table itself, then completed)",
    )
    w.add_argument("--trajectories", metavar="CSV", help="also write every point's trajectory")
    w.add_argument(
        "--every",
        type=int,
        default=1,
        metavar="K",
        help="--trajectories: every K-th row of each point, and its last (default 1: all)",
    )
    w.add_argument(
        "--plot",
        metavar="PNG",
        help="the trade space: --color over the swept axes (contours for two, a line for one, "
        "panels for a third), refused points marked",
    )
    w.add_argument(
        "--color",
        metavar="COLUMN",
        help="--plot: the summary column shown (default D_end, Delta_end at planet 0)",
    )
    w.add_argument(
        "--plot-trajectories",
        type=int,
        default=0,
        metavar="N",
        help="--plot: also draw N trajectories spread over the grid in the upsilon-mu "
        "corridor, in <PNG stem>_corridor<suffix>",
    )
    w.add_argument(
        "--Lambda-lines",
        nargs="+",
        type=float,
        default=[1.0, 2.0, 4.0, 8.0],
        help="corridor: L/D of the equilibrium lines V.8",
    )
    w.add_argument("--title")
    _master_flag(w)
    _progress_flags(w)
    _limit_flag(
        w, ["points", "workers", "rows", "title", "input_mb", "unpacked_mb", "entries", "ratio"]
    )
    w.set_defaults(func=commands.tav_sweep)


def _montecarlo_parser(sub) -> None:
    m = _one_line_errors(
        sub.add_parser(
            "montecarlo",
            help="N dispersed copies of a mission ([dispersions]); statistics and footprint",
        )
    )
    _mission_arguments(m)
    m.add_argument(
        "-n", "--samples", type=int, default=1000, help="dispersed samples N (default 1000)"
    )
    m.add_argument(
        "--seed",
        type=int,
        default=0,
        help="the seed: sample i depends on it and i only (default 0)",
    )
    m.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="a Dask scheduler, e.g. tcp://host:8786 (default: local cluster)",
    )
    m.add_argument("--scheduler-timeout", type=float, default=10.0, metavar="SECONDS")
    m.add_argument("--workers", type=int, default=2, help="local cluster processes (default 2)")
    m.add_argument("--serial", action="store_true", help="no Dask: fly the samples one by one")
    m.add_argument(
        "-o", "--output-file", help="per-sample CSV (default results/<mission>_montecarlo.csv)"
    )
    m.add_argument("--stats", metavar="CSV", help="the statistics table (also printed)")
    m.add_argument(
        "--resume",
        metavar="CSV",
        help="a partial per-sample table of this set (Ctrl-C): fly only the samples it lacks",
    )
    m.add_argument(
        "--plot", metavar="PNG", help="histograms with the percentiles and the footprint"
    )
    m.add_argument(
        "--footprint",
        nargs=2,
        metavar=("X", "Y"),
        default=["t_end", "D_end"],
        help="--plot: the footprint's columns (default t_end D_end)",
    )
    m.add_argument("--title")
    _master_flag(m)
    _progress_flags(m)
    _limit_flag(
        m, ["points", "workers", "rows", "title", "input_mb", "unpacked_mb", "entries", "ratio"]
    )
    m.set_defaults(func=commands.tav_montecarlo)


def _info_parser(sub) -> None:
    i = _one_line_errors(sub.add_parser("info", help="the FMU's model info, variables and limits"))
    i.add_argument("fmu", nargs="?", default=str(commands.DEFAULT_FMU))
    i.add_argument(
        "--causality",
        nargs="+",
        choices=("input", "output", "parameter", "calculatedParameter", "local", "independent"),
        help="only these variables",
    )
    _limit_flag(i, ["unpacked_mb", "entries", "ratio"])
    i.set_defaults(func=commands.tav_info)


def _map_parser(sub) -> None:
    m = _one_line_errors(
        sub.add_parser(
            "map", help="closed-form maps over (planet, Lambda, eta, upsilon_0): table and contours"
        )
    )
    m.add_argument("--planet", nargs="+", help="Earth, Mars, Venus, Titan (default Earth)")
    m.add_argument("--upsilon-o", nargs="+", help="non-dimensional bodies by upsilon_o")
    m.add_argument("--Lambda", default="1:10:46", help="L/D values: start:stop:count or a,b,c")
    m.add_argument("--eta", default="0", help="thrust-to-weight values")
    m.add_argument("--upsilon-0", default="1:19:91", help="initial upsilon values")
    m.add_argument(
        "--theta-limit",
        type=float,
        default=0.1,
        help="|theta| [rad] beyond which the closed forms' theta neglected beside 1/Lambda "
        "(VI.1) is hatched as doubtful (default 0.1; the FMU's small-angle note, sin theta = "
        "theta, is another assumption, at 0.2)",
    )
    m.add_argument(
        "--upsilon-limit",
        type=float,
        default=3.0,
        help="upsilon below which equilibrium is doubtful",
    )
    m.add_argument("--i-sp", type=float, help="non-dimensional I_sp: theta from V.11, not V.14")
    m.add_argument("-o", "--output-file", help="table: .csv (or .parquet with pyarrow)")
    m.add_argument("--plot", metavar="PNG", help="contour plot")
    m.add_argument(
        "--quantity",
        help="what to contour (default: glide range, or distance to orbit when eta > 0)",
    )
    m.add_argument("--x", default="upsilon_0", choices=("Lambda", "eta", "upsilon_0"))
    m.add_argument("--y", default="Lambda", choices=("Lambda", "eta", "upsilon_0"))
    m.add_argument("--title")
    _limit_flag(m, ["cells", "title"])
    m.set_defaults(func=commands.tav_map)


def _vh_parser(sub) -> None:
    v = _one_line_errors(
        sub.add_parser(
            "vh",
            help="assumption III.12: d ln V_H/d tau beside d ln V/d tau along an Earth "
            "trajectory (US 1976)",
        )
    )
    _mission_arguments(v)
    v.add_argument("--threshold", type=float, default=0.1, help="ratio above which it fails")
    v.add_argument(
        "--altitude",
        choices=("geometric", "pressure"),
        default="geometric",
        help="evaluate US 1976 at the FMU's h, or at the altitude of its pressure",
    )
    v.add_argument("-o", "--output-file", help="CSV (default results/<mission>_vh.csv)")
    v.add_argument("--plot", metavar="PNG")
    v.add_argument("--title")
    _progress_flags(v)
    _limit_flag(v, ["rows", "title", "input_mb", "unpacked_mb", "entries", "ratio"])
    v.set_defaults(func=commands.tav_vh)


def _fidelity_parser(sub) -> None:
    f = _one_line_errors(
        sub.add_parser(
            "fidelity",
            help="fly a planet-mode mission at every level (1-3, and 4 with each "
            "rotation and atmosphere) and tabulate what each level's assumptions "
            "cost (docs/fidelity.md)",
        )
    )
    f.add_argument("mission", help="mission file (TOML), planet mode")
    f.add_argument(
        "-o", "--output-file", help="CSV to write (default results/<mission>_fidelity.csv)"
    )
    f.add_argument("--plot", metavar="PNG", help="also write the figure")
    f.add_argument("--title")
    _limit_flag(f, ["rows", "title", "input_mb"])
    f.set_defaults(func=commands.tav_fidelity)


def _load() -> None:
    """Import what the parsers name: tavtools.commands (numpy with it, a quarter of a second)
    and the package's defaults."""
    global commands, DEFAULT_NATIVE_SSP, DEFAULT_NATIVE_TAV, DEFAULT_PROPULSION, DEFAULT_SSP
    global DEFAULT_TAV, EXPERIMENT
    from . import commands
    from .ssp.writer import (
        DEFAULT_NATIVE_SSP,
        DEFAULT_NATIVE_TAV,
        DEFAULT_PROPULSION,
        DEFAULT_SSP,
        DEFAULT_TAV,
        EXPERIMENT,
    )


def parser() -> argparse.ArgumentParser:
    """The parser of the `tav` command: its sub-commands in the order `tav --help` lists them."""
    _load()
    p = argparse.ArgumentParser(prog="tav", description="Trans-atmospheric vehicle model tools")
    p.add_argument("--version", action=_Version)
    sub = p.add_subparsers(dest="command", required=True)
    for add in (
        _build_parser,
        _run_parser,
        _ssp_parser,
        _simulate_parser,
        _plot_parser,
        _sweep_parser,
        _montecarlo_parser,
        _info_parser,
        _map_parser,
        _vh_parser,
        _fidelity_parser,
    ):
        add(sub)
    return p


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run one `tav` command line; returns the exit code (0, 1 for an error, 130 or 143 when
    interrupted by SIGINT or SIGTERM). The handlers are in place before the heavy imports."""
    with interrupt.handling():
        name = "tav"
        try:
            args = parser().parse_args(argv)
            name = f"tav {args.command}"
            args.func(args)
        except interrupt.Interrupted as e:  # what was finished is written; say so in one line
            print(f"{name}: interrupted", file=sys.stderr)
            return e.exit_code
        except KeyboardInterrupt:  # code that installed its own SIGINT handler
            print(f"{name}: interrupted", file=sys.stderr)
            return 130
        except Exception as e:  # one clear line, no traceback, for the user
            print(f"{name}: error: {' '.join(str(e).split())}", file=sys.stderr)
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
