"""write_sources: the whole of sources/ for one FMI version, and the instantiation token (a hash of
every input of the FMU)."""

import hashlib
import shutil
import uuid
from pathlib import Path

from .. import sphere_tables
from .constants import constants_header, levels_header
from .descriptions import build_description, model_description
from .equations import equations_header
from .files import FMI_HEADERS, HEADERS, SRC, fmi_header_dir, sources
from .variables import variables_header


def write_sources(dest, fmi_version):
    """Write sources/ (C, headers, generated headers, FMI headers) into dest; returns the
    instantiation token and the list of compiled files."""
    dest = Path(dest)
    dest.mkdir(parents=True, exist_ok=True)
    files = sources(fmi_version)
    generated = {
        "tav_equations.h": equations_header(),
        "tav_constants.h": constants_header(),
        "tav_levels.h": levels_header(),
        "tav_sphere_tables.h": sphere_tables.header(),
    }
    # the token: a hash of every input of the FMU, so that a different build never takes a
    # state or an instance meant for another
    h = hashlib.sha256()
    for name in files + HEADERS:
        h.update((SRC / name).read_bytes())
    for text in generated.values():
        h.update(text.encode())
    h.update(variables_header(fmi_version, "").encode())
    h.update(model_description(fmi_version, "", files).encode())
    token = "{" + str(uuid.UUID(bytes=h.digest()[:16], version=4)) + "}"
    generated["tav_variables.h"] = variables_header(fmi_version, token)
    for name in files + HEADERS:
        shutil.copyfile(SRC / name, dest / name)
    for name, text in generated.items():
        (dest / name).write_text(text)
    hdr = fmi_header_dir()
    for name in FMI_HEADERS[fmi_version]:
        shutil.copyfile(hdr / name, dest / name)
    if fmi_version == 3:
        (dest / "buildDescription.xml").write_text(build_description(files))
    return token, files
