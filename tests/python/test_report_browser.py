"""report.html in a real browser: headless Chromium (Debian's chromium and chromium-driver,
installed by scripts/deps.sh) opens the pages of real runs in a 1280 px wide window and checks
that every figure loads (each SVG shown, each PNG link), that the page logs no console error and
that nothing overflows the window. Control pages with a missing figure, a console error and a
too-wide element show that each check can fail.

The runs come from the `pilc` binary: PILC_BIN, else the newer of <target>/release/pilc and
<target>/debug/pilc (which `cargo test --workspace` builds).
"""

import os
import pathlib
import shutil
import subprocess

import pytest

from conftest import ROOT, _target_dir

WIDTH = 1280
CHROMIUM_FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    f"--window-size={WIDTH},900",
]


def _which(*names):
    for name in names:
        path = shutil.which(name)
        if path:
            return path
    return None


@pytest.fixture(scope="session")
def pilc_bin() -> pathlib.Path:
    env = os.environ.get("PILC_BIN")
    candidates = [pathlib.Path(env)] if env else [
        _target_dir() / "release" / "pilc",
        _target_dir() / "debug" / "pilc",
    ]
    built = [p for p in candidates if p.is_file()]
    if built:
        return max(built, key=lambda p: p.stat().st_mtime)  # the newest build
    pytest.fail(
        f"no pilc binary at {', '.join(map(str, candidates))} (PILC_BIN); "
        "build it with `cargo build -p pilc-cli`",
        pytrace=False,
    )


@pytest.fixture(scope="session")
def runs(pilc_bin, tmp_path_factory) -> dict:
    """Case 1 (the paper's numbering) and examples/custom.toml (two reference changes, a CSV
    reference, two methods), each a whole run folder with its report."""
    base = tmp_path_factory.mktemp("runs")
    out = {}
    for name, args in {
        "case1": ["--case", "1"],
        "custom": ["--config", str(ROOT / "examples" / "custom.toml")],
    }.items():
        folder = base / name
        done = subprocess.run(
            [str(pilc_bin), "run", *args, "--plant", "embedded", "--out", str(folder), "-q"],
            cwd=ROOT,
            capture_output=True,
            text=True,
            timeout=300,
        )
        assert done.returncode == 0, done.stderr
        assert (folder / "report.html").is_file(), done.stderr
        out[name] = folder
    return out


@pytest.fixture(scope="session")
def browser(tmp_path_factory):
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    chromium = _which("chromium", "chromium-browser")
    driver_bin = _which("chromedriver")
    if not chromium or not driver_bin:
        pytest.fail(
            "headless Chromium needs Debian's chromium and chromium-driver: bash scripts/deps.sh",
            pytrace=False,
        )
    options = webdriver.ChromeOptions()
    options.binary_location = chromium
    for flag in CHROMIUM_FLAGS:
        options.add_argument(flag)
    # A fresh profile: nothing of an earlier session (cache, settings) plays a part.
    options.add_argument(f"--user-data-dir={tmp_path_factory.mktemp('chromium-profile')}")
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service(executable_path=driver_bin), options=options)
    driver.set_page_load_timeout(60)
    driver.set_script_timeout(60)
    yield driver
    driver.quit()


# Every <img> with its state, once the page (and so every image) has loaded.
IMAGES_JS = """
return Array.from(document.images).map(img => ({
    src: img.getAttribute('src'), complete: img.complete,
    natural: [img.naturalWidth, img.naturalHeight],
    declared: [+img.getAttribute('width'), +img.getAttribute('height')],
}));
"""

# Every PNG the page links, loaded as an image: its natural size, or 0 when it does not load.
PNG_LINKS_JS = """
const done = arguments[arguments.length - 1];
const links = Array.from(document.querySelectorAll('a[href$=".png"]')).map(a => a.href);
Promise.all(links.map(href => new Promise(resolve => {
    const img = new Image();
    img.onload = () => resolve({href, size: [img.naturalWidth, img.naturalHeight]});
    img.onerror = () => resolve({href, size: [0, 0]});
    img.src = href;
}))).then(done);
"""

