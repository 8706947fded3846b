"""The native TAV.fmu on every platform it carries a binary for (tavtools.platforms).

- Each binary read as a file with LIEF (ELF, PE, Mach-O): its architecture, the libraries it
  loads (Linux: libc and libm at GLIBC_2.17 or older; Windows: KERNEL32 and the Universal C
  Runtime, no MinGW runtime DLL; macOS: libSystem), its exports (exactly the functions of the
  official FMI header: every one the modelDescription's CS and ME interfaces promise, no other),
  the macOS install name and minimum OS.
- The binaries that run here, run: a master (tests/c_host/platform_master.c) compiled for the
  platform by the same zig cc flies the fmu_oracles missions (dynamics 1-4, an input step, the
  three stops, planet mode) and a fixed-step Model Exchange run under Wine (Windows) and
  qemu-user (ARM Linux); each run passes its oracle and its rows equal the x86-64 Linux master's
  to RTOL, with the same row count and end. The darwin binaries cannot run here.
- Reproducible: a second build in another folder gives the same bytes, native and pythonfmu.
- Bad input: an unknown --platforms name, a failing toolchain, nothing half-written.
"""

import os
import re
import shutil
import struct
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

import fmu_oracles as oracles
import platform_harness as ph
from native_helpers import assert_tables_close
from tavtools import macho, platforms, reproducible, zig

lief = pytest.importorskip("lief")
lief.logging.disable()

ROOT = Path(__file__).resolve().parents[2]
TAV = str(Path(sys.executable).parent / "tav")
#: another platform's rows against x86-64 Linux's: Windows' C runtime computes exp/pow by
#: other code (MinGW's exp, the UCRT's pow), a few ulps apart, amplified along a flight (the
#: phugoid entry most: measured up to ~7e-9); ARM Linux runs the same glibc code (0 measured)
RTOL = 1e-8

FMI2_FOLDERS = {"linux64": ".so", "win64": ".dll", "darwin64": ".dylib"}


def fmi_functions(fmi):
    """Every function name of the official FMI header fmpy ships (fmiXFunctions.h)."""
    from fmu_native.generate import fmi_header_dir

    text = (fmi_header_dir() / f"fmi{fmi}Functions.h").read_text()
    return set(re.findall(rf"#define\s+(fmi{fmi}\w+)\s+fmi{fmi}FullName\(", text))


@pytest.fixture(scope="module")
def fmus(native_fmu, native3_fmu, tmp_path_factory):
    """{fmi: (fmu path, extracted folder)}."""
    out = {}
    for fmi, fmu in ((2, native_fmu), (3, native3_fmu)):
        out[fmi] = (fmu, ph.extract(fmu, tmp_path_factory.mktemp(f"platforms{fmi}")))
    return out


# --- the archive: every platform, where FMI puts it ---------------------------------------


def test_fmi2_and_fmi3_fmus_carry_every_platform(fmus):
    names2 = set(zipfile.ZipFile(fmus[2][0]).namelist())
    assert {n for n in names2 if n.startswith("binaries/")} == {
        f"binaries/{folder}/TAV{suffix}" for folder, suffix in FMI2_FOLDERS.items()
    }
    names3 = set(zipfile.ZipFile(fmus[3][0]).namelist())
    assert {n for n in names3 if n.startswith("binaries/")} == {
        f"binaries/{p}/TAV{s}"
        for p, s in (
            ("x86_64-linux", ".so"),
            ("aarch64-linux", ".so"),
            ("x86_64-windows", ".dll"),
            ("x86_64-darwin", ".dylib"),
            ("aarch64-darwin", ".dylib"),
        )
    }
    assert "sources/buildDescription.xml" in names3
    # fmpy on this machine reads the FMU as one for its own platform, and says which others
    from fmpy import platform, platform_tuple, supported_platforms

    assert {"linux64", "win64", "darwin64", "c-code"} <= set(supported_platforms(str(fmus[2][0])))
    assert (fmus[2][1] / "binaries" / platform / "TAV.so").is_file()
    assert (fmus[3][1] / "binaries" / platform_tuple / "TAV.so").is_file()


