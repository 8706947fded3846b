"""TAV.fmu in a C master (tests/c_host/tav_host.c): what a non-Python host needs.

pythonfmu's binary (binaries/linux64/pythonfmu-export.so) does not link libpython. The FMU's
own binary (the C shim, binaries/linux64/TAV.so) makes the Python C API visible before it loads
pythonfmu's, taking the first of: $TAV_LIBPYTHON; a libpython already in the process
(LD_PRELOAD, a host linked with libpython, or dlopen(..., RTLD_GLOBAL)); the soname
libpython3.X.so.1.0 through the dynamic loader; the path in binaries/linux64/libpython.txt
(written by `tav build`); the library folders of python3.X on PATH. With logging on it says
which; when none works fmi2Instantiate returns NULL and the logger lists what was tried. The
steps are told apart with an FMU whose shim is built for a CPython this machine lacks ("3.99"),
a fake installation of it and LD_LIBRARY_PATH.

Which Python installation the embedded interpreter then uses (sys.prefix, the standard library,
site-packages) is decided by PYTHONHOME, else by the first `python3` on PATH (a venv's python3
gives the venv's site-packages), else by libpython's compiled-in prefix. The FMU itself needs
only the standard library: pythonfmu and tavmodel are bundled in resources/, which pythonfmu
puts first on sys.path.

Every run is a separate process of the compiled C master, given an explicit environment; its
stdout is CSV (comment lines start with '#'). The oracle is tavmodel.closed_forms (dynamics 1,
planet 0), 1e-8 relative, as in test_fmu_hosts.py.
"""

from __future__ import annotations

import csv
import io
import json
import os
import re
import shutil
import subprocess
import sys
import sysconfig
import time
import zipfile
from pathlib import Path

import numpy as np
import pytest

from fmu_harness import DISCARD, OK, REL, assert_rel
from importers import plain_env, python_home
from tavmodel import closed_forms
from tavtools.shim import LIBPYTHON_TXT, find_libpython
from tavtools.shim_fmi2 import compile_shim

HERE = Path(__file__).resolve().parents[1]
HOST_SOURCE = HERE / "c_host" / "tav_host.c"
V0, LAMBDA, ETA, V_O = 3.0, 4.0, 0.5, 19.4  # the host's mission; upsilon_o default
H = 0.1  # the host's communication step
EVENT_NONE, EVENT_ORBIT = 0, 1
N_RUNS = 20
BUNDLED = {"pythonfmu", "tavmodel", "tavfmi", "fmu_src", "tav_fmu_fmi2"}
PY = f"{sys.version_info.major}.{sys.version_info.minor}"
SONAME = f"libpython{PY}{sys.abiflags}.so.1.0"
FOREIGN = "3.99"  # a CPython no machine has: the shim of foreign_dir is built for it
FOREIGN_SONAME = f"libpython{FOREIGN}.so.1.0"
LIBPYTHON_MISSING = (
    f"libpython not found: this FMU needs the shared library of CPython {FOREIGN} "
    f"({FOREIGN_SONAME}, built with --enable-shared); set "
    f"TAV_LIBPYTHON=/path/{FOREIGN_SONAME}, put its folder on LD_LIBRARY_PATH, or "
    f"put its python{FOREIGN} first on PATH (tried:"
)

pytestmark = pytest.mark.skipif(
    not sys.platform.startswith("linux"), reason="the C host test is linux64 only"
)


