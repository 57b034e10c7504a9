"""The small report of ``align --report``: the static methods side by side, with sigma.

One table (each method's pitch, roll, heading and its 1-sigma per axis against the truth,
the noise part of that sigma, the Kalman filter's mean NIS) and one figure (each method's
misalignment against the Kalman filter's, per axis, with its 95 % error bar), written as
``align_report.html`` (figure inline as SVG) and ``align_report.pdf`` (matplotlib's PDF
backend, vector). The agreement of the methods is judged on the noise part of their
sigmas: they share the record's biases, hence the static limit, so only the noise can
set them apart.
"""

from __future__ import annotations

import io
from itertools import combinations

import numpy as np
import pandas as pd

from sinsalign.rotations import misalignment
from sinsalign.units import ARCMIN

__all__ = ["agreement", "comparison_table", "write_align_report"]

#: Two-sided 95 % normal quantile: the error bars and the agreement test.
Z95 = 1.959964

_TEMPLATE = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{{ title }}</title>
<style>body{font-family:sans-serif;max-width:60em;margin:2em auto}
table{border-collapse:collapse}td,th{border:1px solid #999;padding:2px 6px;text-align:right}
caption{text-align:left;font-weight:bold;margin:0.5em 0}</style></head><body>
<h1>{{ title }}</h1>
{% for p in paragraphs %}<p>{{ p }}</p>
{% endfor %}
<table><caption>Table 1. {{ table_title }}</caption>
<tr>{% for c in table.columns %}<th>{{ c }}</th>{% endfor %}</tr>
{% for row in table.itertuples(index=False) %}<tr>{% for v in row %}<td>{{ v }}</td>{% endfor %}</tr>
{% endfor %}</table>
<figure>{{ svg }}<figcaption>Figure 1. {{ caption }}</figcaption></figure>
</body></html>
"""


def _fmt(x, digits=3):
    return "no bound" if x is None or not np.isfinite(x) else f"{x:.{digits}g}"


def comparison_table(estimates):
    """The methods side by side as preformatted strings (pandas.DataFrame)."""
    rows = []
    for e in estimates:
        s = e.summary()
        rows.append({"method": e.name, "pitch [deg]": f"{s['pitch_deg']:.4f}",
                     "roll [deg]": f"{s['roll_deg']:.4f}",
                     "heading [deg]": f"{s['heading_deg']:.4f}",
                     **{f"σ{a} [′]": _fmt(v) for a, v in zip("ENU", e.sigma_arcmin)},
                     "σU noise [′]": _fmt(e.sigma_noise[2] / ARCMIN),
                     "mean NIS": _fmt(s.get("mean_nis", np.nan))})
    return pd.DataFrame(rows).replace("no bound", "—").assign(
        **{"mean NIS": lambda d: d["mean NIS"].replace("—", "")})


def agreement(estimates):
    """Pairwise differences of the methods' attitudes against their noise sigmas.

    Returns
    -------
    dict
        ``"a-b"``: ``diff_arcmin`` (misalignment of b against a, [E, N, U]),
        ``sigma_arcmin`` (root-sum-square of their noise sigmas), ``z`` (the ratio;
        beyond 1.96 the two disagree at 95 %) and ``agree`` per axis.
    """
    out = {}
    for a, b in combinations(estimates, 2):
        d = misalignment(a.C_bn, b.C_bn) / ARCMIN
        s = np.hypot(a.sigma_noise, b.sigma_noise) / ARCMIN
        z = d / s
        out[f"{a.name}-{b.name}"] = {"diff_arcmin": d.tolist(), "sigma_arcmin": s.tolist(),
                                     "z": z.tolist(), "agree": (np.abs(z) <= Z95).tolist()}
    return out


def _draw_comparison(target, estimates):
    """Draw the comparison into ``target`` (a matplotlib Figure or SubFigure)."""
    ref = next((e for e in estimates if e.name == "kf"), estimates[0])
    ax = target.subplots(1, 3, gridspec_kw=dict(left=0.2, right=0.98, bottom=0.16, top=0.95,
                                                wspace=0.15))
    y = np.arange(len(estimates))
    for i, (a, axis) in enumerate(zip(ax, "ENU")):
        for k, e in enumerate(estimates):
            d = misalignment(ref.C_bn, e.C_bn)[i] / ARCMIN
            s = e.sigma_arcmin[i]
            a.errorbar(d, k, xerr=Z95 * s if np.isfinite(s) else None, fmt="o", ms=4,
                       capsize=3, color="C0" if np.isfinite(s) else "C3")
            a.errorbar(d, k, xerr=Z95 * e.sigma_noise[i] / ARCMIN, fmt="none", lw=3,
                       color="C1", alpha=0.6)
        a.axvline(0.0, color="k", lw=0.6)
        a.set_yticks(y, [e.name for e in estimates] if i == 0 else [""] * len(y), fontsize=7)
        a.set_xlabel(f"φ_{axis} − kf [′]", fontsize=8)
        a.tick_params(labelsize=7)
        a.grid(True, alpha=0.3)
        a.invert_yaxis()


def _paragraphs(summary, estimates):
    seg = summary.get("segment")
    used = (f"the stationary segment {seg['t_start_s']:.1f} to {seg['t_end_s']:.1f} s "
            f"({seg['duration_s']:.1f} s of a record from {seg['record_start_s']:.1f} to "
            f"{seg['record_end_s']:.1f} s, found by --segment auto)" if seg else
            f"the whole record, {summary['t_start_s']:.1f} to {summary['t_end_s']:.1f} s")
    out = [f"Site {summary['lat_deg']:.5f}°, {summary['lon_deg']:.5f}°, {summary['h_m']:.1f} m; "
           f"sensor model {summary['grade']}; gravity {summary['gravity']}. Aligned on {used}."]
    agree = summary["agreement"]
    bad = [f"{pair} on {axis} (z = {v['z'][i]:.1f})" for pair, v in agree.items()
           for i, axis in enumerate("ENU") if not v["agree"][i]]
    out.append("Every pair of methods agrees within 95 % of their noise sigmas." if not bad else
               "Pairs that disagree beyond 95 % of their noise sigmas: " + "; ".join(bad) + ".")
    if any("half" in b for b in bad):
        out.append("The halves give the attitude at the end of each half: on a real base a "
                   "disagreement beyond their noise may be the base itself moving between "
                   "those times (steps in the filter's history in align.png), not an error.")
    if not all(e.heading_determinable for e in estimates):
        out.append("Heading has no bound for this grade (its gyro bias limit is beyond the "
                   "small-angle regime); the headings shown are not alignments.")
    return out


def write_align_report(estimates, summary, out_dir):
    """Write ``align_report.html`` and ``align_report.pdf`` in ``out_dir``; return their paths."""
    import jinja2
    from matplotlib.backends.backend_pdf import PdfPages
    from matplotlib.figure import Figure
    from markupsafe import Markup

    table = comparison_table(estimates)
    fig = Figure(figsize=(6.5, 3.6))
    _draw_comparison(fig, estimates)
    svg = io.StringIO()
    fig.savefig(svg, format="svg")
    svg_text = svg.getvalue()
    title = "Static alignment: the methods side by side"
    table_title = ("Attitude at the last sample and 1σ against the truth (static limit of "
                   "the grade's biases plus the record's noise); σU noise: the part two "
                   "methods on one record can disagree by.")
    caption = ("Each method's misalignment against the Kalman filter's, per axis; thin bars: "
               "95 % of the full σ, thick bars: 95 % of its noise part; red: heading not "
               "determinable.")
    paragraphs = _paragraphs(summary, estimates)
    html = jinja2.Template(_TEMPLATE, autoescape=True).render(
        title=title, paragraphs=paragraphs, table=table, table_title=table_title,
        svg=Markup(svg_text[svg_text.index("<svg"):]), caption=caption)
    html_path, pdf_path = out_dir / "align_report.html", out_dir / "align_report.pdf"
    html_path.write_text(html, encoding="utf-8")
    with PdfPages(pdf_path) as pdf:
        pdf.savefig(_pdf_page(title, paragraphs, table, table_title, estimates, caption))
    return html_path, pdf_path


def _pdf_page(title, paragraphs, table, table_title, estimates, caption):
    """One A4 page, all vector: title, text, the table, the figure, its caption."""
    import textwrap

    from matplotlib.figure import Figure

    page = Figure(figsize=(8.27, 11.69))
    top, bottom, _ = page.subfigures(3, 1, height_ratios=[1.6, 1.0, 0.5])
    top.text(0.08, 0.95, title, fontsize=14, weight="bold", va="top")
    text = "\n\n".join(textwrap.fill(p, 100) for p in paragraphs)
    top.text(0.08, 0.88, text, fontsize=8, va="top")
    top.text(0.08, 0.5, "Table 1. " + textwrap.fill(table_title, 100), fontsize=8,
             weight="bold", va="top")
    ax = top.add_axes([0.04, 0.0, 0.92, 0.4])
    ax.axis("off")
    tab = ax.table(cellText=table.to_numpy(), colLabels=list(table.columns), loc="upper center")
    tab.auto_set_font_size(False)
    tab.set_fontsize(6.5)
    tab.scale(1.0, 1.3)
    _draw_comparison(bottom, estimates)
    bottom.text(0.08, 0.0, "Figure 1. " + textwrap.fill(caption, 100), fontsize=8, va="top")
    return page
