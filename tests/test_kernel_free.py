"""ehdob_core.kernel_free: the generic kernel-free slider block.

Structure and accessibility of the HTML (parsed, not substring-matched), the
escaping of every text that reaches the page, the frame order over a grid of
several axes, the size budget, the errors on bad grids, the live-Jupyter
placeholder, and one headless-chromium check from ``file://`` that every key
(arrows, Home/End, PageUp/PageDown) and the mouse swap the frame.
"""
from __future__ import annotations

import base64
import html.parser
import io
import json

import numpy as np
import pytest

from ehdob_core import kernel_free as kf


# --------------------------------------------------------------------------- helpers
class _Tree(html.parser.HTMLParser):
    """Flat list of (tag, attrs) and the text of every <script>."""

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.elements, self.scripts, self._in_script, self.text = [], [], None, []

    def handle_starttag(self, tag, attrs):
        self.elements.append((tag, dict(attrs)))
        if tag == "script":
            self._in_script = []

    def handle_endtag(self, tag):
        if tag == "script" and self._in_script is not None:
            self.scripts.append("".join(self._in_script))
            self._in_script = None

    def handle_data(self, data):
        if self._in_script is not None:
            self._in_script.append(data)
        else:
            self.text.append(data)

    def find(self, tag, **want):
        return [a for t, a in self.elements if t == tag and all(a.get(k.replace("_", "-")) == v for k, v in want.items())]


def parse(s: str) -> _Tree:
    t = _Tree()
    t.feed(s)
    t.close()
    return t


def payload(tree: _Tree) -> dict:
    data = [s for (tag, a), s in zip([e for e in tree.elements if e[0] == "script"], tree.scripts)
            if a.get("type") == "application/json"]
    assert len(data) == 1
    return json.loads(data[0])


def fake_image(tag: str) -> bytes:
    """Distinct 'image' bytes whose content says which grid point they belong to."""
    return b"\x89PNG\r\n\x1a\n" + tag.encode()


def grid2():
    tau = kf.Axis("tau", "filter time constant τ", (0.001, 0.01, 0.1), unit="ms", labels=("1", "10", "100"))
    q = kf.Axis("q", "switching gain q", (0.0, 0.5), unit="V")
    frames = [kf.Frame(fake_image(f"{i}-{j}"), alt=f"frame τ#{i} q#{j}", text=f"metrics {i},{j}")
              for i in range(3) for j in range(2)]
    return (tau, q), frames


def decode(uri: str) -> bytes:
    head, b64 = uri.split(",", 1)
    assert head == "data:image/png;base64"
    return base64.b64decode(b64)


# --------------------------------------------------------------------------- structure
def test_structure_and_accessibility():
    axes, frames = grid2()
    out = kf.slider_html(axes, frames, title="DOB", initial={"tau": 0.01, "q": 0.5})
    t = parse(out)
    roots = [a for tag, a in t.elements if "data-ehdob-frames" in a]
    assert len(roots) == 1 and roots[0]["data-ehdob-frames"] == "6"
    # initial frame: τ index 1, q index 1 -> C order 1*2+1 = 3
    assert roots[0]["data-ehdob-frame-index"] == "3"
    sliders = t.find("input", type="range")
    assert [s["data-axis"] for s in sliders] == ["0", "1"]
    assert [(s["min"], s["max"], s["value"]) for s in sliders] == [("0", "2", "1"), ("0", "1", "1")]
    assert [s["aria-valuetext"] for s in sliders] == ["10 ms", "0.5 V"]
    labels = {a["for"] for a in t.find("label")}
    assert labels == {s["id"] for s in sliders}           # every slider has its <label for=...>
    assert len(set(s["id"] for s in sliders)) == 2
    outputs = t.find("output")
    assert [o["for"] for o in outputs] == [s["id"] for s in sliders]
    live = [a for tag, a in t.elements if a.get("aria-live") == "polite"]
    assert len(live) == 1 and live[0]["role"] == "status"
    imgs = t.find("img")
    assert len(imgs) == 1 and imgs[0]["alt"] == "frame τ#1 q#1"
    assert decode(imgs[0]["src"]) == fake_image("1-1")
    text = "".join(t.text)
    assert "filter time constant τ (ms)" in text and "metrics 1,1" in text
    assert "filter time constant τ = 10 ms, switching gain q = 0.5 V" in text


