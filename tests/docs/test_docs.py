"""The documentation site: it builds with warnings as errors, every page is in the navigation,
its links and anchors resolve, its generated tables say what the code says, its examples (and
the README's) run, the README's two commands are the ones CI runs, and nothing the repository
ships points at files a clone does not have."""

import html
import html.parser
import importlib.util
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path
from urllib.parse import unquote, urlsplit

import mkdocs.config
import pytest

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"


def _hooks():
    spec = importlib.util.spec_from_file_location(
        "tav_mkdocs_hooks", ROOT / "tools" / "mkdocs_hooks.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_committed_tables_are_their_generators():
    """Every generated table in docs/ (read on GitHub as committed) is what its generator gives
    now: a change of the interface table or the planets without `python tools/mkdocs_hooks.py`
    fails here, before any site is built."""
    hooks = _hooks()
    pages = hooks.pages()
    assert {p.name for p in pages} >= {"fmu-reference.md", "planets.md"}
    for page in pages:
        text = page.read_text()
        assert hooks.refresh(text, page.name) == text, f"{page}: run python tools/mkdocs_hooks.py"
        assert text.count("<!-- tav:") == text.count("<!-- /tav:")


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    """The site, built by `mkdocs build --strict` as a maintainer builds it."""
    dest = tmp_path_factory.mktemp("site")
    env = dict(os.environ, NO_MKDOCS_2_WARNING="1")  # the theme's end-of-life banner
    start = time.perf_counter()
    run = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(dest)],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
    )
    seconds = time.perf_counter() - start
    assert run.returncode == 0, f"mkdocs build --strict failed:\n{run.stdout}\n{run.stderr}"
    print(f"mkdocs build --strict: {seconds:.1f} s")
    return dest


def _nav_pages(nav):
    for item in nav:
        target = next(iter(item.values())) if isinstance(item, dict) else item
        if isinstance(target, list):
            yield from _nav_pages(target)
        else:
            yield target


def _included_pages():
    """Site paths of the Markdown files the site shows from outside docs/ (hooks' INCLUDED)."""
    return sorted(p for p in _hooks().INCLUDED if p.endswith(".md"))


def test_site_builds_strictly(site):
    pages = sorted(p.relative_to(DOCS).with_suffix("") for p in DOCS.rglob("*.md"))
    pages += [Path(p).with_suffix("") for p in _included_pages()]
    built = [
        site
        / (
            "index.html"
            if p.name == "index" and p.parent == Path(".")
            else (p.parent if p.name == "index" else p) / "index.html"
        )
        for p in pages
    ]
    missing = [str(b.relative_to(site)) for b in built if not b.is_file()]
    assert not missing, f"pages not built: {missing}"


def test_every_page_is_in_the_nav():
    config = mkdocs.config.load_config(str(ROOT / "mkdocs.yml"))
    listed = list(_nav_pages(config["nav"]))
    pages = {p.relative_to(DOCS).as_posix() for p in DOCS.rglob("*.md")}
    assert sorted(pages - set(listed)) == [], "pages missing from the nav of mkdocs.yml"
    planned = set(_hooks().PLANNED_PAGES)
    included = set(_included_pages())
    assert included <= set(listed), "files the site shows must be in the nav"
    dangling = sorted(set(listed) - pages - planned - included)
    assert dangling == [], "nav entries without a page"
    assert planned <= set(listed), "planned pages must be in the nav to appear when they land"
    assert len(listed) == len(set(listed)), "a page is listed twice"


class _Links(html.parser.HTMLParser):
    def __init__(self):
        super().__init__()
        self.ids, self.links = set(), []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if a.get("id"):
            self.ids.add(a["id"])
        if tag == "a" and a.get("name"):
            self.ids.add(a["name"])
        for key in ("href", "src"):
            if a.get(key) is not None:
                self.links.append(a[key])


def _parse(path):
    p = _Links()
    p.feed(path.read_text(encoding="utf-8"))
    return p


def test_links_and_anchors_of_the_built_site_resolve(site):
    parsed = {path: _parse(path) for path in site.rglob("*.html")}
    broken, external = [], set()
    for page, p in parsed.items():
        for link in p.links:
            url = urlsplit(link)
            if url.scheme in ("http", "https"):
                external.add(link)
                continue
            if url.scheme in ("mailto", "data", "javascript") or url.netloc:
                continue
            path = unquote(url.path)
            # 404.html links from the site's root: it is served at whatever path was missing
            base = site if path.startswith("/") else page.parent
            target = (base / path.lstrip("/")).resolve() if path else page
            if target.is_dir():
                target = target / "index.html"
            if not target.is_file():
                broken.append(f"{page.relative_to(site)}: {link} (no such file)")
            elif (
                url.fragment
                and target.suffix == ".html"
                and unquote(url.fragment) not in parsed[target].ids
            ):
                broken.append(f"{page.relative_to(site)}: {link} (no such anchor)")
    assert not broken, "\n".join(broken)
    # cannot be fetched here (no network): each must at least be a well-formed https address
    malformed = sorted(
        u
        for u in external
        if urlsplit(u).scheme != "https" or "." not in urlsplit(u).hostname or re.search(r"\s", u)
    )
    assert not malformed, "\n".join(malformed)


def _cells(page):
    """{variable name: [cells of its row]} from the built FMU reference."""
    text = page.read_text(encoding="utf-8")
    rows = {}
    for row in re.findall(r"<tr>(.*?)</tr>", text, re.S):
        cells = [
            html.unescape(re.sub(r"<[^>]+>", "", c)).strip()
            for c in re.findall(r"<td>(.*?)</td>", row, re.S)
        ]
        m = re.search(r'<code id="([^"]+)">', row)
        if m and cells:
            rows[m.group(1)] = cells
    return rows


