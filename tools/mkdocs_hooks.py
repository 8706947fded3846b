"""MkDocs hooks of the documentation site (mkdocs.yml `hooks:`).

Tables whose facts live in the code are generated, never typed: between a line
`<!-- tav:NAME -->` and a line `<!-- /tav:NAME -->` a page holds the table NAME of GENERATORS
below, so the FMU's variable table comes from fmu_src/interface.py and the planets' from
tavmodel.planets. The tables are written into the markdown (`python tools/mkdocs_hooks.py`),
so a page reads whole on GitHub too; tests/docs/test_docs.py holds every committed table to its
generator, and the build regenerates them (a lone start marker is filled in). An unknown NAME
stops the build.

Files that live elsewhere in the repository are shown as they are, never copied into docs/:
INCLUDED maps a site path to its repository file (the changelog, the benchmark results) and
FIGURES names the committed figures of the worked examples, served at examples/NAME.png. A
missing one stops the build.

The equations are typeset by MathJax served from the site itself (no CDN: the pages read the
same offline and behind a firewall): MATHJAX_FILES of the installed MathJax (the docs extra's
django-static-mathjax, MathJax 3's own release files) are served under javascripts/mathjax/,
the TeX-to-HTML component and the fonts it loads from beside itself.

Pages that work in progress adds (PLANNED_PAGES) are already in the nav; while one is absent
its nav entry is dropped, so the strict build passes before and after it lands without an edit
of mkdocs.yml. Any other nav entry without its page stays a build error.
"""

import importlib
import re
from pathlib import Path

from mkdocs.exceptions import PluginError
from mkdocs.structure.files import File

from fmu_src import interface
from tavmodel import planets

ROOT = Path(__file__).resolve().parent.parent

PLANNED_PAGES = ("native.md",)

#: site path -> the repository file it shows
INCLUDED = {"changelog.md": "CHANGELOG.md", "benchmarks/results.md": "benchmarks/RESULTS.md"}
#: the worked examples' committed figures, served at examples/NAME.png
FIGURES = "examples/*.png"
#: MathJax's files the site serves, relative to its es5/ folder: the TeX input with HTML output
#: (one script, mkdocs.yml's extra_javascript) and the web fonts it loads from beside itself
MATHJAX_SITE = "javascripts/mathjax"
MATHJAX_FILES = ("tex-chtml.js", "output/chtml/fonts/woff-v2/*.woff")

START = re.compile(r"^<!-- tav:([a-z0-9-]+) -->[ \t]*$")

CAUSALITIES = (
    ("input", "Inputs"),
    ("parameter", "Parameters"),
    ("calculatedParameter", "Calculated parameters"),
    ("output", "Outputs"),
)
# the variability a causality usually has: the tables name only the exceptions
USUAL_VARIABILITY = {
    "input": "continuous",
    "parameter": "fixed",
    "calculatedParameter": "fixed",
    "output": "continuous",
}


def _md(text):
    """Plain text as Markdown that renders as written (inside a table cell too)."""
    text = re.sub(r"([\\`*_{}\[\]|#!])", r"\\\1", str(text))
    return text.replace("<", "&lt;").replace(">", "&gt;")


def _number(x):
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        return _md(x)
    return str(x) if isinstance(x, int) else format(x, ".6g")


def _range(v):
    if v.min is not None and v.max is not None:
        return f"[{_number(v.min)}, {_number(v.max)}]"
    if v.min is not None:
        return f"&ge; {_number(v.min)}"
    if v.max is not None:
        return f"&le; {_number(v.max)}"
    return ""


def fmu_variables():
    """One table per causality, in the order of the interface table, each name an anchor."""
    out = []
    for causality, title in CAUSALITIES:
        rows = [v for v in interface.VARIABLES if v.causality == causality]
        if not rows:
            continue
        out += [
            f"### {title}",
            "",
            "| name | type | start | unit | range | description |",
            "|---|---|---|---|---|---|",
        ]
        for v in rows:
            start = "" if v.start is None else _number(v.start)
            unit = "" if v.unit is None else _md(v.unit)
            type_ = (
                v.type
                if v.variability == USUAL_VARIABILITY[causality]
                else f"{v.type}, {v.variability}"
            )
            out.append(  # an HTML anchor: GitHub shows it as code, the site links to it
                f'| <code id="{v.name}">{v.name}</code> | {type_} | {start} | {unit} | '
                f"{_range(v)} | {_md(v.description)} |"
            )
        out.append("")
    unknown = {v.causality for v in interface.VARIABLES} - {c for c, _ in CAUSALITIES}
    if unknown:
        raise PluginError(f"fmu-variables: no section for causality {sorted(unknown)}")
    return "\n".join(out)


def fmu_events():
    rows = ["| `event` | meaning |", "|---|---|"]
    rows += [f"| {code} | {_md(name)} |" for code, name in sorted(interface.EVENTS.items())]
    return "\n".join(rows) + "\n"


def fmu_default_experiment():
    rows = ["| attribute | value |", "|---|---|"]
    rows += [f"| `{k}` | {_number(x)} |" for k, x in interface.DEFAULT_EXPERIMENT.items()]
    return "\n".join(rows) + "\n"


def fmu_units():
    rows = ["| unit | SI base units |", "|---|---|"]
    rows += [f"| `{name}` | {_units(exps)} |" for name, exps in interface.UNITS.items()]
    return "\n".join(rows) + "\n"


def _units(exps):
    if not exps:
        return "(a pure number)"
    return " ".join(b if e == 1 else f"{b}<sup>{e}</sup>" for b, e in exps.items())


