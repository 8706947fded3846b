"""Shared fixtures: the FMU is built once per session by the real command line."""

import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest

from run_once import built_once, tav_build

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="session")
def tav_fmu():
    """build/TAV.fmu, made by `tav build` as a user makes it."""
    return tav_build("tav_fmu", ROOT / "build" / "TAV.fmu")


@pytest.fixture(scope="session")
def tav3_fmu():
    """build/fmi3/TAV.fmu (FMI 3.0), made by `tav build --fmi3` as a user makes it."""
    return tav_build("tav3_fmu", ROOT / "build" / "fmi3" / "TAV.fmu", "--fmi3")


@pytest.fixture(scope="session")
def native_fmu():
    """build/native/TAV.fmu (C, FMI 2.0 CS + ME), made by `tav build --native`."""
    return tav_build("native_fmu", ROOT / "build" / "native" / "TAV.fmu", "--native")


@pytest.fixture(scope="session")
def propulsion_fmu():
    """build/Propulsion.fmu, built as `tav ssp build` builds it (in a child process: pythonfmu's
    builder must not see the copy of pythonfmu an FMU run puts first on this one's sys.path)."""
    path = ROOT / "build" / "Propulsion.fmu"
    code = (
        "import sys; from tavtools.build_propulsion import build_propulsion; "
        "build_propulsion(sys.argv[1])"
    )
    command = [sys.executable, "-c", code, str(path)]
    built_once("propulsion_fmu", lambda: subprocess.run(command, check=True, cwd=ROOT))
    return path


@pytest.fixture(scope="session")
def native3_fmu():
    """build/native/fmi3/TAV.fmu (C, FMI 3.0 CS + ME), made by `tav build --native --fmi3`."""
    path = ROOT / "build" / "native" / "fmi3" / "TAV.fmu"
    return tav_build("native3_fmu", path, "--native", "--fmi3")


@pytest.fixture(scope="module", params=[2, 3], ids=["fmi2", "fmi3"])
def fmi(request):
    """The FMI version a test module runs over: both Python builds of TAV.fmu keep one promise."""
    return request.param


@pytest.fixture(scope="module")
def fmu(fmi, tav_fmu, tav3_fmu):
    """The Python TAV.fmu of version `fmi`: build/TAV.fmu (2) or build/fmi3/TAV.fmu (3)."""
    return tav_fmu if fmi == 2 else tav3_fmu


@pytest.fixture(scope="module")
def python_fmu(fmu):
    """The Python TAV.fmu of version `fmi` (the native FMU's twin in its tests)."""
    return fmu


@pytest.fixture(scope="module")
def native(fmi, native_fmu, native3_fmu):
    """The native TAV.fmu of version `fmi`: build/native/TAV.fmu (2) or build/native/fmi3."""
    return native_fmu if fmi == 2 else native3_fmu


@pytest.fixture(scope="module")
def native_dir(native, tmp_path_factory):
    """The native TAV.fmu of version `fmi`, extracted."""
    from fmu_harness import extracted

    return extracted(native, tmp_path_factory, "native_dir")


@pytest.fixture(scope="module")
def python_dir(python_fmu, tmp_path_factory):
    """The Python TAV.fmu of version `fmi`, extracted."""
    from fmu_harness import extracted

    return extracted(python_fmu, tmp_path_factory, "python_dir")


@pytest.fixture(scope="session")
def third_party():
    """fmusim and fmuCheck.linux64, built into build/third_party by ../shared/third_party/build.sh
    (idempotent: a tool already built is kept). Skips where ../shared/third_party is absent."""
    shared = ROOT.parent / "shared" / "third_party"
    if not (shared / "build.sh").is_file():
        pytest.skip(f"{shared} is absent: fmusim and fmuCheck are built from its archives")
    dest = ROOT / "build" / "third_party"

    def build():
        command = ["bash", str(shared / "build.sh"), str(dest)]
        proc = subprocess.run(command, capture_output=True, text=True, timeout=1800)
        assert proc.returncode == 0, f"build.sh failed:\n{proc.stdout}\n{proc.stderr}"

    built_once("third_party", build)
    tools = SimpleNamespace(fmusim=dest / "fmusim", fmucheck=dest / "fmuCheck.linux64")
    for exe in (tools.fmusim, tools.fmucheck):
        assert exe.is_file(), f"build.sh did not build {exe}"
    return tools


# --- the quick loop ----------------------------------------------------------------------------

