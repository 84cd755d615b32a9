"""Headless-chromium support for the browser tests of the built book.

Used by the fixtures in ``tests/conftest.py`` (block "browser fixtures") and by
``tests/test_browser.py``.  Nothing here downloads a browser: it drives
Debian's ``/usr/bin/chromium`` through ``/usr/bin/chromedriver`` with selenium.

Public helpers
--------------
``serve_directory(path)``
    Context manager: a ``http.server`` on 127.0.0.1 (random port) in a thread.
``make_driver(user_data_dir)``
    A headless chromium with browser + performance logging enabled and every
    host except 127.0.0.1 unresolvable, so any CDN request fails loudly.
``load_page(driver, url)``
    Load a page, wait for MathJax, ipywidgets and images to settle; return a
    :class:`PageReport` (failed requests, foreign requests, console errors,
    math, images, widgets).
``save_full_screenshot(driver, path)``
    Full-page PNG through the DevTools protocol.
``find_frame_sliders(driver)`` / ``assert_slider_changes_frame(driver, container)``
    The kernel-free interactive figures: a container element carrying the
    attribute ``data-ehdob-frames`` holds an ``<input type="range">`` and the
    displayed frame (``<img>``, ``<svg>``, ``<canvas>`` or any element).  The
    check moves the slider as a user would (keyboard), and asserts that the
    slider value *and* the rendered pixels of the container changed.
"""
from __future__ import annotations

import contextlib
import functools
import hashlib
import http.server
import json
import os
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

CHROMIUM = Path(os.environ.get("EHDOB_CHROMIUM", "/usr/bin/chromium"))
CHROMEDRIVER = Path(os.environ.get("EHDOB_CHROMEDRIVER", "/usr/bin/chromedriver"))
MISSING_BROWSER_MESSAGE = (
    "install Debian chromium and chromium-driver (apt-get install chromium chromium-driver) "
    "to run browser tests"
)
CHROMIUM_FLAGS = (
    "--headless=new",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-dev-shm-usage",
    "--disable-extensions",
    "--window-size=1280,1600",
    # the book must render with no network: every other host fails to resolve
    "--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE 127.0.0.1",
)


def browser_available() -> bool:
    return CHROMIUM.is_file() and os.access(CHROMIUM, os.X_OK) and CHROMEDRIVER.is_file() and os.access(CHROMEDRIVER, os.X_OK)


# ----------------------------------------------------------------------------- the book
ROOT = Path(__file__).resolve().parent.parent
BOOK_HTML = ROOT / "book" / "_build" / "html"
ARTIFACTS = ROOT / "tests" / "artifacts"


def toc_pages(toc_file: Path = ROOT / "book" / "_toc.yml") -> list[str]:
    """Docnames of every page in the book's _toc.yml (root first, in reading order)."""
    import yaml

    toc = yaml.safe_load(toc_file.read_text(encoding="utf8"))
    pages = [toc["root"]]

    def walk(node):
        if isinstance(node, dict):
            if "file" in node:
                pages.append(str(node["file"]))
            for key in ("parts", "chapters", "sections"):
                for child in node.get(key, []) or []:
                    walk(child)
        elif isinstance(node, list):
            for child in node:
                walk(child)

    walk(toc)
    return [p.removesuffix(".md").removesuffix(".ipynb") for p in pages]


# ----------------------------------------------------------------------------- server
class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, format, *args):  # noqa: A002 - signature from the base class
        pass


@contextlib.contextmanager
def serve_directory(path: Path):
    """Serve ``path`` on http://127.0.0.1:<random port>/ ; yields the base URL (with trailing /)."""
    handler = functools.partial(_QuietHandler, directory=str(path))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    server.daemon_threads = True
    thread = threading.Thread(target=server.serve_forever, name="book-http", daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}/"
    finally:
        server.shutdown()
        server.server_close()
        thread.join(timeout=10)


# ----------------------------------------------------------------------------- driver
def make_driver(user_data_dir: Path):
    """A fresh headless chromium (own profile in ``user_data_dir``) driven by chromedriver."""
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    opts = webdriver.ChromeOptions()
    opts.binary_location = str(CHROMIUM)
    for flag in CHROMIUM_FLAGS:
        opts.add_argument(flag)
    opts.add_argument(f"--user-data-dir={user_data_dir}")
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL", "performance": "ALL"})
    service = Service(executable_path=str(CHROMEDRIVER))
    driver = webdriver.Chrome(service=service, options=opts)
    driver.set_page_load_timeout(60)
    driver.set_script_timeout(60)
    # let the browser's own start-up traffic finish before any page is judged
    driver.get("about:blank")
    time.sleep(1.0)
    _drain_logs(driver)
    return driver


