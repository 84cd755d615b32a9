"""The chapters' live sliders in a real Jupyter server, driven like an instructor drives them.

A Jupyter server (JupyterLab 4 and Notebook 7 from this venv; random port,
token, ``--allow-root``, ``--no-browser``, every Jupyter directory private to
the test) serves copies of the real chapter notebooks 02, 03 and 05.  Headless
Debian chromium (the browser of ``tests/browser_support.py``) opens each one —
chapters 02 and 05 in Notebook 7, chapter 03 in JupyterLab — runs all cells,
then moves every slider of each explorer with the keyboard (arrow keys on the
focused handle) and with the mouse (three drags of the handle), and the dashboard's k
drop-down with both; after every move the slider's value and the figure's
pixels must have changed, and no cell may have raised.  Finally Jupyter saves
the notebook, as after a class: the file must be the committed notebook, byte
for byte (no outputs, no precomputed frames), and so must its git-filtered form.

The browser time from the key press / mouse release to the new image (the
``src`` of the figure's ``<img>`` changing, or a new ``<img>`` in the cell) is
recorded and written to ``tests/artifacts/jupyter_live.json`` with its
medians; nothing about time is asserted.

Environment: ``EHDOB_LIVE_NOTEBOOKS`` (a folder of chapter notebooks to use
instead of ``notebooks/``, e.g. edited copies), ``EHDOB_LIVE_FRONTEND``
(``lab`` or ``notebook``: open every chapter in that front end),
``EHDOB_LIVE_KEEP`` (keep the server's log in ``tests/artifacts``),
``EHDOB_LIVE_WINDOWING`` (the notebook's ``windowingMode``; default ``none``,
every cell in the DOM, which the test needs to find the explorers in
JupyterLab; Jupyter's own default is ``contentVisibility``).

Each latency is split: when the widget's message left for the kernel
(``*_sent``), the kernel's own update time (``*_kernel``, from the readout's
``data-update-ms``) and the page's main-thread long tasks between the input
and the new image (``*_busy``).  Every mouse drag is traced (tests/timeline_trace.py):
the largest style recalculation after the release (``mouse_restyled``, elements) must
stay below a tenth of the page's elements -- the end of a noUiSlider drag once
restyled the whole page (:data:`ehdob_core.sliders.CURSOR_JS`).
"""
from __future__ import annotations

import hashlib
import json
import os
import secrets
import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from dataclasses import dataclass
from pathlib import Path

import pytest

import browser_support as bs
import timeline_trace

pytestmark = [pytest.mark.browser, pytest.mark.slow]

ROOT = Path(__file__).resolve().parent.parent
NOTEBOOKS = Path(os.environ.get("EHDOB_LIVE_NOTEBOOKS", ROOT / "notebooks"))
#: chapter → front end that opens it (both front ends are exercised; Notebook 7 is the one
#: whose command mode used to take the arrow keys)
CHAPTERS = {
    "02-disturbance-observer": "notebook",
    "03-global-sliding-mode": "lab",
    "05-interactive-tuning": "notebook",
}
if os.environ.get("EHDOB_LIVE_FRONTEND") in ("lab", "notebook"):      # one front end for all
    CHAPTERS = dict.fromkeys(CHAPTERS, os.environ["EHDOB_LIVE_FRONTEND"])
RUN_ALL_TIMEOUT = 300.0
UPDATE_TIMEOUT = 30.0
KEY_PRESSES = 2          # per slider, then the mouse drags
#: the mouse drags of each slider, as shares of the track (each away from the nearer end): their median is
#: reported; no drag lands where an earlier one did (a cached result would flatter the median)
MOUSE_DRAGS = (0.3, 0.17, 0.23)
#: a mouse release may restyle at most this share of the page's elements (the slider, the
#: readout, the new image: a few dozen; the whole page was restyled before CURSOR_JS)
RESTYLE_SHARE = 0.1
TIMINGS: dict = {}


