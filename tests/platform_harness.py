"""Running the native TAV.fmu's binaries for other platforms on this machine: the master of
tests/c_host/platform_master.c cross-compiled by the same zig cc for each platform, and run there
(x86-64 Linux directly, Windows under Wine, ARM Linux under qemu-user with Debian's
libc6-arm64-cross). `Master(...)` is a `sim` of fmu_oracles.py: an fmpy-like result table."""

import os
import shutil
import subprocess
import tempfile
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import numpy as np

from tavtools import zig

ROOT = Path(__file__).resolve().parent.parent
MASTER_C = ROOT / "tests" / "c_host" / "platform_master.c"
AARCH64_SYSROOT = Path("/usr/aarch64-linux-gnu")

#: platform -> (zig target of the master, the FMI 2.0 folder or None)
MASTER_TARGETS = {
    "x86_64-linux": "x86_64-linux-gnu.2.17",
    "aarch64-linux": "aarch64-linux-gnu.2.17",
    "x86_64-windows": "x86_64-windows-gnu",
}


def runner_missing(platform):
    """Why this machine cannot run platform's binaries (None when it can)."""
    if platform == "x86_64-windows":
        if shutil.which("wine") is None:
            return "wine is not installed (Debian's wine64; .ci/run installs it)"
    elif platform == "aarch64-linux":
        if shutil.which("qemu-aarch64") is None:
            return "qemu-aarch64 is not installed (Debian's qemu-user; .ci/run installs it)"
        if not (AARCH64_SYSROOT / "lib" / "ld-linux-aarch64.so.1").exists():
            return f"{AARCH64_SYSROOT} has no aarch64 glibc (Debian's libc6-arm64-cross)"
    return None


def build_master(platform, dest):
    """The master compiled for platform by zig cc (with fmpy's official FMI headers)."""
    from fmu_native.generate import fmi_header_dir

    dest = Path(dest)
    exe = dest / ("platform_master.exe" if "windows" in platform else "platform_master")
    # no fused multiply-adds, as in the FMU (clang contracts a*b+c on ARM by default): the
    # master's Euler steps must round as on x86-64
    cmd = [*zig.command(), "cc", "-target", MASTER_TARGETS[platform], "-std=c99", "-O2"]
    cmd += ["-ffp-contract=off"]
    cmd += ["-Wall", "-Wextra", "-Werror", "-I", str(fmi_header_dir()), "-o", str(exe)]
    cmd += [str(MASTER_C), "-lm"] + ([] if "windows" in platform else ["-ldl"])
    subprocess.run(cmd, check=True, capture_output=True, text=True, cwd=dest)
    return exe


def wine_path(path):
    """A Unix path as Wine's Z: drive sees it."""
    return "Z:" + str(Path(path).resolve()).replace("/", "\\")


_wineserver = None


def wine_ready(env):
    """Keep one wineserver and Wine's services running between the tests' Windows runs, their
    standard streams on /dev/null. Without it every `wine` call starts a server and services
    that inherit the caller's stdout pipe and outlive the program by the server's grace time:
    subprocess.run then waits about 2.6 s a run for that pipe to close, against 0.06 s here.
    The server leaves by itself 30 s after its last client (no kill: under pytest-xdist another
    worker's program may be running in it; a second server for the same prefix exits at once)."""
    global _wineserver
    if _wineserver is None or _wineserver.poll() is not None:
        quiet = dict(
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            start_new_session=True,
        )
        _wineserver = subprocess.Popen(["wineserver", "-p30"], env=env, **quiet)
        # the services start with the first client: this one, whose streams are /dev/null
        subprocess.run(["wine", "cmd", "/c", "exit"], env=env, timeout=300, **quiet)


def run_command(platform, exe, args):
    if platform == "x86_64-windows":
        env = dict(os.environ, WINEDEBUG="-all", WINEDLLOVERRIDES="mscoree,mshtml=")
        wine_ready(env)
        return ["wine", str(exe), *args], env
    if platform == "aarch64-linux":
        return ["qemu-aarch64", "-L", str(AARCH64_SYSROOT), str(exe), *args], None
    return [str(exe), *args], None


