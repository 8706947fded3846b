"""pythonfmu entry script of Floor.fmu (a name of its own: see FMI-NOTES)."""

import floor_slave
from floor_slave import Floor  # noqa: F401

floor_slave.KEEP_ALIVE.append(globals())
