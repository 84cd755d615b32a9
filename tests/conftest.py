"""Shared pytest fixtures.

Other fixtures may be added above or below the delimited browser block.
"""
from __future__ import annotations

import matplotlib

# figures drawn by the tests themselves (this process only): no display needed.
# Never set MPLBACKEND in the environment instead: nbval's kernels inherit it.
matplotlib.use("Agg")

# ============================================================================
# >>> browser fixtures (tests/test_browser.py; helpers in tests/browser_support.py)
# ============================================================================
import os

import pytest

import browser_support as bs


def _skip_or_fail_without_browser() -> None:
    """Skip with instructions when chromium is missing -- but never skip in CI."""
    if bs.browser_available():
        return
    if os.environ.get("CI"):
        pytest.fail(f"CI is set, so browser tests must run: {bs.MISSING_BROWSER_MESSAGE} "
                    f"(looked for {bs.CHROMIUM} and {bs.CHROMEDRIVER})", pytrace=False)
    pytest.skip(bs.MISSING_BROWSER_MESSAGE)


@pytest.fixture(scope="session")
def book_html_dir():
    """book/_build/html; fails (never skips) when the book has not been built."""
    index = bs.BOOK_HTML / "index.html"
    if not index.is_file():
        pytest.fail(f"{index} is missing: build the book first with `bash scripts/build_book.sh` "
                    "(scripts/test.sh does it for you)", pytrace=False)
    return bs.BOOK_HTML


@pytest.fixture(scope="session")
def chromium(tmp_path_factory):
    """A headless Debian chromium (selenium + chromedriver) with a fresh profile, for the session."""
    _skip_or_fail_without_browser()
    driver = bs.make_driver(tmp_path_factory.mktemp("chromium-profile"))
    try:
        yield driver
    finally:
        driver.quit()


@pytest.fixture(scope="session")
def book_url(book_html_dir):
    """Base URL (trailing /) of book/_build/html served on 127.0.0.1 at a random port."""
    with bs.serve_directory(book_html_dir) as url:
        yield url


@pytest.fixture(scope="session")
def artifacts_dir():
    """tests/artifacts/ (git-ignored): screenshots of every page."""
    bs.ARTIFACTS.mkdir(parents=True, exist_ok=True)
    return bs.ARTIFACTS


@pytest.fixture
def slider_frame_check():
    """``check(driver, container)``: move the ``<input type=range>`` inside a
    ``[data-ehdob-frames]`` container and assert the displayed frame changed
    (see ``browser_support.assert_slider_changes_frame``)."""
    return bs.assert_slider_changes_frame
# ============================================================================
# <<< browser fixtures
# ============================================================================


# ============================================================================
# >>> web fixtures (tests/test_offline.py, tests/test_a11y.py; tests/page_visit.py)
# ============================================================================
@pytest.fixture(scope="session")
def book_visit(chromium, book_html_dir, artifacts_dir):
    """Every page of the book visited once as file://, network blocked: offline checks, axe
    in both themes, alt texts, sliders, interactive figures, self-checks (tests/page_visit.py)."""
    import page_visit

    try:
        return page_visit.visit_book(chromium, book_html_dir, artifacts_dir)
    except FileNotFoundError as exc:
        pytest.fail(str(exc), pytrace=False)
# ============================================================================
# <<< web fixtures
# ============================================================================


# ============================================================================
# >>> tiny books (tests/test_book_build.py, tests/test_reader_view.py)
# ============================================================================
@pytest.fixture(scope="session")
def clean_tiny_book(tmp_path_factory):
    """(book, build process) of a one-chapter copy of the book that must build: a good cell,
    ``chapter.setup()`` and a declared figure, built with ``MPLBACKEND=Agg`` in the environment
    (the environment that once removed every figure: the figure must still be drawn)."""
    from test_book_build import GOOD_CELL, SETUP_CELL, _build, _make_book

    book = _make_book(tmp_path_factory.mktemp("clean-book"), cells=(GOOD_CELL, SETUP_CELL), figure=True)
    return book, _build(book, MPLBACKEND="Agg")


@pytest.fixture(scope="session")
def faulty_tiny_book(tmp_path_factory):
    """(book, build process) of a copy with two independent faults, found by different tests:
    a broken reference in the intro (a Sphinx warning: the build must fail) and the figure bug
    put back (no ``chapter.setup()``, ``MPLBACKEND=Agg``: the reader-view checks must fail on the
    page that ``--keep-going`` still writes)."""
    from test_book_build import GOOD_CELL, _build, _make_book

    book = _make_book(tmp_path_factory.mktemp("faulty-book"), cells=(GOOD_CELL,), figure=True, sphinx_warning=True)
    return book, _build(book, MPLBACKEND="Agg")
# ============================================================================
# <<< tiny books
# ============================================================================


@pytest.fixture(autouse=True)
def _close_figure_tests_figures(request):
    """The figure tests (tests/test_figures_*.py) leave no pyplot figure open behind them."""
    yield
    if request.module.__name__.startswith("test_figures_"):
        import matplotlib.pyplot as plt

        plt.close("all")


# ============================================================================
# >>> parallel runs (pytest-xdist, `--dist loadgroup`; scripts/test.sh uses two workers)
# ============================================================================
#: Tests that share an expensive session fixture run on one worker (built once).
_SHARED = {"book_visit": "book-visit", "clean_tiny_book": "tiny-books", "faulty_tiny_book": "tiny-books",
           "jupyter_server": "jupyter-live", "lab": "jupyterlab"}


def pytest_collection_modifyitems(config, items):
    """Group what must stay together on one xdist worker.

    * the cells of a notebook (nbval runs them in order in one kernel);
    * the tests of one expensive session fixture (:data:`_SHARED`);
    * the tiny-book self-test of the reader view (it asks for its book by name).
    Without xdist the marks do nothing.
    """
    for item in items:
        group = None
        if item.fspath.ext == ".ipynb":
            group = "nb-" + item.fspath.purebasename
        else:
            names = set(getattr(item, "fixturenames", ()))
            group = next((g for f, g in _SHARED.items() if f in names), None)
            if group is None and "catch_missing_figures" in item.name:
                group = "tiny-books"
        if group:
            item.add_marker(pytest.mark.xdist_group(group))
# ============================================================================
# <<< parallel runs
# ============================================================================