# =============================================================================== server
@dataclass
class Server:
    url: str
    token: str
    root: Path
    log: Path

    def page(self, name: str, frontend: str) -> str:
        path = f"notebooks/{name}.ipynb" if frontend == "notebook" else f"lab/tree/{name}.ipynb"
        return f"{self.url}{path}?token={self.token}"


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _shutdown_kernels(url: str, token: str) -> None:
    """Ask the server to stop its kernels (then the server itself stops at once)."""
    try:
        kernels = json.load(urllib.request.urlopen(f"{url}api/kernels?token={token}", timeout=5))
        for k in kernels:
            req = urllib.request.Request(f"{url}api/kernels/{k['id']}?token={token}", method="DELETE")
            urllib.request.urlopen(req, timeout=10)
    except OSError:
        pass


def _settings(settings_dir: Path) -> None:
    """Lab/Notebook settings of the test: every cell in the DOM (unless EHDOB_LIVE_WINDOWING), no news pop-up."""
    for rel, data in {
        "@jupyterlab/notebook-extension/tracker.jupyterlab-settings": {"windowingMode": os.environ.get("EHDOB_LIVE_WINDOWING", "none")},
        "@jupyterlab/apputils-extension/notification.jupyterlab-settings": {"fetchNews": "false",
                                                                            "checkForUpdates": False},
    }.items():
        f = settings_dir / rel
        f.parent.mkdir(parents=True, exist_ok=True)
        f.write_text(json.dumps(data))


@pytest.fixture(scope="module")
def jupyter_server(tmp_path_factory, chromium):
    """A Jupyter server over copies of chapters 02, 03, 05 (module scope; stopped afterwards)."""
    base = tmp_path_factory.mktemp("jupyter-live")
    root = base / "root"
    root.mkdir()
    for name in CHAPTERS:
        src = NOTEBOOKS / f"{name}.ipynb"
        assert src.is_file(), f"{src} is missing"
        shutil.copy(src, root / src.name)
    home = base / "home"
    env = dict(os.environ, JUPYTER_CONFIG_DIR=str(home / "config"), JUPYTER_DATA_DIR=str(home / "data"),
               JUPYTER_RUNTIME_DIR=str(home / "runtime"), JUPYTERLAB_SETTINGS_DIR=str(home / "lab-settings"),
               JUPYTERLAB_WORKSPACES_DIR=str(home / "workspaces"), IPYTHONDIR=str(home / "ipython"),
               MPLCONFIGDIR=str(home / "mpl"), JUPYTER_PLATFORM_DIRS="1",
               EHDOB_CHAPTERS_DIR=str(root))          # the pre-save hook's chapters are these copies
    env.pop("MPLBACKEND", None)
    env.pop("EHDOB_KEEP_OUTPUTS", None)
    _settings(home / "lab-settings")
    port, token = _free_port(), secrets.token_hex(16)
    log = base / "server.log"
    cmd = [sys.executable, "-m", "jupyterlab", "--no-browser", "--allow-root", "--ip=127.0.0.1", f"--port={port}",
           "--ServerApp.port_retries=0", f"--IdentityProvider.token={token}", f"--ServerApp.root_dir={root}",
           "--LabApp.expose_app_in_browser=True", "--JupyterNotebookApp.expose_app_in_browser=True",
           "--ServerApp.disable_check_xsrf=False"]
    with open(log, "w") as fh:
        proc = subprocess.Popen(cmd, cwd=root, env=env, stdout=fh, stderr=subprocess.STDOUT)
    url = f"http://127.0.0.1:{port}/"
    try:
        deadline = time.monotonic() + 90
        while True:
            try:
                urllib.request.urlopen(f"{url}api/status?token={token}", timeout=2)
                break
            except OSError:
                if proc.poll() is not None or time.monotonic() > deadline:
                    pytest.fail(f"the Jupyter server did not start:\n{log.read_text()[-3000:]}", pytrace=False)
                time.sleep(0.3)
        yield Server(url=url, token=token, root=root, log=log)
    finally:
        _shutdown_kernels(url, token)
        proc.terminate()
        try:
            proc.wait(timeout=15)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(timeout=10)
        if os.environ.get("EHDOB_LIVE_KEEP"):
            bs.ARTIFACTS.mkdir(parents=True, exist_ok=True)
            shutil.copy(log, bs.ARTIFACTS / "jupyter_live_server.log")


