"""The documentation site, opened in a real browser (headless Chromium through Playwright).

The site is built by ``docs/build`` into ``site/`` (``.ci/run`` builds it, warnings as errors, before
the tests). Three pages are opened as a reader would: the index, one gallery page and the API page
of ``characterize``. Each must have its title, every image on it must have loaded (a decoded picture,
not a broken link), the gallery page and the index must show a figure, and every local link on
them (anchors, stylesheets, scripts, images) must lead to a file of the site and, where it names
a fragment, to an element with that id.

The test extra brings the docs extra (Sphinx, Playwright); Chromium is the system's (Debian:
``apt-get install chromium``, which ``.ci/run`` does). Without one of them the test fails naming
what to install: like every test of this repository it does not skip (``conftest.py``). Without a
built site it builds one first (``docs/build``: a few minutes).
"""

from __future__ import annotations

import importlib.util
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path
from urllib.parse import unquote, urlsplit

import pytest

ROOT = Path(__file__).resolve().parents[1]
SITE = ROOT / "site"
CHROMIUM_FLAGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]

#: page -> (a text its title must contain, whether it must show a figure)
PAGES = {
    "index.html": ("airspring", True),
    "auto_gallery/plot_01_figure5_loop.html": ("Figure 5", True),
    "reference/generated/airspring.characterize.html": ("airspring.characterize", False),
}

pytestmark = pytest.mark.slow


def _unavailable(reason: str):
    """A missing tool fails the test with what to install (no test of this repository skips)."""
    pytest.fail(f"{reason}; .ci/run installs it")


def _chromium() -> str:
    for name in ("chromium", "chromium-browser"):
        path = shutil.which(name)
        if path:
            return path
    _unavailable("no Chromium (Debian: apt-get install chromium)")


@pytest.fixture(scope="module")
def site() -> Path:
    if importlib.util.find_spec("sphinx") is None or importlib.util.find_spec("playwright") is None:
        _unavailable("Sphinx or Playwright is not installed: pip install -e '.[test]' (it brings the docs extra)")
    if not (SITE / "index.html").exists():
        run = subprocess.run(
            [str(ROOT / "docs" / "build")],
            cwd=ROOT,
            capture_output=True,
            text=True,
            env={**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT / "src"), *sys.path])},
        )
        assert run.returncode == 0, f"docs/build failed:\n{run.stdout[-4000:]}\n{run.stderr[-4000:]}"
    return SITE


@pytest.fixture(scope="module")
def browser_page(site):
    from playwright.sync_api import sync_playwright

    executable = _chromium()
    with tempfile.TemporaryDirectory() as profile, sync_playwright() as pw:
        context = pw.chromium.launch_persistent_context(
            profile, executable_path=executable, headless=True, args=CHROMIUM_FLAGS
        )
        try:
            yield context.new_page()
        finally:
            context.close()


_READ_PAGE = """() => ({
    title: document.title,
    text: document.querySelector('main') ? document.querySelector('main').innerText.length : 0,
    images: Array.from(document.images).map(i => ({src: i.currentSrc || i.src, complete: i.complete,
                                                   width: i.naturalWidth})),
    links: [...Array.from(document.querySelectorAll('a[href]')).map(a => a.href),
            ...Array.from(document.querySelectorAll('link[href]')).map(l => l.href),
            ...Array.from(document.querySelectorAll('script[src]')).map(s => s.src),
            ...Array.from(document.images).map(i => i.src)],
})"""


def _ids(path: Path, cache: dict) -> set:
    if path not in cache:
        cache[path] = set(re.findall(r'\bid="([^"]+)"', path.read_text(errors="replace")))
    return cache[path]


def _broken_local_links(links, site: Path) -> list[str]:
    """The links among ``links`` (absolute URLs, as the browser resolved them) that are files of the
    site but lead nowhere: a missing file, or a fragment no element of the target has as its id."""
    broken, ids = [], {}
    for url in dict.fromkeys(links):
        parts = urlsplit(url)
        if parts.scheme != "file":
            continue  # http(s): outside the site (e.g. MathJax from its CDN), not checked here
        target = Path(unquote(parts.path))
        if target.is_dir():
            target = target / "index.html"
        if not target.is_file():
            broken.append(f"{url}: no such file")
        elif parts.fragment and target.suffix == ".html" and unquote(parts.fragment) not in _ids(target, ids):
            broken.append(f"{url}: no element with id {parts.fragment!r}")
        elif site not in target.resolve().parents:
            broken.append(f"{url}: outside the site")
    return broken


@pytest.mark.parametrize("page_path", list(PAGES))
def test_page_renders_in_chromium(browser_page, site, page_path):
    title_text, needs_figure = PAGES[page_path]
    path = site / page_path
    assert path.is_file(), f"{page_path} is not in the built site"
    browser_page.goto(path.as_uri(), wait_until="load")
    seen = browser_page.evaluate(_READ_PAGE)
    assert title_text in seen["title"], seen["title"]
    assert seen["text"] > 200, f"{page_path}: the main content is (nearly) empty"
    not_loaded = [i["src"] for i in seen["images"] if not (i["complete"] and i["width"] > 0)]
    assert not not_loaded, f"{page_path}: images that did not load: {not_loaded}"
    if needs_figure:
        figures = [i for i in seen["images"] if i["src"].endswith(".png") and i["width"] >= 300]
        assert figures, f"{page_path}: no figure (a PNG at least 300 px wide) shown: {seen['images']}"
    assert len(seen["links"]) > 10, f"{page_path}: {len(seen['links'])} links; expected the site's navigation"
    assert not _broken_local_links(seen["links"], site), _broken_local_links(seen["links"], site)


def test_broken_links_are_found(tmp_path):
    """The link check itself: a missing file and a missing fragment are reported, good links are not."""
    (tmp_path / "a.html").write_text('<p id="here">x</p>')
    good = [(tmp_path / "a.html").as_uri(), (tmp_path / "a.html").as_uri() + "#here", "https://example.org/x"]
    bad = [(tmp_path / "missing.html").as_uri(), (tmp_path / "a.html").as_uri() + "#nowhere"]
    assert _broken_local_links(good, tmp_path) == []
    assert len(_broken_local_links(bad, tmp_path)) == 2
