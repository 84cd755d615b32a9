# Table of contents (Jupyter Book 1.x, sphinx-external-toc format).
# The chapters live in the repository's notebooks/ folder; book/notebooks is a
# symlink to ../notebooks (committed as a symlink), so they are listed as
# notebooks/NAME. With only_build_toc_files, a notebook that is not listed
# here is not built.
format: jb-book
root: intro
chapters:
  - file: notation
  - file: notebooks/01-plant-and-loads
  - file: notebooks/02-disturbance-observer
  - file: notebooks/03-global-sliding-mode
  - file: notebooks/04-simulation-comparison
  - file: notebooks/05-interactive-tuning
  - file: notebooks/06-going-digital
  - file: notebooks/07-robustness-monte-carlo
  - file: notebooks/08-better-gains
  - file: notebooks/09-chattering-vs-accuracy
  - file: notebooks/10-measuring-the-state
  - file: errata
  - file: bibliography
  - file: api
