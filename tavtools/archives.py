"""Untrusted archives: FMUs and SSP packages are checked before anything is extracted or packed.

An archive is refused, with one line naming it and the entry, when an entry
  * has an empty name, a NUL, an absolute path (/x, \\x) or a drive (C:x),
  * climbs out of the folder: a `..` part, with / or \\ as the separator,
  * is not a regular file or a folder (a symlink, a device, a FIFO),
  * is encrypted, or its name appears twice (after normalising ./ and \\, case and the Unicode
    form not counting: they name one file on macOS and Windows),
  * has a ':', a part ending in a dot or a space, or a part that is a Windows device name
    (CON, NUL, COM1, ...): Windows would write it elsewhere,
  * lies below an entry that is a file,
or when the archive has more entries than `entries`, unpacks to more than `unpacked_mb` MiB in
total (both read from the central directory's headers before zipfile builds its structures;
an archive file read whole is at most `unpacked_mb` MiB too), or holds an entry above 1 MiB
that is compressed more than `ratio`:1 (limits.LIMITS).

Extraction is ours (`extract`): each entry is written below the target folder as a new file,
at most its declared size, with its CRC checked. Importers (fmpy, libcosim) get only a checked
copy: an extracted folder, or an archive re-packed from the checked entries (`repack`).
"""

from __future__ import annotations

import contextlib
import os
import re
import shutil
import stat
import struct
import tempfile
import unicodedata
import zipfile
import zlib
from pathlib import Path, PurePosixPath
from typing import Any, Callable, Iterator, Optional, Union

from .limits import LimitError, Limits
from .limits import show as _limits_show

PathLike = Union[str, Path]

MIB = 1 << 20
_DRIVE = re.compile(r"^[A-Za-z]:")
_RESERVED = {
    "CON",
    "PRN",
    "AUX",
    "NUL",
    *(f"{d}{i}" for d in ("COM", "LPT") for i in range(10)),
    "CONIN$",
    "CONOUT$",
}
_CHUNK = 1 << 16


class ArchiveError(ValueError):
    """An archive refused: one line naming the archive and the entry."""


def _entry_parts(name):
    """The path parts of an entry name (\\ counts as a separator), or a reason to refuse.
    Names that Windows (or a case-insensitive file system) would write elsewhere are refused
    too: a ':' (a drive, an alternate data stream), a part ending in a dot or a space (dropped
    there), a reserved device name (CON, NUL, COM1, ...)."""
    if not name:
        return None, "has an empty name"
    if "\x00" in name:
        return None, "has a NUL character in its name"
    if name.startswith(("/", "\\")):
        return None, "is an absolute path"
    if _DRIVE.match(name):
        return None, "names a drive"
    if ":" in name:
        return None, "has a ':' in its name (a drive or a data stream on Windows)"
    parts = [p for p in re.split(r"[\\/]", name) if p not in ("", ".")]
    if ".." in parts:
        return None, "climbs out of the archive's folder (..)"
    if not parts:
        return None, "has an empty path"
    for p in parts:
        if p != p.rstrip(". "):
            return None, f"has a part ending in a dot or a space ({p!r}; Windows drops it)"
        if p.split(".")[0].rstrip(" ").upper() in _RESERVED:
            return None, f"has a part that is a reserved device name on Windows ({p!r})"
    return parts, None


def _key(norm):
    """What two names that land on the same file share: the case-folded NFC form (macOS and
    Windows file systems fold case, macOS normalises Unicode)."""
    return unicodedata.normalize("NFC", norm).casefold()


def entry_name(name: str) -> Optional[str]:
    """The normalised form of an entry name (or of a reference to one, like an SSD's
    `resources/./TAV.fmu`), as check() returns it; None when check() would refuse it."""
    parts, why = _entry_parts(name)
    return None if why else "/".join(parts)


def _kind(info):
    mode = info.external_attr >> 16
    if info.create_system == 3 and stat.S_IFMT(mode):  # a Unix file type recorded
        if stat.S_ISLNK(mode):
            return "is a symbolic link"
        if not (stat.S_ISREG(mode) or stat.S_ISDIR(mode)):
            return "is not a regular file or a folder"
    return None


def _bounded(limits, name, size, what):
    try:
        limits.check(name, size, what)
    except LimitError as e:
        raise ArchiveError(str(e)) from None


def _opened(path, label):
    """The archive file at path opened for reading; its errors as one line naming it."""
    try:
        return open(path, "rb")
    except FileNotFoundError:
        raise ArchiveError(f"{label}: no such file") from None
    except IsADirectoryError:
        raise ArchiveError(f"{label}: is a directory, not an archive") from None
    except OSError as e:
        raise ArchiveError(f"{label}: cannot be read ({e.strerror})") from None


def read_bounded(path: PathLike, label: str, limits: Optional[Limits] = None) -> bytes:
    """The bytes of an archive file, read once (they are what is checked, then used): at most
    `unpacked_mb` MiB, whatever its size said when it was looked at."""
    limits = limits or Limits()
    bound = int(limits["unpacked_mb"] * MIB)
    with _opened(path, label) as f:
        blob = f.read(bound + 1)
        size = max(len(blob), os.fstat(f.fileno()).st_size)  # a pipe has no size
    if len(blob) > bound:
        _bounded(limits, "unpacked_mb", size / MIB, f"{label}: file size in MiB")
    return blob


