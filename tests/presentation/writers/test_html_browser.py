"""Issue #30 in a real browser: every example sheet, the key and its index,
loaded in headless Chromium (Debian's, driven by selenium through
chromedriver) at a phone's width (375 px) and a desktop's (1280 px), light
and dark. Asserted from the rendered page: no MathML error element, no
element wider than the viewport (a long formula or table scrolls inside
its own box), every figure drawn at a nonzero size, every in-page link
reaching its target, no console error, no network request. A screenshot
of each page is written to the test's temporary folder (shots/).

Without Chromium, chromedriver or selenium the tests are skipped, saying
which is missing (as the PDF tests are without TeX)."""

import json
import shutil
import tempfile
from pathlib import Path

import pytest

from symdyn.presentation.problemset.build import build_answer_key

ROOT = Path(__file__).resolve().parents[3]
EXAMPLES = ROOT / "examples"
FOLDERS = ["ps3", "mechanical", "two-ports", "domains", "nonlinear"]
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
DRIVER = shutil.which("chromedriver")
WIDTHS = (375, 1280)

try:
    import selenium  # noqa: F401
    _SELENIUM = True
except ImportError:                 # pragma: no cover - the test extra has it
    _SELENIUM = False

pytestmark = pytest.mark.skipif(
    not (CHROMIUM and DRIVER and _SELENIUM),
    reason="Chromium missing (apt-get install chromium chromium-driver)" if not CHROMIUM else
    "chromedriver missing (apt-get install chromium-driver)" if not DRIVER else
    "selenium missing (pip install selenium)")

#: what the page reports about itself (run in the page, after load)
PROBE = r"""
const vw = document.documentElement.clientWidth;
const scrolls = el => { for (let p = el.parentElement; p; p = p.parentElement) {
    const o = getComputedStyle(p).overflowX; if (o === 'auto' || o === 'scroll' || o === 'hidden') return true; }
  return false; };
const wide = [];
for (const el of document.body.querySelectorAll('*')) {
  const r = el.getBoundingClientRect();
  if (r.width === 0 && r.height === 0) continue;
  if ((r.right > vw + 1 || r.left < -1) && !scrolls(el)) wide.push(el.tagName + ' ' + Math.round(r.left) + '..' + Math.round(r.right));
}
const figures = [...document.querySelectorAll('svg.figure')].map(s => {
  const r = s.getBoundingClientRect(); return [r.width, r.height, s.getAttribute('aria-label')]; });
const links = [...document.querySelectorAll('a[href^="#"]')].map(a => {
  const id = decodeURIComponent(a.getAttribute('href').slice(1));
  return [id, document.getElementById(id) !== null]; });
const merror = document.querySelectorAll('merror').length;
const maths = [...document.querySelectorAll('math')].filter(m => m.getBoundingClientRect().width === 0 && m.getBoundingClientRect().height === 0 && m.offsetParent !== null).length;
return JSON.stringify({vw, docw: document.documentElement.scrollWidth, wide: wide.slice(0, 5),
  figures, links, merror, maths: document.querySelectorAll('math').length, empty_math: maths,
  scripts: document.scripts.length,
  headings: [...document.querySelectorAll('h1,h2,h3,h4,h5,h6')].map(h => +h.tagName[1])});
"""


@pytest.fixture(scope="module")
def pages(tmp_path_factory):
    """Every example folder built as HTML (keys; ps3 and nonlinear for students too)."""
    out = tmp_path_factory.mktemp("html")
    for folder in FOLDERS:
        build_answer_key(EXAMPLES / folder, out / folder, formats=("html",), jobs=2)
    for folder in ("ps3", "nonlinear"):
        build_answer_key(EXAMPLES / folder, out / f"{folder}-student", formats=("html",),
                         audience="student", jobs=2)
    return out


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    opts = webdriver.ChromeOptions()
    opts.binary_location = CHROMIUM
    for a in ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
              "--disable-background-networking", "--disable-component-update", "--disable-sync",
              "--disable-dev-shm-usage", "--hide-scrollbars",
              f"--user-data-dir={tempfile.mkdtemp(dir=tmp_path_factory.mktemp('chrome'))}"):
        opts.add_argument(a)
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL", "performance": "ALL"})
    driver = webdriver.Chrome(service=Service(DRIVER), options=opts)
    driver.set_page_load_timeout(60)
    yield driver
    driver.quit()


def _requests(driver, page_url):
    """The network requests the page made besides its own load."""
    out = []
    for entry in driver.get_log("performance"):
        msg = json.loads(entry["message"])["message"]
        if msg.get("method") == "Network.requestWillBeSent":
            url = msg["params"]["request"]["url"]
            if url != page_url:
                out.append(url)
    return out


