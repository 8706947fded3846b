"""`tav build --native`: the native TAV.fmu (C, Co-Simulation and Model Exchange), FMI 2.0 or 3.0.

The C sources are generated from the model's Python (fmu_native/generate.py) into the FMU's
sources/ folder and compiled with the C compiler of tavtools.compiler ($CC, else cc, gcc or
clang); the binary needs only libc and libm. See docs/native.md.
"""

import platform
import shutil
import sys
import tempfile
import zipfile
from pathlib import Path

from fmu_native import generate

from . import compiler, paths

DEFAULT_NATIVE = paths.NATIVE_FMU
DEFAULT_NATIVE3 = paths.NATIVE_FMU3
# -std=c99: ISO C, no GNU extensions; no contraction into fused multiply-adds (the doubles must
# be the Python runtime's); -fvisibility=hidden: only the FMI functions are exported, so two
# FMUs in one process never share a symbol
CFLAGS = [
    "-std=c99",
    "-O2",
    "-fPIC",
    "-shared",
    "-ffp-contract=off",
    "-fvisibility=hidden",
    "-Wall",
    "-Wextra",
]
# tests/test_reliability.py's sanitized variant (as tests/test_native_sanitize.py's C fuzz): a
# report ends the process
SANITIZE = [
    "-O1",
    "-g",
    "-fno-omit-frame-pointer",
    "-fsanitize=address,undefined,float-cast-overflow",
    "-fno-sanitize-recover=all",
]


def platform_folder(fmi_version):
    """binaries/<folder> of the machine building the FMU (FMI 2.0 or 3.0 names)."""
    machine = platform.machine().lower()
    arch = {"amd64": "x86_64", "x86_64": "x86_64", "arm64": "aarch64", "aarch64": "aarch64"}.get(
        machine, machine
    )
    system = {"linux": "linux", "darwin": "darwin", "win32": "windows"}.get(
        sys.platform, sys.platform
    )
    if fmi_version == 3:
        return f"{arch}-{system}"
    bits = "64" if arch in ("x86_64", "aarch64") else "32"
    return {"windows": "win", "darwin": "darwin"}.get(system, system) + bits


def library_suffix():
    return {"darwin": ".dylib", "win32": ".dll"}.get(sys.platform, ".so")


def compile_library(source_dir, files, out, defines=(), sanitize=False, extra=()):
    """Compile source_dir/files (+ extra sources) into the shared library out."""
    args = CFLAGS + (SANITIZE if sanitize else []) + [f"-D{d}" for d in defines]
    args += ["-I", str(source_dir), "-o", str(out)]
    args += [str(Path(source_dir) / f) for f in files] + [str(e) for e in extra] + ["-lm"]
    compiler.run(args, "native FMU")
    return out


def tav_build_native(args):
    """`tav build --native [--fmi3] [-o FILE]`: the output checked as the other builds check
    theirs (tavtools.tables.plan), then built."""
    from .tables import plan

    default = DEFAULT_NATIVE3 if args.fmi3 else DEFAULT_NATIVE
    (out,) = plan([("--output", args.output or default, (".fmu",), "an FMU")])
    print(f"wrote {build_native(out, fmi3=args.fmi3)}")


def build_native(dest=None, fmi3=False, defines=(), sanitize=False):
    """Write the native TAV.fmu (FMI 2.0, or 3.0 with fmi3) to dest and return its path.

    defines and sanitize are for tests and benchmarks (e.g. TAV_FLOOR, the do-nothing FMU)."""
    fmi = 3 if fmi3 else 2
    dest = Path(dest or (DEFAULT_NATIVE3 if fmi3 else DEFAULT_NATIVE))
    dest.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="tav_native_") as tmp:
        root = Path(tmp) / "fmu"
        sources = root / "sources"
        token, files = generate.write_sources(sources, fmi)
        binaries = root / "binaries" / platform_folder(fmi)
        binaries.mkdir(parents=True)
        compile_library(
            sources,
            files,
            binaries / (generate.MODEL_IDENTIFIER + library_suffix()),
            defines=defines,
            sanitize=sanitize,
        )
        (root / "modelDescription.xml").write_text(generate.model_description(fmi, token, files))
        (root / "documentation").mkdir()
        (root / "documentation" / "index.html").write_text(generate.documentation(fmi))
        tmp_fmu = Path(tmp) / "TAV.fmu"
        with zipfile.ZipFile(tmp_fmu, "w", zipfile.ZIP_DEFLATED) as z:
            for path in sorted(root.rglob("*")):
                if path.is_file():
                    z.write(path, path.relative_to(root).as_posix())
        from .tables import atomic

        with atomic(dest) as tmp_dest:
            shutil.copyfile(tmp_fmu, tmp_dest)
    return dest