# ----------------------------------------------------------------------------- page report
@dataclass
class PageReport:
    url: str
    failed_requests: list[str] = field(default_factory=list)   # network errors and HTTP >= 400
    foreign_requests: list[str] = field(default_factory=list)  # anything not served by the local server
    console_errors: list[str] = field(default_factory=list)    # SEVERE browser log entries
    math_elements: int = 0          # Sphinx math nodes (.math) on the page
    math_unrendered: int = 0        # of those, without an mjx-container inside
    mjx_containers: int = 0
    raw_tex: list[str] = field(default_factory=list)           # TeX left as text outside code blocks
    images: list[dict] = field(default_factory=list)           # {src, complete, naturalWidth, naturalHeight}
    # failures of requests this page never sent (the browser's own background traffic); not asserted
    unattributed_failures: list[str] = field(default_factory=list)
    widget_views: int = 0           # <script type=application/vnd.jupyter.widget-view+json>
    widgets_rendered: int = 0

    @property
    def broken_images(self) -> list[dict]:
        return [im for im in self.images if not im["complete"] or im["naturalWidth"] <= 0 or im["naturalHeight"] <= 0]


_SETTLE_JS = r"""
const done = arguments[arguments.length - 1];
(async () => {
  // images: load lazy ones too, then wait for every decode
  const imgs = Array.from(document.images);
  imgs.forEach(im => { if (im.loading === 'lazy') im.loading = 'eager'; });
  await Promise.all(imgs.map(im => im.decode().catch(() => null)));
  // MathJax 3
  if (window.MathJax && MathJax.startup && MathJax.startup.promise) {
    try { await MathJax.startup.promise; } catch (e) {}
  }
  done(true);
})();
"""

_INSPECT_JS = r"""
const views = Array.from(document.querySelectorAll('script[type="application/vnd.jupyter.widget-view+json"]'));
const rendered = views.filter(s => {
  const prev = s.previousElementSibling;
  return prev && prev.classList.contains('widget-subarea') && prev.querySelector('.jupyter-widgets, .widget-inline-hbox, .lm-Widget') !== null;
}).length;
const maths = Array.from(document.querySelectorAll('.math'));
const unrendered = maths.filter(m => m.querySelector('mjx-container') === null && !m.closest('mjx-container')).length;
// visible text outside code, scripts and rendered math
const clone = document.body.cloneNode(true);
clone.querySelectorAll('pre, code, kbd, samp, script, style, textarea, mjx-container, mjx-assistive-mml, .highlight, .sig').forEach(n => n.remove());
const text = clone.innerText || clone.textContent || '';
const raw = [];
const re = /\\(frac|dfrac|tfrac|begin\{|sqrt|operatorname|mathbf|omega|xi|tau)\b[^\n]{0,40}/g;
let m; while ((m = re.exec(text)) !== null && raw.length < 20) raw.push(m[0]);
return {
  views: views.length, rendered: rendered,
  maths: maths.length, unrendered: unrendered,
  mjx: document.querySelectorAll('mjx-container').length,
  raw: raw,
  images: Array.from(document.images).map(im => ({src: im.currentSrc || im.src, complete: im.complete,
                                                   naturalWidth: im.naturalWidth, naturalHeight: im.naturalHeight})),
};
"""


def _drain_logs(driver) -> tuple[list, list]:
    return driver.get_log("performance"), driver.get_log("browser")


def load_page(driver, url: str, base_url: str, settle_timeout: float = 30.0) -> PageReport:
    """Load ``url`` and collect everything the browser tests assert on."""
    from selenium.webdriver.support.ui import WebDriverWait

    _drain_logs(driver)  # forget the previous page
    driver.get(url)
    WebDriverWait(driver, settle_timeout).until(lambda d: d.execute_script("return document.readyState") == "complete")
    driver.execute_async_script(_SETTLE_JS)
    # ipywidgets render asynchronously after `load`: wait until every view has a rendered widget
    deadline = time.monotonic() + settle_timeout
    info = driver.execute_script(_INSPECT_JS)
    while info["rendered"] < info["views"] and time.monotonic() < deadline:
        time.sleep(0.25)
        info = driver.execute_script(_INSPECT_JS)
    time.sleep(0.5)  # let late console messages / requests arrive
    perf, console = _drain_logs(driver)

    rep = PageReport(url=url)
    requests: dict[str, str] = {}
    for entry in perf:
        msg = json.loads(entry["message"])["message"]
        method, params = msg.get("method"), msg.get("params", {})
        if method == "Network.requestWillBeSent":
            req_url = params["request"]["url"]
            requests[params["requestId"]] = req_url
            # chrome://, devtools:// are the browser's own UI resources, not the page's
            if req_url.startswith(("http:", "https:", "ws:", "wss:", "ftp:")) and not req_url.startswith(base_url):
                rep.foreign_requests.append(req_url)
        elif method == "Network.responseReceived":
            status = params["response"]["status"]
            if status >= 400:
                rep.failed_requests.append(f"HTTP {status} {params['response']['url']}")
        elif method == "Network.loadingFailed":
            rid = params["requestId"]
            text = f"{params.get('errorText', '?')} {requests.get(rid, rid)}" + (" (canceled)" if params.get("canceled") else "")
            # every request of the page is announced by requestWillBeSent first
            (rep.failed_requests if rid in requests else rep.unattributed_failures).append(text)
    rep.console_errors = [f"{e.get('source', '')}: {e['message']}" for e in console if e.get("level") == "SEVERE"]
    rep.math_elements, rep.math_unrendered, rep.mjx_containers = info["maths"], info["unrendered"], info["mjx"]
    rep.raw_tex = info["raw"]
    rep.images = info["images"]
    rep.widget_views, rep.widgets_rendered = info["views"], info["rendered"]
    return rep


