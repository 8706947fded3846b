"""The compiled master loop (tavtools.master) against fmpy's simulate_fmu, which it transcribes:
the same rows, bit for bit, on every mission below and the shipped ones, with the native and
the pythonfmu TAV.fmu; the same refusals; one instance reset between flights as good as a fresh
one; the summary it keeps without a trajectory equal to what fmpy's rows give; and the fall back
to fmpy's loop, with one warning line, where the loop cannot fly.
"""

import copy
import csv
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract

from tavtools import simulate
from tavtools.master import Master, MasterUnavailable
from tavtools.mission import finish, load_mission, mission_from_dict
from tavtools.model_description import read_model_description
from tavtools.simulate import SimulationError, fly, fmpy_arguments, run_fmpy

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = sorted((ROOT / "examples").glob("*.toml")) + [
    ROOT / "tavtools" / "missions" / "earth_boost_glide.toml"
]


def _mission(doc):
    return {"mission": {"stop_time": 20.0, "output_interval": 0.1, **doc.pop("mission", {})}, **doc}


#: what the loop must get right: each kind of stop, the input's time events between two
#: communication points (a variable step), a stop time no interval divides, every dynamics,
#: level 4 with its atmosphere and rotation, and refusals (at the start and at an input)
MISSIONS = {
    "orbit (dynamics 1, tau)": _mission(
        {
            "parameters": {"dynamics": 1, "upsilon_0": 3.0},
            "schedule": [{"t": 0.0, "eta": 0.5, "Lambda": 4.0}],
            "mission": {"stop_time": 60.0},
        }
    ),
    "rest (dynamics 3)": _mission(
        {
            "parameters": {"dynamics": 3, "upsilon_0": 2.0, "mu_0": 0.5},
            "schedule": [{"t": 0.0, "eta": 0.0, "Lambda": 0.5}],
            "mission": {"stop_time": 40.0, "output_interval": 0.25},
        }
    ),
    "input events off the grid": _mission(
        {
            "parameters": {"dynamics": 2, "upsilon_0": 8.0},
            "schedule": [
                {"t": 0.0, "eta": 0.2, "Lambda": 3.0},
                {"t": 0.35, "eta": 0.7},
                {"t": 1.0 / 3.0 + 2.0, "Lambda": 5.5},
                {"t": 7.77, "eta": 0.0},
            ],
            "mission": {"stop_time": 9.0},
        }
    ),
    "stop time no interval divides": _mission(
        {
            "parameters": {"dynamics": 3, "upsilon_0": 6.0},
            "schedule": [{"t": 0.0, "eta": 0.1, "Lambda": 2.0}],
            "mission": {"stop_time": 1.0, "output_interval": 0.3},
        }
    ),
    "Earth ground (dynamics 2, s)": {
        "mission": {"planet": "Earth", "dynamics": 2, "stop_time": 3000.0, "output_interval": 2.0},
        "parameters": {"V_0": 2500.0},
        "schedule": [{"t": 0.0, "eta": 0.0, "Lambda": 3.0}],
    },
    "Mars level 4 west, reference atmosphere": {
        "mission": {"planet": "Mars", "dynamics": 4, "stop_time": 900.0, "output_interval": 1.5},
        "parameters": {"V_0": 3400.0, "h_0": 60000.0, "rotation": 2, "atmosphere": 1},
        "schedule": [{"t": 0.0, "eta": 0.0, "Lambda": 1.5}, {"t": 100.25, "Lambda": 2.5}],
    },
    "refused at the start (above orbit)": _mission(
        {"parameters": {"dynamics": 1, "upsilon_0": 25.0}, "schedule": [{"t": 0.0, "eta": 0.0}]}
    ),
}


@pytest.fixture(scope="module", params=["native", "pythonfmu"])
def fmu(request, tmp_path_factory):
    path = request.getfixturevalue("native_fmu" if request.param == "native" else "tav_fmu")
    directory = extract(str(path), str(tmp_path_factory.mktemp(request.param)))
    return directory, read_model_description(path)


def _kwargs(doc, md, source):
    m, _ = mission_from_dict(doc, md, source=source, allow_sweep=True)
    return fmpy_arguments(finish(m, md), md)


def _both(directory, md, kwargs):
    """(fmpy's result or its error, the compiled loop's): what each master gives."""
    out = []
    for master in ("fmpy", "c"):
        try:
            f = fly(directory, md, kwargs, master=master)
            out.append((f.result, f.log, None))
        except SimulationError as e:
            out.append((None, None, str(e)))
    return out


