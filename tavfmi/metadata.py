"""The FMUs' metadata (modelDescription attributes), shared by every FMU of the project."""

from tavmodel import __version__ as VERSION

AUTHOR = "tavmodel developers"
LICENSE = "MIT"

__all__ = ["AUTHOR", "LICENSE", "VERSION"]
