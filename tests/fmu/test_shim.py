"""Tests of the FMI 2.0 status shim (fmu_src/shim/shim_fmi2.c, tavtools/shim.py).

A probe FMU is built from tests/shim_probe/shimprobe.py with pythonfmu, the
shim is installed with tavtools.shim.install_shim, and the status contract is
checked through fmpy, libcosimpy and a small C master:

* a slave refuses inputs/parameters/steps by logging with Fmi2Status.error
  (never raising) and the call returns fmi2Error with the state kept;
* messages >= fmi2Error always reach the master's logger, others only when the
  master enabled logging (and the category passes its filter);
* after a Python exception (fmi2Fatal) the instance refuses every call with
  fmi2Error (fmi2Fatal for fmi2DoStep) instead of crashing.

Cases that could crash the interpreter (fatal path, many instances, other
masters) run in subprocesses.
"""

from __future__ import annotations

import ctypes
import json
import os
import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import fmpy
import pytest

# Import pythonfmu from the environment before any FMU instance runs in this
# process: pythonfmu's binary puts the FMU's resources folder (which holds a
# copy of pythonfmu without its binaries) at the front of sys.path.
import pythonfmu  # noqa: F401
from fmpy import read_model_description
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2Terminated,
)
from fmpy.validation import validate_fmu

from fmu_harness import DISCARD, ERROR, LOGS, OK, fmi2_callbacks, status_of
from tavtools.shim import LIBPYTHON_TXT, find_libpython
from tavtools.shim_fmi2 import INNER_LIBRARY, compile_shim, install_shim

ROOT = Path(__file__).resolve().parents[2]
PROBE = Path(__file__).resolve().parents[1] / "shim_probe"  # the probe slave and its masters
PROBE_SCRIPT = PROBE / "shimprobe.py"
MODEL_ID = "ShimProbe"
VR_P, VR_U, VR_X = 0, 1, 2
PYTHONFMU_BINARY = (
    Path(pythonfmu.__file__).resolve().parent
    / "resources"
    / "binaries"
    / "linux64"
    / "libpythonfmu-export.so"
)
INFO_SETUP = "probe info: setup_experiment called (100%% %d literal)"

pytestmark = pytest.mark.skipif(
    not sys.platform.startswith("linux"), reason="the shim is linux64 only"
)


# --------------------------------------------------------------------------
# fixtures and helpers
# --------------------------------------------------------------------------


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """(plain pythonfmu FMU, shimmed FMU, extracted shimmed FMU directory)."""
    out = tmp_path_factory.mktemp("shimprobe_build")
    # build in a subprocess: the builder imports the script as a module
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pythonfmu",
            "build",
            "-f",
            str(PROBE_SCRIPT),
            "-d",
            str(out),
            "--handle-state",
            "--serialize-state",
        ],
        check=True,
        capture_output=True,
        text=True,
    )
    plain = out / f"{MODEL_ID}.fmu"
    assert plain.is_file()
    shimmed = out / f"{MODEL_ID}_shimmed.fmu"
    shutil.copy2(plain, shimmed)
    install_shim(shimmed, MODEL_ID)
    unzipped = out / "unzipped"
    with zipfile.ZipFile(shimmed) as zf:
        zf.extractall(unzipped)
    return plain, shimmed, unzipped


@pytest.fixture(scope="module")
def shimmed_fmu(built):
    return built[1]


@pytest.fixture(scope="module")
def fmu_dir(built):
    return built[2]


@pytest.fixture(scope="module")
def guid(fmu_dir):
    return read_model_description(str(fmu_dir / "modelDescription.xml")).guid


@pytest.fixture(autouse=True)
def _restore_sys_path():
    saved = list(sys.path)
    yield
    sys.path[:] = saved


class LogRecorder:
    """The messages of this module's instances as (instance, status, category, message), filed
    by fmu_harness's one logger for the process (fmpy's logger proxy has a single global
    target: see tests/fmu_harness.py)."""

    def __init__(self):
        self.names: list[str] = []

    def callbacks(self, name):
        self.names.append(name)
        LOGS.setdefault(name, [])
        return fmi2_callbacks()

    @property
    def records(self):
        return [(n, *m) for n in self.names for m in LOGS.get(n, [])]

    def messages(self, status=None):
        return [r[3] for r in self.records if status is None or r[1] == status]

    def clear(self):
        for n in self.names:
            LOGS.get(n, []).clear()


