"""The compiled master loop's library: loop_fmi2.c built on first use, kept in a cache.

Built by the machine's compiler (tavtools.compiler: $CC, cc, gcc or clang), else by the zig cc
of the ziglang package that builds the native FMU. A compile costs 0.3 s here, which a single
short flight would feel, so the library is kept where compilers keep theirs: the user's cache
folder ($TAV_CACHE_DIR, else $XDG_CACHE_HOME/tavmodel, else ~/.cache/tavmodel), under the
SHA-256 of the source, the flags and the compiler, written under a temporary name and renamed
(two processes building at once both end with a whole library). Nothing is written beside the
package or the user's files. A cache folder that is not the user's own, or is writable by
others, is not used: the library is then built into a temporary folder removed at exit. A
process that cannot build it gets MasterUnavailable, which the tools turn into one warning line
and fmpy's loop.
"""

from __future__ import annotations

import atexit
import ctypes
import hashlib
import os
import shutil
import stat
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Optional

from .. import compiler

SOURCE = Path(__file__).resolve().parent / "loop_fmi2.c"
# as the native FMU: no fused multiply-adds, so the loop's arithmetic is fmpy's (Python's)
FLAGS = ["-std=c99", "-O2", "-fPIC", "-shared", "-ffp-contract=off", "-Wall"]

_LIBRARY: Optional[ctypes.CDLL] = None
_FAILED: Optional[str] = None


class MasterUnavailable(RuntimeError):
    """The master loop's library cannot be built or loaded here (the message says why)."""


def _headers() -> Path:
    import fmpy

    return Path(fmpy.__file__).resolve().parent / "c-code"


def _suffix() -> str:
    return {"win32": ".dll", "darwin": ".dylib"}.get(sys.platform, ".so")


def _compile(out: Path) -> None:
    args = [*FLAGS, "-I", str(_headers()), "-o", str(out), str(SOURCE), "-lm"]
    errors = []
    try:
        compiler.run(args, "compiled master loop")
        return
    except RuntimeError as e:
        errors.append(str(e).splitlines()[0])
    try:
        from .. import zig

        cmd = [*zig.command(), "cc", *args]
        proc = subprocess.run(cmd, capture_output=True, text=True)
        if proc.returncode == 0 and out.is_file():
            return
        errors.append(f"zig cc failed (exit {proc.returncode})")
    except (zig.ZigError, OSError) as e:
        errors.append(str(e))
    raise MasterUnavailable("; ".join(errors))


def cache_folder() -> Optional[Path]:
    """The user's cache folder for the library, or None where it is not safe to use."""
    root = os.environ.get("TAV_CACHE_DIR") or (
        Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "tavmodel"
    )
    folder = Path(root) / "master"
    try:
        folder.mkdir(parents=True, exist_ok=True, mode=0o700)
        info = folder.stat()
    except OSError:
        return None
    if os.name == "posix" and (
        info.st_uid != os.getuid() or info.st_mode & (stat.S_IWGRP | stat.S_IWOTH)
    ):
        return None
    return folder


def _key() -> str:
    try:
        cc = " ".join(compiler.command("compiled master loop"))
    except RuntimeError:
        cc = "zig"
    h = hashlib.sha256(SOURCE.read_bytes() if SOURCE.is_file() else b"missing")
    h.update(" ".join([*FLAGS, cc, sys.platform]).encode())
    return h.hexdigest()[:24]


def _temporary() -> Path:
    folder = Path(tempfile.mkdtemp(prefix="tav_master_"))
    atexit.register(shutil.rmtree, folder, True)
    return folder


def library() -> ctypes.CDLL:
    """The loop's library, built (or found in the cache) and loaded once per process; raises
    MasterUnavailable."""
    global _LIBRARY, _FAILED
    if _LIBRARY is not None:
        return _LIBRARY
    if _FAILED is not None:
        raise MasterUnavailable(_FAILED)
    try:
        if not SOURCE.is_file():
            raise MasterUnavailable(f"its source {SOURCE} is missing")
        cache = cache_folder()
        out = (cache or _temporary()) / f"tav_master_{_key()}{_suffix()}"
        if not out.is_file():
            fd, tmp = tempfile.mkstemp(prefix=".tav_master_", suffix=_suffix(), dir=out.parent)
            os.close(fd)
            try:
                _compile(Path(tmp))
                os.replace(tmp, out)
            finally:
                if os.path.exists(tmp):
                    os.unlink(tmp)
        _LIBRARY = ctypes.CDLL(str(out))
    except (MasterUnavailable, OSError) as e:
        _FAILED = f"cannot build the compiled master loop ({e})"
        raise MasterUnavailable(_FAILED) from None
    return _LIBRARY
