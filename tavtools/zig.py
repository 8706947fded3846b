"""The cross-compiler of the native TAV.fmu: ``zig cc`` from the PyPI package ``ziglang``.

Why zig: one PyPI wheel (a dependency of the project, so the README's install brings it) holds
clang, lld, the glibc symbol-version stubs, MinGW-w64's C runtime and the macOS libSystem stubs,
so that the five platforms of tavtools.platforms build on any machine with no SDK and no system
package; the version is pinned in pyproject.toml, so one commit gives one set of bytes.

zig keeps what it compiled in its global cache (``ZIG_GLOBAL_CACHE_DIR``, default
~/.cache/zig): the first Windows build compiles MinGW's C runtime (about 80 s on 2 cores), every
later one takes seconds.
"""

import os
import shlex
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import List, Sequence

from . import compiler

__all__ = ["ZigError", "command", "compile_shared"]

#: the native FMU's flags (tavtools.compiler), and nothing of the build machine in the file: no
#: debug information (which holds the build folder), symbols stripped (-s); zig's clang makes
#: __DATE__ and __TIME__ an error
FLAGS = [*compiler.NATIVE_CFLAGS, "-g0", "-s"]


class ZigError(RuntimeError):
    """The toolchain is missing or a compilation failed; the message names the platform and the
    first error, ``output`` holds the command and all the compiler said."""

    def __init__(self, message: str, output: str = ""):
        super().__init__(message)
        self.output = output


def command() -> List[str]:
    """The words that run zig: the ziglang package's binary (the one this Python installed)."""
    try:
        import ziglang
    except ImportError as exc:
        raise ZigError(
            "cannot build the native FMU: the package ziglang is not installed "
            f"({exc}); `pip install ziglang` (a dependency of tavmodel) brings zig cc"
        ) from None
    exe = Path(ziglang.__file__).resolve().parent / ("zig.exe" if os.name == "nt" else "zig")
    if not exe.is_file():
        raise ZigError(f"cannot build the native FMU: ziglang has no zig binary at {exe}")
    return [str(exe)]


def _first_error(text: str) -> str:
    for line in text.splitlines():
        if "error" in line.lower():
            return line.strip()
    lines = [ln.strip() for ln in text.splitlines() if ln.strip()]
    return lines[0] if lines else "(no output)"


def compile_shared(
    platform_name: str,
    target: str,
    source_dir: Path,
    files: Sequence[str],
    out: Path,
    defines: Sequence[str] = (),
) -> Path:
    """Compile source_dir/files for zig's target into the shared library out.

    The library is linked in a fresh folder under its final name (a DLL carries its own name in
    its export table, so the name, not the folder, must be the same from build to build) and only
    it is kept: the import library and any debug file are left behind. Raises ZigError naming
    platform_name and the first compiler error."""
    out = Path(out)
    source_dir = Path(source_dir).resolve()
    with tempfile.TemporaryDirectory(prefix="tav_zig_") as tmp:
        linked = Path(tmp) / out.name
        # relative file names from inside sources/, so that no absolute path reaches the compiler
        # where it could be written into an object (assert messages, symbol tables)
        cmd = [*command(), "cc", "-target", target, *FLAGS, *[f"-D{d}" for d in defines]]
        cmd += ["-I", ".", "-o", str(linked), *files, "-lm"]
        if "-macos" in target:
            # the library's own name, as a Mach-O records it (a linker writes the output path,
            # here a temporary folder): @rpath/<name>, what CMake gives a shared library
            cmd.append(f"-Wl,-install_name,@rpath/{out.name}")
        try:
            proc = subprocess.run(cmd, cwd=source_dir, capture_output=True, text=True)
        except OSError as exc:
            raise ZigError(f"platform {platform_name}: cannot run zig: {exc}") from None
        if proc.returncode != 0 or not linked.is_file():
            text = proc.stderr + proc.stdout
            raise ZigError(
                f"platform {platform_name}: zig cc -target {target} failed "
                f"(exit {proc.returncode}): {_first_error(text)}",
                output=f"command: {' '.join(shlex.quote(c) for c in cmd)}\n{text}",
            )
        out.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(linked, out)
    return out


if __name__ == "__main__":  # `python -m tavtools.zig ARGS`: zig itself, for experiments
    sys.exit(subprocess.call([*command(), *sys.argv[1:]]))