# -- fixtures -----------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def host(tmp_path_factory) -> Path:
    """tav_host compiled with gcc, as a user compiles it (docs/hosts.md)."""
    cc = os.environ.get("CC") or "gcc"
    if shutil.which(cc) is None:
        pytest.skip(f"no C compiler ({cc})")
    exe = tmp_path_factory.mktemp("c_host") / "tav_host"
    proc = subprocess.run(
        [cc, "-std=c99", "-O2", "-Wall", "-o", str(exe), str(HOST_SOURCE), "-ldl"],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return exe


@pytest.fixture(scope="module")
def libpython() -> Path:
    path = find_libpython()
    if path is None:
        pytest.skip("this interpreter has no shared libpython (built without --enable-shared)")
    return path


@pytest.fixture(scope="module")
def fmu_dir(tav_fmu, tmp_path_factory, libpython) -> Path:
    """A private extracted copy of the session's TAV.fmu, unzipped with zipfile."""
    d = tmp_path_factory.mktemp("tav_fmu_c")
    with zipfile.ZipFile(tav_fmu) as z:
        z.extractall(d)
    return d


@pytest.fixture(scope="module")
def bare_dir(fmu_dir, tmp_path_factory) -> Path:
    """The FMU without binaries/linux64/libpython.txt (an FMU whose build path is unknown)."""
    d = tmp_path_factory.mktemp("tav_fmu_bare") / "fmu"
    shutil.copytree(fmu_dir, d)
    (d / "binaries" / "linux64" / LIBPYTHON_TXT).unlink()
    return d


@pytest.fixture(scope="module")
def foreign_dir(bare_dir, tmp_path_factory) -> Path:
    """The FMU as built by a CPython 3.99 (the shim compiled for it), without libpython.txt: on
    this machine no soname and no python3.99 on PATH match, so only what a test provides works."""
    d = tmp_path_factory.mktemp("tav_fmu_foreign") / "fmu"
    shutil.copytree(bare_dir, d)
    compile_shim(
        d / "binaries" / "linux64" / "TAV.so",
        stop_time_vr=34,
        warnings_are_notes=True,
        python_version=FOREIGN,
    )
    return d


def fake_installation(root: Path, version: str, libpython: Path) -> Path:
    """root/bin/python<version> (a stub) and root/lib/libpython<version>.so.1.0 -> libpython:
    what an installation of that CPython looks like to the shim. Returns root/bin."""
    (root / "bin").mkdir(parents=True)
    (root / "lib").mkdir()
    exe = root / "bin" / f"python{version}"
    exe.write_text("#!/bin/sh\nexit 1\n")
    exe.chmod(0o755)
    (root / "lib" / f"libpython{version}.so.1.0").symlink_to(libpython)
    return root / "bin"


def loader_finds(soname: str) -> bool:
    """Whether the dynamic loader resolves `soname` without LD_LIBRARY_PATH: its cache
    (ldconfig -p) or its default folders."""
    ldconfig = shutil.which("ldconfig") or shutil.which("ldconfig", path="/sbin:/usr/sbin")
    if ldconfig:
        out = subprocess.run([ldconfig, "-p"], capture_output=True, text=True).stdout
        if any(line.strip().startswith(soname + " ") for line in out.splitlines()):
            return True
    multiarch = sysconfig.get_config_var("MULTIARCH") or ""
    dirs = ["/lib", "/usr/lib", "/lib64", "/usr/lib64"]
    dirs += [f"{d}/{multiarch}" for d in ("/lib", "/usr/lib") if multiarch]
    return any(os.path.exists(os.path.join(d, soname)) for d in dirs)


@pytest.fixture(scope="module")
def stdlib_home(tmp_path_factory) -> Path:
    """A PYTHONHOME holding this interpreter's standard library and nothing else: no
    site-packages at all (every entry of lib/python3.X but site-packages, as symlinks)."""
    if sys.base_prefix != sys.base_exec_prefix:
        pytest.skip("prefix != exec_prefix: not modelled by this fake home")
    stdlib = Path(
        sysconfig.get_paths(vars={"base": sys.base_prefix, "installed_base": sys.base_prefix})[
            "stdlib"
        ]
    )
    home = tmp_path_factory.mktemp("stdlib_home")
    dest = home / stdlib.relative_to(sys.base_prefix)
    dest.mkdir(parents=True)
    for entry in stdlib.iterdir():
        if entry.name != "site-packages":
            (dest / entry.name).symlink_to(entry)
    return home


def _path_without_venv() -> str:
    """os.environ's PATH without any virtual environment's bin directory: this suite's, and
    any other a user has activated (a folder beside a pyvenv.cfg). A plain C host's PATH holds
    none: with one first, the FMU's discovery would rightly find that environment's Python,
    which is the user's choice, not what these tests set up."""
    venv_bins = {
        os.path.realpath(Path(sys.prefix) / "bin"),
        os.path.realpath(Path(sys.executable).parent),
    }
    dirs = [
        d
        for d in os.environ.get("PATH", "").split(os.pathsep)
        if d
        and os.path.realpath(d) not in venv_bins
        and not (Path(d).parent / "pyvenv.cfg").is_file()
    ]
    return os.pathsep.join(dirs or ["/usr/bin", "/bin"])


def host_env(**changes) -> dict:
    """The environment of a plain C program: none of the Python variables of this session
    (no venv on PATH, no PYTHON*, no LD_PRELOAD / TAV_LIBPYTHON); `changes` set (None removes)."""
    return plain_env(**{"PATH": _path_without_venv(), **changes})


def recommended_env(**changes) -> dict:
    """What docs/importers.md tells a C host to set: TAV_LIBPYTHON, and PYTHONHOME of that
    libpython's installation and PYTHONNOUSERSITE=1 (the FMU then sees the standard library and
    its own resources only)."""
    return host_env(
        **{
            "TAV_LIBPYTHON": find_libpython(),
            "PYTHONHOME": python_home(),
            "PYTHONNOUSERSITE": "1",
            **changes,
        }
    )


def lookup_env(first_on_path=None, **changes) -> dict:
    """recommended_env without TAV_LIBPYTHON (the shim looks for libpython itself), with
    `first_on_path` put first on PATH."""
    if first_on_path is not None:
        changes["PATH"] = os.pathsep.join([str(first_on_path), _path_without_venv()])
    return recommended_env(TAV_LIBPYTHON=None, **changes)


def libpython_used(r) -> str:
    """What the FMU says it loaded (logged with loggingOn: '# LOG tav0 0 logAll libpython: ...')."""
    found = [x for x in r.log if x.startswith("tav0 0 logAll libpython: ")]
    assert len(found) == 1, r
    return found[0][len("tav0 0 logAll libpython: ") :]


class HostRun:
    """One process of the C master: exit code, CSV rows, comment lines, the FMU's log and
    (with --pyinfo) what the FMU's Python saw."""

    def __init__(self, proc: subprocess.CompletedProcess, seconds: float):
        self.proc, self.seconds = proc, seconds
        self.returncode, self.stdout, self.stderr = proc.returncode, proc.stdout, proc.stderr
        lines = proc.stdout.splitlines()
        self.comments = [x[2:] for x in lines if x.startswith("# ")]
        self.csv_text = "\n".join(x for x in lines if not x.startswith("#"))
        self.rows = list(csv.DictReader(io.StringIO(self.csv_text)))
        self.log = []  # the FMU's messages; a multi-line message is one entry
        for x in self.comments:
            if x.startswith("LOG "):
                self.log.append(x[len("LOG ") :])
            elif x.startswith("  ") and self.log:
                self.log[-1] += "\n" + x[2:]
        self.py = {}
        for x in self.comments:
            if x.startswith("PY "):
                key, _, value = x[3:].partition("=")
                self.py[key] = json.loads(value)

    def __repr__(self):
        return (
            f"rc = {self.returncode}\n--- stdout (tail)\n{self.stdout[-3000:]}\n"
            f"--- stderr (tail)\n{self.stderr[-3000:]}"
        )

    def comment(self, prefix: str) -> str:
        found = [x for x in self.comments if x.startswith(prefix)]
        assert found, f"no '# {prefix}' line\n{self!r}"
        return found[-1]

    def run_rows(self, run: int, pass_: int = 0) -> list:
        return [r for r in self.rows if int(r["run"]) == run and int(r["pass"]) == pass_]


def run_host(host: Path, fmu: Path, env: dict, *args: str, timeout: float = 60) -> HostRun:
    t0 = time.perf_counter()
    proc = subprocess.run(
        [str(host), str(fmu), *args],
        capture_output=True,
        text=True,
        env=env,
        timeout=timeout,
        cwd=fmu.parent,
    )
    return HostRun(proc, time.perf_counter() - t0)


def assert_clean_exit(r: HostRun):
    """Exit code 0, no signal, nothing on stderr, the master's last words printed."""
    assert r.returncode == 0, r
    assert r.stderr == "", r
    assert r.comments and r.comments[-1].startswith("exit 0 after"), r


def check_mission(rows: list):
    """One mission (pass 0 of one run) against the closed forms of the boost VI.2 / VI.5."""
    t_orbit = float(closed_forms.time_to_orbit(V0, LAMBDA, ETA, V_O))
    n = int(np.floor(t_orbit / H)) + 1  # the step (t_k, t_k + h] that contains the orbit
    assert [int(r["step"]) for r in rows] == list(range(n + 1))
    col = {k: np.array([float(r[k]) for r in rows]) for k in rows[0] if k not in ("run", "pass")}
    status, event = col["status"].astype(int), col["event"].astype(int)
    # every step is OK (the theta note near orbit changes no status), the last one is the stop
    assert set(status[:-1]) == {OK} and status[-1] == DISCARD
    assert list(event[:-1]) == [EVENT_NONE] * n and event[-1] == EVENT_ORBIT
    flying = slice(0, n)
    tau = col["tau"][flying]
    assert np.allclose(col["time"], np.arange(n + 1) * H, rtol=0, atol=1e-12)
    assert np.allclose(tau, col["time"][flying], rtol=0, atol=1e-9)  # FMU time is tau
    assert (col["event_time"][flying] == -1.0).all()
    assert_rel(
        col["upsilon"][flying], closed_forms.upsilon(tau, V0, LAMBDA, ETA, V_O), REL, "upsilon(tau)"
    )
    assert_rel(
        col["Delta"][flying], closed_forms.distance(tau, V0, LAMBDA, ETA, V_O), REL, "Delta(tau)"
    )
    # the stop: the outputs hold the orbit point
    t_event = col["event_time"][-1]
    assert (n - 1) * H < t_event <= n * H
    assert_rel(t_event, t_orbit, REL, "event_time = time_to_orbit")
    assert col["tau"][-1] == t_event
    assert_rel(
        col["upsilon"][-1],
        closed_forms.upsilon(t_event, V0, LAMBDA, ETA, V_O),
        REL,
        "upsilon at orbit",
    )
    assert_rel(col["upsilon"][-1], V_O, REL, "upsilon at orbit = upsilon_o")
    assert_rel(
        col["Delta"][-1],
        closed_forms.distance(t_event, V0, LAMBDA, ETA, V_O),
        REL,
        "Delta at orbit",
    )


def assert_missions(r: HostRun, runs: int):
    """`runs` missions, all bit-identical, the first checked against the closed forms, each
    ended by fmi2Discard with fmi2GetBooleanStatus(fmi2Terminated) = fmi2True."""
    first = r.run_rows(0)
    check_mission(first)
    for i in range(1, runs):
        assert r.run_rows(i) == [dict(x, run=str(i)) for x in first], f"run {i} differs"
    for i in range(runs):
        assert re.match(rf"run {i} terminated 1 steps {len(first) - 1} ", r.comment(f"run {i} "))
    assert not r.run_rows(runs)


def timings(r: HostRun) -> list:
    """(instantiate s, mission s) of each run, as measured inside the host."""
    out = []
    for x in r.comments:
        m = re.match(r"run \d+ .* instantiate_s ([\d.]+) total_s ([\d.]+)", x)
        if m:
            out.append((float(m.group(1)), float(m.group(2))))
    return out


# -- how the host gets libpython ----------------------------------------------------------------


def test_fmu_names_the_build_libpython(fmu_dir, libpython):
    txt = (fmu_dir / "binaries" / "linux64" / LIBPYTHON_TXT).read_text().splitlines()[0]
    assert Path(txt) == libpython and Path(txt).is_file()


def test_twenty_processes_find_libpython_themselves(host, fmu_dir, libpython):
    """Nothing from the host (no TAV_LIBPYTHON, nothing preloaded): the shim finds libpython
    itself, by the soname through the loader if the loader has it, else at the recorded build
    path. 20 processes in a row: identical results, each exits 0 with an empty stderr."""
    env = recommended_env(TAV_LIBPYTHON=None)
    r = run_host(host, fmu_dir, env, "--logging")
    assert_clean_exit(r)
    if loader_finds(SONAME):
        assert libpython_used(r).endswith(f" (the soname {SONAME}, found by the dynamic loader)")
    else:
        assert libpython_used(r) == (
            f"{libpython} (recorded at build time in "
            f"{fmu_dir / 'binaries' / 'linux64' / LIBPYTHON_TXT})"
        )
    runs = [run_host(host, fmu_dir, env) for _ in range(N_RUNS)]
    for r in runs:
        assert_clean_exit(r)
    assert_missions(runs[0], 1)
    for r in runs[1:]:
        assert r.csv_text == runs[0].csv_text
    wall = [r.seconds for r in runs]
    inside = [timings(r)[0] for r in runs]
    print(
        f"\n{N_RUNS} processes: wall {min(wall):.3f}..{max(wall):.3f} s (mean "
        f"{np.mean(wall):.3f}), instantiate {np.mean([i for i, _ in inside]):.4f} s, "
        f"instantiate + mission {np.mean([t for _, t in inside]):.4f} s"
    )


def test_twenty_instances_in_one_process(host, fmu_dir):
    """instantiate / fly / free 20 times in one process, then dlclose the FMU and exit."""
    r = run_host(host, fmu_dir, recommended_env(), "--cycles", str(N_RUNS), "--dlclose")
    assert_clean_exit(r)
    assert_missions(r, N_RUNS)
    t = timings(r)
    print(
        f"\none process, {N_RUNS} instances: first {t[0][1]:.4f} s (instantiate "
        f"{t[0][0]:.4f} s), then {np.mean([x[1] for x in t[1:]]):.4f} s each (instantiate "
        f"{np.mean([x[0] for x in t[1:]]):.5f} s); process {r.seconds:.3f} s"
    )


def test_exit_with_a_live_instance_and_logging_on(host, fmu_dir):
    """A host that exits without fmi2Terminate / fmi2FreeInstance (Python is finalised at exit
    with the slave alive) still exits 0; with loggingOn the FMU's event message arrives."""
    r = run_host(host, fmu_dir, recommended_env(), "--keep", "--logging")
    assert_clean_exit(r)
    assert_missions(r, 1)
    t_orbit = float(r.run_rows(0)[-1]["event_time"])
    assert f"tav0 0 logEvents orbit: the flight stopped at t = {t_orbit!r}" in "\n".join(r.log)
    # the boost passes theta = 0.2 rad near orbit: the note is logged with status Warning in
    # category logStatusWarning, once, while every fmi2DoStep answered fmi2OK (check_mission)
    notes = [x for x in r.log if x.startswith("tav0 1 logStatusWarning theta = ")]
    assert len(notes) == 1 and "small-angle equilibrium model is doubtful" in notes[0], r.log


def test_last_successful_time_is_the_event_time(host, fmu_dir):
    """After the fmi2Discard at orbit, fmi2GetRealStatus(fmi2LastSuccessfulTime) is the event
    time, bit-identical to the event_time output (printed with 17 digits by the C host), inside
    the last step; fmi2Terminated is true."""
    r = run_host(host, fmu_dir, recommended_env())
    assert_clean_exit(r)
    rows = r.run_rows(0)
    m = re.match(r"run 0 terminated 1 steps (\d+) last_successful_time (\S+) ", r.comment("run 0 "))
    assert m, r
    assert m.group(2) == rows[-1]["event_time"]
    assert float(rows[-2]["time"]) < float(m.group(2)) <= float(rows[-1]["time"])


def test_tav_libpython_comes_first(host, bare_dir, fmu_dir, libpython, tmp_path):
    """(1) TAV_LIBPYTHON names libpython: it is used, even where the loader and libpython.txt
    would give another (here: LD_LIBRARY_PATH with the soname, and the recorded path)."""
    r = run_host(host, bare_dir, recommended_env(), "--logging")
    assert_clean_exit(r)
    assert_missions(r, 1)
    assert libpython_used(r) == f"{libpython} (TAV_LIBPYTHON)"
    elsewhere = fake_installation(tmp_path / "other", PY, libpython).parent / "lib"
    r = run_host(host, fmu_dir, recommended_env(LD_LIBRARY_PATH=elsewhere), "--logging")
    assert_clean_exit(r)
    assert libpython_used(r) == f"{libpython} (TAV_LIBPYTHON)"


def test_ld_preload(host, bare_dir, libpython):
    """(2) LD_PRELOAD puts libpython in the global namespace before the FMU is loaded."""
    r = run_host(
        host, bare_dir, recommended_env(TAV_LIBPYTHON=None, LD_PRELOAD=libpython), "--logging"
    )
    assert_clean_exit(r)
    assert_missions(r, 1)
    assert libpython_used(r) == f"{libpython} (already in the process)"


def test_host_dlopens_libpython_global(host, bare_dir, libpython):
    """(2) A host that dlopens libpython with RTLD_GLOBAL itself (or links it) needs nothing
    else. A TAV_LIBPYTHON naming another library is then not loaded (one CPython per process):
    a warning says so and the run goes on with the host's."""
    r = run_host(
        host,
        bare_dir,
        recommended_env(TAV_LIBPYTHON=None),
        "--libpython",
        str(libpython),
        "--logging",
    )
    assert_clean_exit(r)
    assert_missions(r, 1)
    assert libpython_used(r) == f"{libpython} (already in the process)"
    other = "/nonexistent/lib/" + SONAME
    r = run_host(
        host,
        bare_dir,
        recommended_env(TAV_LIBPYTHON=other),
        "--libpython",
        str(libpython),
        "--logging",
    )
    assert_clean_exit(r)
    assert_missions(r, 1)
    assert (
        f"tav0 1 logStatusWarning libpython: TAV_LIBPYTHON={other} is not loaded: this "
        f"process already runs the libpython {libpython}, and a process holds one CPython" in r.log
    ), r
    assert libpython_used(r) == f"{libpython} (already in the process)"


def test_soname_through_the_loader(host, bare_dir, fmu_dir, libpython, tmp_path):
    """(3) The soname libpython3.X.so.1.0 through the loader's own search: LD_LIBRARY_PATH
    naming a folder that has it is enough, and it comes before the recorded libpython.txt."""
    lib = fake_installation(tmp_path / "py", PY, libpython).parent / "lib"
    for fmu in (bare_dir, fmu_dir):
        r = run_host(
            host, fmu, recommended_env(TAV_LIBPYTHON=None, LD_LIBRARY_PATH=lib), "--logging"
        )
        assert_clean_exit(r)
        assert_missions(r, 1)
        assert libpython_used(r) == (
            f"{lib / SONAME} (the soname {SONAME}, found by the dynamic loader)"
        )


def test_recorded_build_path(host, foreign_dir, libpython, tmp_path):
    """(4) libpython.txt: where the loader has no libpython of the FMU's version (3.99 here),
    the build machine's path recorded in the FMU is used, before python3.X on PATH."""
    moved = tmp_path / "fmu"
    shutil.copytree(foreign_dir, moved)
    txt = moved / "binaries" / "linux64" / LIBPYTHON_TXT
    txt.write_text(f"{libpython}\n")
    on_path = fake_installation(tmp_path / "py399", FOREIGN, libpython)
    env = lookup_env(first_on_path=on_path)
    r = run_host(host, moved, env, "--logging")
    assert_clean_exit(r)
    assert_missions(r, 1)
    assert libpython_used(r) == f"{libpython} (recorded at build time in {txt})"


def test_python_on_path(host, foreign_dir, libpython, tmp_path):
    """(5) The library folders of python3.X on PATH: an installation's bin/../lib, and a venv's
    base interpreter (pyvenv.cfg 'home')."""
    on_path = fake_installation(tmp_path / "py399", FOREIGN, libpython)
    env = lookup_env(first_on_path=on_path)
    r = run_host(host, foreign_dir, env, "--logging")
    assert_clean_exit(r)
    assert_missions(r, 1)
    exe = on_path / f"python{FOREIGN}"
    assert libpython_used(r) == (
        f"{on_path}/../lib/{FOREIGN_SONAME} (the library folder of {exe} on PATH)"
    )

    base = fake_installation(tmp_path / "base399", FOREIGN, libpython)
    venv = tmp_path / "venv399"
    (venv / "bin").mkdir(parents=True)
    (venv / "bin" / f"python{FOREIGN}").symlink_to(Path("/bin/true"))
    (venv / "pyvenv.cfg").write_text(f"home = {base}\nversion = {FOREIGN}.0\n")
    env = lookup_env(first_on_path=venv / "bin")
    r = run_host(host, foreign_dir, env, "--logging")
    assert_clean_exit(r)
    assert_missions(r, 1)
    assert libpython_used(r) == (
        f"{base}/../lib/{FOREIGN_SONAME} (the library folder of the "
        f"base interpreter of {venv / 'bin' / f'python{FOREIGN}'} on "
        f"PATH)"
    )


def test_without_libpython_instantiate_returns_null(host, foreign_dir):
    """No libpython of the FMU's version from anywhere: fmi2Instantiate returns NULL, the host
    keeps running, and the logger (called although loggingOn = fmi2False) lists every step."""
    r = run_host(host, foreign_dir, recommended_env(TAV_LIBPYTHON=None))
    assert r.returncode == 3, r
    assert "INSTANTIATE_NULL" in r.comments
    txt = foreign_dir / "binaries" / "linux64" / LIBPYTHON_TXT
    [line] = r.log
    assert line.startswith(
        f"tav0 4 logStatusFatal {LIBPYTHON_MISSING} [TAV_LIBPYTHON: not set] "
        f"[already in the process: no] [dynamic loader: {FOREIGN_SONAME}: "
    ), r
    assert line.endswith(
        f"cannot open shared object file: No such file or directory] "
        f"[{txt}: missing] [PATH: no python{FOREIGN}])"
    ), r
    assert r.comments[-1].startswith("exit 3 after ")
    assert r.rows == []


def test_bad_tav_libpython(host, foreign_dir, fmu_dir, libpython, tmp_path):
    """TAV_LIBPYTHON naming no library: NULL with the dlopen error when nothing else is left;
    where a later step works the shim falls back to it, with a warning naming the bad value."""
    bad = tmp_path / "libpython3.nope.so"
    r = run_host(host, foreign_dir, recommended_env(TAV_LIBPYTHON=bad))
    assert r.returncode == 3, r
    [line] = r.log
    assert line.startswith(f"tav0 4 logStatusFatal {LIBPYTHON_MISSING} [TAV_LIBPYTHON={bad}: ")
    assert "cannot open shared object file: No such file or directory]" in line
    assert line.endswith(
        f"[{foreign_dir / 'binaries' / 'linux64' / LIBPYTHON_TXT}: missing] "
        f"[PATH: no python{FOREIGN}])"
    )

    lib = fake_installation(tmp_path / "py", PY, libpython).parent / "lib"
    r = run_host(
        host, fmu_dir, recommended_env(TAV_LIBPYTHON=bad, LD_LIBRARY_PATH=lib), "--logging"
    )
    assert_clean_exit(r)
    assert_missions(r, 1)
    used = f"{lib / SONAME} (the soname {SONAME}, found by the dynamic loader)"
    assert libpython_used(r) == used
    [warning] = [x for x in r.log if x.startswith("tav0 1 logStatusWarning libpython: ")]
    assert warning.startswith(
        f"tav0 1 logStatusWarning libpython: TAV_LIBPYTHON={bad} does not "
        f"load (tried: [TAV_LIBPYTHON={bad}: "
    )
    assert warning.endswith(f"; using {used}")


def test_recorded_path_missing_same_result(host, fmu_dir, tmp_path):
    """An FMU built on another machine: libpython.txt names a path that does not exist here.
    Nothing else given (no TAV_LIBPYTHON): it loads all the same, by the soname or a python3.X on
    PATH (this venv's, last on PATH), and flies the same mission bit for bit."""
    moved = tmp_path / "fmu"
    shutil.copytree(fmu_dir, moved)
    gone = f"/nonexistent/python/lib/{SONAME}"
    (moved / "binaries" / "linux64" / LIBPYTHON_TXT).write_text(gone + "\n")
    env = recommended_env(
        TAV_LIBPYTHON=None,
        PATH=os.pathsep.join([_path_without_venv(), str(Path(sys.executable).parent)]),
    )
    original = run_host(host, fmu_dir, env)
    r = run_host(host, moved, env, "--logging")
    assert_clean_exit(original)
    assert_clean_exit(r)
    assert_missions(r, 1)
    assert r.csv_text == original.csv_text
    assert not libpython_used(r).startswith(gone)


# -- what the FMU's Python needs from the environment -------------------------------------------


def _origins(r: HostRun) -> dict:
    return r.py["origin"]


def test_stdlib_only_python_home(host, fmu_dir, stdlib_home):
    """A PYTHONHOME with the standard library and no site-packages at all, a PATH without the
    venv: the FMU runs, and everything it imported is stdlib or its own resources/."""
    r = run_host(
        host,
        fmu_dir,
        host_env(PYTHONHOME=stdlib_home, PYTHONNOUSERSITE="1", TAV_LIBPYTHON=find_libpython()),
        "--pyinfo",
    )
    assert_clean_exit(r)
    assert_missions(r, 1)
    assert r.py["prefix"] == str(stdlib_home) and r.py["base_prefix"] == str(stdlib_home)
    assert r.py["path"][0] == str(fmu_dir / "resources")
    assert not any("site-packages" in p or "dist-packages" in p for p in r.py["path"])
    assert not Path(r.py["purelib"]).exists()
    origin = _origins(r)
    assert {k for k, v in origin.items() if v == "resources"} == BUNDLED
    assert {k: v for k, v in origin.items() if v not in ("stdlib", "resources")} == {}
    assert r.py["import_entry_script"] == "ok"


def test_base_prefix_home_without_pythonfmu(host, fmu_dir):
    """PYTHONHOME = sys.base_prefix, PYTHONNOUSERSITE=1, PATH without the venv (docs/hosts.md's
    recipe): the base installation's site-packages has no pythonfmu, the FMU runs on its
    bundled copies and imports neither numpy nor scipy."""
    base_site = Path(
        sysconfig.get_paths(vars={"base": sys.base_prefix, "platbase": sys.base_exec_prefix})[
            "purelib"
        ]
    )
    assert not (base_site / "pythonfmu").exists()
    r = run_host(host, fmu_dir, recommended_env(), "--pyinfo")
    assert_clean_exit(r)
    assert_missions(r, 1)
    assert r.py["prefix"] == sys.base_prefix
    assert r.py["version"] == sys.version.split()[0]
    assert r.py["enable_user_site"] is False
    origin = _origins(r)
    assert {k for k, v in origin.items() if v == "resources"} == BUNDLED
    assert not {"numpy", "scipy"} & set(origin)


def test_venv_python3_on_path_decides_prefix(host, fmu_dir, tmp_path):
    """No PYTHONHOME: the first python3 on PATH decides sys.prefix. This venv's python3 gives
    the venv's site-packages (which holds pythonfmu and an editable tavmodel) - yet the bundled
    copies in resources/ win, even over PYTHONPATH."""
    poison = tmp_path / "pythonpath"
    for name in ("tavmodel", "pythonfmu"):
        (poison / name).mkdir(parents=True)
        (poison / name / "__init__.py").write_text(f"raise ImportError('{name} from PYTHONPATH')\n")
    venv_bin = Path(sys.prefix) / "bin"
    assert (venv_bin / "python3").exists()
    env = host_env(
        PATH=os.pathsep.join([str(venv_bin), _path_without_venv()]),
        PYTHONPATH=poison,
        TAV_LIBPYTHON=find_libpython(),
    )
    r = run_host(host, fmu_dir, env, "--pyinfo")
    assert_clean_exit(r)
    assert_missions(r, 1)
    assert r.py["executable"] == str(venv_bin / "python3")
    assert r.py["prefix"] == sys.prefix and r.py["base_prefix"] == sys.base_prefix
    site = sysconfig.get_paths()["purelib"]
    assert site in r.py["path"]
    assert r.py["path"][0] == str(fmu_dir / "resources")
    assert r.py["path"][1] == str(poison)
    assert {k for k, v in _origins(r).items() if v == "resources"} == BUNDLED


def test_no_python3_on_path_uses_compiled_prefix(host, fmu_dir, tmp_path):
    """No python3 on PATH and no PYTHONHOME: libpython's compiled-in prefix is used."""
    empty = tmp_path / "bin"
    empty.mkdir()
    r = run_host(host, fmu_dir, host_env(PATH=empty, TAV_LIBPYTHON=find_libpython()), "--pyinfo")
    assert_clean_exit(r)
    assert_missions(r, 1)
    assert r.py["executable"] == ""
    assert r.py["prefix"] == sysconfig.get_config_var("prefix")


def test_foreign_python3_on_path_kills_the_host(host, fmu_dir, tmp_path):
    """No PYTHONHOME and a python3 of another installation first on PATH: its prefix is
    taken (here a fake one with no standard library). Python's initialisation then fails
    fatally and exits the host's process (code 1) inside fmi2Instantiate; a wrong PYTHONHOME
    does the same."""
    fake = tmp_path / "other-python"
    (fake / "bin").mkdir(parents=True)
    exe = fake / "bin" / "python3"
    exe.write_text("#!/bin/sh\nexit 1\n")
    exe.chmod(0o755)
    stdlib = fake / "lib" / f"python{sys.version_info.major}.{sys.version_info.minor}"
    stdlib.mkdir(parents=True)
    (stdlib / "os.py").write_text("")  # the landmark getpath looks for
    fake_first = host_env(
        PATH=os.pathsep.join([str(fake / "bin"), _path_without_venv()]),
        TAV_LIBPYTHON=find_libpython(),
    )
    for env in (fake_first, recommended_env(PYTHONHOME=tmp_path / "nonexistent")):
        r = run_host(host, fmu_dir, env)
        assert r.returncode == 1, r
        assert "Fatal Python error: init_fs_encoding" in r.stderr
        assert "No module named 'encodings'" in r.stderr
        assert r.rows == [] and not any(x.startswith("exit") for x in r.comments)
        if env is fake_first:
            assert f"sys.prefix = '{fake}'" in r.stderr
            assert f"sys.executable = '{exe}'" in r.stderr


def test_system_python3_on_path(host, fmu_dir):
    """The machine's own /usr/bin/python3, if it belongs to another installation than this
    libpython, decides sys.prefix when it is first on PATH and PYTHONHOME is unset. On Debian
    with a pyenv libpython the standard library then lacks the extension modules this libpython
    expects (math is built into Debian's): fmi2Instantiate returns NULL ('[ctor] findClass')."""
    system = shutil.which("python3", path="/usr/bin:/bin")
    if system is None:
        pytest.skip("no /usr/bin/python3")
    prefix = subprocess.run(
        [system, "-c", "import sys; print(sys.prefix)"],
        capture_output=True,
        text=True,
        env=host_env(PATH="/usr/bin:/bin"),
    ).stdout.strip()
    if os.path.realpath(prefix) == os.path.realpath(sys.base_prefix):
        pytest.skip("/usr/bin/python3 is this interpreter's installation")
    r = run_host(
        host, fmu_dir, host_env(PATH="/usr/bin:/bin", TAV_LIBPYTHON=find_libpython()), "--pyinfo"
    )
    assert r.returncode in (0, 3), r  # works or NULL, depending on the two builds
    assert r.py["prefix"] == prefix
    assert r.py["version"] == sys.version.split()[0]  # the interpreter is still libpython's
    if r.returncode == 3:
        assert "INSTANTIATE_NULL" in r.comments
        [message] = r.log
        assert message.startswith("tav0 4 logStatusFatal Fatal py exception encountered: "), r
        print(f"\n/usr/bin/python3 first on PATH: {message}")
    # PYTHONHOME repairs it whatever is on PATH
    r = run_host(host, fmu_dir, recommended_env(PATH="/usr/bin:/bin"))
    assert_clean_exit(r)
    assert_missions(r, 1)


# -- FMU state from C ---------------------------------------------------------------------------


@pytest.fixture(scope="module")
def state_run(host, fmu_dir) -> HostRun:
    return run_host(host, fmu_dir, recommended_env(), "--state", "200")


def test_get_set_fmu_state_replay_is_identical(state_run):
    """fmi2GetFMUstate after step 200, fly on to orbit, fmi2SetFMUstate, replay: the restored
    outputs and every replayed step are bit-identical (compared in C with memcmp, and here as
    the printed %.17g values)."""
    r = state_run
    assert_clean_exit(r)
    assert_missions(r, 1)
    assert "restored_equal 1" in r.comments
    assert r.comment("replay_equal").startswith(
        "replay_equal 1 (state after step 200, replayed steps 201..491)"
    )
    assert "terminated_before_set 1" in r.comments
    original = r.run_rows(0)[201:]
    replay = r.run_rows(0, pass_=1)
    assert len(replay) == len(original) == 291
    assert replay == [dict(x, **{"pass": "1"}) for x in original]


def test_set_fmu_state_clears_terminated(state_run):
    """After fmi2SetFMUstate back to a flying state the FMU no longer wants to terminate."""
    assert "terminated_after_set 0" in state_run.comments


# -- a libpython of another CPython -------------------------------------------------------------


def other_libpython() -> Path:
    """A shared libpython of a CPython minor version other than this one (pyenv's, the system's),
    or skip: the refusal is told apart only with a real library of another version."""
    major, minor = sys.version_info[:2]
    roots = [
        Path.home() / ".pyenv" / "versions",
        Path("/usr/lib"),
        Path("/usr/local/lib"),
        Path("/usr/lib/x86_64-linux-gnu"),
    ]
    for other in (minor + 1, minor - 1, minor + 2, minor - 2):
        name = f"libpython{major}.{other}.so.1.0"
        for root in roots:
            for path in sorted(root.glob(f"*/lib/{name}")) + [root / name]:
                if path.is_file():
                    return path
    pytest.skip(f"no shared libpython of a CPython other than {PY} on this machine")


def _version_of(lib: Path) -> str:
    return re.search(r"libpython(\d+\.\d+)", lib.name).group(1)


def test_tav_libpython_of_another_cpython_is_refused(
    host, foreign_dir, fmu_dir, libpython, tmp_path
):
    """TAV_LIBPYTHON naming another CPython's libpython: the shim does not run the FMU's binary
    on it (that would end the host with 'Fatal Python error'); alone, fmi2Instantiate returns
    NULL naming both versions; with a later step that works, it falls back with a warning."""
    other = other_libpython()
    wrong = f"[TAV_LIBPYTHON={other}: is CPython {_version_of(other)}."
    r = run_host(host, foreign_dir, recommended_env(TAV_LIBPYTHON=other))
    assert r.returncode == 3, r
    assert "INSTANTIATE_NULL" in r.comments and r.rows == []
    [line] = r.log
    assert line.startswith(f"tav0 4 logStatusFatal {LIBPYTHON_MISSING} {wrong}"), r
    assert f", not {FOREIGN}]" in line

    lib = fake_installation(tmp_path / "py", PY, libpython).parent / "lib"
    r = run_host(
        host, fmu_dir, recommended_env(TAV_LIBPYTHON=other, LD_LIBRARY_PATH=lib), "--logging"
    )
    assert_clean_exit(r)
    assert_missions(r, 1)
    assert libpython_used(r) == f"{lib / SONAME} (the soname {SONAME}, found by the dynamic loader)"
    [warning] = [x for x in r.log if x.startswith("tav0 1 logStatusWarning libpython: ")]
    assert warning.startswith(
        f"tav0 1 logStatusWarning libpython: TAV_LIBPYTHON={other} does not load (tried: {wrong}"
    ), r
    assert f", not {PY}]" in warning


def test_host_running_another_cpython_gets_null(host, bare_dir):
    """A host that already runs another CPython (dlopened RTLD_GLOBAL, as an embedding program
    does): one process holds one CPython, so fmi2Instantiate returns NULL and the log names the
    version the process runs and the one the FMU needs; the host goes on."""
    other = other_libpython()
    r = run_host(host, bare_dir, recommended_env(TAV_LIBPYTHON=None), "--libpython", str(other))
    assert r.returncode == 3, r
    assert "INSTANTIATE_NULL" in r.comments and r.rows == []
    [line] = r.log
    assert line.startswith(
        f"tav0 4 logStatusFatal libpython: this process already runs CPython {_version_of(other)}."
    ), r
    assert line.endswith(
        f"({other}), and a process holds one CPython: this FMU needs CPython "
        f"{PY}; load it in a process of that version"
    ), r
    assert r.stderr == "", r
