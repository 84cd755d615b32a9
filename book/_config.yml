# Jupyter Book 1.x configuration of the ehdob book.
# Build: `bash scripts/build_book.sh` (never call jupyter-book by hand on a
# fresh checkout: the offline JavaScript in book/_vendor/ must be fetched first).
title: "DOB + global sliding mode control of an electro-hydraulic servo"
author: "the ehdob contributors"
copyright: "2025"
logo: ""

# Build only what _toc.yml lists: stray files (a throwaway notebook, a README
# in notebooks/) never become orphan pages, and never raise
# "document isn't included in any toctree" under -W.
only_build_toc_files: true
exclude_patterns:
  - _build
  - _vendor          # offline JS fetched from npm (has README.md files of its own)
  - axe              # book/_vendor/axe (axe-core, for tests/test_a11y.py): kept out of the published _static/
  - _ext
  - "**.ipynb_checkpoints"
  - "**/__pycache__"
  - Thumbs.db
  - .DS_Store

#######################################################################################
# Execution. Every notebook is executed at build time.
# `cache`: jupyter-cache (book/_build/.jupyter_cache) re-executes a notebook
# only when its code cells change. scripts/build_book.sh wipes that cache
# whenever ehdob_core/, requirements.txt or this file change, and always when
# CI is set, so a CI build executes everything from scratch and a local build
# never shows outputs of an older package.
execute:
  execute_notebooks: cache
  cache: ""                 # default: book/_build/.jupyter_cache
  timeout: 300              # seconds per cell; a cell that runs longer fails the build
  allow_errors: false       # a cell error is an error ...
  raise_on_error: true      # ... that aborts the build (nb_execution_raise_on_error)
  show_tb: true             # print the failing cell's traceback in the build log
  run_in_temp: false        # cwd = the notebook's folder (notebooks/), as under nbval
  stderr_output: show
  exclude_patterns: []

#######################################################################################
# Parsing
parse:
  myst_enable_extensions:
    - amsmath
    - colon_fence
    - deflist
    - dollarmath
    - substitution
  myst_dmath_double_inline: true

#######################################################################################
# HTML
html:
  favicon: _static/favicon.svg   # else browsers request /favicon.ico (a 404)
  use_multitoc_numbering: true
  home_page_in_navbar: true
  use_repository_button: false
  use_issues_button: false
  use_edit_page_button: false
  comments:
    hypothesis: false
    utterances: false
  analytics:
    plausible_analytics_domain: ""
    google_analytics_id: ""

launch_buttons:
  thebe: false
  binderhub_url: ""
  jupyterhub_url: ""
  colab_url: ""
  deepnote_url: ""

latex:
  latex_engine: xelatex

#######################################################################################
# Bibliography (sphinxcontrib-bibtex; loaded by Jupyter Book when bibtex_bibfiles is set)
bibtex_bibfiles:
  - references.bib
# (bibtex_reference_style is under sphinx.config: Jupyter Book does not pass it through)

#######################################################################################
# Sphinx
sphinx:
  extra_extensions:
    - sphinx_proof            # {prf:theorem}, {prf:proof}, {prf:definition}, ...
    - sphinx_exercise         # {exercise}, {solution}
    - sphinx.ext.autodoc      # API reference from docstrings
    - sphinx.ext.autosummary
    - sphinx.ext.napoleon     # numpy-style docstrings
    # sphinx_design (dropdowns, tabs, cards) is already loaded by Jupyter Book
  local_extensions:
    ehdob_book: _ext/         # offline JS static path, parameter table, API directive
    ehdob_download: _ext/     # the code download (notebooks + ehdob_core wheel + recipe), header button
    ehdob_web: _ext/          # version footer, accessibility CSS, PDF (singlehtml) support
    ehdob_selfcheck: _ext/    # {selfcheck} directive: kernel-free self-check exercises (ehdob_core.selfcheck)
  config:
    bibtex_default_style: alpha          # list labels like [LT96]; never confused with the paper's [3]
    bibtex_reference_style: author_year  # cites read (Lee and Tomizuka, 1996); the paper's [n] is in each entry's note
    # --- no network: everything below points at book/_vendor/ (copied to _static/)
    mathjax_path: mathjax/tex-mml-chtml.js
    nb_ipywidgets_js:                 # order matters: require.js, our setup, the manager
      require.js: {}
      ehdob-widgets-setup.js: {}      # book/_ext/static: local font path + MathJax 3 bridge
      html-manager/embed-amd.js: {}   # built-in base/controls/output widgets; no CDN fetch
    intersphinx_mapping: {}   # intersphinx would download inventories
    intersphinx_disabled_reftypes: ["*"]
    # --- numbering: figures, tables and equations per chapter ("Figure 2.3");
    # the chapters themselves are numbered by book/_toc.yml (numbered: true)
    numfig: true
    numfig_secnum_depth: 1
    numfig_format:
      figure: "Figure %s"
      table: "Table %s"
      code-block: "Listing %s"
      section: "Section %s"
    math_numfig: true          # the book's own labelled equations: (2.1), (2.2), ... (the paper's keep "Eq. (9)")
    # --- strictness (the build runs with -W --keep-going)
    nb_execution_raise_on_error: true
    nb_merge_streams: true
    # --- API reference
    autosummary_generate: false
    autodoc_member_order: bysource
    autodoc_preserve_defaults: true   # signatures show `params=PAPER`, not the repr of a full PaperParams(...)
    autodoc_typehints: description
    napoleon_numpy_docstring: true
    napoleon_google_docstring: false
    html_show_copyright: true
    html_last_updated_fmt: null   # no build date in the pages: deterministic output
    html_context:
      default_mode: light     # pydata theme: an empty default logs "Got invalid theme mode" as a console error
    html_theme_options:
      search_bar_text: "Search this book..."
      use_download_button: true
      use_fullscreen_button: true
      show_toc_level: 2
