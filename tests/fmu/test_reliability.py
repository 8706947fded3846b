"""Reliability of TAV.fmu inside someone else's master (issue 7): fuzzed parameters and inputs,
rollback, a 10^6-step run, many instances in one process.

1. Property-based fuzzing (hypothesis) through fmpy's FMU2Slave: random parameters (valid and
   NaN, +-inf, 0, negative, 1e300, 1e-300, subnormal, wrong integers), input sequences with
   abrupt jumps and bad values, random communication step sizes from 5e-324 to 1.7e308 (and 0,
   negative, NaN, inf), sets of variables that must not be set, unknown value references. Every
   FMI call is checked (RunChecker): the status is OK, or Discard at a physical stop
   (orbit, rest, ground) or Error with a logged reason naming the variable, its value and its
   range (or the stop); never Fatal; after an Error the FMU's values are those before the call
   (state kept); every output is finite after every call, including after Discard and after
   errors; the theta note is a warning-level message that changes no status. An OK step
   advances the FMU's time exactly (tau == (t + h - t_start)/t_H).
2. Rollback: random sequences of fmi2GetFMUstate / SetFMUstate / Serialize / DeSerialize (also
   into a fresh instance) interleaved with steps and input changes; every segment is replayed
   on a fresh instance without FMU state and must agree bit for bit (==).
3. A 10^6-step run: RSS growth after warm-up and the error against tavmodel.closed_forms.
4. Many instances: 8 TAV instances with different parameters plus Propulsion.fmu in one process,
   through fmpy and through libcosim, each equal (==) to its solo run; 100 instantiate/free
   cycles of both FMUs with an RSS bound, and 100 cycles of TAV alone through its binary's
   fmi2 functions (ctypes: nothing of Python made per cycle) with RSS flat. (tests/
   test_fmu_hosts.py covers 8 alternating TAV instances and 100 TAV-only cycles without RSS; not
   repeated here.)

Each test runs against three builds (VARIANTS): the pythonfmu TAV.fmu, the native one (`tav build
--native`) and the native one compiled with -fsanitize=address,undefined,float-cast-overflow,
whose children preload the sanitizer runtimes (a report ends the child and is counted; the
workers' stderr is searched for reports too). The promises are the same for all three; where
the native FMU's FMI state machine refuses a call the pythonfmu FMU takes (fmi2SetReal after a
step reported a stop), the refusal names the call and the state. The harness reads what the
modelDescription lists (the native FMU has Model Exchange variables too), reads no value in
fmi2Instantiated (FMI 2.0 has no get there) and corrupts FMU states as bytes.

Every FMU instance runs in a child process (tests/reliability/): pythonfmu imports the FMU's
bundled tavmodel in its host process, where this test's import would shadow it, and a crash
must be counted, not take the session down. The fuzz cases go to one long-lived worker per
test (tests/reliability/fuzz_worker.py), one JSON line in and one out per case: a case without
an answer line is a crash (or, after CASE_TIMEOUT, a hang) and the worker is restarted.

Reproducible: the hypothesis profile "tav-reliability" is derandomized (the same cases in every
run). TAV_FUZZ_RANDOM=1 draws new cases (and TAV_FUZZ_EXAMPLES=N scales the budget,
TAV_FUZZ_CASE_TIMEOUT=s the hang limit) for exploratory runs; TAV_RELIABILITY_REPORT=path.json
writes the measured figures.
"""

from __future__ import annotations

import json
import math
import os
import re
import select
import shutil
import subprocess
import sys
import time
import zipfile
from collections import Counter
from pathlib import Path

import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from fmu_harness import DISCARD, ERROR, FATAL, OK, WARNING, program_env
from fmu_src import interface
from tavmodel import closed_forms, planets

HERE = Path(__file__).resolve().parents[1] / "reliability"
CORRUPTIONS = ["truncate", "onebyte", "garbage", "flip", "zeros", "extended"]  # fuzz_worker.py
EVENTS = {1: "orbit", 2: "rest", 3: "ground"}
# s for one fuzz case; beyond it the case counts as a hang (the slowest CI case takes ~1 s)
CASE_TIMEOUT = float(os.environ.get("TAV_FUZZ_CASE_TIMEOUT", "120"))