# =============================================================================== page helpers
# the notebook panel of a chapter, found by path (the shell's "current widget" follows the
# keyboard focus, which a headless tab does not always have)
_PANEL = """
const a = window.jupyterapp;
let w = null;
if (a && a.shell) for (const x of a.shell.widgets('main'))
  if (x.context && x.context.path && x.context.path.endsWith(arguments[0] + '.ipynb')) { w = x; break; }
"""

_APP_READY = _PANEL + """
const k = w && w.sessionContext && w.sessionContext.session && w.sessionContext.session.kernel;
return k ? k.status : null;
"""

_RUN_ALL = _PANEL + """
a.shell.activateById(w.id);
w.content.activate();
return a.commands.execute('notebook:run-all-cells');
"""

_MODEL = _PANEL + """
const nb = w.context.model.toJSON();
const code = nb.cells.filter(c => c.cell_type === 'code');
const errors = [];
code.forEach((c, i) => (c.outputs || []).forEach(o => {
  if (o.output_type === 'error') errors.push(`cell ${i}: ${o.ename}: ${String(o.evalue).slice(0, 300)}`);
}));
return {status: w.sessionContext.session.kernel.status, n: code.length,
        done: code.filter(c => c.execution_count !== null).length, errors: errors};
"""

# timing probes: the moment of the key press / mouse release / drop-down change, and every
# later change of an <img> in the watched cell (a new src, or a new <img> element)
_PROBE = """
if (!window.__ehdobT) {
  const T = window.__ehdobT = {t0: null, sent: null, changes: [], cell: null, obs: null, down: false, dragSends: 0,
                               busy: []};
  // the browser's main thread busy (tasks over 50 ms) after the input: time the page, not the kernel, takes
  try {
    new PerformanceObserver(list => { for (const e of list.getEntries()) T.busy.push([e.startTime, e.duration]); })
      .observe({type: 'longtask', buffered: false});
  } catch (err) { /* no long-task timing in this browser */ }
  // comm messages sent while the mouse button is down (a slider that updates while dragging would send them)
  window.addEventListener('pointerdown', e => { if (T.cell && T.cell.contains(e.target)) { T.down = true; T.dragSends = 0; } }, true);
  window.addEventListener('pointerup', () => { T.down = false; }, false);
  const mark = e => { if (T.cell && T.cell.contains(e.target)) { T.t0 = performance.now(); T.sent = null; T.changes = []; } };
  // the moment the widget's message leaves for the kernel (the first comm message after the input)
  const send = WebSocket.prototype.send, dec = new TextDecoder();
  WebSocket.prototype.send = function (data) {
    if (T.t0 !== null && T.sent === null) {
      const txt = typeof data === 'string' ? data : dec.decode(data instanceof ArrayBuffer ? new Uint8Array(data) :
                  new Uint8Array(data.buffer || new ArrayBuffer(0)));
      if (txt.includes('comm_msg')) T.sent = performance.now();
    }
    if (T.down) {
      const txt = typeof data === 'string' ? data : dec.decode(data instanceof ArrayBuffer ? new Uint8Array(data) :
                  new Uint8Array(data.buffer || new ArrayBuffer(0)));
      if (txt.includes('comm_msg')) T.dragSends += 1;
    }
    return send.apply(this, arguments);
  };
  window.addEventListener('keydown', mark, true);
  window.addEventListener('pointerup', mark, true);
  window.addEventListener('mouseup', mark, true);
  T.watch = cell => {
    if (T.obs) T.obs.disconnect();
    T.cell = cell; T.t0 = null; T.changes = [];
    T.obs = new MutationObserver(muts => {
      const now = performance.now();
      for (const m of muts) {
        if (m.type === 'attributes' && m.target.tagName === 'IMG') { T.changes.push(now); return; }
        if (m.type === 'childList') for (const n of m.addedNodes)
          if (n.nodeType === 1 && (n.tagName === 'IMG' || n.querySelector('img'))) { T.changes.push(now); return; }
      }
    });
    T.obs.observe(cell, {subtree: true, childList: true, attributes: true, attributeFilter: ['src']});
  };
}
window.__ehdobT.watch(arguments[0]);
"""

