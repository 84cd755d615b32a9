"""Precomputed frames for the kernel-free interactive figure (ehdob_core.frames).

The frames must be what the simulator gives at their grid points, and the HTML
snippet must be self-contained (inline PNGs, inline JavaScript) and light
enough for the page budget.
"""
from __future__ import annotations

import base64
import json
import re
from html.parser import HTMLParser

import numpy as np
import pytest

import ehdob_core as eh
from ehdob_core import PAPER, gsmc
from ehdob_core import frames as F
from ehdob_core.widgets import DASHBOARD_H, decimate_minmax, run_metrics

GRID = {"tau": (0.006, 0.03), "q": (0.5, 1.5), "k_preset": ("paper", "poles-30")}
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def fs():
    return F.compute_frames(GRID)


@pytest.fixture(scope="module")
def snippet(fs):
    return fs.html()


def _k(preset):
    if preset == "paper":
        return PAPER.k
    assert preset == "poles-30"
    return tuple(gsmc.place_gain(PAPER, (-30.0, -40.0, -50.0)))


@pytest.mark.parametrize("point", [dict(tau=0.006, q=1.5, k_preset="paper"),
                                   dict(tau=0.03, q=0.5, k_preset="poles-30")])
def test_frames_match_direct_simulation(fs, point):
    """At two grid points: the frame's metrics and traces = those of a direct simulate() call."""
    frame = fs.frame(**point)
    assert frame["ok"] and frame["settings"] == point
    res = eh.simulate("dob+gsmc", 2.0, h=DASHBOARD_H, tau=point["tau"], q=point["q"], k=_k(point["k_preset"]))
    m = frame["metrics"]
    assert m["rms_e"] == pytest.approx(res.rms(), rel=1e-9)
    assert m["max_e"] == pytest.approx(res.max_abs(), rel=1e-9)
    assert m["tv_v"] == pytest.approx(res.total_variation(signal="v"), rel=1e-9)
    assert m["switching_rate"] == pytest.approx(res.switching_rate(), rel=1e-9, abs=1e-12)
    assert m["max_d_tilde"] == pytest.approx(np.max(np.abs(res.d - res.d_hat)), rel=1e-9)
    for name in ("e", "v"):
        t_ref, x_ref = decimate_minmax(res.t, getattr(res, name), 1000)
        np.testing.assert_allclose(frame["arrays"][name][0], t_ref)
        np.testing.assert_allclose(frame["arrays"][name][1], x_ref, rtol=1e-9, atol=1e-12)
    # the comparison trace (PID+DOB at the same τ)
    cres = eh.simulate("pid+dob", 2.0, h=DASHBOARD_H, tau=point["tau"])
    assert frame["compare_metrics"]["rms_e"] == pytest.approx(cres.rms(), rel=1e-9)
    # the text shown under the figure carries these numbers
    assert f"{m['rms_e']:.3f}" in frame["text"] and f"{frame['compare_metrics']['rms_e']:.3f}" in frame["text"]


def test_frame_simulate_kwargs_is_the_direct_call(fs):
    point = dict(tau=0.03, q=1.5, k_preset="poles-30")
    kw = F.frame_simulate_kwargs(point)
    assert kw["params"].k == _k("poles-30") and kw["h"] == DASHBOARD_H
    assert fs.frame(**point)["metrics"] == pytest.approx(run_metrics(eh.simulate("dob+gsmc", **kw)))


def test_frame_data_is_json_and_complete(fs):
    data = fs.data()
    assert len(data) == 8 == int(np.prod(fs.shape))
    text = json.dumps(data)
    assert "png" not in json.loads(text)[0]
    # C order: the last axis (k) varies fastest
    assert [d["settings"]["k_preset"] for d in data[:2]] == ["paper", "poles-30"]
    assert fs.index_of(tau=0.03, q=0.5, k_preset="paper") == 4
    with pytest.raises(ValueError, match="not on the grid"):
        fs.index_of(tau=0.5, q=0.5, k_preset="paper")


class _Collect(HTMLParser):
    def __init__(self):
        super().__init__()
        self.tags = []
        self.scripts = []
        self._in_script = None

    def handle_starttag(self, tag, attrs):
        self.tags.append((tag, dict(attrs)))
        if tag == "script":
            self._in_script = dict(attrs)
            self.scripts.append([dict(attrs), ""])

    def handle_endtag(self, tag):
        if tag == "script":
            self._in_script = None

    def handle_data(self, data):
        if self._in_script is not None:
            self.scripts[-1][1] += data