RUN_EXAMPLES = int(os.environ.get("TAV_FUZZ_EXAMPLES", "1000"))
ROLLBACK_EXAMPLES = max(1, RUN_EXAMPLES * 2 // 5)
# the sanitized build gets a tenth of the cases: tests/native/test_native_sanitize.py fuzzes the
# same C under the same sanitizers with 6000 call sequences a version, in C, in about a second;
# what this adds is the sanitized binary loaded and called through fmpy, as an importer does
SANITIZED_SHARE = 10


def examples(fmus, n):
    return max(1, n // SANITIZED_SHARE) if fmus["variant"] == "native-sanitized" else n


settings.register_profile(
    "tav-reliability",
    max_examples=RUN_EXAMPLES,
    deadline=None,
    database=None,
    derandomize=os.environ.get("TAV_FUZZ_RANDOM") != "1",
    print_blob=True,
    suppress_health_check=[
        HealthCheck.too_slow,
        HealthCheck.data_too_large,
        HealthCheck.filter_too_much,
    ],
)
PROFILE = settings.get_profile("tav-reliability")

FIGURES: dict = {}  # measured figures, written to $TAV_RELIABILITY_REPORT at the end


def _report(key, value):
    FIGURES[key] = value
    path = os.environ.get("TAV_RELIABILITY_REPORT")
    if path:
        Path(path).write_text(json.dumps(FIGURES, indent=1, sort_keys=True))


# -- fixtures ------------------------------------------------------------------------------------

# The FMUs held to the promises: the pythonfmu TAV.fmu, the native one (tav build --native), and
# the native one built with -fsanitize=address,undefined (its children run with the sanitizer
# runtime preloaded: Python itself is not instrumented, so leak checking is off there; the C
# fuzz of tests/native/test_native_sanitize.py runs LeakSanitizer on the same sources).
VARIANTS = ["pythonfmu", "native", "native-sanitized"]
# a sanitizer's report in a child's stderr (each also ends the child: halt_on_error)
SANITIZER_REPORT = re.compile(
    r"ERROR: (Address|Leak)Sanitizer|runtime error:|"
    r"Sanitizer CHECK failed"
)


def _sanitizer_env():
    """The environment of a child that loads the sanitized FMU."""
    from tavtools.compiler import command as compiler

    libs = []
    for name in ("libasan.so", "libubsan.so"):
        out = subprocess.run(
            compiler() + [f"-print-file-name={name}"], capture_output=True, text=True
        ).stdout.strip()
        if not os.path.isabs(out):
            pytest.skip(f"the C compiler has no {name} to preload")
        libs.append(out)
    return dict(
        os.environ,
        LD_PRELOAD=" ".join(libs),
        ASAN_OPTIONS="detect_leaks=0:halt_on_error=1:abort_on_error=1",
        UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1",
    )


@pytest.fixture(scope="module", params=VARIANTS)
def fmus(request, tav_fmu, propulsion_fmu, tmp_path_factory):
    """Private copies: TAV.fmu (others may rebuild build/TAV.fmu meanwhile; the native ones are
    built here) and Propulsion.fmu, both also extracted; the children's environment.
    Propulsion.fmu is conftest's, built in a child process: built in this one, pythonfmu's
    builder could be the FMU-bundled copy an earlier in-process FMU run put first on sys.path,
    which has no binaries to pack (an FMU without binaries/linux64/Propulsion.so)."""
    from tavtools.build_native import build_native

    variant = request.param
    d = tmp_path_factory.mktemp(f"reliability_{variant}")
    tav = d / "TAV.fmu"
    env = None
    if variant == "pythonfmu":
        shutil.copyfile(tav_fmu, tav)
    else:
        sanitized = variant == "native-sanitized"
        if sanitized:
            env = _sanitizer_env()
        build_native(tav, sanitize=sanitized)
    prop = d / "Propulsion.fmu"
    shutil.copyfile(propulsion_fmu, prop)
    dirs = {}
    for name, path in (("tav", tav), ("prop", prop)):
        out = d / f"{name}_dir"
        with zipfile.ZipFile(path) as z:
            z.extractall(out)
        dirs[name] = out
    if variant == "native-sanitized":  # the binary is the instrumented one
        so = dirs["tav"] / "binaries" / "linux64" / "TAV.so"
        needed = subprocess.run(
            ["readelf", "-d", str(so)], capture_output=True, text=True, check=True
        ).stdout
        assert "libasan" in needed and "libubsan" in needed, needed
    from fmpy import read_model_description

    md = read_model_description(str(dirs["tav"]))
    # what the workers read after each call: every non-parameter Real, in the model's order
    reals = [v.name for v in md.modelVariables if v.type == "Real" and v.causality != "parameter"]
    return {
        "tav": tav,
        "prop": prop,
        "tav_dir": dirs["tav"],
        "prop_dir": dirs["prop"],
        "work": d,
        "variant": variant,
        "env": env,
        "reals": reals,
    }


def run_script(name, *args, timeout=600, cwd=None, env=None):
    """Run tests/reliability/<name> in a fresh interpreter; returns its last JSON line."""
    t0 = time.perf_counter()
    proc = subprocess.run(
        [sys.executable, str(HERE / name), *map(str, args)],
        capture_output=True,
        text=True,
        timeout=timeout,
        cwd=cwd,
        env=program_env(env),
    )
    seconds = time.perf_counter() - t0
    assert proc.returncode == 0, (
        f"{name}: rc = {proc.returncode} (a crash if < 0)\n"
        f"{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}"
    )
    assert not SANITIZER_REPORT.search(proc.stderr), f"{name}: {proc.stderr[-4000:]}"
    lines = [x for x in proc.stdout.splitlines() if x.startswith("RESULT ")]
    assert lines, f"{name}: no RESULT line\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}"
    res = json.loads(lines[-1][len("RESULT ") :])
    res["_seconds"] = seconds
    return res


# -- the worker pool: one long-lived child per batch ----------------------------------------------


class FuzzWorker:
    """tests/reliability/fuzz_worker.py in a child process, fed one case at a time."""

    def __init__(self, fmu_dir, work, env=None):
        self.fmu_dir, self.work, self.env = str(fmu_dir), Path(work), env
        self.crashes, self.hangs, self.cases, self.starts = [], [], 0, 0
        self.reports = []  # sanitizer reports in the workers' stderr
        self.proc = None
        self.seconds = 0.0

    def _start(self):
        self.starts += 1
        self.stderr = open(self.work / f"worker_{id(self)}_{self.starts}.err", "w+")
        self.proc = subprocess.Popen(
            [sys.executable, str(HERE / "fuzz_worker.py"), self.fmu_dir],
            cwd=HERE,
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=self.stderr,
            text=True,
            bufsize=1,
            env=program_env(self.env),
        )

    def _stop(self, kill=False):
        if self.proc is not None:
            self.reports += self._sanitizer_reports()
            if kill:
                self.proc.kill()
            else:
                self.proc.stdin.close()
            self.proc.wait(timeout=30)
            self.proc.stdout.close()
            self.proc = None
            self.stderr.close()

    def _sanitizer_reports(self):
        self.stderr.flush()
        self.stderr.seek(0)
        text = self.stderr.read()
        return [text[-3000:]] if SANITIZER_REPORT.search(text) else []

    def _stderr_tail(self):
        self.stderr.flush()
        self.stderr.seek(0)
        return self.stderr.read()[-2000:]

    def run(self, case):
        """The worker's answer to case, or None after a crash or a hang (recorded)."""
        if self.proc is None:
            self._start()
        self.cases += 1
        t0 = time.perf_counter()
        try:
            self.proc.stdin.write(json.dumps(case) + "\n")
            self.proc.stdin.flush()
        except BrokenPipeError:
            pass  # died already: read EOF below
        ready, _, _ = select.select([self.proc.stdout], [], [], CASE_TIMEOUT)
        line = self.proc.stdout.readline() if ready else None
        self.seconds += time.perf_counter() - t0
        if line:
            return json.loads(line)
        if line is None:
            self.hangs.append(case)
            self._stop(kill=True)
        else:  # EOF: the worker died during this case
            rc = self.proc.wait(timeout=30)
            self.crashes.append({"case": case, "rc": rc, "stderr": self._stderr_tail()})
            self.reports += self._sanitizer_reports()
            self.proc.stdout.close()
            self.proc = None
            self.stderr.close()
        return None

    def close(self):
        self._stop()


# -- strategies -----------------------------------------------------------------------------------

NAN, INF = math.nan, math.inf
BIG = sys.float_info.max
WILD_REALS = [
    NAN,
    INF,
    -INF,
    0.0,
    -0.0,
    -1.0,
    1e300,
    -1e300,
    1e-300,
    -1e-300,
    5e-324,
    BIG,
    -BIG,
    100.0,
    1e-14,
    2.0**53,
]
WILD_INTS = [-(2**31), -1, 0, 4, 5, 100, 2**31 - 1]


def log_uniform(lo, hi):
    return st.floats(math.log10(lo), math.log10(hi)).map(lambda e: 10.0**e)


# valid (and mostly realistic) values of every parameter and input: the flights must run
VALID = {
    "eta": st.one_of(st.floats(0.0, 2.0), st.floats(0.0, 100.0), st.just(0.0)),
    "Lambda": st.one_of(st.floats(0.3, 10.0), log_uniform(1e-3, 100.0)),
    "dynamics": st.sampled_from([1, 2, 3, 4]),  # 4 in planet mode (see valid_init)
    "planet": st.integers(0, 4),
    "upsilon_0": st.floats(0.5, 19.0),
    "theta_0": st.floats(-0.3, 0.3),
    "mu_0": log_uniform(1e-5, 0.1),
    "upsilon_o": st.floats(5.0, 40.0),
    "i_sp": log_uniform(1.0, 1e3),
    "g_ratio": st.floats(0.3, 3.0),
    "rtol": log_uniform(1e-13, 1e-4),
    "upsilon_rest": log_uniform(1e-2, 0.5),  # (see valid_init)
    "gamma": st.floats(1.05, 5.0 / 3.0),
    "ballistic_coefficient": log_uniform(50.0, 5000.0),
    "V_0": st.floats(500.0, 7500.0),
    "h_0": st.floats(0.0, 120000.0),
    "I_sp": st.floats(100.0, 500.0),
    "V_rest": st.floats(6.0, 50.0),  # >= 0.01 V_H on every planet (see REST_FLOOR)
    "rotation": st.sampled_from([0, 1, 2]),  # dynamics 4 only
    "atmosphere": st.sampled_from([0, 1]),  # dynamics 4 only
}
INTEGERS = {v.name for v in interface.VARIABLES if v.type == "Integer"}
INPUTS = ["eta", "Lambda"]
PARAMETERS = [n for n in VALID if n not in INPUTS]
#: what a master may not set: the calculated parameters and the outputs (the interface table)
NOT_SETTABLE = [
    v.name for v in interface.VARIABLES if v.causality in ("calculatedParameter", "output")
]


def wild(name):
    if name in INTEGERS:
        return st.one_of(st.sampled_from(WILD_INTS), st.integers(-(2**31), 2**31 - 1))
    return st.one_of(st.sampled_from(WILD_REALS), st.floats(allow_nan=True, allow_infinity=True))


def value_for(name, p_valid=3):
    """Mostly a valid value (p_valid : 1), sometimes a wild one."""
    valid = VALID.get(name)
    if valid is None:  # an output or calculated parameter: any value
        return wild(name)
    return st.one_of(*([valid] * p_valid), wild(name))


def weighted(*pairs):
    """One of the strategies, chosen with the given integer weights (shrinks to the first)."""
    table = [strategy for w, strategy in pairs for _ in range(w)]
    return st.sampled_from(table).flatmap(lambda strategy: strategy)


STEP_EDGES = [5e-324, 1e-300, 1e-12, 1e3, 1e6, 1e300, BIG, 0.0, -0.0, -0.1, -1e300, NAN, INF, -INF]


def steps(scale, long=True):
    """Communication step sizes: mostly valid, tiny to very large (times scale: t_H in planet
    mode, where the time is in s), sometimes an edge value. long=False: no valid step longer
    than 2 (see SLOW)."""
    if not long:
        return weighted(
            (12, log_uniform(1e-3, 2.0).map(lambda h: h * scale)),
            (3, log_uniform(1e-12, 1e-3).map(lambda h: h * scale)),
            (1, st.sampled_from([h for h in STEP_EDGES if not 2.0 < h <= BIG])),
        )
    return weighted(
        (12, log_uniform(1e-3, 2.0).map(lambda h: h * scale)),
        (3, log_uniform(1e-12, 1e-3).map(lambda h: h * scale)),
        (1, log_uniform(2.0, 1e4).map(lambda h: h * scale)),
        (1, st.sampled_from(STEP_EDGES)),
    )


# Point-mass flight (dynamics 3) can spend a very long time in regimes that are stiff for the
# explicit DOP853 (~55 us per integrator step): a terminal descent to a low rest speed, where
# theta turns at a rate ~ 1/v (IV.5); a strong boost (eta 25-100) looping deep in the
# atmosphere, where theta turns at ~ Lambda mu v. Measured: single doSteps of 15-37 s (up to
# 7e5 integrator steps) over long intervals, which end correctly (Discard at rest or ground,
# finite values) but do not fit a CI budget. The fuzz therefore gives dynamics 3 no valid step
# longer than 2 time units (t_H in planet mode; its refused edge steps stay, and EDGE_CASE_3
# takes a huge step) and a rest speed >= 0.01. Dynamics 4 is a point mass too.
def slow(params):
    """Is this (pre + init) list dynamics 3 or 4 once applied in order?"""
    return dict(params).get("dynamics", 1) in (3, 4)


def name_value(names, p_valid=3):
    return st.sampled_from(names).flatmap(lambda n: st.tuples(st.just(n), value_for(n, p_valid)))


def ops(scale, long=True):
    return weighted(
        (8, st.tuples(st.just("step"), steps(scale, long))),
        # abrupt jumps of the inputs anywhere in their ranges, and bad inputs
        (
            3,
            st.sampled_from(INPUTS).flatmap(
                lambda n: st.tuples(st.just("set"), st.just(n), VALID[n])
            ),
        ),
        (
            1,
            st.sampled_from(INPUTS).flatmap(
                lambda n: st.tuples(st.just("set"), st.just(n), wild(n))
            ),
        ),
        # variables that must not be set after initialisation, unknown value references
        (1, name_value(PARAMETERS + NOT_SETTABLE, p_valid=1).map(lambda nv: ("set", *nv))),
        # (37 and 38: just past the table of 37 variables)
        (
            1,
            st.tuples(
                st.just("setvr"),
                st.sampled_from([37, 38, 1000, 2**32 - 1, 2, 12, 33, 0]),
                st.sampled_from(["Real", "Integer"]),
                st.integers(-5, 5),
            ),
        ),
    )


ORBIT_SPEED = {c: planets.get(c).upsilon_o * planets.get(c).V_H for c in range(1, 5)}  # m/s
T_H = {c: planets.get(c).t_H for c in range(1, 5)}  # s: the time unit of the planet modes


REST_FLOOR = {1: 1e-6, 2: 1e-6, 3: 1e-2, 4: 1e-2}  # lowest rest speed, per dynamics (see slow)
V_H = {c: planets.get(c).V_H for c in range(1, 5)}


def maybe(draw, p, name, strategy):
    if draw(st.booleans()):
        p[name] = draw(strategy)


@st.composite
def valid_init(draw):
    """A consistent valid set of parameters and inputs (planet 0 or a planet mode)."""
    planet = draw(weighted((3, st.just(0)), (2, st.integers(1, 4))))
    p = {"planet": planet, "dynamics": draw(VALID["dynamics"] if planet else st.integers(1, 3))}
    maybe(draw, p, "eta", VALID["eta"])
    maybe(draw, p, "Lambda", VALID["Lambda"])
    maybe(draw, p, "theta_0", VALID["theta_0"])
    maybe(draw, p, "rtol", VALID["rtol"])
    if planet == 0:
        vo = p["upsilon_o"] = draw(VALID["upsilon_o"])
        v0 = p["upsilon_0"] = vo * draw(st.floats(0.02, 0.99))
        p["upsilon_rest"] = max(v0 * draw(log_uniform(1e-4, 0.5)), REST_FLOOR[p["dynamics"]])
        for name in ("mu_0", "i_sp", "g_ratio", "gamma"):
            maybe(draw, p, name, VALID[name])
    else:
        # level 4's bound is the circular speed at h_0 relative to the rotating planet: below
        # 0.85 of the flat orbital speed on every planet up to 120 km, flying east or west
        top = 0.85 if p["dynamics"] == 4 else 0.99
        v0 = p["V_0"] = ORBIT_SPEED[planet] * draw(st.floats(0.02, top))
        p["V_rest"] = max(
            v0 * draw(log_uniform(1e-4, 0.5)), REST_FLOOR[p["dynamics"]] * V_H[planet]
        )
        for name in ("h_0", "I_sp", "ballistic_coefficient"):
            maybe(draw, p, name, VALID[name])
        if p["dynamics"] == 4:
            for name in ("rotation", "atmosphere"):
                maybe(draw, p, name, VALID[name])
    return draw(st.permutations(list(p.items())))


@st.composite
def run_cases(draw):
    start = draw(
        weighted(
            (6, st.just(0.0)),
            (2, st.floats(-1e3, 1e3)),
            (1, st.sampled_from([NAN, INF, -INF, 1e300, -1e300, 1e16])),
        )
    )
    settable = PARAMETERS + INPUTS
    pre = draw(st.lists(name_value(settable), max_size=2))
    init = draw(weighted((4, valid_init()), (1, st.lists(name_value(settable), max_size=7))))
    init = init + draw(st.lists(name_value(settable, p_valid=1), max_size=2))  # some spoilt
    planet = dict(pre + init).get("planet", 0)
    scale = T_H.get(planet, 1.0)
    n_ops = draw(st.integers(1, 40))
    return {
        "kind": "run",
        "start": start,
        "pre": pre,
        "init": init,
        "ops": draw(st.lists(ops(scale, not slow(pre + init)), min_size=n_ops, max_size=n_ops)),
    }


# every edge value at least once, whatever the generator draws: a valid flight first
EDGE_CASE = {
    "kind": "run",
    "start": 0.0,
    "pre": [["eta", NAN]],
    "init": [["planet", 0], ["dynamics", 2], ["upsilon_0", 12.0], ["Lambda", 3.0]],
    "ops": [
        ["step", 0.1],
        ["step", 5e-324],
        ["step", 1e-300],
        ["step", 0.0],
        ["step", -0.0],
        ["step", -1.0],
        ["step", NAN],
        ["step", INF],
        ["step", -INF],
        ["set", "eta", NAN],
        ["set", "eta", INF],
        ["set", "eta", -1.0],
        ["set", "eta", 1e300],
        ["set", "Lambda", 0.0],
        ["set", "Lambda", 1e-300],
        ["set", "Lambda", -INF],
        ["set", "Lambda", 100.0],
        ["set", "eta", 100.0],
        ["step", 1e-3],  # abrupt jump
        ["set", "eta", 0.0],
        ["set", "Lambda", 1e-6],
        ["step", 1e-3],
        ["set", "upsilon_0", 1.0],
        ["set", "upsilon", 1.0],
        ["set", "V_H", 1.0],
        ["set", "event", 0],
        ["setvr", 1000, "Real", 1],
        ["setvr", 2, "Real", 1],
        ["step", 1e300],
        ["step", 1.0],
        ["set", "Lambda", 2.0],
    ],
}

# dynamics 3 with huge steps (the generator keeps its valid steps <= 2, see slow): a point-mass
# glide in planet mode to the ground, and (the second example) in planet 0 to rest
EDGE_CASE_3 = {
    "kind": "run",
    "start": 0.0,
    "pre": [],
    "init": [["planet", 1], ["dynamics", 3], ["V_0", 5000.0], ["h_0", 40000.0], ["Lambda", 2.0]],
    "ops": [["step", 1.0], ["step", 1e300], ["step", 1.0], ["set", "eta", 0.5], ["step", BIG]],
}


# -- the contract of every FMI call ---------------------------------------------------------------

# an Error's log message must give the reason: the variable, its value and its range, or the
# state that forbids the call; never an unexpected exception caught by the FMU's safety net
REASONS = [
    r"\b\w+ = \S+( [\w/]+)? (is outside the valid range|is not a finite number; the valid "
    r"range is) [\[(]",
    r"\b\w+ = \S+ is not one of \[",
    r"\b(rotation|atmosphere) = \S+ is valid only at dynamics 4 and 5 \(dynamics = ",
    r"\b(latitude_0|longitude_0|heading_0|gravity|sigma) = \S+ is valid only at dynamics 5 ",
    r"rotation = \S+ is not valid at dynamics 5, where heading_0 sets the direction",
    r"dynamics = [45] needs a planet: ",
    r"integration failed, state kept at t = ",
    r"\w+ cannot be set( after initialisation|: it is an? )",
    r"no variable with value reference -?\d+",  # (pythonfmu reads >= 2^31 as < 0)
    r"value reference \d+ \(\w+\) is not an? (Real|Integer)",
    r"communication point t \+ h = \S+ is not a finite number",
    r"fmi2SetFMUstate refused, state kept: ",
    # the native FMU's FMI state machine: e.g. fmi2SetReal after a step reported a stop
    r"fmi2\w+ is not allowed in the FMU state \w+",
]
REASON = re.compile("|".join(f"(?:{r})" for r in REASONS))
STATE_REFUSAL = re.compile(REASONS[-1])  # the call, not a value, is refused: it names the call
BUG = re.compile(r"failed: [A-Z]\w*(Error|Exception)\b")


def _errors(msgs):
    return [m for m in msgs if m[0] >= ERROR]


class RunChecker:
    """The assertions on one answered run case; collects statistics. names: the Reals the
    worker reads (every non-parameter Real of the modelDescription)."""

    def __init__(self, stats, names):
        self.stats = stats
        self.names = names

    def __call__(self, case, res):
        assert "harness_error" not in res, res["harness_error"]
        calls = res["calls"]
        assert res["names"] == self.names
        names_real, start = self.names, case["start"]
        t_start = start if math.isfinite(start) else 0.0  # the FMU refuses a non-finite start
        t = start
        prev = None
        stopped = flying = False  # flying: initialised, a flight exists
        stop_logged = ""  # the messages of the stop, from the call that reached it
        for label, status, msgs, reals, ints, terminated in calls:
            where = f"{label} (status {status}, log {msgs})"
            was_stopped = stopped
            self.stats["calls"] += 1
            self.stats[f"status {status}"] += 1
            # never Fatal; never Warning either: the theta note changes no status (below)
            assert status in (OK, DISCARD, ERROR), f"{where}: never Fatal, never Warning"
            assert not any(BUG.search(m[2]) for m in msgs), f"{where}: an unexpected exception"
            stop_logged += "".join(m[2] for m in msgs if "the flight stopped" in m[2])
            if label in UNREAD:  # fmi2Instantiated: FMI 2.0 has no fmi2GetReal there
                assert reals is None and ints is None, where
                assert status in (OK, ERROR), where
                if status == ERROR:
                    assert _errors(msgs) and all(REASON.search(m[2]) for m in _errors(msgs)), where
                continue
            assert reals is not None and ints is not None, f"{where}: fmi2GetReal/Integer failed"
            bad = [n for n, x in zip(names_real, reals) if not math.isfinite(x)]
            assert not bad, f"{where}: non-finite values {bad}: {dict(zip(names_real, reals))}"
            out = dict(zip(names_real, reals))
            out["event"] = ints[0]
            kind = label.split(":")[1] if ":" in label else label
            for m in msgs:  # the only warning-level message: the model-validity note
                if m[0] == WARNING:
                    assert m[1] == "logStatusWarning" and "theta" in m[2], f"{where}: {m}"
                    self.stats["theta notes"] += 1
            if status == ERROR:
                errs = _errors(msgs)
                assert errs, f"{where}: Error without a logged reason"
                for m in errs:
                    assert REASON.search(m[2]), f"{where}: the reason is not given: {m[2]!r}"
                if kind in ("set", "pre", "init") and not any(
                    STATE_REFUSAL.search(m[2]) for m in errs
                ):
                    name = label.split(":")[-1]
                    assert any(name in m[2] for m in errs), f"{where}: {name} not named"
                self.stats["error " + _reason_kind(errs[0][2])] += 1
                if prev is not None:  # the state is kept
                    assert (reals, ints) == prev, (
                        f"{where}: values changed by a refused call:\n"
                        f"{_diff(self.names, prev, (reals, ints))}"
                    )
            elif status == DISCARD:
                assert kind == "step", f"{where}: Discard only from a step"
                assert out["event"] in EVENTS, f"{where}: Discard without an event"
                assert terminated is True, f"{where}: fmi2Terminated is false"
                # logged by this step, or, for a stop reached outside a step (an input change,
                # the initialisation), by the call that reached it; this step then moves nothing
                assert f"{EVENTS[out['event']]}: the flight stopped" in stop_logged, where
                if was_stopped:  # a step after the stop: Discard again, nothing moved
                    assert (reals, ints) == prev, _diff(self.names, prev, (reals, ints))
                    assert not _errors(msgs), f"{where}: a step after a stop logged an error"
                    self.stats["steps after a stop"] += 1
                assert out["event_time"] >= 0.0 or t_start < 0.0, where
                self.stats["discard " + EVENTS[out["event"]]] += 1
                stopped = True
            if label == "exit":
                self.stats["initialised" if status < ERROR else "initialisation refused"] += 1
            if kind == "set" and label.split(":")[2] in INPUT_RANGES and not was_stopped:
                lo, hi = INPUT_RANGES[label.split(":")[2]]
                if lo <= case["ops"][int(label.split(":")[0])][2] <= hi:
                    assert status == OK, f"{where}: a valid input refused"
            if kind == "step":
                h = case["ops"][int(label.split(":")[0])][1]
                if flying and not was_stopped and 0.0 < h < INF and math.isfinite(t + h):
                    # a valid step: done, or stopped at an event, or (never seen) the
                    # integrator could not go on
                    assert status != ERROR or any("integration failed" in m[2] for m in msgs), (
                        f"{where}: a valid step refused"
                    )
                    self.stats["valid steps"] += 1
                if status in (OK, WARNING):
                    assert not was_stopped and out["event"] == 0, where
                    # the FMU's time follows the master's exactly: nothing lost or added
                    t_scale = out["t_H"] if out["t_H"] > 0.0 else 1.0
                    assert out["tau"] == ((t + h) - t_start) / t_scale, (
                        f"{where}: tau = {out['tau']!r} != (t + h - t_start)/t_H at t = {t!r}, "
                        f"h = {h!r}"
                    )
                    t += h
                    self.stats["steps ok"] += 1
                assert not (status == ERROR and was_stopped), f"{where}: Error after a stop"
                if not flying:  # the initialisation failed: every step is refused
                    assert status == ERROR and any("initialisation failed" in m[2] for m in msgs), (
                        where
                    )
            if label == "exit":
                flying = status in (OK, WARNING)
            if flying and out["event"] != 0:  # (initialisation mode previews the outputs)
                stopped = True  # at an event, possibly already at the initialisation
            prev = (reals, ints)


def _reason_kind(text):
    for key in (
        "integration failed",
        "cannot be set",
        "value reference",
        "initialisation failed",
        "input refused",
        "communication step size",
        "communication point",
        "start time",
    ):
        if key in text:
            return key
    return "other"


def _diff(names, a, b):
    (ra, ia), (rb, ib) = a, b
    lines = [f"  {n}: {x!r} -> {y!r}" for n, x, y in zip(names, ra, rb) if x != y]
    if ia != ib:
        lines.append(f"  ints: {ia} -> {ib}")
    return "\n".join(lines)


INPUT_RANGES = {"eta": (0.0, 100.0), "Lambda": (1e-6, 100.0)}  # closed intervals
# the worker's calls in fmi2Instantiated (values not read there; see fuzz_worker.py)
UNREAD = {"instantiate", "setup"} | {f"pre:{n}" for n in VALID}


# -- 1. fuzzing -----------------------------------------------------------------------------------


def test_fuzzed_runs_never_crash_and_never_give_nan(fmus):
    """>= RUN_EXAMPLES random runs (a tenth for the sanitized build), every FMI call checked (see
    RunChecker)."""
    n_cases = examples(fmus, RUN_EXAMPLES)
    worker = FuzzWorker(fmus["tav_dir"], fmus["work"], fmus["env"])
    stats = Counter()
    check = RunChecker(stats, fmus["reals"])
    slowest = []  # (seconds, case) of the 5 slowest cases

    @settings(PROFILE, max_examples=n_cases)
    @given(case=run_cases())
    @example(case=EDGE_CASE)
    @example(case=dict(EDGE_CASE, start=NAN))
    @example(case=dict(EDGE_CASE, start=1e300))
    @example(case=dict(EDGE_CASE, init=[["planet", 3], ["dynamics", 3], ["V_0", 7000.0]]))
    @example(
        case=dict(
            EDGE_CASE,
            init=[["planet", 4], ["dynamics", 2], ["V_0", 1000.0]],
            pre=[["Lambda", 1e-300], ["eta", -INF]],
        )
    )
    @example(
        case=dict(
            EDGE_CASE,
            init=[
                ["planet", 1],
                ["dynamics", 1],
                ["V_0", 5000.0],
                ["I_sp", 5e-324],
                ["V_rest", 1e300],
            ],
        )
    )
    @example(case=EDGE_CASE_3)
    @example(
        case=dict(
            EDGE_CASE_3,
            init=[
                ["planet", 0],
                ["dynamics", 3],
                ["upsilon_0", 10.0],
                ["Lambda", 2.0],
                ["theta_0", -0.05],
            ],
        )
    )
    def prop(case):
        case = dict(case, id=worker.cases)
        res = worker.run(case)
        assert res is not None, (
            f"the worker crashed or hung on {json.dumps(case)}: "
            f"{(worker.crashes or worker.hangs)[-1]}"
        )
        stats["cases"] += 1
        slowest.append((res["seconds"], case))
        slowest.sort(key=lambda x: -x[0])
        del slowest[5:]
        try:
            check(case, res)
        except AssertionError as e:  # the case as JSON: replay it with fuzz_worker.py
            raise AssertionError(f"{e}\ncase: {json.dumps(case)}") from None

    t0 = time.perf_counter()
    try:
        prop()
    finally:
        worker.close()
    seconds = time.perf_counter() - t0
    _report(
        f"fuzz_run_{fmus['variant']}",
        {
            "cases": stats["cases"],
            "crashes": len(worker.crashes),
            "sanitizer_reports": len(worker.reports),
            "hangs": len(worker.hangs),
            "seconds": round(seconds, 1),
            "worker_seconds": round(worker.seconds, 1),
            "slowest_cases": [[round(t, 2), c] for t, c in slowest],
            "stats": dict(sorted(stats.items())),
        },
    )
    assert worker.crashes == [] and worker.hangs == []
    assert worker.reports == [], worker.reports[0]
    assert stats["cases"] >= n_cases
    # the search reached every outcome the contract speaks of
    for key in (
        "status 0",
        "theta notes",
        "status 2",
        "status 3",
        "discard orbit",
        "discard rest",
        "discard ground",
        "steps after a stop",
        "steps ok",
    ):
        assert stats[key] > 0, (key, stats)


def test_the_worker_counts_a_crash_and_goes_on(fmus):
    """The harness itself: a worker that dies in a case (os.abort, as a segfault would) costs
    that case only; it is counted with its exit code and the next case runs in a new worker."""
    worker = FuzzWorker(fmus["tav_dir"], fmus["work"], fmus["env"])
    try:
        ok = {"kind": "run", "start": 0.0, "pre": [], "init": [], "ops": [["step", 0.1]]}
        assert worker.run(dict(ok, id=0))["calls"][-1][1] == OK
        assert worker.run({"id": 1, "kind": "abort"}) is None
        assert worker.run(dict(ok, id=2))["calls"][-1][1] == OK
    finally:
        worker.close()
    assert [c["rc"] for c in worker.crashes] == [-6] and worker.hangs == []  # SIGABRT
    assert worker.starts == 2


def test_the_sanitized_children_report_a_bug(tmp_path):
    """The harness itself: a library built like the sanitized FMU, with a use after free (which
    only AddressSanitizer sees), loaded by a child with the sanitized variant's environment: the
    child ends non-zero and its stderr holds a report SANITIZER_REPORT finds (so a pass means no
    report, not no checking)."""
    from tavtools.build_native import compile_library

    (tmp_path / "bug.c").write_text(
        '#include <stdlib.h>\n__attribute__((visibility("default"))) int bug(int i)\n'
        "{ int* p = calloc(4, sizeof *p); free(p); return p[i]; }\n"
    )
    lib = compile_library(tmp_path, ["bug.c"], tmp_path / "bug.so", sanitize=True)
    code = f"import ctypes; ctypes.CDLL({str(lib)!r}).bug(1)"
    proc = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        env=_sanitizer_env(),
        timeout=60,
    )
    assert proc.returncode != 0 and SANITIZER_REPORT.search(proc.stderr), proc.stderr[-2000:]
    assert "AddressSanitizer: heap-use-after-free" in proc.stderr, proc.stderr[-2000:]


# -- 2. rollback ----------------------------------------------------------------------------------


def rollback_ops(scale, long=True):
    slot, blob = st.integers(0, 2), st.sampled_from(["a", "b"])
    return weighted(
        (6, st.tuples(st.just("step"), log_uniform(1e-3, 2.0).map(lambda h: h * scale))),
        (1, st.tuples(st.just("step"), steps(scale, long))),
        (
            3,
            st.sampled_from(INPUTS).flatmap(
                lambda n: st.tuples(st.just("set"), st.just(n), VALID[n])
            ),
        ),
        (
            1,
            st.sampled_from(INPUTS).flatmap(
                lambda n: st.tuples(st.just("set"), st.just(n), wild(n))
            ),
        ),
        (2, st.tuples(st.just("get"), slot)),
        (2, st.tuples(st.just("restore"), slot)),
        (1, st.tuples(st.just("ser"), slot, blob)),
        (1, st.tuples(st.just("deser"), blob)),
        (1, st.tuples(st.just("fresh"), blob)),
        (1, st.tuples(st.just("bad"), st.sampled_from(CORRUPTIONS))),
    )


@st.composite
def rollback_cases(draw):
    init = draw(valid_init())
    scale = T_H.get(dict(init)["planet"], 1.0)
    n = draw(st.integers(2, 30))
    ops_ = draw(st.lists(rollback_ops(scale, not slow(init)), min_size=n, max_size=n))
    # at least one state is taken, serialised and brought back
    i = draw(st.integers(0, len(ops_)))
    ops_[i:i] = [("get", 0), ("ser", 0, "a")]
    j = draw(st.integers(i + 2, len(ops_)))
    ops_.insert(j, draw(st.sampled_from([("restore", 0), ("deser", "a"), ("fresh", "a")])))
    return {"kind": "rollback", "init": init, "ops": ops_}


def test_rollback_replays_bit_identically(fmus):
    """Random get/set/serialise/deserialise sequences (also into a fresh instance): every
    segment between restores equals (==) a fresh instance's run of the same path, and so do the
    values right after each restore and fmi2Terminated."""
    worker = FuzzWorker(fmus["tav_dir"], fmus["work"], fmus["env"])
    stats = Counter()

    n_cases = examples(fmus, ROLLBACK_EXAMPLES)

    @settings(PROFILE, max_examples=n_cases)
    @given(case=rollback_cases())
    def prop(case):
        case = dict(case, id=worker.cases)
        res = worker.run(case)
        assert res is not None, (
            f"the worker crashed or hung on {json.dumps(case)}: "
            f"{(worker.crashes or worker.hangs)[-1]}"
        )
        assert "harness_error" not in res, res["harness_error"]
        stats["cases"] += 1
        stats["steps"] += res["steps"]
        stats["restores"] += res["restores"]
        stats["fresh instances"] += sum(op[0] == "fresh" for op in case["ops"])
        assert res["state_calls"] == [], f"FMU-state calls that failed: {res['state_calls']}"
        assert res["nonfinite"] == [], res["nonfinite"]
        assert res["n_mismatches"] == 0, json.dumps(res["mismatches"][:1])
        for got, expected in res["terminated_after_restore"]:
            assert got == expected, "fmi2Terminated after a restore"
        for how, deser, setst, unchanged, msgs in res["bad_restores"]:
            # refused with a logged reason (at fmi2DeSerializeFMUstate or fmi2SetFMUstate),
            # never fatal, nothing changed; the replay above shows the run goes on unharmed
            assert ERROR in (deser, setst) and FATAL not in (deser, setst), (how, deser, setst)
            assert unchanged and any(m[0] == ERROR for m in msgs), (how, msgs)
            stats["corrupted states refused"] += 1
        stats["terminated restored"] += sum(got for got, _ in res["terminated_after_restore"])

    t0 = time.perf_counter()
    try:
        prop()
    finally:
        worker.close()
    _report(
        f"fuzz_rollback_{fmus['variant']}",
        {
            "cases": stats["cases"],
            "crashes": len(worker.crashes),
            "sanitizer_reports": len(worker.reports),
            "hangs": len(worker.hangs),
            "seconds": round(time.perf_counter() - t0, 1),
            "stats": dict(sorted(stats.items())),
        },
    )
    assert worker.crashes == [] and worker.hangs == []
    assert worker.reports == [], worker.reports[0]
    assert stats["cases"] >= n_cases
    assert stats["restores"] >= stats["cases"] and stats["terminated restored"] > 0
    assert stats["corrupted states refused"] > 0


# -- 3. a long run ---------------------------------------------------------------------------------

LONG_N, LONG_H = 1_000_000, 2e-5  # tau 0 -> 20 of a weak-thrust glide (rest at tau 127)
LONG_PARAMS = {"dynamics": 1, "upsilon_0": 10.0, "Lambda": 5.0, "eta": 0.1}  # i_sp 10, v_o 19.4
LONG_SCHEDULE = [[250_000, 0.0], [500_000, 0.1], [750_000, 0.05]]  # eta switched at these steps
LONG_REL = 1e-9  # relative error allowed against the chained closed forms
RSS_GROWTH = 5 * 2**20  # bytes, after the warm-up (the first 1% of the steps)


def chained_closed_forms(tau, v0, Lam, etas, i_sp=10.0, v_o=19.4):
    """upsilon, Delta, mass_ratio at tau for eta switched at (tau_k, eta_k): the closed forms
    VI.2/VII.2, VI.5/VII.5 and IV.8 restarted at every switch from their own values there."""
    t0, v, d, lnm = 0.0, v0, 0.0, 0.0
    for (_, eta), nxt in zip(etas, etas[1:] + [(math.inf, None)]):
        t_end = min(tau, nxt[0])
        dt = t_end - t0
        v_next = float(closed_forms.upsilon(dt, v, Lam, eta, v_o))
        d += float(closed_forms.distance(dt, v, Lam, eta, v_o))
        lnm -= eta * dt / i_sp
        v, t0 = v_next, t_end
        if tau <= nxt[0]:
            break
    return v, d, math.exp(lnm)


def test_million_steps_hold_memory_and_accuracy(fmus):
    """10^6 steps (set eta, doStep, get every Real output: a master's call pattern) of one
    instance in one process, with three abrupt eta changes: no error status, RSS growth after
    the first 1% within 5 MB, the time exactly the master's and upsilon, Delta, m/m0 within
    1e-9 relative of the closed forms chained at the switches."""
    every = 10_000
    r = run_script(
        "long_run.py",
        fmus["tav_dir"],
        LONG_N,
        LONG_H,
        json.dumps(LONG_PARAMS),
        every,
        json.dumps(LONG_SCHEDULE),
        cwd=HERE,
        env=fmus["env"],
    )
    assert r["statuses"] == {} and r["log"] == []
    rss = {int(k): v for k, v in r["rss"].items()}
    warm = rss[LONG_N // 100]
    growth = max(v for k, v in rss.items() if k >= LONG_N // 100) - warm
    etas = [(0.0, LONG_PARAMS["eta"])] + [(i * LONG_H, eta) for i, eta in LONG_SCHEDULE]
    worst = {"upsilon": 0.0, "Delta": 0.0, "mass_ratio": 0.0}
    assert len(r["samples"]) == LONG_N // every
    for k, tau, v, d, m, event_time in r["samples"]:
        assert tau == (k - 1) * LONG_H + LONG_H, (k, tau)  # the master's time, nothing lost
        assert event_time == -1.0
        ref = chained_closed_forms(tau, LONG_PARAMS["upsilon_0"], LONG_PARAMS["Lambda"], etas)
        for name, got, exp in zip(worst, (v, d, m), ref):
            worst[name] = max(worst[name], abs(got - exp) / abs(exp))
    _report(
        "long_run",
        {
            "steps": LONG_N,
            "seconds": round(r["_seconds"], 1),
            "us_per_step": round(r["us_per_step"], 2),
            "rss_mb": {k: round(v / 2**20, 2) for k, v in sorted(rss.items())},
            "rss_growth_after_warmup_bytes": growth,
            "max_rel_error": {k: float(f"{v:.3g}") for k, v in worst.items()},
        },
    )
    assert growth <= RSS_GROWTH, f"RSS grew by {growth / 2**20:.2f} MB after the warm-up"
    assert max(worst.values()) <= LONG_REL, worst


# -- 4. many instances -----------------------------------------------------------------------------

MULTI = {
    "tavs": [
        {"dynamics": 1, "upsilon_0": 5.0, "Lambda": 2.0},  # driven by Propulsion
        {"dynamics": 2, "upsilon_0": 8.0, "Lambda": 4.0, "eta": 0.3, "i_sp": 5.0},
        {"dynamics": 3, "upsilon_0": 10.0, "Lambda": 2.0, "theta_0": -0.05},
        {"dynamics": 3, "upsilon_0": 12.0, "Lambda": 3.0, "eta": 0.5, "mu_0": 0.002, "rtol": 1e-10},
        {"planet": 1, "dynamics": 1, "V_0": 5000.0, "Lambda": 2.0, "eta": 0.2},
        {"planet": 2, "dynamics": 3, "V_0": 3000.0, "h_0": 30000.0, "Lambda": 1.5},
        {"planet": 3, "dynamics": 2, "V_0": 6000.0, "Lambda": 3.0, "eta": 0.1},
        {"planet": 4, "dynamics": 1, "V_0": 1500.0, "Lambda": 2.0},
    ],
    "prop": {"eta_0": 0.8, "burnout_mass_ratio": 0.5},
    "coupled": 0,
    "h": 0.05,
    "n": 100,
    # fmpy only (libcosim runs the initial values): abrupt input changes, and TAV 2 boosted to
    # orbit (Discard at step ~61) while the others fly on
    "changes": {
        "30": [[1, "Lambda", 2.5], [4, "eta", 0.0]],
        "60": [[2, "eta", 100.0], [7, "Lambda", 3.0]],
    },
}


@pytest.mark.parametrize("host", ["fmpy", "libcosim"])
def test_eight_tavs_and_propulsion_in_one_process_equal_their_solo_runs(fmus, host):
    """8 TAV instances (dynamics 1-3, planet modes 0-4, different inputs) and one Propulsion
    instance driving TAV 0, all in one process, stepped together (fmpy: in an order rotating
    every step); each instance's record equals (==) its run alone in a fresh process."""
    files = (fmus["tav_dir"], fmus["prop_dir"]) if host == "fmpy" else (fmus["tav"], fmus["prop"])
    cfg = json.dumps(MULTI)
    t0 = time.perf_counter()
    together = run_script("multi_host.py", host, *files, cfg, "all", cwd=HERE, env=fmus["env"])
    n = MULTI["n"]
    for i in range(len(MULTI["tavs"])):
        solo = run_script("multi_host.py", host, *files, cfg, i, cwd=HERE, env=fmus["env"])
        assert together["tav"][str(i)] == solo["tav"][str(i)], f"{host}: TAV {i} != its solo run"
        if i == MULTI["coupled"]:
            assert together["prop"] == solo["prop"] and len(solo["prop"]) == n
    rows = together["tav"]
    # not trivially equal: the instances differ, Propulsion drove TAV 0, the changes acted
    assert len({json.dumps(r[-1][1:]) for r in rows.values()}) == len(MULTI["tavs"])
    etas = {row[1] for row in rows["0"]} if host == "fmpy" else {row[0] for row in rows["0"]}
    assert len(etas) > n // 2  # eta = eta_0/mass_ratio rises step by step
    if host == "fmpy":
        statuses = {i: [r[0] for r in rows[str(i)]] for i in range(len(MULTI["tavs"]))}
        assert statuses[2][-1] == DISCARD and 60 < len(statuses[2]) < n  # orbit
        for i in (0, 1, 3, 4, 5, 6, 7):
            assert statuses[i] == [OK] * n, (i, statuses[i])
    else:
        assert all(len(r) == n for r in rows.values())
    _report(
        f"multi_{host}",
        {
            "instances": len(MULTI["tavs"]) + 1,
            "steps": n,
            "seconds": round(time.perf_counter() - t0, 1),
        },
    )


CYCLES = 100
CYCLE_RSS = 4 * 2**20  # bytes, fmpy, cycles 10 -> 100
# The sanitized native FMU: fmpy loads and unloads an FMU's binary for every instance, and each
# load of the AddressSanitizer-instrumented binary keeps memory of ASan's (measured, linear over
# 300 cycles: 53-55 KB per cycle in three runs for the 1.39 MB binary that flies dynamics 4,
# 42 KB for the 0.93 MB one before it; 0-4 KB over 90 cycles when the binary stays loaded, the
# raw test below). So its bound is per load: 72 KiB, 1.3 times the largest measured, 6.3 MiB
# over cycles 10 -> 100. Leaks of the FMU itself are the raw test's and LeakSanitizer's
# (test_native_sanitize.py).
CYCLE_RSS_SANITIZED_PER_LOAD = 72 * 2**10


@pytest.mark.parametrize("host", ["fmpy", "libcosim"])
def test_hundred_instantiate_free_cycles_of_both_fmus(fmus, host):
    """100 cycles, each a TAV (dynamics 1-3) and a Propulsion instance created, initialised,
    stepped three times coupled, freed: no crash, the same outputs every cycle, bounded RSS.

    fmpy: RSS growth after 10 cycles within 4 MB (measured ~1 MB; in the steady state ~2.7 KB
    per cycle, of which ~1.9 KB are the entry scripts' globals the FMUs keep on purpose, see
    fmu_src/tav_fmu_fmi2.py); the sanitized native FMU within 72 KiB per load of its binary
    (CYCLE_RSS_SANITIZED_PER_LOAD). libcosim extracts the FMUs into a new folder for every
    execution and the shim then loads a new copy of pythonfmu-export.so, which it never unloads
    (Python lives in there): ~0.28 MB per FMU per execution; bounded here at 1 MB per
    execution."""
    files = (fmus["tav_dir"], fmus["prop_dir"]) if host == "fmpy" else (fmus["tav"], fmus["prop"])
    r = run_script("cycles.py", host, *files, CYCLES, cwd=HERE, env=_rss_env(fmus["env"]))
    assert r["cycles"] == CYCLES and r["statuses"] == ["0"]
    assert {k: len(v) for k, v in r["finals"].items()} == {"1": 1, "2": 1, "3": 1}
    growth = r["rss"][-1] - r["rss"][9]
    _report(
        f"cycles_{host}_{fmus['variant']}",
        {
            "cycles": CYCLES,
            "seconds": round(r["_seconds"], 1),
            "rss_growth_after_10_bytes": growth,
            "per_cycle_bytes": round(growth / (CYCLES - 10)),
            "pythonfmu_export_copies": r["inner_copies"],
        },
    )
    if host == "fmpy":
        bound = CYCLE_RSS
        if fmus["variant"] == "native-sanitized":
            bound = (CYCLES - 10) * CYCLE_RSS_SANITIZED_PER_LOAD
        assert growth <= bound, f"RSS grew by {growth / 2**20:.2f} MB"
        # pythonfmu's binary, loaded once per FMU however many instances (the native TAV.fmu
        # has none: the copy counted is Propulsion's)
        assert r["inner_copies"] == (2 if fmus["variant"] == "pythonfmu" else 1)
    else:
        assert growth <= (CYCLES - 10) * 2**20, f"RSS grew by {growth / 2**20:.2f} MB"


RAW_RSS = 64 * 2**10  # bytes, cycles 10 -> 100: a native instance holds 4.3 KB, so a leaked
# instance per cycle would add ~390 KB (measured: 4-12 KB, Python's own pages)


def _rss_env(env):
    """Under AddressSanitizer, freed memory goes back to the allocator at once (no quarantine),
    so that RSS measures what the FMU keeps, not what ASan holds back to catch a late use."""
    if env is None:
        return None
    return dict(
        env,
        ASAN_OPTIONS=env["ASAN_OPTIONS"] + ":quarantine_size_mb=0:"
        "thread_local_quarantine_size_kb=0",
    )


def test_hundred_raw_instantiate_free_cycles_keep_rss_flat(fmus):
    """TAV alone, through its binary's fmi2* functions (ctypes, the library loaded once,
    nothing of Python made per cycle): 100 cycles of instantiate, initialise, three steps, read
    every Real, terminate, free; the same values every cycle and RSS flat after 10 cycles."""
    r = run_script(
        "cycles.py", "raw", fmus["tav_dir"], "-", CYCLES, cwd=HERE, env=_rss_env(fmus["env"])
    )
    assert r["cycles"] == CYCLES and r["statuses"] == ["0"]
    assert {k: len(v) for k, v in r["finals"].items()} == {"1": 1, "2": 1, "3": 1}
    growth = r["rss"][-1] - r["rss"][9]
    _report(
        f"cycles_raw_{fmus['variant']}", {"cycles": CYCLES, "rss_growth_after_10_bytes": growth}
    )
    assert growth <= RAW_RSS, f"RSS grew by {growth / 2**10:.0f} KB"
