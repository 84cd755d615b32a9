"""Write the headline numbers of Sec. 4 that tests/test_headline_numbers.py pins.

    .venv/bin/python scripts/pin_headline_numbers.py [--out tests/data/headline_numbers.json]

Re-pinning is this one command; the change shows as a diff of the JSON file,
which must be committed with a message that says why the numbers moved.
The numbers are computed by :func:`ehdob_core.reproduce.headline_numbers`,
the same function the test calls.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from ehdob_core import reproduce  # noqa: E402

DEFAULT_OUT = ROOT / "tests" / "data" / "headline_numbers.json"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=DEFAULT_OUT, help="JSON file to write (default: %(default)s)")
    args = ap.parse_args(argv)
    numbers = reproduce.headline_numbers()
    doc = dict(
        about=("Headline numbers of the paper's Sec. 4 as the package computes them: RMS and max tracking "
               "error (deg) per scheme and window of a 10-s run of the paper's scenario (continuous-time "
               "controllers), the critical sample time (s) of each scheme's digital controller (ZOH), and the "
               "tracking errors of digital controllers at 10 kHz and 1 kHz (ZOH). "
               "Written by scripts/pin_headline_numbers.py; checked by tests/test_headline_numbers.py."),
        **numbers)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(doc, indent=2, ensure_ascii=False) + "\n", encoding="utf-8")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