def test_frames_in_c_order_and_identical_images_stored_once():
    tau = kf.Axis("tau", "τ", (1, 2, 3))
    q = kf.Axis("q", "q", (10, 20))
    # frames of q = 20 share one image whatever τ: stored once
    frames = [kf.Frame(fake_image(f"t{i}") if j == 0 else fake_image("same"), alt=f"{i}{j}")
              for i in range(3) for j in range(2)]
    p = payload(parse(kf.slider_html((tau, q), frames)))
    assert p["shape"] == [3, 2]
    assert len(p["sources"]) == 4
    for k, point in enumerate(kf.grid_points((tau, q))):
        i, j = tau.values.index(point["tau"]), q.values.index(point["q"])
        assert k == i * 2 + j
        assert p["frames"][k]["alt"] == f"{i}{j}"
        assert decode(p["sources"][p["frames"][k]["s"]]) == (fake_image(f"t{i}") if j == 0 else fake_image("same"))


def test_every_text_is_escaped_and_json_cannot_close_its_script():
    evil = '</script><script>alert(1)</script><!-- "&'
    ax = kf.Axis("a", f"label {evil}", (1, 2), unit='u"<', labels=(f"one{evil}", "two"))
    frames = [kf.Frame(fake_image("1"), alt=f"alt {evil}", text=f"text {evil}"),
              kf.Frame(fake_image("2"), alt="second", text="plain")]
    out = kf.slider_html([ax], frames, title=f"title {evil}", note=f"note {evil}")
    t = parse(out)
    # exactly our two scripts: the JSON data and the inline program
    assert [a.get("type") for tag, a in t.elements if tag == "script"] == ["application/json", None]
    assert out.count("<script") == 2 and out.count("</script>") == 2
    assert "<!--" not in out
    p = payload(t)                                    # the JSON still round-trips to the original strings
    assert p["frames"][0]["alt"] == f"alt {evil}" and p["frames"][0]["text"] == f"text {evil}"
    assert p["labels"][0][0] == f"one{evil}"
    assert t.find("img")[0]["alt"] == f"alt {evil}"   # attribute value survives escaping intact
    assert t.find("input", type="range")[0]["aria-valuetext"] == f'one{evil} u"<'
    text = "".join(t.text)
    for s in (f"title {evil}", f"text {evil}", f"note {evil}", f"label {evil}"):
        assert s in text


def test_trusted_html_per_frame_is_kept():
    ax = kf.Axis("a", "a", (1, 2))
    frames = [kf.Frame(fake_image(str(i)), alt=str(i), html=f"<b>frame {i}</b>") for i in (1, 2)]
    out = kf.slider_html([ax], frames)
    assert "<b>frame 1</b>" in out
    assert payload(parse(out))["frames"][1]["html"] == "<b>frame 2</b>"


def test_budget_error_names_the_size_and_the_remedy():
    rng = np.random.default_rng(0)
    ax = kf.Axis("a", "a", tuple(range(4)))
    # incompressible: 4 × 133 kB of base64 in the data, plus the first frame once more in <img src>
    frames = [kf.Frame(rng.bytes(100_000), alt=str(i)) for i in range(4)]
    with pytest.raises(kf.FrameBudgetExceeded, match=r"0\.6[67] MB, above its budget of 0\.30 MB") as ex:
        kf.slider_html([ax], frames, budget_bytes=300_000)
    assert isinstance(ex.value, ValueError) and "dpi" in str(ex.value)
    assert len(kf.slider_html([ax], frames, budget_bytes=None)) > 500_000
    assert len(kf.slider_html([ax], frames, budget_bytes=700_000)) > 660_000


