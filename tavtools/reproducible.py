"""FMU archives whose bytes depend only on what they hold: two builds of one commit, in other
folders at other times, give the same file, so a receiver can check an FMU against its source.

- entries in sorted order, each stamped with one time: ``SOURCE_DATE_EPOCH`` when it is set (the
  reproducible-builds convention), else 1980-01-01 00:00 (the earliest a zip can hold);
- fixed permissions (0644, 0755 for binaries), Unix as the creating system, no extra fields,
  deflate at one level;
- the pythonfmu builders' random GUID (uuid1) and build time in modelDescription.xml replaced by
  a token derived from the archive's other bytes and by SOURCE_DATE_EPOCH (or left out).
"""

import hashlib
import os
import re
import time
import uuid
import zipfile
from pathlib import Path
from typing import Iterable, Optional, Tuple

__all__ = ["date_time", "generation_date", "normalize_fmu", "sha256", "token_of", "write_zip"]

ZIP_EPOCH = (1980, 1, 1, 0, 0, 0)
BINARY_SUFFIXES = (".so", ".dll", ".dylib")


def _epoch() -> Optional[int]:
    text = os.environ.get("SOURCE_DATE_EPOCH", "").strip()
    if not text:
        return None
    try:
        value = int(text)
    except ValueError:
        raise ValueError(
            f"SOURCE_DATE_EPOCH={text!r} is not a whole number of seconds since 1970"
        ) from None
    if value < 0:
        raise ValueError(f"SOURCE_DATE_EPOCH={value} is negative: it must be >= 0")
    return value


def date_time() -> Tuple[int, ...]:
    """The time every entry is stamped with (UTC, clamped to the zip format's 1980-2107)."""
    epoch = _epoch()
    if epoch is None:
        return ZIP_EPOCH
    stamp = time.gmtime(epoch)[:6]
    return max(ZIP_EPOCH, min(stamp, (2107, 12, 31, 23, 59, 58)))


def generation_date() -> Optional[str]:
    """generationDateAndTime for modelDescription.xml: SOURCE_DATE_EPOCH in ISO 8601, or None
    (the attribute is optional, and a build time would make every build's bytes differ)."""
    epoch = _epoch()
    return None if epoch is None else time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime(epoch))


def write_zip(dest: Path, entries: Iterable[Tuple[str, bytes]]) -> Path:
    """Write the zip ``dest`` of (name, bytes) entries, deterministically (module docstring)."""
    stamp = date_time()
    with zipfile.ZipFile(dest, "w") as z:
        for name, data in sorted(entries):
            info = zipfile.ZipInfo(name, date_time=stamp)
            info.compress_type = zipfile.ZIP_DEFLATED
            info.create_system = 3  # Unix: external_attr holds the permissions
            mode = 0o755 if name.endswith(BINARY_SUFFIXES) else 0o644
            info.external_attr = (0o100000 | mode) << 16
            z.writestr(info, data, compresslevel=6)
    return Path(dest)


def sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def token_of(entries: Iterable[Tuple[str, bytes]]) -> str:
    """A GUID (as pythonfmu writes one, braces aside) from the names and bytes of entries."""
    h = hashlib.sha256()
    for name, data in sorted(entries):
        h.update(name.encode() + b"\0" + hashlib.sha256(data).digest())
    return str(uuid.UUID(bytes=h.digest()[:16], version=4))


# the root element's attributes pythonfmu and pythonfmu3 fill at random and with the build time
_TOKEN = re.compile(rb'\b(guid|instantiationToken)="[^"]*"')
_DATE = re.compile(rb'\s+generationDateAndTime="[^"]*"')


def normalize_fmu(path: Path) -> Path:
    """Rewrite a built FMU in place so that its bytes are reproducible: its modelDescription's
    GUID (or FMI 3.0 instantiation token) derived from every other entry and the description
    without it, its build time SOURCE_DATE_EPOCH or left out, the zip written by write_zip.
    Entries are copied byte for byte otherwise (a pythonfmu FMU does not check its GUID at
    instantiation, so the new one is safe)."""
    path = Path(path)
    with zipfile.ZipFile(path) as z:
        entries = {i.filename: z.read(i) for i in z.infolist() if not i.is_dir()}
    xml = entries["modelDescription.xml"]
    date = generation_date()
    xml = _DATE.sub(b"" if date is None else f' generationDateAndTime="{date}"'.encode(), xml)
    blank = _TOKEN.sub(rb'\1=""', xml)
    others = [(n, d) for n, d in entries.items() if n != "modelDescription.xml"]
    token = token_of(others + [("modelDescription.xml", blank)])
    entries["modelDescription.xml"] = _TOKEN.sub(lambda m: m.group(1) + f'="{token}"'.encode(), xml)
    tmp = path.with_name(f".{path.name}.reproducible.tmp")
    try:
        write_zip(tmp, entries.items())
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    return path