_EOCD = struct.Struct("<4s4H2LH")  # end of central directory record
_EOCD64 = struct.Struct("<4sQ2H2L4Q")  # its zip64 form
_LOCATOR64 = struct.Struct("<4sLQL")
_CENTRAL = struct.Struct("<4s4s4HL2L5H2L")  # one central directory header


def _directory(f):
    """(entries, central directory's offset and size) from the end of the archive, or None
    (then zipfile says what is wrong)."""
    f.seek(0, os.SEEK_END)
    size = f.tell()
    n = min(size, _EOCD.size + 0xFFFF)
    f.seek(size - n)
    tail = f.read(n)
    at = tail.rfind(b"PK\x05\x06")
    if at < 0 or len(tail) - at < _EOCD.size:
        return None
    _, _, _, _, count, cd_size, cd_offset, _ = _EOCD.unpack_from(tail, at)
    end = size - n + at
    if (
        at >= _LOCATOR64.size
        and tail[at - _LOCATOR64.size : at - _LOCATOR64.size + 4] == b"PK\x06\x07"
    ):
        end64 = end - _LOCATOR64.size - _EOCD64.size
        if end64 >= 0:
            f.seek(end64)
            rec = f.read(_EOCD64.size)
            if len(rec) == _EOCD64.size and rec[:4] == b"PK\x06\x06":
                _, _, _, _, _, _, _, count, cd_size, cd_offset = _EOCD64.unpack(rec)
                end = end64
    return count, max(0, end - cd_size), cd_size


def _scan(f, start, cd_size, label, limits):
    """Count the central directory's headers and sum their declared uncompressed sizes (the
    zip64 ones too), header by header as zipfile will read them (up to the directory's end,
    whatever the record's count says), stopping at the first bound exceeded."""
    count, total, pos, stop = 0, 0, start, start + cd_size
    while pos < stop:
        f.seek(pos)
        head = f.read(_CENTRAL.size)
        if len(head) < _CENTRAL.size or head[:4] != b"PK\x01\x02":
            return  # zipfile refuses it, naming what is wrong
        count += 1
        if count > limits["entries"]:
            bound = _limits_show(limits["entries"])
            raise ArchiveError(
                f"{label}: number of entries = more than {bound} (in its "
                f"central directory) exceeds the limit entries = {bound} (raise "
                f"it with --limit entries=N)"
            )
        usize, name_len, extra_len, comment_len = _CENTRAL.unpack(head)[8:12]
        if usize == 0xFFFFFFFF:
            f.seek(pos + _CENTRAL.size + name_len)
            extra = f.read(extra_len)
            i = 0
            while i + 4 <= len(extra):
                tag, length = struct.unpack_from("<2H", extra, i)
                if tag == 1 and length >= 8:
                    usize = struct.unpack_from("<Q", extra, i + 4)[0]
                    break
                i += 4 + length
        total += usize
        pos += _CENTRAL.size + name_len + extra_len + comment_len
    _bounded(limits, "unpacked_mb", total / MIB, f"{label}: unpacked size in MiB")


class _Zip(zipfile.ZipFile):
    """A ZipFile on a file that open_zip opened: closing it closes the file."""

    def __init__(self, f):
        self._owned = f
        super().__init__(f)

    def close(self):
        try:
            super().close()
        finally:
            self._owned.close()


def open_zip(
    source: Any, label: Optional[str] = None, limits: Optional[Limits] = None
) -> zipfile.ZipFile:
    """zipfile.ZipFile of source (a path or a binary file), after its entry count and total
    unpacked size were read from the end of central directory record and the central
    directory's headers and found within the bounds (before zipfile builds an entry's
    structures); a one-line ArchiveError naming it when it is no archive or beyond a bound."""
    label = label or str(source)
    limits = limits or Limits()
    f = _opened(source, label) if isinstance(source, (str, os.PathLike)) else source
    try:
        found = _directory(f)
        if found is not None:
            _bounded(limits, "entries", found[0], f"{label}: number of entries")
            _scan(f, found[1], found[2], label, limits)
        f.seek(0, os.SEEK_END)  # zipfile reads its central directory whole
        _bounded(limits, "unpacked_mb", f.tell() / MIB, f"{label}: file size in MiB")
        f.seek(0)
        if f is source:
            return zipfile.ZipFile(f)
        return _Zip(f)
    except (zipfile.BadZipFile, OSError, ValueError, EOFError, struct.error) as e:
        if f is not source:
            f.close()
        if isinstance(e, ArchiveError):
            raise
        raise ArchiveError(f"{label}: not a zip archive ({e})") from None
    except BaseException:
        if f is not source:
            f.close()
        raise


