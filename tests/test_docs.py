"""The reference site builds without a warning, and what it links to exists.

``make docs`` builds the site with the gallery run; here (the exhaustive tier) it is
built once without running the gallery (``tests/test_gallery.py`` runs every script),
and the HTML is read back: one page per public module, every public name on its module's
page, the front page's data-flow diagram, and every link between the pages pointing at a
page and an anchor that exist.
"""

from __future__ import annotations

import html
import os
import re
import subprocess
import sys
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlsplit

import pytest
from docstring_rules import public_modules, public_names

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("docs") / "html"
    env = dict(os.environ, MPLBACKEND="Agg", OPENBLAS_NUM_THREADS="1")
    run = subprocess.run(
        [sys.executable, "-m", "sphinx", "-W", "--keep-going", "-E", "-q", "-b", "html",
         "-D", "plot_gallery=0", str(ROOT / "docs"), str(out)],
        capture_output=True, text=True, env=env, cwd=ROOT, timeout=1200)
    assert run.returncode == 0, f"sphinx-build failed:\n{run.stdout}\n{run.stderr}"
    return out


class _Links(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.ids: set[str] = set()
        self.hrefs: list[str] = []
        self.images: list[str] = []

    def handle_starttag(self, tag, attrs):
        values = dict(attrs)
        if values.get("id"):
            self.ids.add(values["id"])
        if tag == "a" and values.get("href"):
            self.hrefs.append(values["href"])
        if tag in ("img", "object", "embed") and (values.get("src") or values.get("data")):
            self.images.append(values.get("src") or values.get("data"))


def _parse(path: Path) -> _Links:
    parser = _Links()
    parser.feed(path.read_text(encoding="utf-8"))
    return parser


@pytest.mark.slow
def test_every_public_module_has_its_page_with_its_names(site):
    missing_pages = [m for m in public_modules() if not (site / "api" / f"{m}.html").exists()]
    assert not missing_pages
    pages = {m: _parse(site / "api" / f"{m}.html").ids for m in public_modules()}
    undocumented = []
    for result in public_names():
        module = result.path.rsplit(".", 2 if result.kind == "method" else 1)[0]
        if result.path not in pages[module]:
            undocumented.append(result.path)
    assert not undocumented, f"{len(undocumented)} names without an entry: {undocumented[:20]}"


@pytest.mark.slow
def test_front_page_draws_the_data_flow_and_links_the_guide(site):
    front = _parse(site / "index.html")
    assert any(src.endswith("dataflow.svg") for src in front.images)
    svg = next(site.rglob("dataflow.svg"))
    assert "ImpedanceDesign" in svg.read_text(encoding="utf-8")
    for page in ("guide/trust.html", "guide/specification.html", "api/sea_impedance.html",
                 "auto_examples/index.html"):
        assert page in front.hrefs or any(h.endswith(page) for h in front.hrefs), page


@pytest.mark.slow
def test_every_internal_link_reaches_a_page_and_an_anchor(site):
    parsed = {path: _parse(path) for path in site.rglob("*.html")}
    broken = []
    for path, links in parsed.items():
        for href in links.hrefs + links.images:
            parts = urlsplit(href)
            if parts.scheme or parts.netloc or href.startswith(("mailto:", "javascript:")):
                continue
            target = (path.parent / unquote(parts.path)).resolve() if parts.path else path
            if not target.exists():
                broken.append(f"{path.relative_to(site)} -> {href}")
                continue
            if parts.fragment and target.suffix == ".html":
                ids = parsed[target].ids if target in parsed else _parse(target).ids
                if parts.fragment not in ids:
                    broken.append(f"{path.relative_to(site)} -> {href}")
    assert not broken, f"{len(broken)} broken links:\n" + "\n".join(sorted(broken)[:40])


@pytest.mark.slow
def test_no_page_shows_an_unrendered_role_or_substitution(site):
    """Markup that slipped through as text (a role left literal), or a constant shown with
    its type's docstring instead of its own."""
    builtin_docs = [(type(v).__doc__ or "").split("\n")[0] for v in ((), {}, 0.0, 0, "", frozenset())]
    bad = []
    for path in (site / "api").glob("*.html"):
        text = re.sub(r"<(pre|code)[^>]*>.*?</\1>", "", path.read_text(encoding="utf-8"),
                      flags=re.S)
        for match in re.finditer(r":(py:)?(func|class|meth|mod|obj|attr|data):`", text):
            bad.append(f"{path.name}: {text[match.start():match.start() + 60]!r}")
        plain = html.unescape(text)
        bad += [f"{path.name}: a type's docstring {doc[:40]!r}" for doc in builtin_docs
                if doc and doc in plain]
    assert not bad, "\n".join(bad[:20])


@pytest.mark.slow
def test_every_cross_reference_of_the_guide_resolves(site):
    """A ``:py:func:`` to a name that is not documented renders as bare code, no link.

    The guide's references are all to the package (the reference pages also name numpy,
    python-control and builtins, which this offline build does not link)."""
    unresolved = []
    for path in [site / "index.html", *sorted((site / "guide").glob("*.html"))]:
        text = path.read_text(encoding="utf-8")
        for match in re.finditer(r'<code class="xref py[^"]*"><span class="pre">([^<]*)</span>',
                                 text):
            if not text[:match.start()].endswith('">'):  # not the text of an <a ...> link
                unresolved.append(f"{path.relative_to(site)}: {match.group(1)}")
    assert not unresolved, "\n".join(unresolved)