def test_tav_info_prints_the_binaries_and_the_sha256(fmus):
    for fmi, (fmu, _) in fmus.items():
        out = subprocess.run([TAV, "info", str(fmu)], capture_output=True, text=True, check=True)
        digest = reproducible.sha256(fmu)
        assert re.search(rf"SHA-256\s+{digest}$", out.stdout, re.M), out.stdout[:800]
        line = re.search(r"Binaries\s+(.*)$", out.stdout, re.M).group(1)
        if fmi == 2:
            assert line == ("darwin64: TAV.dylib (x86_64, arm64); linux64: TAV.so; win64: TAV.dll")
        else:
            assert "aarch64-linux: TAV.so" in line and "x86_64-darwin: TAV.dylib (x86_64)" in line
            assert line.count(": TAV.") == 5


# --- each binary as a file: imports, exports, architecture ----------------------------------


def _glibc_versions(elf):
    return {
        aux.name for req in elf.symbols_version_requirement for aux in req.get_auxiliary_symbols()
    }


@pytest.mark.parametrize(
    "fmi, folder, machine",
    [(2, "linux64", "X86_64"), (3, "x86_64-linux", "X86_64"), (3, "aarch64-linux", "AARCH64")],
)
def test_linux_binaries_need_glibc_2_17_libc_and_libm_only(fmus, fmi, folder, machine):
    elf = lief.parse(str(fmus[fmi][1] / "binaries" / folder / "TAV.so"))
    assert elf.header.machine_type.name == machine
    assert set(elf.libraries) <= {"libc.so.6", "libm.so.6"}, list(elf.libraries)
    versions = _glibc_versions(elf)
    assert versions and all(v.startswith("GLIBC_") for v in versions), versions
    newest = max(tuple(int(x) for x in v[6:].split(".")) for v in versions)
    assert newest <= (2, 17), versions
    assert {f.name for f in elf.exported_functions} == fmi_functions(fmi)


@pytest.mark.parametrize("fmi, folder", [(2, "win64"), (3, "x86_64-windows")])
def test_windows_binaries_need_only_system_dlls(fmus, fmi, folder):
    pe = lief.parse(str(fmus[fmi][1] / "binaries" / folder / "TAV.dll"))
    assert pe.header.machine.name == "AMD64"
    dlls = {i.name.lower() for i in pe.imports}
    # KERNEL32 and the Universal C Runtime's API sets (a part of Windows since 10); nothing a
    # user would have to carry: no libgcc_s, libwinpthread, msvcp or vcruntime
    others = {d for d in dlls if d != "kernel32.dll" and not d.startswith("api-ms-win-crt-")}
    assert "kernel32.dll" in dlls and not others, sorted(dlls)
    assert {f.name for f in pe.exported_functions} == fmi_functions(fmi)
    # no debug file named in the binary (a build path), only the reproducible-build stamp
    assert {d.type.name for d in pe.debug} <= {"REPRO"}


def _macho_slices(path):
    fat = lief.MachO.parse(str(path))
    return [fat.at(i) for i in range(fat.size)]


@pytest.mark.parametrize(
    "fmi, folder, archs",
    [
        (2, "darwin64", ["X86_64", "ARM64"]),
        (3, "x86_64-darwin", ["X86_64"]),
        (3, "aarch64-darwin", ["ARM64"]),
    ],
)
def test_macos_binaries_need_only_libsystem(fmus, fmi, folder, archs):
    path = fmus[fmi][1] / "binaries" / folder / "TAV.dylib"
    slices = _macho_slices(path)
    assert [b.header.cpu_type.name for b in slices] == archs
    minimum = {"X86_64": [10, 13, 0], "ARM64": [11, 0, 0]}
    for b in slices:
        loads = {lib.name for lib in b.libraries if lib.command.name != "ID_DYLIB"}
        ids = [lib.name for lib in b.libraries if lib.command.name == "ID_DYLIB"]
        assert loads == {"/usr/lib/libSystem.B.dylib"}, loads
        assert ids == ["@rpath/TAV.dylib"]
        exported = {f.name for f in b.exported_functions}
        fmi_names = {n[1:] for n in exported if n.startswith("_fmi")}
        assert fmi_names == fmi_functions(fmi)
        # beside them only what the linker defines in every dylib
        assert exported - {f"_{n}" for n in fmi_names} <= {"___dso_handle", "__mh_dylib_header"}
        # LC_BUILD_VERSION, or LC_VERSION_MIN_MACOSX for a target older than 10.14
        minos = b.build_version.minos if b.has_build_version else b.version_min.version
        assert list(minos) == minimum[b.header.cpu_type.name]