#: Modules marked `slow`, left out of the developer's quick loop (`pytest -m "not slow"`, about a
#: minute) and run by the full gate (`pytest`, what CI runs), with what makes each slow. Every
#: test of the model, the integrator, the FMUs' contracts and the tools' commands stays quick.
#: Longest first: the full run starts them first (pytest_collection_modifyitems).
SLOW_MODULES = {
    "test_reliability.py": "fuzzing, a million steps, sanitizers",
    "test_omsimulator.py": "OMSimulator built from its sources",
    "test_untrusted.py": "hostile files through every command",
    "test_ssp.py": "SSP packages in libcosim, ecos and fmpy",
    "test_interrupts.py": "signals sent to real processes mid-run",
    "test_native.py": "the native FMU against the pythonfmu one, every oracle mission",
    "test_platforms.py": "the native FMU for five platforms, under Wine and qemu",
    "test_importers.py": "fmusim, FMUComplianceChecker and fmpy on every example",
    "test_fmu_hosts.py": "C and C++ hosts, libcosim",
    "test_native_composition.py": "random states and flights through the C",
    "test_docs.py": "the site built, its pages in a browser",
    "test_native_tools.py": "the tav commands on the native FMU",
    "test_fidelity_cli.py": "every level flown per mission",
    "test_montecarlo.py": "Monte Carlo sets on Dask",
    "test_native_sanitize.py": "the native FMU under AddressSanitizer",
    "test_figures.py": "matplotlib figures",
    "test_c_host.py": "a C host's libpython discovery",
    "test_maps.py": "matplotlib figures",
    "test_notebook.py": "a notebook executed",
    "test_master.py": "the compiled master loop against fmpy's on every mission",
    "test_native_level4.py": "the native FMU at dynamics 4, bit for bit",
    "test_native_sphere.py": "the C atmospheres, with the sanitizers",
    "test_density_scale.py": "both FMUs on every planet and atmosphere",
    "test_shim.py": "the status shims compiled and run in C masters",
}


def pytest_collection_modifyitems(config, items):
    for item in items:
        if item.path.name in SLOW_MODULES:
            item.add_marker(pytest.mark.slow)
    # the slow modules first, in SLOW_MODULES' order (the longest first): an idle pytest-xdist
    # worker then steals short tests at the end, and the run does not wait for a long one begun
    # late (stable: a module's own order is kept)
    rank = {name: i for i, name in enumerate(SLOW_MODULES)}
    items.sort(key=lambda item: rank.get(item.path.name, len(rank)))


# --- skips, counted by reason ------------------------------------------------------------------

#: Skip reasons that may happen on CI (a regular expression each, and why). Where
#: TAV_STRICT_SKIPS=1 (.ci/run sets it: CI has ../shared/third_party, Wine, qemu and every
#: extra), a skip for any other reason fails the run: a test that stops running there is found,
#: not counted as passed. Elsewhere (a clone without ../shared) skips are only counted.
ALLOWED_SKIPS: dict = {}
_SKIPS: list = []


def _skip_reason(report) -> str:
    longrepr = report.longrepr
    if isinstance(longrepr, tuple) and len(longrepr) == 3:
        reason = longrepr[2]
    else:
        reason = str(longrepr)
    return reason[len("Skipped: ") :] if reason.startswith("Skipped: ") else reason


def pytest_runtest_logreport(report):
    if report.skipped and not hasattr(report, "wasxfail"):
        _SKIPS.append((report.nodeid, _skip_reason(report)))


def _disallowed():
    import re

    return [(n, r) for n, r in _SKIPS if not any(re.search(p, r) for p in ALLOWED_SKIPS)]


def pytest_sessionfinish(session, exitstatus):
    import os

    if os.environ.get("TAV_STRICT_SKIPS") == "1" and _disallowed() and exitstatus == 0:
        session.exitstatus = pytest.ExitCode.TESTS_FAILED


def pytest_terminal_summary(terminalreporter, exitstatus, config):
    import os
    from collections import Counter

    if not _SKIPS:
        return
    tr = terminalreporter
    tr.section("skips by reason")
    for reason, n in Counter(r for _, r in _SKIPS).most_common():
        tr.write_line(f"{n:5d}  {reason}")
    bad = _disallowed()
    if os.environ.get("TAV_STRICT_SKIPS") == "1" and bad:
        tr.write_line(
            f"TAV_STRICT_SKIPS=1: {len(bad)} skips for reasons not in conftest.ALLOWED_SKIPS, "
            f"first {bad[0][0]}: {bad[0][1]}",
            red=True,
        )
