"""The trajectory does not depend on the output interval: the FMU's integrator runs ahead of the
master with its own steps and serves every communication point inside its last step from the
dense output, so rows at 1 s and at 0.1 s (or 0.05 tau) are one trajectory, each dynamics level,
with the native and the pythonfmu TAV.fmu, through the default master loop.

The tolerance: the flights here hold their inputs but for one schedule step, at a time both
grids share; where fmpy's linear interpolation of a held input yields a value one ulp off
(0.6000000000000001), the FMU takes it as a changed input and restarts its integrator, at points
that differ between the two grids. Each restart changes the steps that follow within the
integrator's own error, rtol 1e-12 (planet mode runs at 1e-12 too, tools_harness), so 1e-9
relative over a few hundred steps leaves a thousandfold margin, while serving a point from the
wrong step or restarting at every point (what this guards) is off by 1e-6 or more.
"""

import copy

import numpy as np
import pytest
from fmpy import extract

from tavtools.mission import finish, mission_from_dict
from tavtools.model_description import read_model_description
from tavtools.simulate import fly, fmpy_arguments

CASES = {
    "dynamics 1 (tau)": {
        "mission": {"planet": 0, "dynamics": 1, "stop_time": 30.0},
        "parameters": {"upsilon_0": 6.0},
        "schedule": [{"t": 0.0, "eta": 0.4, "Lambda": 3.0}, {"t": 10.0, "eta": 0.0}],
    },
    "dynamics 2, Earth": {
        "mission": {"planet": "Earth", "dynamics": 2, "stop_time": 2000.0},
        "parameters": {"V_0": 2000.0},
        "schedule": [{"t": 0.0, "eta": 0.6, "Lambda": 4.0}, {"t": 300.0, "eta": 0.0}],
    },
    "dynamics 3, Mars phugoid": {
        "mission": {"planet": "Mars", "dynamics": 3, "stop_time": 1500.0},
        "parameters": {"V_0": 3400.0, "h_0": 75000.0, "theta_0": 0.0},
        "schedule": [{"t": 0.0, "eta": 0.0, "Lambda": 3.0}],
    },
    "dynamics 4, Earth west, US 1976": {
        "mission": {"planet": "Earth", "dynamics": 4, "stop_time": 1500.0},
        "parameters": {"V_0": 6000.0, "h_0": 70000.0, "rotation": 2, "atmosphere": 1},
        "schedule": [{"t": 0.0, "eta": 0.0, "Lambda": 2.0}],
    },
}
COARSE = {0: 0.5, 1: 1.0}  # tau or s
FINE = 10  # the fine interval is COARSE / FINE
REL = 1e-9


@pytest.fixture(scope="module", params=["native", "pythonfmu"])
def fmu(request, tmp_path_factory):
    path = request.getfixturevalue("native_fmu" if request.param == "native" else "tav_fmu")
    return extract(str(path), str(tmp_path_factory.mktemp(request.param))), read_model_description(
        path
    )


def _rows(fmu, doc, interval):
    directory, md = fmu
    doc = copy.deepcopy(doc)
    doc["mission"]["output_interval"] = interval
    m, _ = mission_from_dict(doc, md, source="case")
    return fly(directory, md, fmpy_arguments(finish(m, md), md)).result


@pytest.mark.parametrize("name", list(CASES))
def test_rows_at_two_intervals_lie_on_one_trajectory(fmu, name):
    doc = CASES[name]
    planet = 0 if doc["mission"]["planet"] == 0 else 1
    coarse = _rows(fmu, doc, COARSE[planet])
    fine = _rows(fmu, doc, COARSE[planet] / FINE)
    # the coarse grid's points, but the stop row (its time is the event's in both)
    n = len(coarse) - (1 if coarse["event"][-1] else 0)
    assert n > 20
    fine_at = fine[::FINE][:n]
    assert np.allclose(fine_at["time"], coarse["time"][:n], rtol=1e-12, atol=0)
    for col in ("upsilon", "theta", "mu", "Delta", "mass_ratio", "V", "h", "D"):
        a, b = coarse[col][:n], fine_at[col]
        scale = np.max(np.abs(a)) or 1.0  # theta and h pass through 0: relative to the column
        assert np.max(np.abs(a - b)) <= REL * scale, (name, col, np.max(np.abs(a - b)) / scale)
    assert coarse["event"][-1] == fine["event"][-1]
    if coarse["event"][-1]:
        assert coarse["event_time"][-1] == pytest.approx(fine["event_time"][-1], rel=REL)