def test_universal_binary_is_what_lipo_reads(fmus, tmp_path):
    """macho.fat against LLVM's lipo where it is installed (Debian's llvm), and always against
    its own format: aligned slices holding the thin files byte for byte."""
    thin = [
        (fmus[3][1] / "binaries" / p / "TAV.dylib").read_bytes()
        for p in ("x86_64-darwin", "aarch64-darwin")
    ]
    data = macho.fat(thin)
    magic, n = struct.unpack_from(">II", data)
    assert (magic, n) == (macho.FAT_MAGIC, 2)
    for i, original in enumerate(thin):
        _, _, offset, size, align = struct.unpack_from(">iiIII", data, 8 + 20 * i)
        assert offset % (1 << align) == 0 and data[offset : offset + size] == original
    assert macho.architectures(data) == ["x86_64", "arm64"]
    (tmp_path / "fat.dylib").write_bytes(data)
    assert [b.header.cpu_type.name for b in _macho_slices(tmp_path / "fat.dylib")] == [
        "X86_64",
        "ARM64",
    ]
    with pytest.raises(macho.MachOError, match="same architecture"):
        macho.fat([thin[0], thin[0]])
    with pytest.raises(macho.MachOError, match="not a thin"):
        macho.fat([b"\x7fELF" + bytes(60)])
    lipo = shutil.which("llvm-lipo") or shutil.which("llvm-lipo-14")
    if lipo is None:
        pytest.skip("llvm-lipo is not installed (Debian's llvm): checked by LIEF only")
    info = subprocess.run(
        [lipo, "-info", str(tmp_path / "fat.dylib")], capture_output=True, text=True, check=True
    ).stdout
    assert "x86_64 arm64" in info
    subprocess.run(
        [
            lipo,
            str(tmp_path / "fat.dylib"),
            "-thin",
            "arm64",
            "-output",
            str(tmp_path / "arm64.dylib"),
        ],
        check=True,
    )
    assert (tmp_path / "arm64.dylib").read_bytes() == thin[1]


# --- the binaries run, where this machine can run them --------------------------------------

#: the oracle missions of fmu_oracles.py, each a function of `sim` (its checks run on the rows)
ORACLE_MISSIONS = {
    "dynamics1-boost": lambda sim: oracles.dynamics1(sim, 3.0, 4.0, 0.5),
    "dynamics1-glide": lambda sim: oracles.dynamics1(sim, 15.0, 3.0, 0.0),
    "input-step": oracles.boost_cut_off_to_glide,
    "dynamics2": lambda sim: oracles.dynamics2(sim, *oracles.DYNAMICS2_CASES[0]),
    "dynamics3": oracles.dynamics3,
    "planet-mode-mars": lambda sim: oracles.planet_scales(sim, 2, 3, start_time=100.0),
    "planet-mode-titan": lambda sim: oracles.planet_scales(sim, 4, 1),
    "altitude-at-orbit": oracles.altitude_at_orbit,
}


def _terminal_events(sim):
    for name, start in oracles.TERMINAL_EVENTS.items():
        res, _ = sim(2000.0 if name == "ground" else 60.0, 1.0, **start)
        expected, rel = oracles.expected_event(name)
        assert res["event"][-1] == oracles.EVENT_CODES[name]
        for out, value in expected.items():
            assert res[out][-1] == pytest.approx(value, rel=rel, abs=0), (name, out)


#: the level-4 Earth entry with its phugoid, to rest, on the rotating Earth
EARTH_ENTRY = dict(
    planet=1,
    dynamics=4,
    V_0=7000.0,
    h_0=100000.0,
    theta_0=-0.05,
    Lambda=1.0,
    V_rest=1500.0,
    rotation=1,
)


def _level4(sim):
    """Dynamics 4: the Earth entry with its phugoid, to rest, in the US 1976 atmosphere on the
    rotating Earth; the Mars glide due west in the tabulated Mars atmosphere, to the ground."""
    res, _ = sim(2000.0, 5.0, **EARTH_ENTRY, atmosphere=1)
    assert res["event"][-1] == oracles.EVENT_CODES["rest"]
    assert res["V"][-1] == pytest.approx(1500.0, rel=1e-12)
    res, _ = sim(
        2000.0,
        5.0,
        planet=2,
        dynamics=4,
        V_0=3200.0,
        h_0=50000.0,
        theta_0=0.0,
        Lambda=0.5,
        rotation=2,
        atmosphere=1,
    )
    assert res["event"][-1] == oracles.EVENT_CODES["ground"] and res["h"][-1] == 0.0


