"""Where the `tav` commands write and look for their files by default, relative to the working
folder (as `tav build` writes them). One home for each path: the builds, the SSP writer and the
commands import them from here. Standard library only, so that the light commands (`tav ssp
run`) can import it without tavmodel."""

from pathlib import Path

BUILD = Path("build")
TAV_FMU = BUILD / "TAV.fmu"  # tav build
TAV_FMU3 = BUILD / "fmi3" / "TAV.fmu"  # tav build --fmi3
NATIVE_FMU = BUILD / "native" / "TAV.fmu"  # tav build --native
NATIVE_FMU3 = BUILD / "native" / "fmi3" / "TAV.fmu"  # tav build --native --fmi3
PROPULSION_FMU = BUILD / "Propulsion.fmu"  # tav ssp build
SSP = BUILD / "BoostGlide.ssp"  # tav ssp build
NATIVE_SSP = BUILD / "native" / "BoostGlide.ssp"  # tav ssp build --native
