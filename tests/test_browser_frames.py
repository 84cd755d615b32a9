"""The kernel-free interactive figure of ehdob_core.frames, in a real (headless) browser.

Uses the browser harness of tests/conftest.py and tests/browser_support.py
(Debian chromium + chromedriver via selenium; skips with instructions when
they are missing, fails instead when CI is set).

* A page generated here from :func:`ehdob_core.frames.compute_frames` (small
  grid), served on 127.0.0.1: every slider moved with the keyboard changes the
  displayed image, the settings label and the metrics text, to exactly the
  precomputed frame of the new grid point.
(The built book's chapter page is covered by tests/test_offline.py, which moves
every kernel-free slider of every page.)
"""
from __future__ import annotations

import json

import pytest

import browser_support as bs
from ehdob_core import frames as F

pytestmark = pytest.mark.browser

GRID = {"tau": (0.006, 0.015, 0.03), "q": (0.25, 1.0), "k_preset": ("paper", "poles-30")}

_STATE_JS = """
const root = arguments[0];
return {
  src: root.querySelector('img.ehdob-frame-img').getAttribute('src'),
  label: root.querySelector('.ehdob-frame-label').textContent,
  metrics: root.querySelector('.ehdob-frame-metrics').textContent,
  index: root.getAttribute('data-ehdob-frame-index'),
  values: Array.from(root.querySelectorAll('input[type=range]')).map(s => s.value),
};
"""


@pytest.fixture(scope="module")
def frameset():
    return F.compute_frames(GRID)


def _press(driver, slider, key):
    driver.execute_script("arguments[0].scrollIntoView({block: 'center'});", slider)
    driver.execute_script("arguments[0].focus();", slider)
    slider.send_keys(key)


def _check_every_slider(driver, container, expected=None):
    """Move each slider one step with the keyboard; the frame, label and metrics must follow."""
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys

    sliders = container.find_elements(By.CSS_SELECTOR, 'input[type="range"]')
    assert sliders, "no sliders in the interactive figure"
    for a, slider in enumerate(sliders):
        before = driver.execute_script(_STATE_JS, container)
        hi = int(slider.get_attribute("max"))
        key = Keys.ARROW_LEFT if int(before["values"][a]) >= hi else Keys.ARROW_RIGHT
        _press(driver, slider, key)
        after = driver.execute_script(_STATE_JS, container)
        assert after["values"][a] != before["values"][a], f"slider {a} did not move"
        assert after["src"] != before["src"], f"slider {a}: the displayed image did not change"
        assert after["label"] != before["label"], f"slider {a}: the settings label did not change"
        assert after["metrics"] != before["metrics"], f"slider {a}: the metrics text did not change"
        if expected is not None:
            idx = int(after["index"])
            shape = expected["shape"]
            flat = 0
            for n, v in zip(shape, after["values"]):
                flat = flat * n + int(v)
            assert idx == flat
            assert after["label"] == expected["frames"][idx]["label"]
            assert after["metrics"] == expected["frames"][idx]["text"]
            assert after["src"] == expected["srcs"][idx]


def test_generated_frames_page_reacts_to_sliders(chromium, tmp_path, frameset, slider_frame_check):
    snippet = frameset.html()
    page = ('<!doctype html><html><head><meta charset="utf-8"><link rel="icon" href="data:,">'
            f"<title>frames</title></head><body>{snippet}</body></html>")
    (tmp_path / "frames.html").write_text(page, encoding="utf8")
    payload = json.loads(snippet.split('class="ehdob-kf-data">', 1)[1].split("</script>", 1)[0])
    expected = dict(shape=payload["shape"], frames=frameset.data(),
                    srcs=[payload["sources"][f["s"]] for f in payload["frames"]])
    with bs.serve_directory(tmp_path) as url:
        rep = bs.load_page(chromium, url + "frames.html", url)
        assert not rep.console_errors, rep.console_errors
        assert not rep.failed_requests and not rep.foreign_requests, rep
        assert not rep.broken_images, rep.broken_images
        (container,) = bs.find_frame_sliders(chromium)
        slider_frame_check(chromium, container)          # the book harness' own check (first slider)
        _check_every_slider(chromium, container, expected)