_LATENCY = """
const T = window.__ehdobT;
if (T.t0 === null) return null;
const after = T.changes.filter(t => t >= T.t0);
if (!after.length) return null;
const busy = T.busy.filter(b => b[0] + b[1] > T.t0 && b[0] < after[0])
                   .reduce((s, b) => s + Math.min(b[0] + b[1], after[0]) - Math.max(b[0], T.t0), 0);
return [after[0] - T.t0, T.sent === null ? null : T.sent - T.t0, T.dragSends, busy];
"""

# the cells holding live controls next to a figure
_CONTROL_CELLS = """
return Array.from(document.querySelectorAll('.jp-CodeCell')).filter(c =>
  c.querySelector('.jp-OutputArea .widget-slider') && c.querySelector('.jp-OutputArea img'));
"""


def _open(driver, server: Server, name: str, frontend: str) -> None:
    """Load the notebook in the current tab and wait for its kernel."""
    driver.get(server.page(name, frontend))
    deadline = time.monotonic() + 90
    while driver.execute_script(_APP_READY, name) != "idle":
        if time.monotonic() > deadline:
            bs.ARTIFACTS.mkdir(parents=True, exist_ok=True)
            driver.save_screenshot(str(bs.ARTIFACTS / f"jupyter_live_{name}_{frontend}.png"))
            pytest.fail(f"{name}: the kernel did not become idle in {frontend} within 90 s (status "
                        f"{driver.execute_script(_APP_READY, name)!r}; screenshot in tests/artifacts)", pytrace=False)
        time.sleep(0.3)


def _wait_run_all(driver, name: str, frontend: str, t0: float) -> float:
    """Wait until every code cell has run (no error); returns the time since ``t0`` (s)."""
    deadline = t0 + RUN_ALL_TIMEOUT
    while True:
        m = driver.execute_script(_MODEL, name)
        if m["errors"]:
            pytest.fail(f"{name} raised in {frontend}: " + "; ".join(m["errors"]), pytrace=False)
        if m["status"] == "idle" and m["done"] == m["n"]:
            return time.monotonic() - t0
        if time.monotonic() > deadline:
            pytest.fail(f"{name}: {m['done']} of {m['n']} cells ran in {RUN_ALL_TIMEOUT:.0f} s", pytrace=False)
        time.sleep(0.5)


def _figure(cell):
    """The cell's figure: its largest visible <img>."""
    from selenium.webdriver.common.by import By

    imgs = [i for i in cell.find_elements(By.CSS_SELECTOR, ".jp-OutputArea img") if i.is_displayed()]
    assert imgs, "no figure in the explorer's cell"
    return max(imgs, key=lambda i: i.size["width"] * i.size["height"])


def _pixels(driver, cell) -> str:
    img = _figure(cell)
    driver.execute_script("arguments[0].scrollIntoView({block: 'center'});", img)
    return hashlib.sha256(img.screenshot_as_png).hexdigest()


def _wait_new_figure(driver, cell, before: str, what: str) -> dict:
    """Wait until the figure's pixels differ from ``before``; return the update's timings (ms).

    ``""``: input to new image (the latency); ``"_sent"``: input to the widget's
    message leaving for the kernel; ``"_kernel"``: the kernel's own update
    (recompute + redraw + PNG, from the readout's ``data-update-ms``);
    ``"_busy"``: the page's long tasks between input and image;
    ``"_drag_sends"``: messages sent while the mouse button was down.
    """
    deadline = time.monotonic() + UPDATE_TIMEOUT
    while True:
        lat = driver.execute_script(_LATENCY)
        if lat is not None:
            try:
                if _pixels(driver, cell) != before:
                    kernel = driver.execute_script(
                        "const e = arguments[0].querySelector('[data-update-ms]');"
                        "return e ? parseFloat(e.getAttribute('data-update-ms')) : null;", cell)
                    return {"": lat[0], "_sent": lat[1], "_kernel": kernel, "_busy": lat[3], "_drag_sends": lat[2]}
            except Exception:                      # the old <img> was replaced while we looked
                pass
        if time.monotonic() > deadline:
            pytest.fail(f"{what}: the figure did not change within {UPDATE_TIMEOUT:.0f} s", pytrace=False)
        time.sleep(0.05)