def _assert_same(a, b):
    (ra, la, ea), (rb, lb, eb) = a, b
    assert ea == eb
    if ea is None:
        assert ra.dtype == rb.dtype and len(ra) == len(rb)
        assert ra.tobytes() == rb.tobytes()
        assert la == lb


@pytest.mark.parametrize("name", list(MISSIONS))
def test_the_compiled_loop_gives_fmpys_rows_bit_for_bit(fmu, name):
    directory, md = fmu
    kwargs = _kwargs(copy.deepcopy(MISSIONS[name]), md, name)
    ref, got = _both(directory, md, kwargs)
    _assert_same(ref, got)
    if name.startswith("refused"):
        assert "upsilon_0 = 25.0" in got[2]
    else:
        assert len(got[0]) >= 5


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.name)
def test_the_shipped_missions_fly_the_same_in_both_masters(fmu, path):
    directory, md = fmu
    monte_carlo = "\n[dispersions]" in path.read_text()  # its nominal flight
    m, _ = load_mission(path, md, allow="dispersions" if monte_carlo else "sweep")
    ref, got = _both(directory, md, fmpy_arguments(finish(m, md), md))
    _assert_same(ref, got)


def test_fmpys_own_simulate_fmu_is_the_reference(fmu):
    """fly(master="fmpy") is fmpy.simulate_fmu itself: the loop is held to fmpy, not to us."""
    directory, md = fmu
    kwargs = _kwargs(copy.deepcopy(MISSIONS["input events off the grid"]), md, "x")
    direct, _ = run_fmpy(directory, md, kwargs)
    via = fly(directory, md, kwargs, master="c").result
    assert direct.tobytes() == via.tobytes()


def test_a_reset_instance_flies_as_a_fresh_one(fmu):
    """One instance, many flights with fmi2Reset between them (a refused one among them): each
    flight's rows equal those of a fresh instance's first flight."""
    directory, md = fmu
    names = list(MISSIONS)
    kw = {n: _kwargs(copy.deepcopy(MISSIONS[n]), md, n) for n in names}
    with Master(directory, md) as shared:
        order = names + names[::-1]
        for n in order:
            try:
                mine = shared.fly(**kw[n]).result
            except Exception as e:  # the refusal: the next flight must not notice it
                mine = type(e).__name__
            with Master(directory, md) as fresh:
                try:
                    ref = fresh.fly(**kw[n]).result
                except Exception as e:
                    ref = type(e).__name__
            if isinstance(ref, str):
                assert mine == ref
            else:
                assert mine.tobytes() == ref.tobytes(), n


@pytest.mark.parametrize("every", [1, 3, 7, 10_000])
def test_summary_and_every_kth_row_are_fmpys_rows_thinned(fmu, every):
    directory, md = fmu
    kwargs = _kwargs(copy.deepcopy(MISSIONS["Mars level 4 west, reference atmosphere"]), md, "m")
    full, _ = run_fmpy(directory, md, kwargs)
    with Master(directory, md) as m:
        thin = m.fly(**kwargs, every=every)
        none = m.fly(**kwargs, trajectory=False)
        watched = m.fly(**kwargs, trajectory=False, watch=["theta", "load_factor"])
    want = np.concatenate([full[::every], full[-1:]]) if (len(full) - 1) % every else full[::every]
    assert thin.result.tobytes() == want.tobytes()
    assert none.result is None
    for f in (thin, none, watched):
        assert f.rows == len(full)
        assert f.last.tobytes() == full[-1:].tobytes()
        for name in ("load_factor", "theta") if f is watched else ("load_factor", "theta", "h"):
            assert f.maximum[name] == np.max(full[name])
            assert f.max_abs[name] == np.max(np.abs(full[name]))
    assert set(watched.maximum) == {"theta", "load_factor"}


def test_an_fmi3_fmu_falls_back_to_fmpys_loop_with_one_warning(
    tav3_fmu, tmp_path, capsys, monkeypatch
):
    md = read_model_description(tav3_fmu)
    directory = extract(str(tav3_fmu), str(tmp_path / "x"))
    with pytest.raises(MasterUnavailable, match="FMI 2.0 Co-Simulation"):
        Master(directory, md)
    monkeypatch.setattr(simulate, "_WARNED", [])
    monkeypatch.setattr(simulate, "_COMPILED", {})
    kwargs = _kwargs(copy.deepcopy(MISSIONS["orbit (dynamics 1, tau)"]), md, "o")
    a = fly(directory, md, kwargs, master="c")
    b = fly(directory, md, kwargs, master="c")
    ref, _ = run_fmpy(directory, md, kwargs)
    assert a.result.tobytes() == b.result.tobytes() == ref.tobytes()
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and err[0].startswith("warning:") and "fmpy's loop" in err[0]