@pytest.fixture(scope="module")
def recorder():
    return LogRecorder()


@pytest.fixture
def open_slave(fmu_dir, guid, recorder):
    """open_slave(name, logging_on) -> instantiated FMU2Slave; freed at teardown."""
    opened = []
    recorder.clear()

    def _open(name, logging_on=False):
        slave = FMU2Slave(
            guid=guid, unzipDirectory=str(fmu_dir), modelIdentifier=MODEL_ID, instanceName=name
        )
        cb = recorder.callbacks(name)
        slave.instantiate(callbacks=cb, loggingOn=logging_on)
        opened.append((slave, cb))
        return slave

    yield _open
    for slave, _cb in opened:
        slave.freeInstance()


def initialized(slave, p=None):
    if p is not None:
        slave.setReal([VR_P], [p])
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    return slave


def run_probe(name: str, *args: str, timeout: float = 300) -> subprocess.CompletedProcess:
    """Run tests/shim_probe/NAME.py ARGS in a child process (a crash must not end the session)."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    return subprocess.run(
        [sys.executable, str(PROBE / f"{name}.py"), *args],
        capture_output=True,
        text=True,
        timeout=timeout,
        env=env,
    )


# --------------------------------------------------------------------------
# packaging (tavtools.shim)
# --------------------------------------------------------------------------


def test_install_shim_layout(built):
    plain, shimmed, _ = built
    with zipfile.ZipFile(plain) as zp, zipfile.ZipFile(shimmed) as zs:
        before = {i.filename: zp.read(i) for i in zp.infolist()}
        after = {i.filename: zs.read(i) for i in zs.infolist()}
    lib = f"binaries/linux64/{MODEL_ID}.so"
    inner = f"binaries/linux64/{INNER_LIBRARY}"
    txt = f"binaries/linux64/{LIBPYTHON_TXT}"
    # pythonfmu's binary moved unchanged; the shim took its name
    assert after[inner] == before[lib] == PYTHONFMU_BINARY.read_bytes()
    assert after[lib] != before[lib]
    assert after[lib][:4] == b"\x7fELF"
    # pythonfmu's win64 binary (no shim: fmi2Fatal where the contract says fmi2Error, untested)
    # is left out; every other entry is byte-identical
    win64 = f"binaries/win64/{MODEL_ID}.dll"
    assert win64 in before and win64 not in after
    assert not any(name.startswith("binaries/win64/") for name in after)
    for name, data in before.items():
        if name not in (lib, win64):
            assert after[name] == data, name
    assert set(before) - set(after) == {win64}
    libpython = find_libpython()
    if libpython is None:
        assert set(after) - set(before) == {inner}
    else:
        assert set(after) - set(before) == {inner, txt}
        path = Path(after[txt].decode().splitlines()[0])
        assert path.is_file() and path == libpython


def test_install_shim_refuses_second_install(tmp_path, shimmed_fmu):
    copy = tmp_path / "again.fmu"
    shutil.copy2(shimmed_fmu, copy)
    data = copy.read_bytes()
    with pytest.raises(ValueError, match="already installed"):
        install_shim(copy, MODEL_ID)
    assert copy.read_bytes() == data


def test_compile_shim_reports_missing_compiler(tmp_path, monkeypatch):
    monkeypatch.setenv("CC", "/nonexistent/tav-cc")
    with pytest.raises(RuntimeError, match=r"/nonexistent/tav-cc.*-shared"):
        compile_shim(tmp_path / "x.so")


def test_the_shim_and_the_native_build_find_one_compiler_alike(tmp_path, monkeypatch):
    """tavtools.compiler for both: $CC split as a shell does (a quoted path with a space, an
    argument), the same refusal naming the command for a $CC that is not there, and, with $CC
    unset and nothing on PATH, one naming the compilers looked for."""
    from tavtools import compiler
    from tavtools.build_native import compile_library

    gcc = shutil.which("gcc") or shutil.which("cc")
    if gcc is None:
        pytest.skip("no C compiler on PATH")
    spaced = tmp_path / "my cc" / "gcc"
    spaced.parent.mkdir()
    spaced.symlink_to(gcc)
    monkeypatch.setenv("CC", f'"{spaced}" -DTAV_UNUSED=1')
    assert compiler.command() == [str(spaced), "-DTAV_UNUSED=1"]
    assert compile_shim(tmp_path / "x.so").is_file()
    src = tmp_path / "one.c"
    src.write_text("int tav_one(void) { return 1; }\n")
    assert compile_library(tmp_path, ["one.c"], tmp_path / "one.so").is_file()
    monkeypatch.setenv("CC", "/nonexistent/tav-cc")
    for build, flag in [
        (lambda: compile_shim(tmp_path / "y.so"), "-ldl"),
        (lambda: compile_library(tmp_path, ["one.c"], tmp_path / "y.so"), "-lm"),
    ]:
        with pytest.raises(
            RuntimeError,
            match=r"compiler '/nonexistent/tav-cc' \(from \$CC\) "
            r"not found \(command: /nonexistent/tav-cc -std=c99 "
            rf".*{flag}\); install gcc or set \$CC",
        ):
            build()
    monkeypatch.delenv("CC")
    monkeypatch.setenv("PATH", str(tmp_path / "empty"))
    with pytest.raises(
        RuntimeError,
        match=r"no C compiler found \(\$CC is unset; none of cc, "
        r"gcc, clang is on PATH\) \(command: cc -std=c99",
    ):
        compile_library(tmp_path, ["one.c"], tmp_path / "z.so")


def test_shim_exports_full_fmi2_cs_api(fmu_dir):
    lib = ctypes.CDLL(str(fmu_dir / "binaries" / "linux64" / f"{MODEL_ID}.so"))
    names = """fmi2GetTypesPlatform fmi2GetVersion fmi2SetDebugLogging fmi2Instantiate
        fmi2FreeInstance fmi2SetupExperiment fmi2EnterInitializationMode
        fmi2ExitInitializationMode fmi2Terminate fmi2Reset fmi2GetReal fmi2GetInteger
        fmi2GetBoolean fmi2GetString fmi2SetReal fmi2SetInteger fmi2SetBoolean
        fmi2SetString fmi2GetFMUstate fmi2SetFMUstate fmi2FreeFMUstate
        fmi2SerializedFMUstateSize fmi2SerializeFMUstate fmi2DeSerializeFMUstate
        fmi2GetDirectionalDerivative fmi2SetRealInputDerivatives fmi2GetRealOutputDerivatives
        fmi2DoStep fmi2CancelStep fmi2GetStatus fmi2GetRealStatus fmi2GetIntegerStatus
        fmi2GetBooleanStatus fmi2GetStringStatus""".split()
    for name in names:
        assert hasattr(lib, name), name
    lib.fmi2GetTypesPlatform.restype = ctypes.c_char_p
    lib.fmi2GetVersion.restype = ctypes.c_char_p
    assert lib.fmi2GetTypesPlatform() == b"default"
    assert lib.fmi2GetVersion() == b"2.0"


def test_null_component_returns_error(fmu_dir):
    lib = ctypes.CDLL(str(fmu_dir / "binaries" / "linux64" / f"{MODEL_ID}.so"))
    lib.fmi2DoStep.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int]
    lib.fmi2GetReal.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_size_t, ctypes.c_void_p]
    lib.fmi2SetDebugLogging.argtypes = [
        ctypes.c_void_p,
        ctypes.c_int,
        ctypes.c_size_t,
        ctypes.c_void_p,
    ]
    lib.fmi2Terminate.argtypes = [ctypes.c_void_p]
    lib.fmi2FreeInstance.argtypes = [ctypes.c_void_p]
    lib.fmi2FreeInstance.restype = None
    assert lib.fmi2DoStep(None, 0.0, 1.0, 1) == ERROR
    assert lib.fmi2GetReal(None, None, 0, None) == ERROR
    assert lib.fmi2SetDebugLogging(None, 1, 0, None) == ERROR
    assert lib.fmi2Terminate(None) == ERROR
    lib.fmi2FreeInstance(None)  # must not crash


def test_validate_fmu_finds_no_problems(shimmed_fmu):
    assert validate_fmu(str(shimmed_fmu)) == []


# --------------------------------------------------------------------------
# status contract through fmpy
# --------------------------------------------------------------------------


def test_refused_input_returns_error_and_keeps_value(open_slave, recorder):
    slave = initialized(open_slave("refuse_u", logging_on=False))
    slave.setReal([VR_U], [2.5])
    recorder.clear()
    assert status_of(slave.setReal, [VR_U], [-1.0]) == ERROR
    assert ("refuse_u", ERROR, "logStatusError", "u = -1.0 is outside [0, inf)") in recorder.records
    assert slave.getReal([VR_U]) == [2.5]
    assert status_of(slave.setReal, [VR_U], [float("nan")]) == ERROR
    assert "u = nan is outside [0, inf)" in recorder.messages(ERROR)
    assert slave.getReal([VR_U]) == [2.5]
    # still usable: the next valid value is accepted and used
    slave.setReal([VR_U], [1.0])
    slave.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.5)
    assert slave.getReal([VR_X]) == [0.5]


def test_exit_initialization_error_for_negative_parameter(open_slave, recorder):
    slave = open_slave("neg_p")
    slave.setReal([VR_P], [-1.0])
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    assert status_of(slave.exitInitializationMode) == ERROR
    assert "p = -1.0 must be >= 0" in recorder.messages(ERROR)
    assert slave.getReal([VR_P, VR_X]) == [-1.0, 0.0]  # instance kept


def test_refused_step_returns_error_and_keeps_state(open_slave, recorder):
    slave = initialized(open_slave("refuse_step"))
    slave.setReal([VR_U], [2.0])
    slave.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.5)
    assert slave.getReal([VR_X]) == [1.0]
    slave.setReal([VR_U], [7.0])
    assert status_of(slave.doStep, 0.5, 0.5) == ERROR
    assert "probe: u == 7 refuses the step" in recorder.messages(ERROR)
    assert slave.getReal([VR_X]) == [1.0]
    assert slave.getBooleanStatus(fmi2Terminated) is False
    slave.setReal([VR_U], [2.0])
    slave.doStep(currentCommunicationPoint=0.5, communicationStepSize=0.5)
    assert slave.getReal([VR_X]) == [2.0]


def test_terminating_step_is_discard_and_terminated(open_slave):
    slave = initialized(open_slave("terminate"))
    slave.setReal([VR_U], [100.0])
    slave.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.5)  # x = 50
    assert slave.getBooleanStatus(fmi2Terminated) is False
    assert status_of(slave.doStep, 0.5, 1.0) == DISCARD  # x = 150 > 100
    assert slave.getReal([VR_X]) == [150.0]
    assert slave.getBooleanStatus(fmi2Terminated) is True
    # fmi2Reset gives a fresh slave that is no longer terminated
    slave.reset()
    initialized(slave)
    assert slave.getBooleanStatus(fmi2Terminated) is False
    assert slave.getReal([VR_U, VR_X]) == [0.0, 0.0]


def test_info_messages_follow_logging_flag(open_slave, recorder):
    quiet = initialized(open_slave("quiet", logging_on=False))
    quiet.setReal([VR_U], [1.0])
    assert recorder.messages(OK) == []

    recorder.clear()
    loud = initialized(open_slave("loud", logging_on=True))
    loud.setReal([VR_U], [1.0])
    # the text arrives verbatim: '%' in it is not used as a format
    assert ("loud", OK, "logAll", INFO_SETUP) in recorder.records
    assert ("loud", OK, "logAll", "probe info: u = 1.0 accepted") in recorder.records


def test_set_debug_logging_controls_forwarding(open_slave, recorder):
    slave = initialized(open_slave("dbg", logging_on=False))
    slave.setDebugLogging(True, [])
    recorder.clear()
    slave.setReal([VR_U], [1.0])
    assert recorder.messages(OK) == ["probe info: u = 1.0 accepted"]

    slave.setDebugLogging(True, ["logStatusError"])  # filter: info (logAll) is dropped
    recorder.clear()
    slave.setReal([VR_U], [2.0])
    assert status_of(slave.setReal, [VR_U], [-2.0]) == ERROR
    assert recorder.messages() == ["u = -2.0 is outside [0, inf)"]

    slave.setDebugLogging(True, ["logAll"])
    recorder.clear()
    slave.setReal([VR_U], [3.0])
    assert recorder.messages(OK) == ["probe info: u = 3.0 accepted"]

    slave.setDebugLogging(False, [])
    recorder.clear()
    slave.setReal([VR_U], [4.0])
    assert status_of(slave.setReal, [VR_U], [-4.0]) == ERROR
    assert recorder.messages() == ["u = -4.0 is outside [0, inf)"]  # errors always pass


def test_get_set_and_serialize_fmu_state(open_slave):
    slave = initialized(open_slave("state"))
    slave.setReal([VR_U], [1.0])
    slave.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.5)
    state = slave.getFMUstate()
    blob = slave.serializeFMUstate(state)
    slave.setReal([VR_U], [3.0])
    slave.doStep(currentCommunicationPoint=0.5, communicationStepSize=0.5)
    assert slave.getReal([VR_U, VR_X]) == [3.0, 2.0]
    slave.setFMUstate(state)
    assert slave.getReal([VR_U, VR_X]) == [1.0, 0.5]
    slave.freeFMUstate(state)

    slave.doStep(currentCommunicationPoint=0.5, communicationStepSize=0.5)
    assert slave.getReal([VR_X]) == [1.0]
    restored = slave.deSerializeFMUstate(blob)
    slave.setFMUstate(restored)
    assert slave.getReal([VR_U, VR_X]) == [1.0, 0.5]
    slave.freeFMUstate(restored)


def test_simulate_fmu_runs_the_shimmed_fmu(shimmed_fmu):
    result = fmpy.simulate_fmu(
        str(shimmed_fmu),
        start_time=0.0,
        stop_time=1.0,
        step_size=0.1,
        output_interval=0.1,
        start_values={"u": 2.0},
        output=["x"],
    )
    assert result["time"][-1] == pytest.approx(1.0)
    assert result["x"][-1] == pytest.approx(2.0)


# --------------------------------------------------------------------------
# subprocess cases: fatal path, many instances, other masters
# --------------------------------------------------------------------------


def test_fatal_makes_instance_unusable_without_crashing(fmu_dir):
    proc = run_probe("fatal_master", str(fmu_dir), MODEL_ID)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    lines = proc.stdout.splitlines()
    assert lines[-1] == "END"
    results = [
        line
        for line in lines
        if re.match(r"(STEP13|GETREAL|SETREAL|DOSTEP|TERMINATE|HEALTHY) ", line)
    ]
    expected_round = [
        "STEP13 4",
        "GETREAL 3",
        "SETREAL 3",
        "DOSTEP 4",
        "TERMINATE 3",
        "HEALTHY 1.0",
    ]
    assert results == expected_round * 5
    # the Python exception is reported as fatal, later calls as errors
    assert sum("[FATAL]" in line and "Fatal py exception" in line for line in lines) == 5
    assert "RuntimeError('probe: u == 13 raises on purpose')" in proc.stdout
    assert (
        sum(
            "instance is unusable after a fatal error" in line and line.startswith("[ERROR]")
            for line in lines
        )
        == 5 * 4
    )


def test_failed_inner_instantiate_returns_null(fmu_dir, tmp_path):
    broken = tmp_path / "broken"
    shutil.copytree(fmu_dir, broken)
    with open(broken / "resources" / "shimprobe.py", "a") as f:
        f.write("\nthis is not python(\n")
    proc = run_probe("broken_master", str(broken), MODEL_ID)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    lines = proc.stdout.splitlines()
    assert lines.count("INSTANTIATE_FAILED Failed to instantiate model") == 3
    assert "INSTANTIATED" not in lines
    # the fatal reason reaches the master although logging is off
    assert sum(line.startswith("[FATAL] Fatal py exception") for line in lines) == 3
    assert proc.stdout.count("SyntaxError") == 3


def test_hundred_instantiate_free_cycles(fmu_dir):
    proc = run_probe("cycles_master", str(fmu_dir), MODEL_ID, "100")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "CYCLES 100" in proc.stdout


def test_libcosimpy_runs_the_shimmed_fmu(shimmed_fmu):
    pytest.importorskip("libcosimpy")
    proc = run_probe("cosim_master", str(shimmed_fmu))
    assert proc.returncode == 0, proc.stdout + proc.stderr
    line = [x for x in proc.stdout.splitlines() if x.startswith("RESULT ")][-1]
    result = json.loads(line[len("RESULT ") :])
    assert result["ok"] is True
    p, u, x = result["values"]
    assert (p, u) == (1.0, 2.0)
    assert x == pytest.approx(2.0)


@pytest.fixture(scope="module")
def c_master(tmp_path_factory):
    cc = os.environ.get("CC") or "gcc"
    if shutil.which(cc) is None:
        pytest.skip(f"no C compiler ({cc})")
    d = tmp_path_factory.mktemp("cmaster")
    subprocess.run(
        [cc, "-std=c99", "-O2", "-o", str(d / "master"), str(PROBE / "c_master.c"), "-ldl"],
        check=True,
        capture_output=True,
        text=True,
    )
    return d / "master"


def _c_env(**extra):
    env = {
        k: v
        for k, v in os.environ.items()
        if k not in ("LD_PRELOAD", "TAV_LIBPYTHON", "PYTHONPATH")
    }
    # the embedded interpreter finds its standard library from the base installation
    env["PYTHONHOME"] = (
        sys.base_prefix
        if sys.base_prefix == sys.base_exec_prefix
        else f"{sys.base_prefix}:{sys.base_exec_prefix}"
    )
    env.update(extra)
    return env


_C_EXPECTED = [
    "SETUP 0",
    "ENTER 0",
    "EXIT 0",
    "SETREAL_NEG 3",
    "SETREAL_OK 0",
    "DOSTEP 0",
    "GETREAL 0",
    "X 1",
    "TERMINATE 0",
    "DONE",
]


def _c_results(stdout):
    return [line for line in stdout.splitlines() if not line.startswith("LOG ")]


def test_c_master_finds_libpython(c_master, fmu_dir, guid):
    """Nothing from the host: the shim finds a libpython itself (the soname through the loader or
    the recorded libpython.txt, test_c_host.py checks which)."""
    if find_libpython() is None:
        pytest.skip("interpreter has no shared libpython")
    assert (fmu_dir / "binaries" / "linux64" / LIBPYTHON_TXT).is_file()
    proc = subprocess.run(
        [str(c_master), str(fmu_dir), MODEL_ID, guid],
        capture_output=True,
        text=True,
        timeout=120,
        env=_c_env(),
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert _c_results(proc.stdout) == _C_EXPECTED
    assert "LOG cmaster 3 logStatusError u = -1.0 is outside [0, inf)" in proc.stdout.splitlines()


def test_c_master_without_libpython(c_master, fmu_dir, guid, tmp_path):
    """An FMU built for a CPython this machine does not have (the shim compiled for "3.99"), no
    libpython.txt: every step of the lookup fails, fmi2Instantiate returns NULL and the reason
    lists what was tried. A TAV_LIBPYTHON of another CPython is refused too (naming its version:
    the binary would kill the host on it); with the shim built for this CPython it decides."""
    libpython = find_libpython()
    if libpython is None:
        pytest.skip("interpreter has no shared libpython")
    bare = tmp_path / "bare"
    shutil.copytree(fmu_dir, bare)
    (bare / "binaries" / "linux64" / LIBPYTHON_TXT).unlink()
    compile_shim(bare / "binaries" / "linux64" / f"{MODEL_ID}.so", python_version="3.99")

    proc = subprocess.run(
        [str(c_master), str(bare), MODEL_ID, guid],
        capture_output=True,
        text=True,
        timeout=120,
        env=_c_env(),
    )
    assert proc.returncode == 3, proc.stdout + proc.stderr
    assert "INSTANTIATE_NULL" in proc.stdout
    assert (
        "libpython not found: this FMU needs the shared library of CPython 3.99 "
        "(libpython3.99.so.1.0, built with --enable-shared)"
    ) in proc.stdout
    assert "[dynamic loader: libpython3.99.so.1.0: " in proc.stdout

    proc = subprocess.run(
        [str(c_master), str(bare), MODEL_ID, guid],
        capture_output=True,
        text=True,
        timeout=120,
        env=_c_env(TAV_LIBPYTHON=str(libpython)),
    )
    assert proc.returncode == 3, proc.stdout + proc.stderr
    version = ".".join(map(str, sys.version_info[:3]))
    assert f"[TAV_LIBPYTHON={libpython}: is CPython {version}, not 3.99]" in proc.stdout

    this = f"{sys.version_info.major}.{sys.version_info.minor}"
    compile_shim(bare / "binaries" / "linux64" / f"{MODEL_ID}.so", python_version=this)
    proc = subprocess.run(
        [str(c_master), str(bare), MODEL_ID, guid],
        capture_output=True,
        text=True,
        timeout=120,
        env=_c_env(TAV_LIBPYTHON=str(libpython)),
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert _c_results(proc.stdout) == _C_EXPECTED
