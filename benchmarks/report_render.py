"""Speed of a study's report: build the document, write the HTML (SVG figures), the PDF.

Each study directory given on the command line is copied to a temporary directory
(the stored results are only read) and its report written there 3 times; prints the
median wall time of each step and of the whole, and the median CPU time of the whole
(the wall time on a machine shared with other work is longer). The target is <= 10 s
per study. A ``study all`` directory's studies get their own reports first, untimed, as
``study all`` writes them before its summary (which reuses their findings); then the
summary report is timed.

Run: ``MPLBACKEND=Agg .venv/bin/python benchmarks/report_render.py DIR [DIR ...]``
"""

import shutil
import sys
import tempfile
import time
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from reports import build_report, write_report
from reports.data import study_dirs
from reports.document import close_figures
from reports.html import page, write_html
from reports.pdf import write_pdf

RUNS = 3


def _once(d):
    """Wall seconds of (build, html, pdf) and CPU seconds of the whole, for one rendering
    of the study in ``d``."""
    cpu = time.process_time()
    tic = time.perf_counter()
    with plt.rc_context({"figure.max_open_warning": 0}):
        report = build_report(d)
    built = time.perf_counter()
    view = page(report)
    write_html(report, d / "report.html", view)
    written = time.perf_counter()
    write_pdf(report, d / "report.pdf", view)
    done = time.perf_counter()
    close_figures(report)
    return built - tic, written - built, done - written, time.process_time() - cpu


def main(dirs):
    for name in dirs:
        with tempfile.TemporaryDirectory(prefix="render-bench-") as tmp:
            d = Path(tmp) / Path(name).name
            shutil.copytree(name, d, ignore=shutil.ignore_patterns("report.*", "tables"))
            for study in study_dirs(d):
                write_report(study)
            steps = np.array([_once(d) for _ in range(RUNS)])
            total = steps[:, :3].sum(axis=1)
            build, html, pdf, cpu = np.median(steps, axis=0)
            print(f"{Path(name).name:14s} median of {RUNS}: {np.median(total):5.2f} s wall, "
                  f"{cpu:5.2f} s CPU (build {build:.2f} s, HTML+SVG {html:.2f} s, PDF "
                  f"{pdf:.2f} s)", flush=True)


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