def test_a_loop_that_cannot_be_built_is_one_warning_and_fmpys_loop(tav_fmu, tmp_path):
    """No compiler can build the loop (its source is missing here): tav simulate says so in one
    line and flies with fmpy's loop, to the same table."""
    prog = f"""
import sys
from pathlib import Path
import tavtools.master.build as b
b.SOURCE = Path({str(tmp_path / "missing.c")!r})
from tavtools.cli import main
sys.exit(main(sys.argv[1:]))
"""
    args = ["simulate", "--fmu", str(tav_fmu), "--planet", "0", "--stop-time", "3"]
    outs = []
    for i, extra in enumerate((["--master", "fmpy"], [])):
        out = tmp_path / f"o{i}.csv"
        p = subprocess.run(
            [sys.executable, "-c", prog, *args, *extra, "-o", str(out)],
            capture_output=True,
            text=True,
            cwd=tmp_path,
        )
        assert p.returncode == 0, p.stderr
        outs.append((out.read_text(), p.stderr))
    assert outs[0][1] == ""
    warning = [line for line in outs[1][1].splitlines() if line.strip()]
    assert len(warning) == 1 and "cannot build the compiled master loop" in warning[0]
    assert "fmpy's loop" in warning[0]
    body = [[x for x in t.splitlines() if not x.startswith("#")] for t, _ in outs]
    assert body[0] == body[1]


def test_a_sweeps_summary_is_the_same_through_either_master(native_fmu, tmp_path):
    """tav sweep keeps only the summary with the compiled loop (a batch of points in one call,
    reading the watched outputs at every step, the whole last row at the end): its table equals
    the one fmpy's full rows give, point by point, refused points included, but for the wall
    time of each point; parameters, a held input and the planet swept."""
    from tools_harness import tav_main

    m = tmp_path / "m.toml"
    m.write_text(
        '[mission]\nplanet = "Mars"\ndynamics = 3\nstop_time = 3000.0\noutput_interval = 1.0\n'
        "[parameters]\nh_0 = 75000.0\ntheta_0 = 0.0\n"
        "[[schedule]]\nt = 0.0\neta = 0.0\nLambda = 3.0\n[[schedule]]\nt = 100.5\nLambda = 2.0\n"
    )
    tables = []
    for master in ("c", "fmpy"):
        out = tmp_path / f"{master}.csv"
        tav_main(
            "sweep",
            m,
            "--fmu",
            native_fmu,
            "--serial",
            "--master",
            master,
            "--grid",
            "planet=Mars,Earth",
            "--grid",
            "V_0=2500,3400,9999",
            "--grid",
            "ballistic_coefficient=200,800",
            "--grid",
            "Lambda=1.5,3",
            "-o",
            out,
        )
        lines = [x for x in out.read_text().splitlines() if not x.startswith("#")]
        rows = list(csv.reader(lines))
        k = rows[0].index("seconds")
        tables.append([r[:k] + r[k + 1 :] for r in rows])
    assert tables[0] == tables[1]
    # V_0 = 9999 m/s is above orbit on both planets: 2 x 2 x 2 refused points
    assert sum(r[tables[0][0].index("status")] != "ok" for r in tables[0][1:]) == 8


def test_an_fmu_whose_binary_does_not_load_is_one_line_as_before(native_fmu, tmp_path, capsys):
    """The compiled loop cannot load a broken binary; fmpy's loop cannot either and says why:
    one line, no warning of the loop before it."""
    import zipfile

    from tools_harness import one_line_error, tav_main

    bad = tmp_path / "bad.fmu"
    with zipfile.ZipFile(native_fmu) as src, zipfile.ZipFile(bad, "w") as dst:
        for item in src.infolist():
            data = src.read(item.filename)
            if item.filename == "binaries/linux64/TAV.so":
                data = b"\x7fELF not a library" + bytes(64)
            dst.writestr(item, data)
    here = os.getcwd()
    code = tav_main("simulate", "--fmu", bad, "--planet", "0", "-o", tmp_path / "o.csv")
    assert code == 1
    one_line_error(capsys.readouterr().err, prefix="tav simulate: error:")
    assert not (tmp_path / "o.csv").exists()
    # fmpy leaves the process in the FMU's binaries/ folder when the load fails; we do not
    assert os.getcwd() == here