def _look(driver, path, width, shots, dark=False, shot=True):
    """Load ``path`` at ``width``; assert what the issue lists; screenshot it
    (``shot``; the whole page, up to 5000 px down)."""
    driver.set_window_size(width, 900)
    driver.execute_cdp_cmd("Emulation.setEmulatedMedia", {
        "features": [{"name": "prefers-color-scheme", "value": "dark" if dark else "light"}]})
    driver.get_log("browser")
    driver.get_log("performance")
    url = path.as_uri()
    driver.get(url)
    info = json.loads(driver.execute_script(PROBE))
    errors = [e for e in driver.get_log("browser") if e["level"] in ("SEVERE", "ERROR")]
    requests = _requests(driver, url)
    where = f"{path.name} at {width} px"
    assert info["merror"] == 0, where
    assert info["scripts"] == 0, where
    assert info["docw"] <= info["vw"], f"{where}: the page scrolls sideways ({info['docw']} px)"
    assert not info["wide"], f"{where}: wider than the viewport: {info['wide']}"
    for w, h, label in info["figures"]:
        assert w > 20 and h > 20 and label, f"{where}: figure {label!r} is {w}x{h}"
    assert all(ok for _, ok in info["links"]), f"{where}: " + str(
        [i for i, ok in info["links"] if not ok])
    assert not errors, f"{where}: console errors {errors[:3]}"
    assert not requests, f"{where}: network requests {requests[:3]}"
    h = info["headings"]
    assert h[0] == 1 and all(b <= a + 1 for a, b in zip(h, h[1:])), f"{where}: headings {h}"
    if not shot:
        return info
    height = driver.execute_script("return document.documentElement.scrollHeight")
    driver.set_window_size(width, min(height, 5000))
    shots.mkdir(exist_ok=True)
    driver.save_screenshot(str(shots / f"{path.parent.name}-{path.stem}-{width}"
                                       f"{'-dark' if dark else ''}.png"))
    return info


@pytest.mark.parametrize("folder", FOLDERS + ["ps3-student", "nonlinear-student"])
def test_every_page_reads_at_a_phones_and_a_desktops_width(pages, browser, folder, tmp_path):
    shots = tmp_path / "shots"
    # every sheet; the combined key is ps3's (the others hold the same sheets again)
    files = [p for p in sorted((pages / folder).glob("*.html"))
             if folder == "ps3" or p.stem not in ("answer-key", "problem-sheet")]
    assert files
    for path in files:
        for width in WIDTHS:           # a screenshot per page, at the phone's width
            info = _look(browser, path, width, shots, shot=width == WIDTHS[0])
            if path.stem not in ("index",):
                assert info["maths"] > 0 or "student" in folder, path.name
    print(f"screenshots: {shots}")


def test_the_key_and_index_link_within_and_to_every_sheet(pages, browser, tmp_path):
    shots = tmp_path / "shots"
    key = _look(browser, pages / "ps3" / "answer-key.html", 1280, shots)
    ids = [i for i, _ in key["links"]]
    assert "summary" in ids and len(ids) >= 6 * 6     # each problem and its six sections
    # the figures of all six problems, drawn
    assert len(key["figures"]) >= 6 * 2
    index = _look(browser, pages / "ps3" / "index.html", 375, shots)
    assert [i for i, _ in index["links"]] == ["problems", "summary"]
    # each sheet link of the index opens the sheet
    from selenium.webdriver.common.by import By
    hrefs = [a.get_attribute("href") for a in browser.find_elements(By.CSS_SELECTOR,
                                                                     "ol a[href$='.html']")]
    assert len(hrefs) == 6
    for h in hrefs:
        browser.get(h)
        assert browser.find_element(By.TAG_NAME, "h1").text


def test_dark_scheme_and_print(pages, browser, tmp_path):
    shots = tmp_path / "shots"
    page = pages / "ps3" / "problem2.html"
    _look(browser, page, 375, shots, dark=True)
    bg = browser.execute_script("return getComputedStyle(document.body).backgroundColor")
    assert bg != "rgb(253, 253, 252)"                  # the dark background, not the light
    # printed: the page as a PDF (Chromium's print), the contents list left out
    browser.execute_cdp_cmd("Emulation.setEmulatedMedia", {"media": "print"})
    hidden = browser.execute_script(
        "return getComputedStyle(document.querySelector('nav.contents')).display")
    assert hidden == "none"
    browser.execute_cdp_cmd("Emulation.setEmulatedMedia", {"media": ""})
    pdf = browser.print_page()
    import base64
    data = base64.b64decode(pdf)
    assert data.startswith(b"%PDF")
    (shots / "problem2-print.pdf").write_bytes(data)