# Elements whose box reaches past the window, unless a scrolling or clipping ancestor holds them.
OVERFLOW_JS = """
const width = document.documentElement.clientWidth;
const clipped = el => {
    for (let p = el.parentElement; p; p = p.parentElement) {
        const o = getComputedStyle(p).overflowX;
        if (o === 'auto' || o === 'scroll' || o === 'hidden' || o === 'clip') return true;
    }
    return false;
};
const out = [];
for (const el of document.body.querySelectorAll('*')) {
    const r = el.getBoundingClientRect();
    if ((r.right > width + 0.5 || r.left < -0.5) && !clipped(el)) {
        out.push(`${el.tagName.toLowerCase()}${el.id ? '#' + el.id : ''} ` +
                 `[${Math.round(r.left)}, ${Math.round(r.right)}]`);
    }
}
return {width, inner: window.innerWidth, scroll: document.documentElement.scrollWidth,
        elements: out};
"""


def problems(driver, page: pathlib.Path) -> list:
    """What is wrong with `page` in the browser: broken figures, console errors, overflow."""
    driver.get_log("browser")  # drop what an earlier page logged
    driver.get(page.resolve().as_uri())
    found = []
    images = driver.execute_script(IMAGES_JS)
    if not images:
        found.append("no image on the page")
    for img in images:
        if not img["complete"] or img["natural"][0] == 0:
            found.append(f"broken image {img['src']}")
        elif img["natural"] != img["declared"]:
            found.append(f"{img['src']}: {img['natural']} px, the page says {img['declared']}")
    shown = {pathlib.PurePosixPath(img["src"]).stem: img["natural"] for img in images}
    for link in driver.execute_async_script(PNG_LINKS_JS):
        stem = pathlib.PurePosixPath(link["href"]).stem
        if link["size"][0] == 0:
            found.append(f"PNG {link['href']} does not load")
        elif stem in shown and link["size"] != [2 * v for v in shown[stem]]:
            found.append(f"PNG {stem}: {link['size']} px, not twice the figure")
    for entry in driver.get_log("browser"):
        if entry["level"] in ("SEVERE", "ERROR"):
            found.append(f"console: {entry['message']}")
    lay = driver.execute_script(OVERFLOW_JS)
    if lay["inner"] != WIDTH:
        found.append(f"the window is {lay['inner']} px wide, not {WIDTH}")
    if lay["scroll"] > lay["width"]:
        found.append(f"the page scrolls sideways: {lay['scroll']} px in {lay['width']} px")
    found.extend(f"overflows: {e}" for e in lay["elements"])
    return found


@pytest.mark.parametrize("name", ["case1", "custom"])
def test_report_page_in_headless_chromium(browser, runs, name):
    page = runs[name] / "report.html"
    figures = sorted(p.stem for p in (runs[name] / "figures").glob("*.svg"))
    assert len(figures) >= 8, figures
    assert problems(browser, page) == []
    # Every figure of the folder is on the page, and the page shows nothing else.
    shown = browser.execute_script(
        "return Array.from(document.images).map(i => i.getAttribute('src'))"
    )
    assert sorted(pathlib.PurePosixPath(s).stem for s in shown) == figures


def _copy(run: pathlib.Path, into: pathlib.Path) -> pathlib.Path:
    shutil.copytree(run, into)
    return into / "report.html"


def test_the_checks_can_fail(browser, runs, tmp_path):
    # A figure missing from figures/.
    page = _copy(runs["case1"], tmp_path / "missing")
    (page.parent / "figures" / "fig12a.svg").unlink()
    (page.parent / "figures" / "fig12b.png").unlink()
    found = problems(browser, page)
    assert any("broken image figures/fig12a.svg" in p for p in found), found
    assert any("fig12b.png does not load" in p for p in found), found

    # A script error and a console error.
    page = _copy(runs["case1"], tmp_path / "console")
    html = page.read_text()
    html = html.replace(
        "</body>", "<script>console.error('from the control'); undefinedCall();</script></body>"
    )
    page.write_text(html)
    found = problems(browser, page)
    assert any("from the control" in p for p in found), found
    assert any("undefinedCall" in p for p in found), found

    # An element wider than the window, outside any scrolling box.
    page = _copy(runs["case1"], tmp_path / "wide")
    html = page.read_text().replace(
        "<h2>Figures</h2>", "<h2>Figures</h2><p id=wide style='width:1500px'>wide</p>"
    )
    page.write_text(html)
    found = problems(browser, page)
    assert any("overflows: p#wide" in p for p in found), found
    assert any("scrolls sideways" in p for p in found), found
