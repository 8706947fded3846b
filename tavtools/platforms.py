"""The platforms the native TAV.fmu carries binaries for, and the names FMI gives their folders.

Every binary is cross-compiled by ``zig cc`` from the PyPI package ``ziglang`` (tavtools.zig), so
a machine with only the project's install builds all of them: no system cross-compiler, no SDK.

| platform (FMI 3.0) | FMI 2.0 folder | zig target             | needs at import            |
|--------------------|----------------|------------------------|----------------------------|
| x86_64-linux       | linux64        | x86_64-linux-gnu.2.17  | glibc >= 2.17: libc, libm  |
| aarch64-linux      | (none)         | aarch64-linux-gnu.2.17 | glibc >= 2.17: libc, libm  |
| x86_64-windows     | win64          | x86_64-windows-gnu     | KERNEL32 and the UCRT      |
| x86_64-darwin      | darwin64 (*)   | x86_64-macos.10.13     | libSystem                  |
| aarch64-darwin     | darwin64 (*)   | aarch64-macos.11.0     | libSystem                  |

(*) FMI 2.0 has one darwin64 folder for both architectures: it holds one universal Mach-O
(tavtools.macho). FMI 2.0 names no folder for ARM Linux (linux64 is x86-64, and an importer on
ARM looks in it for an x86-64 binary): ARM Linux takes the FMI 3.0 FMU.
"""

from dataclasses import dataclass
from typing import Iterable, Optional, Tuple

__all__ = ["PLATFORMS", "Platform", "PlatformError", "by_name", "fmi2_folders", "select"]


@dataclass(frozen=True)
class Platform:
    name: str  # the FMI 3.0 binaries folder, also the name --platforms takes
    fmi2_folder: Optional[str]  # the FMI 2.0 binaries folder, None where FMI 2.0 has none
    zig_target: str
    suffix: str  # of the shared library
    # the oldest OS release the binary loads on, as the zig target pins it (docs/importers.md)
    needs: str


PLATFORMS: Tuple[Platform, ...] = (
    # .2.17: glibc symbol versions no newer than GLIBC_2.17 (the build machine's gcc links
    # exp/log/pow at GLIBC_2.29, which RHEL/CentOS 7 and 8, Ubuntu 18.04 and Debian 10 lack)
    Platform("x86_64-linux", "linux64", "x86_64-linux-gnu.2.17", ".so", "glibc 2.17"),
    Platform("aarch64-linux", None, "aarch64-linux-gnu.2.17", ".so", "glibc 2.17"),
    Platform("x86_64-windows", "win64", "x86_64-windows-gnu", ".dll", "Windows 10"),
    # the oldest macOS each architecture's toolchain targets without warnings (10.13 is the
    # oldest the current Xcode deploys to; arm64 Macs start at 11)
    Platform("x86_64-darwin", "darwin64", "x86_64-macos.10.13", ".dylib", "macOS 10.13"),
    Platform("aarch64-darwin", "darwin64", "aarch64-macos.11.0", ".dylib", "macOS 11"),
)

NAMES = tuple(p.name for p in PLATFORMS)


class PlatformError(ValueError):
    """A platform name that is not one of PLATFORMS, or one the FMI version has no folder for."""


def by_name(name: str) -> Platform:
    for p in PLATFORMS:
        if p.name == name:
            return p
    raise PlatformError(
        f"unknown platform {name!r}: the native FMU is built for {', '.join(NAMES)}"
    )


def select(names: Optional[Iterable[str]], fmi_version: int) -> Tuple[Platform, ...]:
    """The platforms to build, in PLATFORMS' order: all that the FMI version has folders for
    when names is None, else the named ones (comma- or space-separated words are split)."""
    if names is None:
        chosen = PLATFORMS
    else:
        words = [w for n in names for w in n.replace(",", " ").split()]
        if not words:
            raise PlatformError(f"--platforms names no platform: choose from {', '.join(NAMES)}")
        wanted = {by_name(w).name for w in words}
        chosen = tuple(p for p in PLATFORMS if p.name in wanted)
    if fmi_version == 2:
        if names is None:
            chosen = tuple(p for p in chosen if p.fmi2_folder)
        for p in chosen:
            if p.fmi2_folder is None:
                raise PlatformError(
                    f"platform {p.name!r}: FMI 2.0 names no binaries folder for it (linux64 is "
                    "x86-64); build the FMI 3.0 FMU (--fmi3) for it"
                )
    return chosen


def fmi2_folders(chosen: Iterable[Platform]) -> dict:
    """{FMI 2.0 folder: [platforms whose binaries it holds]}: darwin64 takes both Macs."""
    out: dict = {}
    for p in chosen:
        out.setdefault(p.fmi2_folder, []).append(p)
    return out