ORACLE_MISSIONS["terminal-events"] = _terminal_events
ORACLE_MISSIONS["dynamics4"] = _level4


def _model_exchange(sim):
    """Model Exchange with Euler steps of 0.01: a point-mass glide to rest (dynamics 3) and the
    level-4 Earth entry to rest; the stop is an event the master finds by the indicators."""
    res, _ = sim(40.0, 0.01, dynamics=3, upsilon_0=6.0, Lambda=3.0, eta=0.0, upsilon_rest=1.0)
    assert res["event"][-1] == oracles.EVENT_CODES["rest"]
    res, _ = sim(2000.0, 0.05, **EARTH_ENTRY, atmosphere=0)
    assert res["event"][-1] == oracles.EVENT_CODES["rest"]


class Recorder:
    """A sim that keeps every (result, log) it returned, in order."""

    def __init__(self, sim):
        self.sim, self.runs = sim, []

    def __call__(self, *args, **kw):
        res, log = self.sim(*args, **kw)
        self.runs.append(res)
        return res, log


#: (platform, FMI version) -> the binary's folder in the FMU; (aarch64-linux, 2): FMI 2.0 has no
#: folder for it, so that binary is compiled from the FMI 2.0 FMU's sources/ as an importer that
#: builds from source does (the same zig cc and flags as the build's)
FOLDERS = {
    ("x86_64-linux", 2): "linux64",
    ("x86_64-linux", 3): "x86_64-linux",
    ("x86_64-windows", 2): "win64",
    ("x86_64-windows", 3): "x86_64-windows",
    ("aarch64-linux", 2): None,
    ("aarch64-linux", 3): "aarch64-linux",
}


@pytest.fixture(scope="module")
def masters(tmp_path_factory):
    """{platform: the master compiled for it}."""
    d = tmp_path_factory.mktemp("masters")
    out = {}
    for platform in ph.MASTER_TARGETS:
        (d / platform).mkdir()
        out[platform] = ph.build_master(platform, d / platform)
    return out


def _library(fmus, platform, fmi, tmp_path_factory):
    folder = FOLDERS[(platform, fmi)]
    fmu_dir = fmus[fmi][1]
    if folder is not None:
        suffix = ".dll" if "windows" in platform else ".so"
        return fmu_dir / "binaries" / folder / f"TAV{suffix}"
    from fmu_native.generate import sources

    out = tmp_path_factory.mktemp("fmi2-aarch64") / "TAV.so"
    return zig.compile_shared(
        platform, platforms.by_name(platform).zig_target, fmu_dir / "sources", sources(2), out
    )


@pytest.fixture(scope="module")
def reference(fmus, masters, tmp_path_factory):
    """{(fmi, mode, mission): the x86-64 Linux master's rows}, computed once."""
    cache = {}

    def rows(fmi, mode, mission):
        key = (fmi, mode, mission)
        if key not in cache:
            lib = _library(fmus, "x86_64-linux", fmi, tmp_path_factory)
            v = ph.Variables(fmus[fmi][0])
            rec = Recorder(ph.Master("x86_64-linux", masters["x86_64-linux"], lib, v, mode))
            (_model_exchange if mode == "me" else ORACLE_MISSIONS[mission])(rec)
            cache[key] = rec.runs
        return cache[key]

    return rows


def test_the_x86_64_master_gives_fmpy_s_rows(fmus, masters):
    """The master is a faithful importer: on this machine its Co-Simulation rows are fmpy's
    (simulate_fmu) bit for bit, on a boost to orbit and the input step."""
    for fmi in (2, 3):
        fmu = fmus[fmi][0]
        lib = _library(fmus, "x86_64-linux", fmi, None)
        m = ph.Master("x86_64-linux", masters["x86_64-linux"], lib, ph.Variables(fmu))
        ours, _ = m(60.0, 1.0, **oracles.TERMINAL_EVENTS["orbit"])
        kw = dict(early_return=True) if fmi == 3 else {}
        theirs, _ = oracles.simulate(fmu, 60.0, 1.0, **kw, **oracles.TERMINAL_EVENTS["orbit"])
        assert_tables_close(theirs, ours, 0.0, label=f"fmi{fmi}")
        signal = np.array(
            [(0.0, 0.5, 4.0), (12.0, 0.5, 4.0), (12.0, 0.0, 4.0), (35.0, 0.0, 4.0)],
            dtype=[("time", float), ("eta", float), ("Lambda", float)],
        )
        ours, _ = m(35.0, 0.1, inputs=signal, dynamics=1, upsilon_0=3.0)
        theirs, _ = oracles.simulate(fmu, 35.0, 0.1, signal, **kw, dynamics=1, upsilon_0=3.0)
        assert_tables_close(theirs, ours, 0.0, label=f"fmi{fmi} input step")


