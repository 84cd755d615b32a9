"""The chapters read well in a live Jupyter: no raw MyST markup, numbers shown, book-only text hidden.

A real JupyterLab server (this venv, jupyterlab-myst installed from
requirements.txt) is started on 127.0.0.1 at a random port with a token, on a
temporary root folder holding copies of the notebooks; headless chromium
opens chapters as a reader would:

* the sliding-mode primer is run ("Run All Cells") in JupyterLab, and every
  rendered markdown cell must show its numbers ({eval} evaluated) and no raw
  ``{glue``, ``{eval}``, ``:class:`` or fenced-directive text;
* chapter 05 (converted to {eval}) is opened in JupyterLab and in Notebook 7
  without running it: admonitions, exercises and solutions render, and the
  note meant for the static book only (``:class: ehdob-book-only hidden``)
  is not displayed;
* the same note *is* displayed in the built book (so the mechanism hides it
  in Jupyter only).
"""
from __future__ import annotations

import contextlib
import os
import re
import secrets
import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

import browser_support as bs

pytestmark = pytest.mark.browser

ROOT = Path(__file__).resolve().parent.parent
NOTEBOOKS = ROOT / "notebooks"
PRIMER = "02b-sliding-mode-primer.ipynb"
CH05 = "05-interactive-tuning.ipynb"
BOOK_ONLY_TEXT = "does not respond"          # in chapter 05's book-only note
RAW_MARKUP = ("{glue", "{eval}", ":class:", "```{", ":::{", "{exercise}", "{solution}")

# innerText of every markdown cell, as rendered (hidden elements are not in innerText)
MARKDOWN_TEXTS_JS = """
// the markdown cells of the notebook in front (another notebook's tab, hidden, would read as empty)
var app = window.jupyterapp, w = app && app.shell && app.shell.currentWidget;
var root = (w && w.node && w.node.querySelector('.jp-MarkdownCell')) ? w.node : document;
return Array.from(root.querySelectorAll('.jp-MarkdownCell')).map(function (c) {
  var r = c.querySelector('.jp-RenderedMarkdown, .jp-RenderedMySTMarkdown, .myst') || c;
  return r.innerText;
});
"""
# true once every code cell has an execution count and the kernel is idle
RUN_DONE_JS = """
var w = window.jupyterapp.shell.currentWidget;
if (!w || !w.content || !w.sessionContext || !w.sessionContext.session) { return false; }
var kernel = w.sessionContext.session.kernel;
var cells = w.content.widgets.filter(function (c) { return c.model.type === 'code'; });
return kernel.status === 'idle' && cells.length > 0 && cells.every(function (c) { return c.model.executionCount; });
"""


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@contextlib.contextmanager
def jupyter_server(root_dir: Path, home: Path):
    """``jupyter lab`` from this venv on a random port; yields (base_url, token)."""
    port, token = _free_port(), secrets.token_hex(16)
    env = dict(os.environ)
    settings = home / "lab-settings"
    # render every cell (JupyterLab 4 otherwise renders only the cells in view) and fetch no news
    for plugin, body in {"notebook-extension/tracker": '{"windowingMode": "none"}',
                         "apputils-extension/notification": '{"fetchNews": "false"}'}.items():
        f = settings / "@jupyterlab" / (plugin + ".jupyterlab-settings")
        f.parent.mkdir(parents=True, exist_ok=True)
        f.write_text(body, encoding="utf8")
    env.update(JUPYTER_CONFIG_DIR=str(home / "config"), JUPYTER_RUNTIME_DIR=str(home / "runtime"),
               IPYTHONDIR=str(home / "ipython"), JUPYTER_PLATFORM_DIRS="1",
               JUPYTERLAB_SETTINGS_DIR=str(settings))
    env.pop("MPLBACKEND", None)
    jupyter = Path(sys.executable).with_name("jupyter")
    log = (home / "server.log").open("w")
    proc = subprocess.Popen(
        [str(jupyter), "lab", "--allow-root", "--no-browser", "--ip=127.0.0.1", f"--port={port}",
         f"--IdentityProvider.token={token}", f"--ServerApp.root_dir={root_dir}",
         "--LabApp.expose_app_in_browser=True",
         "--LabApp.check_for_updates_class=jupyterlab.NeverCheckForUpdate",
         f"--LabApp.workspaces_dir={home / 'workspaces'}"],
        stdout=log, stderr=subprocess.STDOUT, env=env, cwd=root_dir)
    base = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + 60
        while True:
            try:
                with urllib.request.urlopen(f"{base}/api/status?token={token}", timeout=2) as resp:
                    if resp.status == 200:
                        break
            except OSError:
                pass
            if proc.poll() is not None or time.monotonic() > deadline:
                log.flush()
                pytest.fail("JupyterLab did not start:\n" + (home / "server.log").read_text()[-3000:])
            time.sleep(0.3)
        yield base, token
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=15)
        except subprocess.TimeoutExpired:
            proc.kill()
        log.close()