class Variables:
    """The modelDescription's variables: name -> (kind letter, value reference), outputs."""

    def __init__(self, fmu):
        with zipfile.ZipFile(fmu) as z:
            root = ET.fromstring(z.read("modelDescription.xml"))
        self.fmi = 3 if root.get("fmiVersion").startswith("3") else 2
        self.token = root.get("guid") or root.get("instantiationToken")
        self.kinds, self.outputs = {}, []
        vars_ = root.find("ModelVariables")
        for v in vars_:
            if self.fmi == 2:
                typed = v[0].tag
                kind = {"Real": "r", "Integer": "i", "Enumeration": "e", "Boolean": "i"}[typed]
            else:
                kind = {"Float64": "r", "Int32": "i", "Enumeration": "e"}.get(v.tag)
                if kind is None:
                    continue
            self.kinds[v.get("name")] = (kind, int(v.get("valueReference")))
            if v.get("causality") == "output":
                self.outputs.append(v.get("name"))
        structure = root.find("ModelStructure")
        if self.fmi == 2:
            self.states = len(structure.findall("Derivatives/Unknown"))
            self.indicators = int(root.get("numberOfEventIndicators") or 0)
        else:
            self.states = len(structure.findall("ContinuousStateDerivative"))
            self.indicators = len(structure.findall("EventIndicator"))


class Master:
    """A `sim` of fmu_oracles for one binary of the native FMU on one platform:
    `Master(platform, exe, library, variables)(stop, dt, inputs=None, **start)` returns
    (result, log) as fmu_oracles.simulate does; `mode="me"` flies Model Exchange (Euler)."""

    def __init__(self, platform, exe, library, variables, mode="cs", timeout=600):
        self.platform, self.exe, self.library = platform, exe, library
        self.v, self.mode, self.timeout = variables, mode, timeout
        self.ends = []

    def mission(self, stop, dt, inputs, start):
        lines = [f"mode {self.mode}", f"stop {stop!r}", f"step {dt!r}"]
        lines.append(f"start {float(start.pop('start_time', 0.0))!r}")
        lines += [f"states {self.v.states}", f"indicators {self.v.indicators}"]
        for name, value in start.items():
            kind, vr = self.v.kinds[name]
            lines.append(f"set {kind} {vr} {float(value)!r}")
        if inputs is not None:
            for rec in inputs:
                for name in inputs.dtype.names[1:]:
                    kind, vr = self.v.kinds[name]
                    lines.append(f"input {kind} {vr} {float(rec[0])!r} {float(rec[name])!r}")
        for name in self.v.outputs:
            kind, vr = self.v.kinds[name]
            lines.append(f"out {kind} {vr}")
        return "\n".join(lines) + "\n"

    def __call__(self, stop, dt=0.1, inputs=None, early_return=False, **start):
        with tempfile.TemporaryDirectory(prefix="tav_master_") as tmp:
            path = Path(tmp) / "mission.txt"
            path.write_text(self.mission(stop, dt, inputs, dict(start)))
            lib, mission = self.library, path
            if self.platform == "x86_64-windows":
                lib, mission = wine_path(lib), wine_path(mission)
            args = [str(self.v.fmi), str(lib), "file:///nowhere", self.v.token, str(mission)]
            cmd, env = run_command(self.platform, self.exe, args)
            proc = subprocess.run(
                cmd, capture_output=True, text=True, timeout=self.timeout, env=env
            )
        assert proc.returncode == 0, (
            self.platform,
            proc.returncode,
            proc.stdout[-2000:],
            proc.stderr[-2000:],
        )
        return self.parse(proc.stdout)

    def parse(self, text):
        rows, log, end = [], [], None
        for line in text.splitlines():
            line = line.rstrip("\r")
            if line.startswith("# log "):
                status, _category, message = line[6:].split(" ", 2)
                log.append((int(status), message))
            elif line.startswith("# end "):
                end = line[6:]
            elif line and not line.startswith("#"):
                rows.append(tuple(float(x) for x in line.split(",")))
        assert end is not None, (self.platform, text[-2000:])
        assert not end.startswith("failed"), (self.platform, end, log[-5:])
        self.ends.append(end)
        dtype = [("time", float)] + [
            (n, np.int32 if self.v.kinds[n][0] != "r" else float) for n in self.v.outputs
        ]
        return np.array(rows, dtype=dtype), log


def extract(fmu, dest):
    with zipfile.ZipFile(fmu) as z:
        z.extractall(dest)
    return Path(dest)
