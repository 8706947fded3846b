"""The tree's layout: every module is imported by its package's name, so no file puts a folder
on sys.path (the FMUs' Python is bundled as the package fmu_src and found there by the
interpreter the FMU starts; test programs get tests/ from the PYTHONPATH their harness sets;
pytest gets tests/ and benchmarks/ from pyproject.toml)."""

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
FOLDERS = (
    "tavmodel",
    "tavfmi",
    "tavtools",
    "fmu_src",
    "fmu_native",
    "tests",
    "benchmarks",
    "tools",
)
#: a change of sys.path: insert/append/extend, +=, or an assignment to it or a slice of it
CHANGE = re.compile(r"sys\.path\s*(\.(insert|append|extend|remove)\(|\+=|(\[[^\]]*\])?\s*=(?!=))")
#: file: why its one change is not an insert. Restoring what an in-process pythonfmu FMU run
#: put first on sys.path is undoing a change, not making one.
ALLOWED = {"tests/fmu/test_shim.py": "sys.path[:] = saved"}


def python_files():
    for folder in FOLDERS:
        yield from sorted((ROOT / folder).rglob("*.py"))


def test_no_file_changes_sys_path():
    found = []
    for path in python_files():
        if path == Path(__file__).resolve():  # the examples below
            continue
        rel = path.relative_to(ROOT).as_posix()
        for n, line in enumerate(path.read_text().splitlines(), 1):
            if CHANGE.search(line) and not (rel in ALLOWED and ALLOWED[rel] in line):
                found.append(f"{rel}:{n}: {line.strip()}")
    assert not found, "\n".join(found)


def test_the_check_finds_each_kind_of_change():
    """The pattern the test above greps with catches every way of changing sys.path, and leaves
    reading it alone."""
    changes = [
        "sys.path.insert(0, str(ROOT))",
        "sys.path.append(x)",
        "sys.path.extend([a])",
        "sys.path.remove(p)",
        "sys.path += [a]",
        "sys.path[:] = [resources] + rest",
        "sys.path = [a]",
    ]
    reads = ["if p not in sys.path:", "saved = list(sys.path)", "sys.path == old"]
    assert all(CHANGE.search(c) for c in changes)
    assert not any(CHANGE.search(r) for r in reads)


@pytest.mark.parametrize("workers", [[], ["-n", "2"]], ids=["in-process", "xdist"])
def test_strict_skips_fail_a_run_that_skips_for_another_reason(tmp_path, workers):
    """conftest.py's skip accounting, on a copy of it: a skip whose reason is not allowed fails
    the run where TAV_STRICT_SKIPS=1 (as .ci/run runs the suite), and is only counted elsewhere;
    in one process and under pytest-xdist, whose workers report to the controller."""
    import os
    import shutil
    import subprocess
    import sys

    for name in ("conftest.py", "run_once.py"):
        shutil.copyfile(ROOT / "tests" / name, tmp_path / name)
    (tmp_path / "test_one.py").write_text(
        "import pytest\n\ndef test_skips():\n    pytest.skip('a tool is missing')\n\n"
        "def test_passes():\n    pass\n"
    )

    def run(strict):
        env = {k: v for k, v in os.environ.items() if k != "TAV_STRICT_SKIPS"}
        if strict:
            env["TAV_STRICT_SKIPS"] = "1"
        cmd = [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", *workers]
        cmd.append("test_one.py")
        return subprocess.run(cmd, cwd=tmp_path, env=env, capture_output=True, text=True)

    lax, strict = run(False), run(True)
    assert lax.returncode == 0 and "1  a tool is missing" in lax.stdout, lax.stdout
    assert strict.returncode == 1, strict.stdout
    assert "test_one.py::test_skips: a tool is missing" in strict.stdout


# --- the import graph --------------------------------------------------------------------------

PACKAGES = ("tavmodel", "tavfmi", "tavtools", "fmu_src", "fmu_native")


def _modules():
    """{dotted name: (file, is a package's __init__)} of the packages."""
    out = {}
    for package in PACKAGES:
        for path in (ROOT / package).rglob("*.py"):
            parts = list(path.relative_to(ROOT).with_suffix("").parts)
            init = parts[-1] == "__init__"
            out[".".join(parts[:-1] if init else parts)] = (path, init)
    return out


def import_graph():
    """{module: the modules of the packages it imports}, from every import statement, at the
    top or inside a function (an import inside a function hides a circle; it does not remove
    it). `from package import name` counts as importing package.name where that is a module."""
    import ast

    mods = _modules()
    graph = {m: set() for m in mods}
    for m, (path, init) in mods.items():
        package = m if init else m.rpartition(".")[0]
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    up = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                    base = ".".join(up + ([node.module] if node.module else []))
                targets = [
                    f"{base}.{a.name}" if f"{base}.{a.name}" in mods else base for a in node.names
                ]
            else:
                continue
            for t in targets:
                while t and t not in mods:  # a name inside a module: the module
                    t = t.rpartition(".")[0]
                if t and t != m:
                    graph[m].add(t)
    return graph


def circles(graph):
    """The strongly connected components of more than one module (Tarjan's algorithm)."""
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                out.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_no_import_circle():
    assert circles(import_graph()) == []


def test_the_circle_finder_finds_a_circle_through_a_function_level_import():
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}, "e": set()}
    assert circles(graph) == [["a", "b", "c"]]
    g = import_graph()  # and reads the tree: commands delegates to the sweep's command module
    assert "tavtools.sweep.command" in g["tavtools.commands"]


