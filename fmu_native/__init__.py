"""The native TAV.fmu: its C sources (src/), the generator of its headers and modelDescription
from the Python model (the package generate) and the ast translator of tavmodel's equations
(translate.py). Built by `tav build --native` (tavtools/build_native.py); see docs/native.md."""
