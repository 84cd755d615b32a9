"""The rebuilt Fig. 1 of the paper (ehdob_core.diagrams): the blocks, signals and signs of Eqs. (3)-(5)."""
from collections import Counter

import numpy as np
from matplotlib.patches import Circle, FancyArrowPatch, FancyBboxPatch

from ehdob_core import diagrams


def _drawn():
    ax = diagrams.dob_block_diagram()
    texts = {t.get_text(): t.get_position() for t in ax.texts}
    return ax, texts, Counter(t.get_text() for t in ax.texts)


def test_every_block_and_signal_is_labelled():
    _, texts, _ = _drawn()
    assert set(diagrams.DOB_DIAGRAM_LABELS) <= set(texts)


def test_three_summing_junctions_with_the_signs_of_eqs_3_to_5():
    ax, _, count = _drawn()
    junctions = [p.center for p in ax.patches if isinstance(p, Circle)]
    assert len(junctions) == 3
    # v = u - d_hat, plant input v + d, d_hat = Q Gn^-1 y - Q v: four '+' and two '-' in all
    assert count["+"] == 4 and count["−"] == 2
    # each '-' sits next to a junction: the d_hat feedback and the Q v branch
    minus = [t.get_position() for t in ax.texts if t.get_text() == "−"]
    for m in minus:
        assert min(np.hypot(m[0] - c[0], m[1] - c[1]) for c in junctions) < 0.6


def test_blocks_and_arrows():
    ax, _, _ = _drawn()
    blocks = [p for p in ax.patches if isinstance(p, FancyBboxPatch)]
    arrows = [p for p in ax.patches if isinstance(p, FancyArrowPatch)]
    assert len(blocks) == 3            # G_p, Q, Q G_n^-1
    assert len(arrows) >= 10           # every signal path ends in an arrow head
    assert not ax.axison


def test_draws_on_a_given_axes():
    from matplotlib.figure import Figure
    ax = Figure().subplots()
    assert diagrams.dob_block_diagram(ax) is ax