@pytest.fixture(scope="module")
def lab(tmp_path_factory, chromium):
    root = tmp_path_factory.mktemp("lab-root")
    for name in (PRIMER, CH05):
        shutil.copy2(NOTEBOOKS / name, root / name)
    home = tmp_path_factory.mktemp("lab-home")
    with jupyter_server(root, home) as (base, token):
        yield chromium, base, token


def _wait(driver, predicate, timeout, what):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(0.25)
    pytest.fail(f"timed out after {timeout} s waiting for {what}")


def _open(driver, url):
    driver.get(url)
    def rendered():
        texts = driver.execute_script(MARKDOWN_TEXTS_JS)
        return texts if len(texts) > 3 and all(t.strip() for t in texts) else None

    # generous: on a busy machine (the full suite on two workers) JupyterLab takes over a minute
    _wait(driver, rendered, 150, f"every markdown cell rendered at {url}")
    time.sleep(1.0)                          # let the MyST renderer finish the last cells
    # the texts once every cell is rendered (JupyterLab may later window cells out of view)
    return _wait(driver, rendered, 60, f"every markdown cell still rendered at {url}")


def _assert_no_raw_markup(texts: list[str]):
    bad = [(i, m, t[max(0, t.find(m) - 60): t.find(m) + 60]) for i, t in enumerate(texts)
           for m in RAW_MARKUP if m in t]
    assert not bad, f"raw MyST markup in rendered markdown cells: {bad[:5]}"


def test_primer_runs_in_jupyterlab_and_shows_its_numbers(lab, artifacts_dir):
    driver, base, token = lab
    _open(driver, f"{base}/lab/tree/{PRIMER}?token={token}")
    before = driver.execute_script(MARKDOWN_TEXTS_JS)
    _assert_no_raw_markup(before)
    driver.execute_script("window.jupyterapp.commands.execute('notebook:run-all-cells');")

    try:
        _wait(driver, lambda: driver.execute_script(RUN_DONE_JS), 120, "every code cell of the primer to run")
    finally:
        bs.save_full_screenshot(driver, artifacts_dir / "jupyterlab-primer.png")
    time.sleep(1.5)                          # markdown cells re-render with their evaluated expressions
    texts = driver.execute_script(MARKDOWN_TEXTS_JS)
    _assert_no_raw_markup(texts)
    errors = driver.execute_script(
        "return Array.from(document.querySelectorAll('.jp-OutputArea-output[data-mime-type*=error]'))"
        ".map(e => e.innerText.slice(0, 300));")
    assert not errors, errors
    joined = "\n".join(texts)
    # numbers formatted into string variables by the code are shown by {eval}, without quotes
    reach = re.search(r"arrives after (\S+) s \(exactly the bound, (\S+) s\)", joined)
    assert reach, "the reaching-time sentence did not render its numbers"
    assert re.fullmatch(r"\d+\.\d\d", reach.group(1)) and reach.group(1) == reach.group(2)
    assert "_txt" not in joined, "an {eval} expression was shown by name, not by value"


@pytest.mark.parametrize("ui", ["lab", "notebook7"])
def test_chapter05_renders_without_raw_markup_and_hides_book_only_text(lab, ui, artifacts_dir):
    driver, base, token = lab
    path = f"lab/tree/{CH05}" if ui == "lab" else f"notebooks/{CH05}"
    texts = _open(driver, f"{base}/{path}?token={token}")
    bs.save_full_screenshot(driver, artifacts_dir / f"jupyter-{ui}-ch05.png")
    _assert_no_raw_markup(texts)
    joined = "\n".join(texts)
    assert "Exercise" in joined and "Solution" in joined, "exercise/solution blocks did not render"
    assert BOOK_ONLY_TEXT not in joined, "text meant for the static book only is shown in Jupyter"
    # the note is in the page, just not displayed (proves the text matched is the right one)
    present = driver.execute_script(
        "return Array.from(document.querySelectorAll('.jp-MarkdownCell *'))"
        ".some(e => e.children.length === 0 && (e.textContent || '').includes(arguments[0]));", BOOK_ONLY_TEXT)
    assert present, "chapter 05's book-only note is missing from the notebook"


def test_book_only_note_is_shown_in_the_built_book(chromium, book_url, book_html_dir):
    page = "notebooks/05-interactive-tuning.html"
    bs.load_page(chromium, book_url + page, book_url)
    shown = chromium.execute_script(
        "return Array.from(document.querySelectorAll('.ehdob-book-only'))"
        ".filter(e => e.offsetParent !== null).map(e => e.innerText);")
    assert any(BOOK_ONLY_TEXT in t for t in shown), f"book-only note not displayed in the book: {shown}"