RUN_CASES = [
    (platform, fmi, mode, mission)
    for platform in ("x86_64-windows", "aarch64-linux")
    for fmi in (2, 3)
    for mode, mission in [("cs", m) for m in ORACLE_MISSIONS] + [("me", "euler")]
]


@pytest.mark.parametrize(
    "platform, fmi, mode, mission",
    RUN_CASES,
    ids=[f"{p}-fmi{f}-{mode}-{m}" for p, f, mode, m in RUN_CASES],
)
def test_other_platforms_fly_the_oracle_missions_as_x86_64_linux(
    fmus, masters, reference, tmp_path_factory, platform, fmi, mode, mission
):
    why = ph.runner_missing(platform)
    if why and os.environ.get("CI"):  # .ci/run installs them: a skip there would hide a gap
        pytest.fail(f"CI must run the {platform} binaries: {why}")
    if why:
        pytest.skip(why)
    lib = _library(fmus, platform, fmi, tmp_path_factory)
    master = ph.Master(platform, masters[platform], lib, ph.Variables(fmus[fmi][0]), mode)
    rec = Recorder(master)
    (_model_exchange if mode == "me" else ORACLE_MISSIONS[mission])(rec)  # its oracle's checks
    ref = reference(fmi, mode, mission)
    assert len(rec.runs) == len(ref)
    for ours, theirs in zip(rec.runs, ref):
        assert len(ours) == len(theirs)
        assert ours["event"][-1] == theirs["event"][-1]
        assert_tables_close(theirs, ours, RTOL, label=f"{platform} fmi{fmi} {mission}")
    if platform == "aarch64-linux":  # the same glibc code, the same instructions' rounding
        for ours, theirs in zip(rec.runs, ref):
            assert_tables_close(theirs, ours, 0.0, label=f"{platform} bit for bit")


# --- reproducible builds ------------------------------------------------------------------


def test_a_second_native_build_elsewhere_gives_the_same_bytes(fmus, tmp_path):
    """Another folder, another working directory, another TMPDIR, later: the same bytes."""
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    env = dict(os.environ, TMPDIR=str(tmp))
    for fmi, (fmu, _) in fmus.items():
        out = tmp_path / f"fmi{fmi}" / "TAV.fmu"
        cmd = [TAV, "build", "--native", "-o", str(out)] + (["--fmi3"] if fmi == 3 else [])
        subprocess.run(cmd, check=True, cwd=tmp_path, env=env, capture_output=True)
        assert out.read_bytes() == fmu.read_bytes(), f"fmi{fmi}"
        with zipfile.ZipFile(out) as z:
            names = [i.filename for i in z.infolist()]
            assert names == sorted(names)
            assert {i.date_time for i in z.infolist()} == {reproducible.ZIP_EPOCH}
            for i in z.infolist():
                data = z.read(i)
                assert str(ROOT).encode() not in data and str(tmp_path).encode() not in data


def test_source_date_epoch_stamps_the_archive_and_the_description(tmp_path):
    env = dict(os.environ, SOURCE_DATE_EPOCH="1767225600")  # 2026-01-01T00:00:00Z
    outs = []
    for name in ("a", "b"):
        out = tmp_path / name / "TAV.fmu"
        subprocess.run(
            [TAV, "build", "--native", "--platforms", "x86_64-linux", "-o", str(out)],
            check=True,
            env=env,
            capture_output=True,
        )
        outs.append(out.read_bytes())
    assert outs[0] == outs[1]
    with zipfile.ZipFile(tmp_path / "a" / "TAV.fmu") as z:
        assert {i.date_time for i in z.infolist()} == {(2026, 1, 1, 0, 0, 0)}
        xml = z.read("modelDescription.xml").decode()
    assert 'generationDateAndTime="2026-01-01T00:00:00Z"' in xml
    bad = subprocess.run(
        [TAV, "build", "--native", "-o", str(tmp_path / "c" / "TAV.fmu")],
        env=dict(env, SOURCE_DATE_EPOCH="yesterday"),
        capture_output=True,
        text=True,
    )
    assert bad.returncode == 1 and "SOURCE_DATE_EPOCH='yesterday'" in bad.stderr
    assert not (tmp_path / "c" / "TAV.fmu").exists()


