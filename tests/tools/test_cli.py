"""The `tav` command line itself: its sub-commands, --version, `tav info`, one-line argument
errors, and the rules the layout keeps (every parser in tavtools/cli.py; `tav ssp run` never
imports tavmodel, whose copy inside TAV.fmu must be the one an in-process FMU uses)."""

import re
import subprocess
import sys

import pytest

import tavmodel
from tools_harness import ROOT, one_line_error, tav, tav_main

COMMANDS = [
    "build",
    "run",
    "ssp",
    "simulate",
    "plot",
    "sweep",
    "montecarlo",
    "info",
    "map",
    "vh",
    "fidelity",
]


def test_version_is_tavmodels(tmp_path):
    p = tav("--version", cwd=tmp_path)
    assert p.returncode == 0 and p.stdout == f"tav {tavmodel.__version__}\n"
    from importlib.metadata import version

    assert version("tavmodel") == tavmodel.__version__  # the installed package says the same


def test_every_command_has_help(capsys):
    for args in [[]] + [[c] for c in COMMANDS] + [["ssp", "build"], ["ssp", "run"]]:
        with pytest.raises(SystemExit) as exit_:
            tav_main(*args, "--help")
        out = capsys.readouterr().out
        usage = " ".join(["usage: tav", *args])
        assert exit_.value.code == 0 and out.startswith(usage), args
        if not args:
            assert re.search(r"\{([a-z,]+)\}", out).group(1).split(",") == COMMANDS


def test_the_dynamics_help_names_every_level_of_tavmodel(capsys):
    """--dynamics' help is a literal (the CLI must not import tavmodel): it names each of
    tavmodel.codes.LEVELS, the last one as planet mode's only."""
    from tavmodel import codes

    with pytest.raises(SystemExit):
        tav_main("simulate", "--help")
    out = " ".join(capsys.readouterr().out.split())
    *first, last = codes.LEVELS
    assert f"--dynamics DYNAMICS {', '.join(map(str, first))} or {last} (" in out
    assert f"{codes.SPHERICAL} and {codes.SPHERICAL_3D} in planet mode only" in out


def test_argument_errors_are_one_line(tmp_path):
    """The trade-study commands print one line for a malformed command line, exit 2; a file
    that is not there is an error of the command, exit 1."""
    p = tav("plot", "--kind", "pie", cwd=tmp_path)
    assert p.returncode == 2
    one_line_error(p, "--kind", "'pie'", prefix="tav plot: error:")
    p = tav("info", tmp_path / "nope.fmu", cwd=tmp_path)
    assert p.returncode == 1
    one_line_error(p, "nope.fmu", "not found", prefix="tav info: error:")
    p = tav("bogus", cwd=tmp_path)
    assert p.returncode == 2 and "invalid choice: 'bogus'" in p.stderr


def test_info_lists_every_variable_with_its_limits(tav_fmu, capsys):
    from fmpy import read_model_description

    assert tav_main("info", tav_fmu) == 0
    out = capsys.readouterr().out
    assert "Co-Simulation" in out and "TAV" in out and "Default Experiment" in out
    rows = {
        line.split()[0]: line
        for line in out.splitlines()
        if line.startswith("  ") and len(line.split()) > 2
    }
    for v in read_model_description(str(tav_fmu)).modelVariables:
        assert v.name in rows, v.name
        assert v.causality in rows[v.name]
    assert "0.0" in rows["Lambda"] and "100.0" in rows["Lambda"] and "input" in rows["Lambda"]
    assert "kg/m2" in rows["ballistic_coefficient"]
    assert tav_main("info", tav_fmu, "--causality", "input") == 0
    out = capsys.readouterr().out
    assert "Lambda" in out and "upsilon_0" not in out


def test_every_parser_is_in_the_cli_module():
    offenders = [
        f"{path.relative_to(ROOT)}:{n}"
        for path in sorted((ROOT / "tavtools").rglob("*.py"))
        if path.name != "cli.py"
        for n, line in enumerate(path.read_text().splitlines(), 1)
        if re.search(r"\bargparse\b|add_argument\(|add_parser\(", line)
        and not line.lstrip().startswith(("#", "from argparse import Namespace"))
    ]
    assert not offenders, offenders


@pytest.mark.parametrize("importer", ["libcosim", "fmpy"])
def test_the_ssp_run_path_never_imports_tavmodel(importer):
    """Everything `tav ssp run` imports until the run has ended (the CLI, the reader, the
    runner) leaves tavmodel unimported; only the figure, drawn after, needs it."""
    runner = {"libcosim": "libcosim_runner", "fmpy": "fmpy_runner"}[importer]
    code = (
        "import sys, tavtools.cli, tavtools.commands, tavtools.ssp.reader, "
        f"tavtools.ssp.{runner}; print(sorted(m for m in sys.modules "
        "if m.split('.')[0] == 'tavmodel'))"
    )
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip() == "[]"
