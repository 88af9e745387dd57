"""The HTML key next to the Markdown key (#30): prints a Markdown table.

    python benchmarks/html_key.py [--rounds N]

The seed problem set's key, ``symdyn build examples/ps3 --formats md`` next
to ``--formats html`` (each sheet a page, answer-key.html and index.html)
and ``--formats md,html``, each into a new, empty folder (nothing to reuse),
``--jobs 1``; whole processes (interpreter start included), run in turn
round after round after a warm-up round; the medians of ``--rounds`` (3)
rounds, and each one's ratio to the Markdown key (the median of the rounds'
ratios). No target: the row shows what the HTML costs.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from build import EXAMPLES, symdyn, timed  # noqa: E402

JOBS = {"md": "md", "html": "html", "md,html": "md,html"}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args(argv)
    times = {k: [] for k in JOBS}
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(args.rounds + 1):         # round 0: the warm-up
            for name, formats in JOBS.items():
                out = Path(tmp) / f"{name.replace(',', '-')}-{r}"
                took = timed(symdyn("build", EXAMPLES / "ps3", "-o", out, "--formats", formats,
                                    "--jobs", 1, "-q"))
                if r:
                    times[name].append(took)
    ratios = {k: statistics.median(a / b for a, b in zip(times[k], times["md"])) for k in JOBS}
    print("| job | time (s) | / Markdown key |")
    print("|---|---|---|")
    for name in JOBS:
        what = {"md": "seed key, Markdown (`--formats md`)",
                "html": "seed key, HTML (`--formats html`: pages, answer-key.html, index.html)",
                "md,html": "seed key, Markdown and HTML (`--formats md,html`)"}[name]
        print(f"| {what} | {statistics.median(times[name]):.2f} | {ratios[name]:.2f}× |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