def test_html_snippet_is_self_contained(fs, snippet):
    """One kernel-free block (ehdob_core.kernel_free): sliders with the live sliders' readouts, inline PNGs."""
    from ehdob_core import sliders

    p = _Collect()
    p.feed(snippet)
    containers = [a for t, a in p.tags if "data-ehdob-frames" in a]
    assert len(containers) == 1 and containers[0]["data-ehdob-frames"] == "8"
    assert "ehdob-kf" in containers[0]["class"]
    ranges = [a for t, a in p.tags if t == "input"]
    assert [a["type"] for a in ranges] == ["range"] * 3
    assert [int(a["max"]) for a in ranges] == [n - 1 for n in fs.shape]
    # the readout of the frame shown first is the live slider's ("30 ms", "0.5 V", "paper's k")
    i0 = fs.index_of(tau=0.03, q=0.5, k_preset="paper")
    assert [a["aria-valuetext"] for a in ranges] == [sliders.format_value("tau", 0.03),
                                                    sliders.format_value("q", 0.5), "paper's k"]
    imgs = [a for t, a in p.tags if t == "img"]
    assert len(imgs) == 1 and imgs[0]["src"].startswith("data:image/png;base64,")
    assert imgs[0]["alt"] == fs.frames[i0]["alt"] and "DOB+GSMC" in imgs[0]["alt"]
    # one PNG per distinct frame in the JSON block, each a valid PNG
    (data_attrs, blob), (js_attrs, js) = p.scripts
    assert data_attrs["type"] == "application/json" and "type" not in js_attrs
    payload = json.loads(blob)
    assert payload["shape"] == list(fs.shape) and len(payload["frames"]) == 8
    for src in payload["sources"]:
        assert base64.b64decode(src.split(",", 1)[1]).startswith(PNG_SIGNATURE)
    assert len({fr["s"] for fr in payload["frames"]}) == 8          # every frame differs
    # the frame shown without JavaScript is the one nearest the paper's τ, its q and k
    assert imgs[0]["src"] == payload["sources"][payload["frames"][i0]["s"]]
    assert [fr["alt"] for fr in payload["frames"]] == [f["alt"] for f in fs.frames]
    # no external resource, no CDN: nothing is loaded from a URL
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:)?//""", snippet)
    assert "http://" not in js and "https://" not in js and "import(" not in js
    assert "</script" not in blob.lower()


def test_actuator_warning_is_an_amber_line_under_the_frame(fs):
    """The paper's k kicks v to 17 V at t = 0: beyond ±v_max, so the frame says so in amber, in text and alt."""
    paper, fast = fs.frame(tau=0.03, q=0.5, k_preset="paper"), fs.frame(tau=0.03, q=0.5, k_preset="poles-30")
    assert paper["metrics"]["max_v"] > PAPER.v_max and paper["warnings"]
    assert paper["html"].count("ehdob-frame-warning") == len(paper["warnings"]) and "#d97706" in paper["html"]
    assert "beyond the actuator range" in paper["alt"]
    # the text under the image (its textContent) is the frame's text
    assert re.sub(r"<[^>]+>", "", paper["html"]).replace("&#x27;", "'") == paper["text"]
    assert (fast["metrics"]["max_v"] > PAPER.v_max) == bool(fast["warnings"])


def test_default_grid_is_the_sliders_grid():
    from ehdob_core import sliders

    assert F.DEFAULT_GRID["tau"] == sliders.frame_values("tau", 5) and PAPER.tau in F.DEFAULT_GRID["tau"]
    assert F.DEFAULT_GRID["q"] == sliders.frame_values("q", 5) and PAPER.q in F.DEFAULT_GRID["q"]
    assert F.DEFAULT_GRID["k_preset"] == sliders.frame_values("k_preset")
    assert all(sliders.spec(n).position(v) is not None for n in ("tau", "k_preset") for v in F.DEFAULT_GRID[n])


def test_live_jupyter_gets_a_note_not_the_frames(fs, monkeypatch):
    monkeypatch.setenv("EHDOB_KERNEL_FREE", "never")            # as under a Jupyter server
    kf = fs.kernel_free_slider(initial={"tau": 0.03, "q": 0.5, "k_preset": "paper"})
    bundle = kf._repr_mimebundle_()
    assert "data-ehdob-frames" not in bundle["text/html"] and "dashboard" in bundle["text/html"]
    assert "image/png" not in bundle and len(bundle["text/html"]) < 500
    monkeypatch.setenv("EHDOB_KERNEL_FREE", "always")           # the book build
    bundle = fs._repr_mimebundle_()
    assert "data-ehdob-frames" in bundle["text/html"] and bundle["image/png"].startswith(PNG_SIGNATURE)


def test_page_weight_within_budget(fs, snippet):
    """The default grid (75 frames) extrapolated from this one stays under the 5 MB page budget."""
    per_frame = np.mean([len(base64.b64encode(f["png"])) for f in fs.frames])
    overhead = len(snippet) - sum(len(base64.b64encode(f["png"])) for f in fs.frames)
    n_default = int(np.prod([len(v) for v in F.DEFAULT_GRID.values()]))
    estimate = n_default * per_frame * 1.3 + overhead * n_default / 8      # 30 % margin on the images
    assert estimate < F.PAGE_BUDGET_BYTES * 0.8, f"estimated {estimate / 1e6:.2f} MB for {n_default} frames"


def test_unsafe_grid_point_is_a_message_frame():
    fs = F.compute_frames({"tau": (0.015,), "q": (0.5,), "k_preset": ("paper", "unstable")})
    good, bad = fs.frames
    assert good["ok"] and not bad["ok"]
    assert "Theorem 1" in bad["problems"][0] and "not shown" in bad["text"]
    assert bad["png"].startswith(PNG_SIGNATURE)       # a frame with the message, not a blown-up plot
    assert "not shown" in fs.html(initial={"tau": 0.015, "q": 0.5, "k_preset": "unstable"})


def test_render_false_has_no_images():
    fs = F.compute_frames({"tau": (0.015,), "q": (0.5,), "k_preset": ("paper",)}, render=False)
    assert fs.frames[0]["png"] is None and fs.frames[0]["ok"]
    with pytest.raises(ValueError, match="render=False"):
        fs.html()