def test_every_package_of_the_tree_is_in_the_wheel():
    """pyproject.toml lists the packages the wheel carries by name: a package of the tree left
    out of the list (a new sub-package) would be missing from every install but the editable
    one, which finds it in the checkout."""
    import tomllib

    listed = set(
        tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"]
    )
    found = {
        ".".join(p.parent.relative_to(ROOT).parts)
        for package in PACKAGES
        for p in (ROOT / package).rglob("__init__.py")
    }
    assert found == listed


# -- names: a file for one FMI version ends in _fmi2 or _fmi3 (docs/developer-guide.md) --------

#: the native FMU's FMI entry points, named as Reference-FMUs names them
REFERENCE_FMUS_NAMES = {"fmi2Functions", "fmi3Functions"}
SOURCE_SUFFIXES = {".py", ".c", ".h"}


def source_files():
    for package in ("tavmodel", "tavfmi", "tavtools", "fmu_src", "fmu_native"):
        for path in sorted((ROOT / package).rglob("*")):
            if path.suffix in SOURCE_SUFFIXES and "__pycache__" not in path.parts:
                yield path


def naming_slips(paths):
    """The files whose names break the scheme: a name that mentions fmi2/fmi3 other than as its
    _fmi2/_fmi3 ending, a bare version digit (build3.py, tav3_slave.py), or an _fmi3 file without
    its _fmi2 twin beside it."""
    slips = []
    stems = {(p.parent, p.stem) for p in paths}
    for p in paths:
        stem = p.stem
        if stem in REFERENCE_FMUS_NAMES:
            continue
        if re.search(r"fmi[23]", stem, re.I) and not re.fullmatch(r"[a-z0-9_]+_fmi[23]", stem):
            slips.append(f"{p.name}: the version is not its _fmi2/_fmi3 ending")
        elif re.search(r"(?<![0-9])(?<!fmi)[23](_|$)", stem):  # tav3_slave, build3 (not dop853)
            slips.append(f"{p.name}: a bare version digit")
        elif stem.endswith("_fmi3") and (p.parent, stem[:-1] + "2") not in stems:
            slips.append(f"{p.name}: no {stem[:-1]}2 beside it")
    return slips


def test_fmi_versions_are_named_one_way():
    assert naming_slips(list(source_files())) == []


def test_the_naming_check_finds_each_kind_of_slip():
    base = ROOT / "pkg"
    names = ("build3.py", "tav3_slave.py", "fmi2_shim.c", "only_fmi3.py", "shim_fmi2.c", "x853.c")
    assert naming_slips([base / n for n in names]) == [
        "build3.py: a bare version digit",
        "tav3_slave.py: a bare version digit",
        "fmi2_shim.c: the version is not its _fmi2/_fmi3 ending",
        "only_fmi3.py: no only_fmi2 beside it",
    ]


def public_functions(module) -> set:
    """The functions and constants a module defines itself at its top level (not those it
    imports, which its twin may import too)."""
    import ast

    names = set()
    for node in ast.parse(Path(module.__file__).read_text()).body:
        if isinstance(node, ast.FunctionDef):
            names.add(node.name)
        elif isinstance(node, (ast.Assign, ast.AnnAssign)):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            names |= {t.id for t in targets if isinstance(t, ast.Name)}
    return {n for n in names if not n.startswith("_") and n != "__all__"}


def test_twin_modules_name_their_functions_alike():
    """What the FMI 3.0 twin of a tavtools module offers, its FMI 2.0 twin offers under the
    same name (shim_fmi2.install_shim and shim_fmi3.install_shim), so a caller switches the
    version by the module alone."""
    import importlib

    for stem in ("build", "shim"):
        fmi2 = importlib.import_module(f"tavtools.{stem}_fmi2")
        fmi3 = importlib.import_module(f"tavtools.{stem}_fmi3")
        extra = public_functions(fmi3) - public_functions(fmi2)
        assert not extra, f"tavtools.{stem}_fmi3 has {sorted(extra)}; {stem}_fmi2 does not"