def save_full_screenshot(driver, path: Path, max_height: int = 16000) -> Path:
    """PNG of the whole page: the window is made as tall as the page (at most ``max_height``), then restored.

    A page taller than ``max_height`` (Chromium cannot draw a taller window) is
    captured in window-high slices, scrolling between them, and the slices are
    stitched into one image, so the screenshot always shows the end of the page.
    (DevTools' captureBeyondViewport mis-renders the book theme's sticky layout.)
    """
    import io

    from PIL import Image

    size = driver.get_window_size()
    height = int(driver.execute_script(
        "return Math.max(document.documentElement.scrollHeight, document.body ? document.body.scrollHeight : 0);"))
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        driver.set_window_size(size["width"], max(size["height"], min(height + 200, max_height)))
        time.sleep(0.3)
        if height + 200 <= max_height:
            driver.save_screenshot(str(path))
            return path
        slices, y = [], 0
        while y < height:
            driver.execute_script("window.scrollTo(0, arguments[0]);", y)
            time.sleep(0.3)
            top = int(driver.execute_script("return Math.round(window.scrollY);"))
            shot = Image.open(io.BytesIO(driver.get_screenshot_as_png()))
            view_h = shot.height
            keep = shot.crop((0, y - top, shot.width, min(view_h, height - top)))
            slices.append(keep)
            y = top + min(view_h, height - top)
            if keep.height == 0:
                break
        page = Image.new("RGB", (slices[0].width, sum(s.height for s in slices)), "white")
        offset = 0
        for s in slices:
            page.paste(s, (0, offset))
            offset += s.height
        page.save(path)
        driver.execute_script("window.scrollTo(0, 0);")
    finally:
        driver.set_window_size(size["width"], size["height"])
    return path


# ----------------------------------------------------------------------------- interactive frames
FRAMES_SELECTOR = "[data-ehdob-frames]"


def find_frame_sliders(driver) -> list:
    """Every interactive-figure container (``[data-ehdob-frames]``) on the current page."""
    from selenium.webdriver.common.by import By

    return driver.find_elements(By.CSS_SELECTOR, FRAMES_SELECTOR)


def _frame_signature(driver, container) -> tuple:
    """What the reader sees of the container: visible <img> sources + a hash of its pixels."""
    srcs = driver.execute_script(
        "return Array.from(arguments[0].querySelectorAll('img'))"
        ".filter(i => i.offsetParent !== null && getComputedStyle(i).visibility !== 'hidden')"
        ".map(i => i.currentSrc || i.src);",
        container,
    )
    pixels = hashlib.sha256(container.screenshot_as_png).hexdigest()
    return tuple(srcs), pixels


def assert_slider_changes_frame(driver, container, timeout: float = 10.0) -> dict:
    """Move the container's ``<input type=range>`` like a user and assert the displayed frame changes.

    Returns ``{"value_before", "value_after", "before", "after"}``.  Raises
    ``AssertionError`` if there is no slider, the value does not move, or the
    displayed frame (visible image sources and rendered pixels) stays the same.
    """
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys

    sliders = container.find_elements(By.CSS_SELECTOR, 'input[type="range"]')
    assert sliders, "no <input type=range> inside the [data-ehdob-frames] container"
    slider = sliders[0]
    driver.execute_script("arguments[0].scrollIntoView({block: 'center'});", container)
    time.sleep(0.2)
    value_before = slider.get_attribute("value")
    before = _frame_signature(driver, container)
    lo, hi = float(slider.get_attribute("min") or 0), float(slider.get_attribute("max") or 100)
    key = Keys.ARROW_LEFT if float(value_before) >= hi else Keys.ARROW_RIGHT
    slider.click()                      # focus (a click may itself move the thumb: fine)
    slider.send_keys(key, key)
    deadline = time.monotonic() + timeout
    after = _frame_signature(driver, container)
    while after == before and time.monotonic() < deadline:
        time.sleep(0.2)
        after = _frame_signature(driver, container)
    value_after = slider.get_attribute("value")
    assert value_after != value_before, f"the slider did not move (value {value_before}, range [{lo}, {hi}])"
    assert after[1] != before[1] and after != before, (
        f"moving the slider from {value_before} to {value_after} did not change the displayed frame"
    )
    return {"value_before": value_before, "value_after": value_after, "before": before, "after": after}
