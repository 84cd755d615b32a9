"""Number formatting of ehdob_core.chapter: what the chapters write in their text."""
import pytest

from ehdob_core import chapter


@pytest.mark.parametrize("x, digits, text", [
    (9.2e-6, 1, "9.2 × 10⁻⁶"),
    (8.24e-7, 1, "8.2 × 10⁻⁷"),
    (3.2e-10, 1, "3.2 × 10⁻¹⁰"),
    (1.0e5, 0, "1 × 10⁵"),
    (-2.7e-3, 1, "−2.7 × 10⁻³"),
    (9.96e-4, 1, "1.0 × 10⁻³"),      # the mantissa's rounding carries into the exponent
])
def test_fmt_sci(x, digits, text):
    assert chapter.fmt_sci(x, digits) == text


@pytest.mark.parametrize("t, text", [(5e-5, "50 µs"), (1.2e-4, "120 µs"), (1.4e-4, "140 µs"), (2.5e-6, "2.5 µs")])
def test_fmt_us(t, text):
    assert chapter.fmt_us(t) == text
