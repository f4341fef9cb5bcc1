"""The documentation site as a reader gets it: built with `mkdocs build --strict` from the committed reports,
opened in headless Chromium. The leaderboard page's tables have rows, every image on the checked pages
has loaded (natural size > 0), and no internal link of the site points to a missing file."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path
from urllib.parse import unquote, urlparse

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGES = ("index.html", "leaderboards/v2/index.html", "leaderboards/v1/index.html", "leaderboards/broad/index.html",
         "environments/index.html", "benchmark_v2/report/index.html")

pytest.importorskip("mkdocs", reason="the docs extra: pip install -e .[docs]")
selenium = pytest.importorskip("selenium", reason="the docs extra: pip install -e .[docs]")


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    out = tmp_path_factory.mktemp("site")
    subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--quiet", "--site-dir", str(out)],
                   cwd=ROOT, check=True, env={**__import__("os").environ, "NO_MKDOCS_2_WARNING": "1"})
    return out


@pytest.fixture(scope="module")
def browser():
    from selenium import webdriver

    if shutil.which("chromium") is None or shutil.which("chromedriver") is None:
        pytest.fail("headless Chromium is needed (Debian: apt-get install chromium chromium-driver; .ci/run does)")
    options = webdriver.ChromeOptions()
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--window-size=1400,1000",
                "--allow-file-access-from-files"):
        options.add_argument(arg)
    options.binary_location = shutil.which("chromium")
    driver = webdriver.Chrome(service=webdriver.ChromeService(executable_path=shutil.which("chromedriver")),
                              options=options)
    yield driver
    driver.quit()


def test_the_leaderboard_table_and_every_image_render(site, browser, tmp_path):
    for page in PAGES:
        browser.get((site / page).as_uri())
        images = browser.execute_script(
            "return Array.from(document.images).map(i => [i.src, i.complete && i.naturalWidth > 0]);")
        assert all(ok for _, ok in images), (page, [src for src, ok in images if not ok])
        if page.startswith("leaderboards/"):
            rows = browser.execute_script("return document.querySelectorAll('article table tbody tr').length;")
            assert rows >= 4, page  # the model-based methods at least, then the agents
            assert "protocol v3" in browser.title + browser.find_element("tag name", "h1").text
    browser.get((site / "leaderboards" / "v2" / "index.html").as_uri())
    assert browser.find_elements("xpath", "//td[normalize-space()='ppo_stiffness']")
    browser.save_screenshot(str(tmp_path / "leaderboard.png"))  # kept in pytest's tmp folder to look at


def test_no_internal_link_of_the_site_is_broken(site):
    broken = []
    for html in site.rglob("*.html"):
        for href in re.findall(r'(?:href|src)="([^"#?]+)', html.read_text(errors="replace")):
            if urlparse(href).scheme or href.startswith(("//", "mailto:")):
                continue
            base = site if href.startswith("/") else html.parent  # 404.html links from the site's root
            target = (base / unquote(href).lstrip("/")).resolve()
            if target.is_dir():
                target = target / "index.html"
            if not target.exists():
                broken.append(f"{html.relative_to(site)} -> {href}")
    assert not broken, broken[:20]
