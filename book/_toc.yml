# Table of contents (Jupyter Book 1.x, sphinx-external-toc format).
# The chapters live in the repository's notebooks/ folder; book/notebooks is a
# symlink to ../notebooks (committed as a symlink), so they are listed as
# notebooks/NAME. With only_build_toc_files, a notebook that is not listed
# here is not built.
#
# Numbering: only the "Chapters" part is numbered (numbered: true), so the
# chapters are 1, 2, ... in reading order, and figures, equations and
# exercises are numbered per chapter ("Fig. 2.3"); the front and back matter
# are not numbered.
format: jb-book
root: intro
parts:
  - caption: Before you start
    chapters:
      - file: notation
  - caption: Chapters
    numbered: true
    chapters:
      - file: notebooks/01-plant-and-loads
      - file: notebooks/02-disturbance-observer
      - file: notebooks/02b-sliding-mode-primer
      - file: notebooks/03-global-sliding-mode
      - file: notebooks/04-simulation-comparison
      - file: notebooks/05-interactive-tuning
      - file: notebooks/06-going-digital
      - file: notebooks/07-robustness-monte-carlo
      - file: notebooks/08-better-gains
      - file: notebooks/09-chattering-vs-accuracy
      - file: notebooks/10-measuring-the-state
  - caption: Reference
    chapters:
      - file: glossary
      - file: errata
      - file: bibliography
      - file: api