def test_fmu_reference_shows_the_interface_table(site):
    """Every variable of fmu_src/interface.py, with its type, unit and range, under its
    causality, in the order of the table; a variable added to the table appears unedited."""
    from fmu_src import interface

    page = site / "fmu-reference" / "index.html"
    rows = _cells(page)
    assert list(rows) == [
        v.name
        for c in ("input", "parameter", "calculatedParameter", "output")
        for v in interface.VARIABLES
        if v.causality == c
    ]
    for v in interface.VARIABLES:
        name_cell, type_, start, unit, range_, description = rows[v.name]
        usual = "fixed" if "arameter" in v.causality else "continuous"
        assert type_ == (v.type if v.variability == usual else f"{v.type}, {v.variability}")
        assert unit == (v.unit or ""), v.name
        if v.start is None:
            assert start == "", v.name
        else:
            assert float(start) == pytest.approx(v.start, rel=1e-5), v.name
        for bound in (v.min, v.max):
            if bound is not None:
                shown = [float(x) for x in re.findall(r"-?\d[\d.]*(?:e[-+]?\d+)?", range_)]
                assert any(x == pytest.approx(bound, rel=1e-5, abs=0.0) for x in shown), v.name
        assert description == v.description


def _python_examples():
    return [
        pytest.param(block, id=f"{page.relative_to(ROOT)}-{i}")
        for page in [ROOT / "README.md", *sorted(DOCS.rglob("*.md"))]
        for i, block in enumerate(
            re.findall(r"^```python\n(.*?)^```", page.read_text(), re.S | re.M)
        )
    ]


@pytest.mark.parametrize("code", _python_examples())
def test_python_examples_of_the_docs_run(code, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # an example that writes files writes them here
    exec(compile(code, "<docs example>", "exec"), {})


def test_the_readme_is_short_and_its_two_commands_are_the_ones_ci_runs():
    """At most 150 lines; the first two commands fly the default mission from a plain install
    and run the suite from the test install, and .ci/run runs that second one as written."""
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    assert len(readme.splitlines()) <= 150
    commands = re.findall(r"^```sh\n(python3 -m venv .*?)\n```", readme, re.M)
    assert commands[:2] == [
        "python3 -m venv .venv && .venv/bin/pip install -q -e . && .venv/bin/tav run",
        "python3 -m venv .venv && .venv/bin/pip install -q -e '.[test]' && "
        ".venv/bin/python -m pytest",
    ], commands
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8").splitlines()
    assert commands[1] in ci, ".ci/run must run the README's test command as written"


# Files a clone of the repository does not have: the project's source notes sit beside it.
OUTSIDE = re.compile(r"\.\./shared|EQUATIONS\.md|FMI-NOTES\.md|STYLE\.md|paper\.txt")
SHIPPED = ["docs", "tavmodel", "fmu_src", "tavtools"]
TEXT = {
    ".py",
    ".md",
    ".c",
    ".h",
    ".html",
    ".js",
    ".css",
    ".toml",
    ".yml",
    ".yaml",
    ".txt",
    ".ipynb",
}


def test_nothing_shipped_points_outside_the_repository():
    files = [
        ROOT / "README.md",
        ROOT / "CHANGELOG.md",
        ROOT / "mkdocs.yml",
        ROOT / "tools" / "mkdocs_hooks.py",
        ROOT / "benchmarks" / "RESULTS.md",
        *sorted((ROOT / "examples").glob("*.ipynb")),
    ]
    for folder in SHIPPED:
        files += [
            p
            for p in (ROOT / folder).rglob("*")
            if p.suffix in TEXT and p.is_file() and "__pycache__" not in p.parts
        ]
    offenders = [
        f"{f.relative_to(ROOT)}:{n}: {line.strip()}"
        for f in files
        for n, line in enumerate(f.read_text(encoding="utf-8").splitlines(), 1)
        if OUTSIDE.search(line)
    ]
    assert not offenders, "\n".join(offenders)


# --- the equations, typeset in a real browser ---------------------------------------------------

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
#: pages whose equations are TeX (pymdownx.arithmatex marks each for MathJax)
MATH_PAGES = ("model/scales", "model/equations", "model/closed-forms", "fidelity", "fidelity-3d")


@pytest.mark.skipif(
    CHROMIUM is None,
    reason="chromium is not installed (apt-get install chromium): the typeset equations are "
    "checked in a real browser",
)
@pytest.mark.parametrize("page", MATH_PAGES)
def test_the_equations_are_typeset_by_the_sites_own_mathjax(site, page):
    """Every formula arithmatex marked is a MathJax element once a headless Chromium has run the
    page's scripts from the built files (no server, no network), none of them a TeX error, and
    the renderer is the site's own file, no CDN's."""
    path = site / page / "index.html"
    text = path.read_text(encoding="utf-8")
    scripts = re.findall(r'<script[^>]*\ssrc="([^"]+)"', text)
    assert not [s for s in scripts if s.startswith(("http:", "https:", "//"))], scripts
    assert any(s.endswith("javascripts/mathjax/tex-chtml.js") for s in scripts), scripts
    assert (site / "javascripts" / "mathjax" / "tex-chtml.js").is_file()
    marked = text.count('class="arithmatex"')
    assert marked > 0, f"{page} has no TeX formula"
    dom = subprocess.run(
        [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--virtual-time-budget=20000",
         "--dump-dom", path.as_uri()],
        capture_output=True, text=True, timeout=180,
    ).stdout  # fmt: skip
    assert dom.count("<mjx-container") == marked, (
        f"{page}: {dom.count('<mjx-container')} of {marked}"
    )
    assert "<mjx-merror" not in dom
