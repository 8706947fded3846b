"""The C compiler the tools build with, found one way for all of them: the FMI status shims
(tavtools.shim, tavtools.shim_fmi3) and the native TAV.fmu (tavtools.build_native).

``$CC`` split as a shell splits it (``CC="ccache gcc"``, a quoted path with spaces), else the
first of cc, gcc and clang on PATH. A ``$CC`` whose program is missing is an error, not a
reason to take another compiler: the user asked for that one.
"""

import os
import shlex
import shutil
import subprocess
from typing import List, Sequence

__all__ = ["FALLBACKS", "NATIVE_CFLAGS", "command", "run"]

#: the compilers looked for on PATH when $CC is unset or empty, in this order
FALLBACKS = ("cc", "gcc", "clang")
#: the native TAV.fmu's flags, whichever compiler builds it (zig cc for the shipped binaries,
#: this machine's for the sanitized test build): -std=c99: ISO C, no GNU extensions; no
#: contraction into fused multiply-adds (the doubles must be the Python runtime's);
#: -fvisibility=hidden: only the FMI functions are exported, so two FMUs in one process never
#: share a symbol
NATIVE_CFLAGS = (
    "-std=c99",
    "-O2",
    "-fPIC",
    "-shared",
    "-ffp-contract=off",
    "-fvisibility=hidden",
    "-Wall",
    "-Wextra",
)


def _candidate() -> List[str]:
    """$CC's words, else the first fallback on PATH, else the first fallback (not found)."""
    cc = shlex.split(os.environ.get("CC") or "")
    if cc:
        return cc
    return [next((c for c in FALLBACKS if shutil.which(c)), FALLBACKS[0])]


def _missing(cmd: Sequence[str], what: str) -> RuntimeError:
    printable = " ".join(shlex.quote(c) for c in cmd)
    if os.environ.get("CC", "").strip():
        who = f"compiler {cmd[0]!r} (from $CC) not found"
    else:
        who = f"no C compiler found ($CC is unset; none of {', '.join(FALLBACKS)} is on PATH)"
    return RuntimeError(
        f"cannot compile the {what}: {who} (command: {printable}); install gcc or set $CC"
    )


def command(what: str = "C sources") -> List[str]:
    """The compiler's command words (``$CC`` shlex-split, else cc, gcc or clang on PATH).

    Raises RuntimeError naming the compiler when it is not found."""
    cc = _candidate()
    if shutil.which(cc[0]) is None:
        raise _missing(cc, what)
    return cc


def run(args: Sequence[str], what: str) -> subprocess.CompletedProcess:
    """Run the compiler with ``args``; returns the finished process.

    Raises RuntimeError naming ``what`` and the whole command when the compiler is not found,
    cannot be run or fails."""
    cc = _candidate()
    cmd = [*cc, *args]
    if shutil.which(cc[0]) is None:
        raise _missing(cmd, what)
    printable = " ".join(shlex.quote(c) for c in cmd)
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True)
    except OSError as exc:
        raise RuntimeError(f"cannot run the C compiler: {printable}: {exc}") from exc
    if proc.returncode != 0:
        raise RuntimeError(
            f"compiling the {what} failed (exit {proc.returncode}): {printable}\n"
            f"{proc.stdout}{proc.stderr}"
        )
    return proc