def planet_table():
    """The presets as tavmodel defines them, with the scales derived from them."""
    presets = sorted(planets.BY_INDEX.items())
    out = [
        "| `planet` | body | g (m/s²) | R (km) | p₀ (kPa) | T (K) | R<sub>s</sub> (J/(kg K)) | γ |",
        "|---|---|---|---|---|---|---|---|",
    ]
    out += [
        f"| {i} | {p.name} | {p.g:.4g} | {p.R / 1e3:.1f} | {p.p0 / 1e3:.4g} | {p.T:.5g} | "
        f"{p.R_s:.5g} | {p.gamma:.3g} |"
        for i, p in presets
    ]
    out += [
        "",
        "and the scales that follow from them:",
        "",
        "| body | H (km) | V<sub>H</sub> (m/s) | t<sub>H</sub> (s) | υ<sub>o</sub> "
        "| g/g<sub>0</sub> |",
        "|---|---|---|---|---|---|",
    ]
    out += [
        f"| {p.name} | {p.H / 1e3:.3g} | {p.V_H:.3g} | {p.t_H:.3g} | {p.upsilon_o:.3g} | "
        f"{p.g_ratio:.3g} |"
        for _, p in presets
    ]
    return "\n".join(out) + "\n"


GENERATORS = {
    "fmu-variables": fmu_variables,
    "fmu-events": fmu_events,
    "fmu-default-experiment": fmu_default_experiment,
    "fmu-units": fmu_units,
    "planets": planet_table,
}


def _prune(nav, present):
    """The nav without entries of PLANNED_PAGES that are not in the docs yet."""
    kept = []
    for item in nav:
        if isinstance(item, dict):
            ((title, target),) = item.items()
            if isinstance(target, list):
                target = _prune(target, present)
                if not target:
                    continue
            elif target in PLANNED_PAGES and target not in present:
                continue
            kept.append({title: target})
        elif not (item in PLANNED_PAGES and item not in present):
            kept.append(item)
    return kept


def on_config(config):
    # `mkdocs serve` rebuilds in one process: read the sources afresh each time
    importlib.reload(interface)
    importlib.reload(planets)
    docs = Path(config["docs_dir"])
    present = {p for p in PLANNED_PAGES if (docs / p).is_file()}
    if config["nav"]:
        config["nav"] = _prune(config["nav"], present)
    return config


def included_files():
    """{site path: repository file} of every file the site shows from outside docs/."""
    found = {site: ROOT / source for site, source in INCLUDED.items()}
    found.update({f"examples/{p.name}": p for p in sorted(ROOT.glob(FIGURES))})
    return found


def mathjax_files():
    """{site path: file} of the MathJax the site serves (MATHJAX_FILES)."""
    try:
        import mathjax
    except ImportError:
        raise PluginError(
            "MathJax is not installed: pip install -e '.[docs]' (django-static-mathjax serves "
            "MathJax's files to the site)"
        ) from None
    es5 = Path(mathjax.__file__).resolve().parent / "static" / "mathjax" / "es5"
    found = {}
    for pattern in MATHJAX_FILES:
        for path in sorted(es5.glob(pattern)):
            found[f"{MATHJAX_SITE}/{path.relative_to(es5).as_posix()}"] = path
    if f"{MATHJAX_SITE}/tex-chtml.js" not in found:
        raise PluginError(f"{es5}/tex-chtml.js is missing: reinstall django-static-mathjax")
    return found


def on_files(files, config):
    for site, source in mathjax_files().items():
        files.append(File.generated(config, site, abs_src_path=str(source)))
    for site, source in included_files().items():
        if not source.is_file():
            raise PluginError(f"{source.relative_to(ROOT)} is missing: the site shows it at {site}")
        if files.get_file_from_path(site) is not None:
            raise PluginError(f"docs/{site} hides {source.relative_to(ROOT)}: remove one")
        files.append(File.generated(config, site, abs_src_path=str(source)))
    return files


def refresh(markdown, where="page"):
    """The page with every generated table between its markers made afresh (a start marker
    without its end marker gets the table and the end marker after it)."""
    lines, out, i = markdown.split("\n"), [], 0
    while i < len(lines):
        m = START.match(lines[i])
        if not m:
            out.append(lines[i])
            i += 1
            continue
        name = m.group(1)
        if name not in GENERATORS:
            raise PluginError(
                f"{where}: unknown generated table '{name}'; known: {', '.join(sorted(GENERATORS))}"
            )
        end = f"<!-- /tav:{name} -->"
        j = next((k for k in range(i + 1, len(lines)) if lines[k].strip() == end), None)
        out += [lines[i], "", *GENERATORS[name]().rstrip("\n").split("\n"), "", end]
        i = i + 1 if j is None else j + 1
    return "\n".join(out)


def pages():
    """The docs' markdown files that hold a generated table."""
    return [p for p in sorted((ROOT / "docs").rglob("*.md")) if "<!-- tav:" in p.read_text()]


def on_page_markdown(markdown, page, config, files):
    return refresh(markdown, page.file.src_path)


def on_serve(server, config, builder):
    sources = [ROOT / "fmu_src" / "interface.py", ROOT / "tavmodel" / "planets.py"]
    for source in sources + list(included_files().values()):
        server.watch(str(source))
    return server


if __name__ == "__main__":  # python tools/mkdocs_hooks.py: write the tables into the pages
    for path in pages():
        text = path.read_text()
        new = refresh(text, str(path.relative_to(ROOT)))
        if new != text:
            path.write_text(new)
            print(f"wrote {path.relative_to(ROOT)}")