@pytest.mark.parametrize("make, match", [
    (lambda: kf.slider_html([], []), "at least one Axis"),
    (lambda: kf.Axis("a", "a", ()), "at least one grid point"),
    (lambda: kf.Axis("a", "a", (1.0, 1.0)), "distinct"),
    (lambda: kf.Axis("a", "a", (1.0, float("nan"))), "finite"),
    (lambda: kf.Axis("a", "a", (1, 2), labels=("x",)), "one label per value"),
    (lambda: kf.Axis("a b", "a", (1,)), "identifier"),
    (lambda: kf.Axis("a", " ", (1,)), "label"),
    (lambda: kf.slider_html([kf.Axis("a", "a", (1, 2))], [kf.Frame(b"x", alt="x")]), "has 2 points but 1 frames"),
    (lambda: kf.slider_html([kf.Axis("a", "a", (1,)), kf.Axis("a", "b", (2,))], [kf.Frame(b"x", alt="x")]),
     "distinct"),
    (lambda: kf.slider_html([kf.Axis("a", "a", (1,))], [kf.Frame(b"x", alt="x")], initial={"a": 3}),
     "not on the grid"),
    (lambda: kf.slider_html([kf.Axis("a", "a", (1,))], [kf.Frame(b"x", alt="x")], initial={"b": 1}),
     "unknown axis"),
    (lambda: kf.slider_html([kf.Axis("a", "a", (1,))], [kf.Frame(b"x", alt="x")], budget_bytes=0),
     "budget_bytes"),
    (lambda: kf.Frame(b"x", alt=""), "alt"),
    (lambda: kf.Frame(b"x", alt="x", format="gif"), "format"),
    (lambda: kf.Frame(b"x", alt="x", text="t", html="h"), "not both"),
])
def test_bad_grids_raise_value_error(make, match):
    with pytest.raises(ValueError, match=match):
        make()


def test_wrong_types_raise_type_error():
    with pytest.raises(TypeError):
        kf.Frame("not bytes", alt="x")
    with pytest.raises(TypeError):
        kf.slider_html([kf.Axis("a", "a", (1,))], ["frame"])
    with pytest.raises(TypeError):
        kf.Axis("a", "a", "abc")


def test_initial_value_matches_floats_to_rounding():
    ax = kf.Axis("tau", "τ", (0.1 * 3, 0.5))
    assert ax.index(0.3) == 0          # 0.1*3 = 0.30000000000000004
    assert ax.index(np.float64(0.5)) == 1


def test_live_jupyter_shows_a_note_not_the_frames(monkeypatch, tmp_path):
    axes, frames = grid2()
    monkeypatch.delenv("EHDOB_KERNEL_FREE", raising=False)
    monkeypatch.delenv("JPY_SESSION_NAME", raising=False)
    block = kf.KernelFreeSlider(axes, frames)
    assert block._repr_html_() == block.html and "data-ehdob-frames" in block.html
    monkeypatch.setenv("JPY_SESSION_NAME", str(tmp_path / "02.ipynb"))   # what a Jupyter server sets
    note = block._repr_html_()
    assert "data-ehdob-frames" not in note and len(note) < 400
    monkeypatch.setenv("EHDOB_KERNEL_FREE", "always")
    assert block._repr_html_() == block.html


def test_render_grid_draws_every_point():
    from matplotlib.figure import Figure
    import PIL.Image

    fig = Figure(figsize=(2, 1.5), dpi=50)
    ax = fig.subplots()
    (line,) = ax.plot([0, 1], [0, 0])
    ax.set_ylim(-3, 3)
    axis = kf.Axis("slope", "slope", (-2, 0, 2))

    def draw(slope):
        line.set_data([0, 1], [0, slope])
        return {"alt": f"a line of slope {slope}", "text": f"slope {slope}"}

    frames = kf.render_grid([axis], fig, draw, colors=16)
    assert [f.alt for f in frames] == ["a line of slope -2", "a line of slope 0", "a line of slope 2"]
    assert len({f.image for f in frames}) == 3
    sizes = {PIL.Image.open(io.BytesIO(f.image)).size for f in frames}
    assert sizes == {(100, 75)}
    svg = kf.render_grid([axis], fig, draw, format="svg")
    assert svg[0].format == "svg" and svg[0].image.lstrip().startswith(b"<?xml")
    assert "data:image/svg+xml;base64," in kf.slider_html([axis], svg)


