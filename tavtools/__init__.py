"""tavtools: the `tav` command and the tools around TAV.fmu, one concern a module.

cli                the command line: every parser and option, main
commands           what each `tav` command does
model_description  an FMU's model description (checked), its variables, `tav info`'s text
mission            missions: the TOML schema, validated against the FMU; the default mission
                   of `tav run` (missions/earth_boost_glide.toml, package data)
simulate           running a mission through the FMU with fmpy
sweep              many missions on Dask, gathered into one summary
maps               closed-form maps over (planet, Lambda, eta, upsilon_0)
vh_study           assumption III.12 (V_H slow beside V) along an Earth flight
ssp                the BoostGlide SSP package: writer, reader, libcosim and fmpy runners
tables             every CSV and Parquet table read or written, output paths, atomic writes
plots              every figure
progress           the progress bars
archives, limits, interrupt
                   untrusted archives, bounds on the work, clean interruptions
build, build_fmi2, build_fmi3, build_propulsion, build_native
                   the FMU builds (`tav build`, `tav ssp build`); a name without a version
                   is shared by both FMI versions, one for a single version ends in _fmi2/_fmi3
shim, shim_fmi2, shim_fmi3
                   the status shims in front of pythonfmu's and pythonfmu3's binaries
"""