def _note(record: dict, label: str, kind: str, timings: dict, parts=("", "_sent", "_kernel", "_busy")) -> None:
    """Append one update's timings (:func:`_wait_new_figure`) under ``record[label][kind + part]``."""
    for part in parts:
        record.setdefault(label, {}).setdefault(kind + part, []).append(timings[part])


_IDLE = """
const done = arguments[arguments.length - 1];
requestAnimationFrame(() => requestAnimationFrame(() =>
  (window.requestIdleCallback || setTimeout)(() => done(true), {timeout: 2000})));
"""


def _settle(driver) -> None:
    """Wait until the page has rendered the last scroll and is idle, as a reader's page is before a drag.

    A scroll just before the input makes the notebook render the cells that came
    into view (Notebook 7 and JupyterLab window their cells); that work would
    otherwise be timed as the slider's latency.
    """
    driver.execute_async_script(_IDLE)


def _label(widget) -> str:
    from selenium.webdriver.common.by import By

    labs = widget.find_elements(By.CSS_SELECTOR, ".widget-label")
    return labs[0].text.strip() if labs else "?"


def _move_slider(driver, cell, slider, name: str, record: dict) -> None:
    """Keyboard (arrow presses) and mouse (drags of the handle, MOUSE_DRAGS): value and figure must change."""
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys

    handle = slider.find_element(By.CSS_SELECTOR, ".noUi-handle")
    label = _label(slider)

    readout = slider.find_elements(By.CSS_SELECTOR, ".widget-readout")

    def value():
        # the readout is the slider's value as formatted by the widget (aria-valuenow is rounded
        # to the step's first digit by ipywidgets: 0.55 reads "0.6")
        return (readout[0].text if readout else "") + "|" + (handle.get_attribute("aria-valuenow") or "")

    for i in range(KEY_PRESSES):
        driver.execute_script("arguments[0].scrollIntoView({block: 'center'}); arguments[0].focus();", handle)
        at_max = float(handle.get_attribute("aria-valuenow")) >= float(handle.get_attribute("aria-valuemax"))
        before_v, before_px = value(), _pixels(driver, cell)
        driver.execute_script("arguments[0].focus();", handle)
        driver.switch_to.active_element.send_keys(Keys.ARROW_LEFT if at_max else Keys.ARROW_RIGHT)
        what = f"{name}, slider {label!r}, arrow key {i + 1}"
        timings = _wait_new_figure(driver, cell, before_px, what)
        assert value() != before_v, f"{what}: the slider's value did not move ({before_v})"
        assert driver.execute_script("return document.activeElement === arguments[0];", handle), \
            f"{what}: the key moved the focus away from the slider"
        _note(record, label, "keyboard", timings)
    track = slider.find_element(By.CSS_SELECTOR, ".noUi-target")
    width = track.size["width"]
    for i, share in enumerate(MOUSE_DRAGS):
        frac = float(handle.get_attribute("aria-valuenow")) - float(handle.get_attribute("aria-valuemin"))
        frac /= max(1e-12, float(handle.get_attribute("aria-valuemax")) - float(handle.get_attribute("aria-valuemin")))
        dx = int(-share * width) if frac > 0.5 else int(share * width)
        before_v, before_px = value(), _pixels(driver, cell)
        driver.execute_script("arguments[0].scrollIntoView({block: 'center'});", handle)
        _settle(driver)
        n_elements = driver.execute_script("return document.getElementsByTagName('*').length;")
        with timeline_trace.Trace(driver) as trace:
            ActionChains(driver).click_and_hold(handle).move_by_offset(dx // 2, 0).move_by_offset(dx - dx // 2, 0) \
                .release().perform()
            what = f"{name}, slider {label!r}, mouse drag {i + 1}"
            timings = _wait_new_figure(driver, cell, before_px, what)
        after_up = trace.summary("mouseup")
        timings["_restyled"] = after_up["restyled"]
        # the end of a drag restyles the slider and the figure, not the page: noUiSlider's body cursor
        # reset restyled every element (8,202 in chapter 02) until ehdob_core.sliders.CURSOR_JS
        assert after_up["restyled"] < RESTYLE_SHARE * n_elements, (
            f"{what}: the mouse release restyled {after_up['restyled']} of the page's {n_elements} elements "
            f"({after_up['restyle_ms']} ms); most frequent reasons: {after_up['invalidations']}")
        assert value() != before_v, f"{what}: the slider's value did not move ({before_v})"
        _note(record, label, "mouse", timings, parts=("", "_sent", "_kernel", "_busy", "_drag_sends", "_restyled"))


def _move_dropdown(driver, cell, dropdown, name: str, record: dict) -> None:
    """The dashboard's k presets: ArrowDown on the focused drop-down, then a mouse selection."""
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys
    from selenium.webdriver.support.ui import Select

    select = dropdown.find_element(By.TAG_NAME, "select")
    label = _label(dropdown)
    sel = Select(select)
    before_v, before_px = select.get_attribute("value"), _pixels(driver, cell)
    driver.execute_script("arguments[0].scrollIntoView({block: 'center'}); arguments[0].focus();", select)
    driver.switch_to.active_element.send_keys(Keys.ARROW_DOWN)
    what = f"{name}, drop-down {label!r}, arrow key"
    timings = _wait_new_figure(driver, cell, before_px, what)
    assert select.get_attribute("value") != before_v, f"{what}: the selection did not move"
    _note(record, label, "keyboard", timings)
    before_v, before_px = select.get_attribute("value"), _pixels(driver, cell)
    target = next(i for i, o in enumerate(sel.options) if o.get_attribute("value") != before_v
                  and "unsafe" not in o.text)
    sel.select_by_index(target)                   # selenium clicks the option
    what = f"{name}, drop-down {label!r}, mouse"
    timings = _wait_new_figure(driver, cell, before_px, what)
    assert select.get_attribute("value") != before_v, f"{what}: the selection did not move"
    _note(record, label, "mouse", timings)


def _visible(elements):
    return [e for e in elements if e.is_displayed()]


def _enabled(slider) -> bool:
    from selenium.webdriver.common.by import By

    return not slider.find_elements(By.CSS_SELECTOR, ".noUi-target[disabled]")


# =============================================================================== the test
@pytest.mark.parametrize("name", list(CHAPTERS))
def test_live_sliders_respond_to_keyboard_and_mouse(chromium, jupyter_server, name):

    driver, frontend = chromium, CHAPTERS[name]
    try:
        _drive_chapter(driver, jupyter_server, name, frontend)
    finally:
        _shutdown_kernels(jupyter_server.url, jupyter_server.token)     # the next chapter gets the CPU


def _drive_chapter(driver, jupyter_server, name, frontend):
    from selenium.webdriver.common.by import By

    _open(driver, jupyter_server, name, frontend)
    t0 = time.monotonic()
    driver.execute_script(_RUN_ALL, name)
    t_run = _wait_run_all(driver, name, frontend, t0)
    cells = driver.execute_script(_CONTROL_CELLS)
    assert cells, f"{name}: no cell with a slider next to a figure after Run All"
    record: dict = {}
    for cell in cells:
        driver.execute_script(_PROBE, cell)
        sliders = [s for s in _visible(cell.find_elements(By.CSS_SELECTOR, ".widget-slider")) if _enabled(s)]
        assert sliders, f"{name}: the explorer shows no usable slider"
        for s in sliders:
            _move_slider(driver, cell, s, name, record)
        # the tuning dashboard: its k presets, and the τ slider on the "DOB" tab
        for dd in _visible(cell.find_elements(By.CSS_SELECTOR, ".widget-dropdown")):
            if _label(dd) == "k":
                _move_dropdown(driver, cell, dd, name, record)
        tabs = [t for t in cell.find_elements(By.CSS_SELECTOR, ".lm-TabBar-tab") if t.text.strip() == "DOB"]
        if tabs:
            tabs[0].click()
            time.sleep(0.3)
            for s in _visible(cell.find_elements(By.CSS_SELECTOR, ".widget-slider")):
                if s not in sliders and _enabled(s):
                    _move_slider(driver, cell, s, name, record)
    errors = driver.execute_script(_MODEL, name)["errors"]
    assert not errors, f"{name}: a slider callback raised: {errors}"
    _record(name, frontend, t_run, record)
    _check_saved_notebook(driver, jupyter_server, name)


_SAVE = _PANEL + """
a.shell.activateById(w.id);
return a.commands.execute('docmanager:save');
"""


def _check_saved_notebook(driver, server: Server, name: str) -> None:
    """Saved by Jupyter after the class, the chapter is byte for byte the committed notebook.

    Two guards: the venv's Jupyter saves chapters without outputs (the pre-save
    hook of scripts/jupyter_server_config.py), and git's filter
    (scripts/nbstripout_filter) would strip a notebook saved by any other Jupyter.
    """
    driver.execute_script(_SAVE, name)
    deadline = time.monotonic() + 30
    while driver.execute_script(_PANEL + "return w.context.model.dirty;", name):
        if time.monotonic() > deadline:
            pytest.fail(f"{name}: Jupyter did not save the notebook", pytrace=False)
        time.sleep(0.2)
    committed = (NOTEBOOKS / f"{name}.ipynb").read_bytes()
    saved = (server.root / f"{name}.ipynb").read_bytes()
    env = dict(os.environ, EHDOB_VENV=sys.prefix)
    res = subprocess.run(["sh", str(ROOT / "scripts" / "nbstripout_filter")], input=saved, capture_output=True,
                         cwd=ROOT, env=env, check=True)
    assert res.stdout == committed, f"{name}: the saved notebook does not strip back to the committed one"
    frames = "data-ehdob-frames" in saved.decode("utf8")
    assert saved == committed, (
        f"{name}: saved after the class, the file is {len(saved) / 1e3:.0f} kB instead of "
        f"{len(committed) / 1e3:.0f} kB{' (with the precomputed frames)' if frames else ''}: the venv's Jupyter "
        "does not strip chapter outputs on save (run `bash scripts/setup_env.sh`)")


def _median(xs):
    xs = sorted(x for x in xs if x is not None)
    if not xs:
        return None
    n = len(xs)
    return xs[n // 2] if n % 2 else 0.5 * (xs[n // 2 - 1] + xs[n // 2])


def _summary(kind, kinds) -> str:
    """'mouse median 140 ms (n=1, message sent after 1 ms, kernel 60 ms)'."""
    parts = [f"n={len(kinds[kind])}"]
    for suffix, what, unit in (("_sent", "message sent after", "ms"), ("_kernel", "kernel", "ms"),
                               ("_busy", "page busy", "ms"), ("_restyled", "restyled", "elements")):
        m = _median(kinds.get(kind + suffix, []))
        if m is not None:
            parts.append(f"{what} {m:.0f} {unit}")
    return f"{kind} median {_median(kinds[kind]):.0f} ms ({', '.join(parts)})"


def _record(name, frontend, t_run, record):
    entry = dict(frontend=frontend, run_all_s=round(t_run, 1), load=os.getloadavg(), controls={})
    lines = [f"{name} ({frontend}): Run All {t_run:.1f} s"]
    for label, kinds in record.items():
        # "<kind>_sent": from the input to the widget's message leaving for the kernel (the rest of the
        # latency is the kernel's update, the reply and the browser showing the new image)
        entry["controls"][label] = {k: dict(ms=[None if x is None else round(x, 1) for x in v],
                                            median_ms=None if _median(v) is None else round(_median(v), 1))
                                    for k, v in kinds.items()}
        lines.append("  " + label + ": " + ", ".join(_summary(k, kinds) for k in kinds
                                                      if not k.endswith(("_sent", "_sends", "_kernel", "_busy", "_restyled"))))
    TIMINGS[name] = entry
    bs.ARTIFACTS.mkdir(parents=True, exist_ok=True)
    out = bs.ARTIFACTS / "jupyter_live.json"
    old = json.loads(out.read_text()) if out.is_file() else {}
    old.update(TIMINGS)
    out.write_text(json.dumps(old, indent=1, ensure_ascii=False))
    print("\n".join(lines))
