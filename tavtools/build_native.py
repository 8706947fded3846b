"""`tav build --native`: the native TAV.fmu (C, Co-Simulation and Model Exchange), FMI 2.0 or 3.0.

The C sources are generated from the model's Python (the package fmu_native.generate) into the FMU's
sources/ folder, and cross-compiled from there by zig cc (tavtools.zig) for every platform of
tavtools.platforms: Linux on x86-64 and ARM (glibc 2.17), Windows, macOS on Intel and Apple
silicon. The archive is written reproducibly (tavtools.reproducible). The sanitized variant of the
tests is built for this machine alone by its own C compiler (tavtools.compiler: $CC, else cc,
gcc or clang). See docs/native.md.
"""

import platform
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from fmu_native import generate

from . import compiler, macho, paths, platforms, reproducible, zig

DEFAULT_NATIVE = paths.NATIVE_FMU
DEFAULT_NATIVE3 = paths.NATIVE_FMU3
CFLAGS = list(compiler.NATIVE_CFLAGS)
# tests/fmu/test_reliability.py's sanitized variant (as tests/native/test_native_sanitize.py's
# C fuzz): a report ends the process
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


def host_platform():
    """The tavtools.platforms name of this machine (None where the native FMU has no binary)."""
    name = platform_folder(3)
    return name if name in platforms.NAMES else None


def tav_build_native(args):
    """`tav build --native [--fmi3] [--platforms P ...] [-o FILE]`: the output checked as the
    other builds check theirs (tavtools.tables.plan), then built."""
    from .tables import plan

    fmi = 3 if args.fmi3 else 2
    chosen = platforms.select(args.platforms, fmi)  # a wrong name is refused before anything
    default = DEFAULT_NATIVE3 if args.fmi3 else DEFAULT_NATIVE
    (out,) = plan([("--output", args.output or default, (".fmu",), "an FMU")])
    timings = {}
    path = build_native(out, fmi3=args.fmi3, platforms=[p.name for p in chosen], timings=timings)
    folders = ", ".join(f"{p.name} ({timings[p.name]:.1f} s)" for p in chosen)
    print(f"wrote {path}: {folders}")


def _compile_all(sources, files, chosen, defines, timings):
    """{platform name: the thin binary's bytes}, compiled two at a time (the machines these
    builds run on have two cores; zig compiles each platform's files on one)."""

    def one(p):
        start = time.perf_counter()
        with tempfile.TemporaryDirectory(prefix="tav_bin_") as tmp:
            lib = zig.compile_shared(
                p.name,
                p.zig_target,
                sources,
                files,
                Path(tmp) / (generate.MODEL_IDENTIFIER + p.suffix),
                defines=defines,
            )
            data = lib.read_bytes()
        timings[p.name] = time.perf_counter() - start
        return data

    with ThreadPoolExecutor(max_workers=2) as pool:
        results = {p.name: pool.submit(one, p) for p in chosen}
    # every failure is known before one is raised; the first in PLATFORMS' order is named
    return {name: future.result() for name, future in results.items()}


def _binaries(fmi, chosen, built):
    """{zip entry name: bytes} of binaries/ for the FMI version: FMI 3.0 one thin binary a
    platform, FMI 2.0 the folders of platforms.fmi2_folders, darwin64 one universal Mach-O."""
    name = generate.MODEL_IDENTIFIER
    if fmi == 3:
        return {f"binaries/{p.name}/{name}{p.suffix}": built[p.name] for p in chosen}
    out = {}
    for folder, group in platforms.fmi2_folders(chosen).items():
        thin = [built[p.name] for p in group]
        data = thin[0] if len(thin) == 1 else macho.fat(thin)
        out[f"binaries/{folder}/{name}{group[0].suffix}"] = data
    return out


def build_native(
    dest=None, fmi3=False, defines=(), sanitize=False, platforms=None, timings=None, host=False
):
    """Write the native TAV.fmu (FMI 2.0, or 3.0 with fmi3) to dest and return its path.

    platforms: tavtools.platforms names (default: all the FMI version has folders for).
    defines, sanitize and host are for tests and benchmarks (e.g. TAV_FLOOR, the do-nothing
    FMU): a sanitized or a host FMU holds one binary, for this machine, built by its own C
    compiler (tavtools.compiler; benchmarks/native_step_cost.py --against compares it with zig's
    build). timings, a dict, receives the seconds each platform took. Nothing is written to dest
    unless every platform built."""
    from . import platforms as known
    from .tables import atomic

    fmi = 3 if fmi3 else 2
    dest = Path(dest or (DEFAULT_NATIVE3 if fmi3 else DEFAULT_NATIVE))
    timings = {} if timings is None else timings
    reproducible.date_time()  # a malformed SOURCE_DATE_EPOCH is refused before any work
    with tempfile.TemporaryDirectory(prefix="tav_native_") as tmp:
        sources = Path(tmp) / "sources"
        token, files = generate.write_sources(sources, fmi)
        entries = {
            f"sources/{p.relative_to(sources).as_posix()}": p.read_bytes()
            for p in sorted(sources.rglob("*"))
            if p.is_file()
        }
        if sanitize or host:
            lib = Path(tmp) / (generate.MODEL_IDENTIFIER + library_suffix())
            start = time.perf_counter()
            compile_library(sources, files, lib, defines=defines, sanitize=sanitize)
            timings[platform_folder(fmi)] = time.perf_counter() - start
            entries[f"binaries/{platform_folder(fmi)}/{lib.name}"] = lib.read_bytes()
        else:
            chosen = known.select(platforms, fmi)
            built = _compile_all(sources, files, chosen, defines, timings)
            entries.update(_binaries(fmi, chosen, built))
        date = reproducible.generation_date()
        entries["modelDescription.xml"] = generate.model_description(
            fmi, token, files, generation_date=date
        ).encode()
        entries["documentation/index.html"] = generate.documentation(fmi).encode()
        with atomic(dest) as tmp_dest:
            reproducible.write_zip(tmp_dest, entries.items())
    return dest