def test_pythonfmu_fmus_build_reproducibly(tav_fmu, tav3_fmu, propulsion_fmu, tmp_path):
    """The pythonfmu builds, rebuilt elsewhere: the same bytes (their random GUID and build
    time replaced, tavtools.reproducible), and the GUID is what the archive's bytes give."""
    code = (
        "import sys; from tavtools.build_propulsion import build_propulsion; "
        "build_propulsion(sys.argv[1])"
    )
    rebuilt = {
        tav_fmu: [TAV, "build", "-o", str(tmp_path / "TAV.fmu")],
        tav3_fmu: [TAV, "build", "--fmi3", "-o", str(tmp_path / "fmi3" / "TAV.fmu")],
        propulsion_fmu: [sys.executable, "-c", code, str(tmp_path / "Propulsion.fmu")],
    }
    for fmu, cmd in rebuilt.items():
        subprocess.run(cmd, check=True, cwd=tmp_path, capture_output=True)
        again = Path(cmd[-1])
        assert again.read_bytes() == fmu.read_bytes(), fmu.name
        with zipfile.ZipFile(fmu) as z:
            xml = z.read("modelDescription.xml").decode()
        assert "generationDateAndTime" not in xml
        token = re.search(r'(?:guid|instantiationToken)="([^"]+)"', xml).group(1)
        assert re.fullmatch(
            r"[0-9a-f]{8}-[0-9a-f]{4}-4[0-9a-f]{3}-[89ab][0-9a-f]{3}-[0-9a-f]{12}", token
        )


# --- bad input ------------------------------------------------------------------------------


def test_an_unknown_platform_is_refused_with_the_list(tmp_path):
    out = tmp_path / "TAV.fmu"
    p = subprocess.run(
        [TAV, "build", "--native", "--platforms", "riscv64-linux", "-o", str(out)],
        capture_output=True,
        text=True,
    )
    assert p.returncode == 1 and len(p.stderr.strip().splitlines()) == 1
    assert "unknown platform 'riscv64-linux'" in p.stderr
    for name in platforms.NAMES:
        assert name in p.stderr
    p = subprocess.run(
        [TAV, "build", "--native", "--platforms", "aarch64-linux", "-o", str(out)],
        capture_output=True,
        text=True,
    )
    assert p.returncode == 1 and "FMI 2.0 names no binaries folder" in p.stderr
    assert "--fmi3" in p.stderr
    assert not out.exists() and list(tmp_path.iterdir()) == []
    p = subprocess.run(
        [TAV, "build", "--platforms", "x86_64-linux", "-o", str(out)],
        capture_output=True,
        text=True,
    )
    assert p.returncode == 1 and "--platforms needs --native" in p.stderr


def test_platforms_restrict_the_build(tmp_path):
    out = tmp_path / "TAV.fmu"
    p = subprocess.run(
        [
            TAV,
            "build",
            "--native",
            "--fmi3",
            "--platforms",
            "aarch64-linux,x86_64-windows",
            "-o",
            str(out),
        ],
        capture_output=True,
        text=True,
        check=True,
    )
    assert "aarch64-linux" in p.stdout and "x86_64-windows" in p.stdout
    names = {n for n in zipfile.ZipFile(out).namelist() if n.startswith("binaries/")}
    assert names == {"binaries/aarch64-linux/TAV.so", "binaries/x86_64-windows/TAV.dll"}


def test_a_failing_toolchain_names_the_platform_and_leaves_nothing(tmp_path):
    from tavtools.build_native import build_native

    dest = tmp_path / "out" / "TAV.fmu"
    dest.parent.mkdir()
    with pytest.raises(zig.ZigError) as e:
        # a define that breaks every file that includes math.h: the compiler's own error
        build_native(dest, defines=["sqrt=@"], platforms=["x86_64-windows", "x86_64-linux"])
    message = str(e.value)
    assert message.startswith("platform x86_64-linux: zig cc -target x86_64-linux-gnu.2.17")
    assert "error" in message.split("failed", 1)[1] and "\n" not in message
    assert "sqrt" in e.value.output
    assert list(dest.parent.iterdir()) == []
