"""The V_H study (tavtools.vh_study, `tav vh`): assumption III.12 along the Earth example,
against the US 1976 atmosphere (tavmodel.atmosphere) and the FMU's own dynamics (V.6)."""

import numpy as np
import pytest

from tavmodel import equations as eq
from tavmodel import planets as planets_
from tavmodel.atmosphere import US1976
from tavtools import vh_study
from tavtools.mission import load_mission
from tavtools.model_description import read_model_description
from tavtools.simulate import run
from tools_harness import EXAMPLES, PNG, one_line_error, read_csv, tav_main


def test_vh_study_along_the_earth_example(tav_fmu, tmp_path, capsys):
    out, png = tmp_path / "vh.csv", tmp_path / "vh.png"
    assert (
        tav_main(
            "vh", EXAMPLES / "earth_boost_glide.toml", "--fmu", tav_fmu, "-o", out, "--plot", png
        )
        == 0
    )
    text = capsys.readouterr().out
    assert "III.12" in text and "ratio > 0.1" in text and "fails t =" in text
    s = read_csv(out)
    atm = US1976()
    for i in (0, 500, 2000, len(s["h"]) - 1):
        h = s["h"][i]
        assert s["V_H"][i] == pytest.approx(
            (2 * atm.gravity(h) * atm.scale_height(h)) ** 0.5, rel=1e-12
        )
    assert np.all(np.diff(s["tau"]) > 0)
    assert np.array_equal(s["fails"], (s["ratio"] > 0.1).astype(float))
    # in the standard's isothermal layer (h 11-20 km geopotential) V_H barely changes
    layer = (s["h"] > 12e3) & (s["h"] < 19e3)
    assert layer.any() and np.all(np.abs(s["dlnVH_dtau"][layer]) < 1e-3)
    # d ln V/d tau agrees with the FMU's own dynamics: V.6 with V.11 fed back (dynamics 2)
    md = read_model_description(tav_fmu)
    mission, _ = load_mission(EXAMPLES / "earth_boost_glide.toml", md)
    result, _ = run(tav_fmu, mission, md=md)
    st = vh_study.study(result, [300.0])
    earth = planets_.EARTH
    v = result["upsilon"][100:250]  # rows 100-250 s: the boost, eta = 0.6
    theta = result["theta"][100:250]
    rate = eq.dv_dtau_V6(v, theta, 0.6, 4.0, earth.upsilon_o) / v
    assert np.allclose(st["dlnV_dtau"][100:250], rate, rtol=1e-4)
    assert png.read_bytes()[:8] == PNG


def test_vh_needs_earth(tav_fmu, capsys):
    assert tav_main("vh", EXAMPLES / "mars_glide.toml", "--fmu", tav_fmu) == 1
    one_line_error(capsys.readouterr().err, "planet = Mars", "Earth")