# --------------------------------------------------------------------------- in a browser (file://)
_STATE = """
const r = arguments[0];
return {idx: r.getAttribute('data-ehdob-frame-index'), src: r.querySelector('img').getAttribute('src'),
        alt: r.querySelector('img').alt, status: r.querySelector('[aria-live]').textContent,
        out: Array.from(r.querySelectorAll('output')).map(o => o.textContent),
        vt: Array.from(r.querySelectorAll('input[type=range]')).map(s => s.getAttribute('aria-valuetext')),
        body: r.querySelector('.ehdob-kf-body').textContent};
"""


@pytest.mark.browser
def test_keys_and_mouse_swap_the_frame_from_file_url(chromium, tmp_path):
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys
    from matplotlib.figure import Figure

    fig = Figure(figsize=(3, 1.5), dpi=60)
    ax = fig.subplots()
    (line,) = ax.plot([0, 1], [0, 0], lw=3)
    ax.set_ylim(-10, 10)
    a = kf.Axis("k", "gain k", tuple(range(10)), unit="V")
    b = kf.Axis("m", "mode", ("x", "y"))
    frames = kf.render_grid([a, b], fig, lambda k, m: {"alt": f"k {k} mode {m}", "text": f"k={k} m={m}"}
                            if line.set_data([0, 1], [0, k if m == "x" else -k]) is None else "")
    page = tmp_path / "kf.html"
    page.write_text("<!doctype html><meta charset=utf-8><body>" + kf.slider_html([a, b], frames, initial={"k": 4})
                    + "</body>", encoding="utf8")
    chromium.get(page.as_uri())
    root = chromium.find_element(By.CSS_SELECTOR, "[data-ehdob-frames]")
    s_k, s_m = root.find_elements(By.CSS_SELECTOR, "input[type=range]")

    def state():
        return chromium.execute_script(_STATE, root)

    st = state()
    assert st["idx"] == str(4 * 2) and st["out"] == ["4 V", "x"] and st["vt"] == ["4 V", "x"]
    seen = {st["src"]}
    chromium.execute_script("arguments[0].focus();", s_k)
    for key, k_expected in ((Keys.ARROW_RIGHT, 5), (Keys.ARROW_LEFT, 4), (Keys.PAGE_UP, 6), (Keys.PAGE_DOWN, 4),
                            (Keys.END, 9), (Keys.HOME, 0), (Keys.ARROW_UP, 1)):
        s_k.send_keys(key)
        st = state()
        assert st["idx"] == str(k_expected * 2), key
        assert st["alt"] == f"k {k_expected} mode x" and st["body"] == f"k={k_expected} m=x"
        assert st["vt"][0] == f"{k_expected} V" and st["out"][0] == f"{k_expected} V"
        assert st["status"] == f"gain k = {k_expected} V, mode = x"
        seen.add(st["src"])
    assert len(seen) == 6                                           # k = 4, 5, 6, 9, 0, 1 shown
    chromium.execute_script("arguments[0].focus();", s_m)
    s_m.send_keys(Keys.ARROW_RIGHT)
    assert state()["idx"] == str(1 * 2 + 1)
    # the mouse: a click at the right end of the τ slider track goes to (near) the maximum
    w = s_k.size["width"]
    ActionChains(chromium).move_to_element_with_offset(s_k, w // 2 - 2, 0).click().perform()
    st = state()
    assert int(st["idx"]) // 2 >= 8 and st["alt"].endswith("mode y")
    # and the shared check of the book's browser tests accepts the block
    import browser_support as bs
    assert bs.find_frame_sliders(chromium) == [root]
    bs.assert_slider_changes_frame(chromium, root)


def test_display_bundle_has_the_html_and_the_first_frame(monkeypatch):
    monkeypatch.delenv("EHDOB_KERNEL_FREE", raising=False)
    monkeypatch.delenv("JPY_SESSION_NAME", raising=False)
    axes, frames = grid2()
    block = kf.KernelFreeSlider(axes, frames, initial={"tau": 0.1, "q": 0.5})
    bundle = block._repr_mimebundle_()
    assert bundle["text/html"] == block.html
    assert bundle["image/png"] == fake_image("2-1")          # τ index 2, q index 1: the initial frame
    monkeypatch.setenv("JPY_SESSION_NAME", "x.ipynb")
    assert set(block._repr_mimebundle_()) == {"text/html", "text/plain"}
