"""ehdob_core.plotting.TextStamps: a full draw with kept text pixels is, pixel for pixel, a plain draw."""
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ehdob_core.plotting import TextStamps


def _figure(label_x=-0.12):
    fig = Figure(figsize=(4, 3), dpi=80)
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    ax.set_title("a title that never changes")
    ax.set_ylabel("y (unit)")
    ax.yaxis.set_label_coords(label_x, 0.5)
    ax.plot([0, 1], [0, 1], label="a line")
    ax.legend(loc="lower right", framealpha=1)
    return fig, ax


def _static(ax):
    return [ax.title, ax.yaxis.label, *ax.get_legend().get_texts()]


def _plain(ylim, label_x=-0.12):
    fig, ax = _figure(label_x)
    ax.set_ylim(*ylim)
    fig.canvas.draw()
    return np.array(fig.canvas.buffer_rgba())


def _stamped(ylim, label_x=-0.12):
    fig, ax = _figure(label_x)
    stamps = TextStamps(fig.canvas)
    stamps.full_draw(_static(ax))             # first draw: the texts' pixels are kept
    ax.set_ylim(*ylim)
    stamps.full_draw(_static(ax))             # new limits: the texts come from the kept pixels
    return np.array(fig.canvas.buffer_rgba()), stamps


def test_new_limits_with_stamped_texts_equal_a_plain_draw():
    got, _ = _stamped((-3.0, 7.0))
    assert np.array_equal(got, _plain((-3.0, 7.0)))


def test_the_kept_texts_are_not_rasterised_again(monkeypatch):
    from matplotlib.backends.backend_agg import RendererAgg

    fig, ax = _figure()
    stamps = TextStamps(fig.canvas)
    stamps.full_draw(_static(ax))
    drawn = []
    real = RendererAgg.draw_text
    monkeypatch.setattr(RendererAgg, "draw_text", lambda self, gc, x, y, s, *a, **k: (drawn.append(s),
                                                                                     real(self, gc, x, y, s, *a, **k)))
    ax.set_ylim(-3.0, 7.0)
    stamps.full_draw(_static(ax))
    assert drawn, "the tick labels are drawn"
    assert not {"a title that never changes", "y (unit)", "a line"} & set(drawn)


def test_a_tick_label_reaching_a_kept_text_falls_back_to_a_plain_draw():
    # the y label sits where long tick labels go: the stamped picture would hide part of them
    label_x = -0.05
    ylim = (-123456.0, 987654.0)
    got, _ = _stamped(ylim, label_x)
    assert np.array_equal(got, _plain(ylim, label_x))


# ----------------------------------------------------------------------------- TextPixels
def _blit_figure():
    fig = Figure(figsize=(4, 3), dpi=80)
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    line, = ax.plot([], [], lw=3)
    txt = ax.text(0.5, 0.5, "⚠ a status text: |v| up to 11.1 V", ha="center")
    fig.canvas.draw()
    return fig, line, txt, fig.canvas.copy_from_bbox(fig.bbox)


def _frame(fig, line, txt, bg, y, text, pixels=None):
    """Restore the background, draw the line at height y and the text: with TextPixels or plainly."""
    line.set_data([0, 1], [y, y])
    txt.set_text(text)
    fig.canvas.restore_region(bg)
    fig.draw_artist(line)
    if pixels is None:
        fig.draw_artist(txt)
    else:
        pixels.draw(txt)
    return np.array(fig.canvas.buffer_rgba())


def test_kept_text_pixels_equal_a_plain_draw_and_follow_what_lies_behind():
    from ehdob_core.plotting import TextPixels

    # the line crosses the text (y = 0.51), then lies elsewhere: what is behind the text changes
    frames = [(0.1, "a"), (0.1, "a"), (0.51, "a"), (0.51, "a"), (0.9, "a"), (0.9, "b"), (0.1, "a")]
    plain_fig = _blit_figure()
    kept_fig = _blit_figure()
    pixels = TextPixels(kept_fig[0].canvas)
    for y, which in frames:
        text = "⚠ a status text: |v| up to 11.1 V" if which == "a" else "⚠ another text: 12.5 V"
        want = _frame(*plain_fig, y, text)
        got = _frame(*kept_fig, y, text, pixels)
        assert np.array_equal(got, want), (y, which)
    # kept: frames 2, 4 and 7 (the same text on the same pixels); frame 5 meets frame 3's pixels (the line
    # behind the text) and draws again, as does frame 6 (another text)
    assert (pixels.hits, pixels.misses) == (3, 4)


def test_text_pixels_are_not_rasterised_again(monkeypatch):
    from matplotlib.backends.backend_agg import RendererAgg
    from ehdob_core.plotting import TextPixels

    fig, line, txt, bg = _blit_figure()
    pixels = TextPixels(fig.canvas)
    _frame(fig, line, txt, bg, 0.1, txt.get_text(), pixels)
    drawn = []
    real = RendererAgg.draw_text
    monkeypatch.setattr(RendererAgg, "draw_text", lambda self, gc, x, y, s, *a, **k: (drawn.append(s),
                                                                                     real(self, gc, x, y, s, *a, **k)))
    _frame(fig, line, txt, bg, 0.1, txt.get_text(), pixels)
    assert drawn == [] and pixels.hits == 1
