"""The user's pages teach before they prove: what a user does and needs comes first, and the
evidence (what a step costs in micro- or nanoseconds, which test or benchmark shows what) sits
in one section at the end, `## Verification` (`## How it is built and checked` on native.md),
that the page links to. The pages that are themselves the evidence or the developer's
(benchmarks, performance, reliability, design decisions, the developer guide, about the docs)
are not user pages."""

import re
from pathlib import Path

import pytest

DOCS = Path(__file__).resolve().parents[2] / "docs"
#: the pages whose subject is the evidence or the developer's work
NOT_USER_PAGES = {
    "about-docs.md",
    "benchmarks.md",
    "design-decisions.md",
    "developer-guide.md",
    "performance.md",
    "reliability.md",
}
#: the heading that opens a page's evidence, where it is not "Verification"
EVIDENCE_HEADING = {"native.md": "How it is built and checked"}
#: evidence: a time in micro- or nanoseconds, a test or benchmark file, the benchmarks' results;
#: the C host of tests/c_host/ is a program for users to copy, not evidence
EVIDENCE = re.compile(
    r"\d ?(us|µs|ns)\b|(?<![\w/])tests/(?!c_host/)|(?<![\w/])benchmarks/|RESULTS\.md"
)


def user_pages():
    return sorted(p.name for p in DOCS.glob("*.md") if p.name not in NOT_USER_PAGES)


def misplaced_evidence(text: str, heading: str) -> list:
    """The lines of evidence before the page's evidence heading (or anywhere, without one),
    outside code blocks."""
    found, fenced = [], False
    for n, line in enumerate(text.splitlines(), 1):
        if line.startswith("```"):
            fenced = not fenced
        if not fenced and line.strip() == f"## {heading}":
            break
        if not fenced and EVIDENCE.search(line):
            found.append(f"{n}: {line.strip()[:100]}")
    return found


@pytest.mark.parametrize("page", user_pages())
def test_user_pages_put_their_evidence_last(page):
    text = (DOCS / page).read_text()
    heading = EVIDENCE_HEADING.get(page, "Verification")
    found = misplaced_evidence(text, heading)
    assert not found, f"{page}: evidence before '## {heading}':\n" + "\n".join(found)
    if f"\n## {heading}\n" in text:  # the section is the page's last and is linked from it
        after = text.split(f"\n## {heading}\n", 1)[1]
        assert not re.search(r"^## ", after, re.M), f"{page}: a section after '## {heading}'"
        anchor = "#" + heading.lower().replace(" ", "-")
        assert anchor in text, f"{page}: nothing links to its '## {heading}'"


def test_the_check_finds_evidence_before_the_section_and_only_there():
    text = (
        "# A page\n\nFly it with `tav run`.\nA step costs 0.07 us.\n"
        "```sh\nbenchmarks/x.py  # in a code block: a command, not a claim\n```\n"
        "See tests/model/test_x.py and tests/c_host/tav_host.c.\n"
        "## Verification\n\nbenchmarks/y.py measured 3 ns.\n"
    )
    assert misplaced_evidence(text, "Verification") == [
        "4: A step costs 0.07 us.",
        "8: See tests/model/test_x.py and tests/c_host/tav_host.c.",
    ]