def check(z: zipfile.ZipFile, label: str, limits: Optional[Limits] = None) -> list:
    """Check every entry of a ZipFile from open_zip (which bounded their number and total
    size); returns [(info, normalised name)] in order."""
    limits = limits or Limits()
    infos = z.infolist()  # counted and sized by open_zip already
    seen, files, dirs, out = {}, set(), set(), []
    for info in infos:
        parts, why = _entry_parts(info.filename)
        if why is None:
            why = _kind(info)
        if why is None and info.flag_bits & 0x1:
            why = "is encrypted"
        if why is None:
            norm = "/".join(parts)
            key = _key(norm)
            if key in seen:
                why = (
                    f"appears twice (as {seen[key]!r}, the same file where case or the "
                    f"Unicode form does not count)"
                    if seen[key] != info.filename
                    else "appears twice"
                )
            else:
                for k in range(1, len(parts)):
                    if _key("/".join(parts[:k])) in files:
                        why = f"lies below the file {'/'.join(parts[:k])!r}"
                        break
        if why is None and not info.is_dir():
            if key in dirs:
                why = "is a file and a folder"
            elif (
                info.file_size > MIB
                and info.compress_size > 0
                and info.file_size / info.compress_size > limits["ratio"]
            ):
                why = (
                    f"is compressed {info.file_size / info.compress_size:.0f}:1, beyond "
                    f"the limit ratio = {limits['ratio']:g} (raise it with --limit ratio=N)"
                )
        if why is not None:
            raise ArchiveError(f"{label}: entry {info.filename!r} {why}; refused")
        seen[key] = info.filename
        (dirs if info.is_dir() else files).add(key)
        dirs.update(_key("/".join(parts[:k])) for k in range(1, len(parts)))
        out.append((info, norm))
    return out


def _read_entry(z, info, label, sink):
    """Copy one entry's bytes to sink (a callable), at most its declared size, CRC checked."""
    left = info.file_size
    try:
        with z.open(info) as f:
            while True:
                chunk = f.read(min(_CHUNK, left + 1) if left >= 0 else _CHUNK)
                if not chunk:
                    break
                left -= len(chunk)
                if left < 0:
                    raise ArchiveError(
                        f"{label}: entry {info.filename!r} holds more than its "
                        f"declared {info.file_size} bytes; refused"
                    )
                sink(chunk)
    except (zipfile.BadZipFile, zlib.error, EOFError, OSError, NotImplementedError) as e:
        raise ArchiveError(f"{label}: entry {info.filename!r} is corrupt ({e}); refused") from None


def extract(
    path: PathLike, dest: PathLike, label: Optional[str] = None, limits: Optional[Limits] = None
) -> Path:
    """Check the archive, then write its entries below dest (created; must not exist)."""
    label = label or str(path)
    dest = Path(dest)
    with open_zip(path, label, limits) as z:
        entries = check(z, label, limits)
        dest.mkdir(parents=True)
        root = dest.resolve()
        for info, norm in entries:
            target = root.joinpath(*PurePosixPath(norm).parts)
            if root not in target.parents:  # defence in depth; check() refused climbing names
                raise ArchiveError(f"{label}: entry {info.filename!r} leaves the folder; refused")
            if info.is_dir():
                target.mkdir(parents=True, exist_ok=True)
                continue
            target.parent.mkdir(parents=True, exist_ok=True)
            fd = os.open(target, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
            with os.fdopen(fd, "wb") as out:
                _read_entry(z, info, label, out.write)
            if info.create_system == 3 and (info.external_attr >> 16) & 0o100:
                os.chmod(target, 0o755)  # keep executables (FMU binaries) executable
    return dest


def read_entry(z: zipfile.ZipFile, info: zipfile.ZipInfo, label: str) -> bytes:
    """One checked entry's bytes (bounded by the checks on its declared size)."""
    parts = []
    _read_entry(z, info, label, parts.append)
    return b"".join(parts)


def repack(
    path: PathLike,
    dest: PathLike,
    label: Optional[str] = None,
    limits: Optional[Limits] = None,
    inner: Optional[Callable[[str, bytes], bytes]] = None,
) -> PathLike:
    """Write a checked copy of the archive at path to dest: the checked entries only, stored
    under their normalised names. inner(name, data) may replace an entry's bytes (an SSP's
    FMUs get re-packed the same way)."""
    label = label or str(path)
    with open_zip(path, label, limits) as z, zipfile.ZipFile(dest, "x", zipfile.ZIP_STORED) as out:
        for info, norm in check(z, label, limits):
            if info.is_dir():
                continue
            data = read_entry(z, info, label)
            if inner is not None:
                data = inner(norm, data)
            out.writestr(zipfile.ZipInfo(norm, date_time=info.date_time), data)
    return dest


@contextlib.contextmanager
def checked_folder(
    path: PathLike, label: Optional[str] = None, limits: Optional[Limits] = None
) -> Iterator[Path]:
    """A temporary folder holding the checked extraction of the archive at path, removed after
    (also on an error or an interruption)."""
    tmp = Path(tempfile.mkdtemp(prefix="tav_"))
    try:
        yield extract(path, tmp / "unpacked", label, limits)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
