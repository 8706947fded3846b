"""A universal (fat) Mach-O from thin ones: what Apple's ``lipo -create`` writes.

FMI 2.0 has one ``darwin64`` folder for Intel and Apple-silicon Macs, so its binary holds both
architectures. zig builds thin Mach-O files and has no lipo; the format is small (a big-endian
header, one record per architecture, each slice at an aligned offset), so it is written here
rather than taking a platform tool that a Linux or Windows machine lacks. Checked against
LLVM's llvm-lipo and LIEF in tests/native/test_platforms.py.
"""

import struct
from typing import Sequence, Tuple

__all__ = ["MachOError", "architectures", "fat", "thin_architecture"]

FAT_MAGIC = 0xCAFEBABE
MH_MAGIC_64 = 0xFEEDFACF  # a 64-bit thin Mach-O, read little-endian (x86_64 and arm64 both)
CPU_TYPE_X86_64 = 0x01000007
CPU_TYPE_ARM64 = 0x0100000C
#: log2 of each slice's alignment, as lipo chooses it: the page size of the architecture
ALIGN = {CPU_TYPE_X86_64: 12, CPU_TYPE_ARM64: 14}
NAMES = {CPU_TYPE_X86_64: "x86_64", CPU_TYPE_ARM64: "arm64"}


class MachOError(ValueError):
    """Not a 64-bit little-endian thin Mach-O, or two slices of one architecture."""


def thin_architecture(data: bytes) -> Tuple[int, int]:
    """(cputype, cpusubtype) of a thin 64-bit Mach-O."""
    if len(data) < 32 or struct.unpack_from("<I", data)[0] != MH_MAGIC_64:
        raise MachOError("not a thin 64-bit Mach-O file")
    return struct.unpack_from("<ii", data, 4)


def fat(slices: Sequence[bytes]) -> bytes:
    """The universal binary holding the thin Mach-O files ``slices`` (in the order given)."""
    archs = [thin_architecture(s) for s in slices]
    if len({a[0] for a in archs}) != len(archs):
        raise MachOError("two slices of the same architecture")
    header = struct.pack(">II", FAT_MAGIC, len(slices))
    offset = len(header) + 20 * len(slices)
    records, body = [], []
    for data, (cputype, cpusubtype) in zip(slices, archs):
        align = ALIGN.get(cputype, 14)
        start = -(-offset // (1 << align)) * (1 << align)
        body.append(b"\0" * (start - offset) + data)
        records.append(struct.pack(">iiIII", cputype, cpusubtype, start, len(data), align))
        offset = start + len(data)
    return header + b"".join(records) + b"".join(body)


def architectures(data: bytes) -> list:
    """The architectures of a Mach-O file, thin or universal (["x86_64", "arm64"]); [] for
    anything else. Reads the headers only."""
    if len(data) >= 8 and struct.unpack_from(">I", data)[0] == FAT_MAGIC:
        (n,) = struct.unpack_from(">I", data, 4)
        if len(data) < 8 + 20 * n:
            return []
        types = [struct.unpack_from(">i", data, 8 + 20 * i)[0] for i in range(n)]
    else:
        try:
            types = [thin_architecture(data)[0]]
        except MachOError:
            return []
    return [NAMES.get(t, hex(t)) for t in types]
