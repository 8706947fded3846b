"""Build build/Propulsion.fmu (fmu_src/propulsion_fmu_fmi2.py + propulsion_slave_fmi2.py) with
pythonfmu, on TAV.fmu's FMI layer (tavfmi) and with the same status shim."""

from pathlib import Path

import fmu_src

from . import paths

FMU_SRC = Path(fmu_src.__file__).resolve().parent
DEFAULT_FMU = paths.PROPULSION_FMU

_DOC = """<!DOCTYPE html>
<html lang="en">
<head><meta charset="utf-8"><title>Propulsion.fmu</title>
<style>body{{font-family:sans-serif;max-width:60em;margin:2em auto;line-height:1.4}}
table{{border-collapse:collapse}}td,th{{border:1px solid #aaa;padding:2px 6px;vertical-align:top}}
code{{background:#eee}}</style></head>
<body>
<h1>Propulsion.fmu: constant-thrust engine with cut-off</h1>
<p>An FMI 2.0 Co-Simulation FMU giving the thrust-to-weight ratio <code>eta = F/(m g)</code> of a
constant-thrust engine to <code>TAV.fmu</code>: <code>eta = eta_0 / mass_ratio</code> with
<code>eta_0 = F/(m0 g)</code> and <code>mass_ratio = m/m0</code> from the vehicle, so eta rises
as propellant burns.</p>
<h2>Cut-off</h2>
<p>The engine stops for good (<code>eta = 0</code>) at the first communication point where
<code>mass_ratio &lt;= burnout_mass_ratio</code> (burnout, <code>cutoff = 1</code>),
<code>upsilon &gt;= upsilon_cutoff</code> (target speed, <code>cutoff = 2</code>) or
<code>t &gt;= t_cutoff</code> (<code>cutoff = 3</code>; t in the master's time unit, with a
tolerance of 1e-6 of the communication step for rounding). The FMU has no continuous state:
its outputs are functions of the inputs at the current communication point (direct
feedthrough); they change only at communication points and the master holds them over the next
step. With a master that exchanges values once per step (Jacobi), a cut-off triggered by an
input (burnout, target speed) therefore reaches the vehicle one communication step later; a
time cut-off on the master's grid reaches it at that point.</p>
<h2>Errors</h2>
<p>Parameters out of range make <code>fmi2ExitInitializationMode</code> return fmi2Error with
a log message naming the parameter, its value and the valid range. An input out of range is
refused (fmi2Error, the last valid value is kept); <code>mass_ratio = 0</code> is read as "no
value yet" (masters that start connections at 0) and ignored with a warning.</p>
<h2>Variables</h2>
<table><tr><th>name</th><th>causality</th><th>type</th><th>start</th><th>unit</th>
<th>range</th><th>description</th></tr>
{rows}
</table>
</body></html>
"""


def _slave_module():
    from fmu_src import propulsion_slave_fmi2

    return propulsion_slave_fmi2


def documentation_html():
    """documentation/index.html, generated from the slave's variable table."""
    from fmu_native.generate.documentation import variable_rows

    return _DOC.format(rows=variable_rows(_slave_module().VARIABLES))


def build_propulsion(dest=DEFAULT_FMU, shim=True):
    """Write Propulsion.fmu to dest and return its path."""
    from pythonfmu.builder import FmuBuilder

    from .build import TAVFMI, TAVMODEL, run_fmu_builder
    from .build_fmi2 import PYTHONFMU_OPTIONS
    from .shim_fmi2 import install_shim

    return run_fmu_builder(
        FmuBuilder,
        FMU_SRC / "propulsion_fmu_fmi2.py",
        dest,
        # tavmodel for its parameters' ranges (the eta of TAV.fmu) and the version
        project_files=[TAVFMI, TAVMODEL],
        documentation=documentation_html(),
        install=(lambda fmu: install_shim(fmu, "Propulsion")) if shim else None,
        **PYTHONFMU_OPTIONS,
    )
