"""Summary text, plots (PNG) and one self-contained HTML page of an analysed run.

:func:`format_summary` prints the tables of a :class:`~soilcomp_ros.bag.summary.RunSummary`;
:func:`write_report` writes the depth profile, the stress at the gauges over time, the risk
timeline and the loads over time as PNG (matplotlib, Agg) and ``report.html`` with the same
tables and the PNGs embedded (base64), so the page can be mailed or archived alone.
"""
from __future__ import annotations

import base64
import html
import math
from pathlib import Path

import numpy as np

from soilcomp_ros.bag.run import Run
from soilcomp_ros.bag.summary import RunSummary, hold_durations
from soilcomp_ros.physics.risk import RISK_CLASSES, TERRANIMO

REPORT_DEPTHS_M = (0.1, 0.2, 0.3, 0.5, 0.8)
"""Depths of the summary table (m)."""
LEVEL_NAMES = ("no risk", "risk", "high risk", "not assessed")
LEVEL_COLOURS = ("#4caf50", "#ff9800", "#d32f2f", "#9e9e9e")
KPA = 1e-3
PLOT_FROM_DEPTH_M = 0.1
"""The depth profile's stress axis fits the stresses from this depth down (m); the contact
stress at the surface may leave the plot."""
DPI = 110
FILES = {"depth": "depth_profile.png", "gauges": "gauge_stress.png",
         "risk": "risk_timeline.png", "loads": "loads.png", "html": "report.html",
         "text": "summary.txt", "map": "field_map.png"}


# --- tables ----------------------------------------------------------------------------------

def _number(value: float, digits: int = 1) -> str:
    return "-" if value is None or not math.isfinite(value) else f"{value:.{digits}f}"


def _table_depths(summary: RunSummary) -> list[float]:
    depths = summary.depths_m
    return [d for d in REPORT_DEPTHS_M if depths.size and depths[0] <= d <= depths[-1]]


def _classes(name: str):
    return RISK_CLASSES.get(name, TERRANIMO)


def stress_table(summary: RunSummary) -> tuple[list[str], list[list[str]]]:
    """Header and rows: peak sigma_z (kPa) per gear at the report depths, then Pc there."""
    depths = _table_depths(summary)
    header = ["depth (m)", *(f"{d:.2f}" for d in depths)]
    rows = [[name, *(_number(summary.peak_at(name, d) * KPA) for d in depths)]
            for name in summary.peak_stress_pa]
    if summary.pc_pa.size:
        rows.append(["Pc", *(_number(summary.pc_at(d) * KPA) for d in depths)])
        for bound in _classes(summary.risk_classes).bounds:
            rows.append([f"{bound:g} x Pc",
                         *(_number(bound * summary.pc_at(d) * KPA) for d in depths)])
    return header, rows


def risk_table(summary: RunSummary) -> tuple[list[str], list[list[str]]]:
    """Header and rows: seconds at each risk level, worst level and stress / Pc per name."""
    header = ["", *(f"{n} (s)" for n in LEVEL_NAMES), "worst", "max sigma/Pc",
              "peak load (kN)", "peak contact (kPa)"]
    rows = []
    for name, seconds in summary.time_at_level_s.items():
        worst = summary.worst_level[name]
        rows.append([name, *(_number(s) for s in seconds),
                     LEVEL_NAMES[worst] if worst >= 0 else "-",
                     _number(summary.worst_ratio[name], 2),
                     _number(summary.peak_load_n.get(name, math.nan) * KPA),
                     _number(summary.peak_contact_stress_pa.get(name, math.nan) * KPA)])
    return header, rows


def gauge_table(summary: RunSummary) -> tuple[list[str], list[list[str]]]:
    """Header and rows: per gauge n, r, bias and RMS difference, peaks (kPa)."""
    header = ["gauge", "depth (m)", "lateral (m)", "n", "r", "bias (kPa)", "rmse (kPa)",
              "peak measured (kPa)", "peak predicted (kPa)"]
    rows = [[g.gauge_id, _number(g.depth_m, 2), _number(g.lateral_m, 2), str(g.n),
             _number(g.r, 3), _number(g.bias_pa * KPA), _number(g.rmse_pa * KPA),
             _number(g.peak_measured_pa * KPA), _number(g.peak_predicted_pa * KPA)]
            for g in summary.gauges.values()]
    return header, rows


def _text_table(header, rows) -> str:
    table = [header, *rows]
    widths = [max(len(row[i]) for row in table) for i in range(len(header))]
    lines = ["  ".join(cell.ljust(w) if i == 0 else cell.rjust(w)
                       for i, (cell, w) in enumerate(zip(row, widths, strict=True)))
             for row in table]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def _title(summary: RunSummary) -> str:
    info = summary.info
    scenario = f"scenario {info['name']}: " if info.get("name") else ""
    expected = f" (expected: {info['expected_risk']})" if info.get("expected_risk") else ""
    vehicle = f", vehicle {info['vehicle']}" if info.get("vehicle") else ""
    return (f"{scenario}{summary.source} run of {', '.join(summary.bags)}, "
            f"{_number(summary.duration_s)} s{vehicle}; overall worst: "
            f"{_worst_text(summary)}{expected}")


def _worst_text(summary: RunSummary) -> str:
    worst = summary.worst_level.get("overall", -1)
    return LEVEL_NAMES[worst] if worst >= 0 else "no assessed verdict"


def gaps_table(summary: RunSummary) -> tuple[list[str], list[list[str]]]:
    """Header and rows: every interval without a verdict, then their total."""
    header = ["from (s)", "length (s)", "reason"]
    rows = [[_number(g.start_s), _number(g.length_s), g.reason] for g in summary.gaps]
    rows.append(["total", _number(summary.unassessed_s),
                 f"{100 * summary.unassessed_s / summary.duration_s:.1f} % of the run"
                 if summary.duration_s > 0 else ""])
    return header, rows


def _sections(summary: RunSummary) -> list[tuple[str, tuple]]:
    classes = _classes(summary.risk_classes)
    bounds = " / ".join(f"{b:g}" for b in classes.bounds)
    sections = [("Peak vertical stress sigma_z over the run (kPa), largest across the profile",
                 stress_table(summary)),
                (f"Time at each risk level ({summary.risk_classes or classes.name}: "
                 f"stress / Pc bounds {bounds})", risk_table(summary))]
    if summary.gaps:
        sections.append(("Intervals without a verdict", gaps_table(summary)))
    if summary.gauges:
        sections.append(("Gauges: predicted against measured stress (seed 000 Tables 2-4)",
                         gauge_table(summary)))
    return sections


def format_summary(summary: RunSummary) -> str:
    """Return the summary as text tables (stresses in kPa, depths in m, times in s).

    Parameters
    ----------
    summary : RunSummary
        From :func:`soilcomp_ros.bag.summary.summarize`.

    Returns
    -------
    str
        Title, peak stress per gear at 0.1/0.2/0.3/0.5/0.8 m with Pc and the class lines,
        time at each risk level, gauge agreement, warnings.
    """
    parts = [_title(summary)]
    for title, (header, rows) in _sections(summary):
        parts += ["", title, _text_table(header, rows)]
    if summary.advice:
        parts += ["", "What would help:", *(f"  {line}" for line in summary.advice)]
    if summary.field_map:
        parts += ["", "Field map:", *summary.field_map]
    if summary.warnings:
        parts += ["", "Warnings:", *(f"  - {w}" for w in summary.warnings)]
    return "\n".join(parts)


# --- plots -----------------------------------------------------------------------------------

def _pyplot():
    """Return matplotlib.pyplot on the Agg backend, imported by the first plot only.

    The summary text alone (``--no-report``) needs no matplotlib, whose import costs more
    than the offline analysis of a bag.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _elapsed(run: Run, t_s) -> np.ndarray:
    return np.asarray(t_s, dtype=float) - run.start_s


def plot_depth_profile(run: Run, summary: RunSummary, path: Path) -> Path:
    """Peak sigma_z against depth per gear, the Pc profile and the class lines; save to path."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 6.5))
    depths = summary.depths_m
    colours = plt.get_cmap("tab10")
    styles = ("-", "--", "-.", ":")
    for i, (name, peak) in enumerate(summary.peak_stress_pa.items()):
        if name == "vehicle":
            ax.plot(peak * KPA, depths, color="black", lw=1.0, marker=".", markersize=4,
                    label="peak sigma_z vehicle (all gears superposed)")
        else:
            ax.plot(peak * KPA, depths, color=colours(i), ls=styles[i % len(styles)], lw=1.8,
                    label=f"peak sigma_z {name}")
    if summary.pc_pa.size:
        ax.plot(summary.pc_pa * KPA, depths, color="saddlebrown", lw=2.2, label="Pc")
        for bound, style in zip(_classes(summary.risk_classes).bounds, (":", "--", "-."),
                                strict=False):
            ax.plot(bound * summary.pc_pa * KPA, depths, color="saddlebrown", ls=style, lw=1.2,
                    label=f"{bound:g} x Pc")
    gauges = [g for g in summary.gauges.values() if math.isfinite(g.peak_measured_pa)]
    if gauges:
        ax.scatter([g.peak_measured_pa * KPA for g in gauges], [g.depth_m for g in gauges],
                   marker="o", facecolors="none", edgecolors="crimson", s=45, zorder=5,
                   label="peak measured at gauges")
    ax.set_ylim(depths[-1] if depths.size else 1.0, 0.0)
    ax.set_xlim(0.0, _stress_axis_kpa(summary))
    ax.set_xlabel("vertical stress (kPa)")
    ax.set_ylabel("depth (m)")
    ax.set_title("Peak vertical stress over the run against precompression stress")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    return _save(fig, path)


def _stress_axis_kpa(summary: RunSummary) -> float:
    """Upper stress limit (kPa) showing the subsoil: the peaks below PLOT_FROM_DEPTH_M."""
    below = summary.depths_m >= PLOT_FROM_DEPTH_M
    values = [p[below] for p in summary.peak_stress_pa.values()]
    values += [max(_classes(summary.risk_classes).bounds) * summary.pc_pa,
               [g.peak_measured_pa for g in summary.gauges.values()]]
    finite = np.concatenate([np.ravel(v) for v in values])
    finite = finite[np.isfinite(finite)]
    return 1.1 * KPA * float(finite.max()) if finite.size and finite.max() > 0 else 1.0


def plot_gauges(run: Run, path: Path) -> Path | None:
    """Measured and predicted stress over time at every gauge, one panel per depth."""
    if not run.gauges:
        return None
    depths = sorted({g.depth_m for g in run.gauges.values()})
    plt = _pyplot()
    fig, axes = plt.subplots(len(depths), 1, figsize=(9, 2.6 * len(depths) + 0.8),
                             sharex=True, squeeze=False)
    predicted_t = [g.predicted_t_s for g in run.gauges.values() if g.predicted_t_s.size]
    colours = plt.get_cmap("tab10")
    for ax, depth in zip(axes[:, 0], depths, strict=True):
        for i, g in enumerate(s for s in run.gauges.values() if s.depth_m == depth):
            label = f"{g.gauge_id} (y {g.lateral_m:+.2f} m)"
            ax.plot(_elapsed(run, g.measured_t_s), g.measured_pa * KPA, color=colours(i),
                    lw=1.2, label=f"measured {label}")
            ax.plot(_elapsed(run, g.predicted_t_s), g.predicted_pa * KPA, color=colours(i),
                    ls="--", lw=1.6, label=f"predicted {g.gauge_id}")
        ax.set_ylabel("sigma_z (kPa)")
        ax.set_title(f"gauges at {depth:.2f} m depth", fontsize=10)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="upper right", ncol=2)
    if predicted_t:
        first = min(t.min() for t in predicted_t)
        last = max(t.max() for t in predicted_t)
        axes[0, 0].set_xlim(*_elapsed(run, [first - 1.0, last + 1.0]))
    axes[-1, 0].set_xlabel("time since start of the run (s)")
    fig.suptitle("Stress at the buried gauges: measured (solid) and predicted (dashed)")
    return _save(fig, path)


def plot_risk_timeline(run: Run, path: Path) -> Path | None:
    """Risk level over time per gear and overall, as coloured bands."""
    if not run.risk_t_s.size:
        return None
    order = np.argsort(run.risk_t_s, kind="stable")
    t = _elapsed(run, run.risk_t_s[order])
    held = hold_durations(run.risk_t_s[order])
    names = run.risk_names
    from matplotlib.patches import Patch

    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(9, 0.55 * len(names) + 1.6))
    for row in range(len(names)):
        levels = run.risk_level[order, row]
        for level, colour in enumerate(LEVEL_COLOURS):
            spans = [(start, width) for start, width, lv in zip(t, held, levels, strict=True)
                     if lv == level and width > 0]
            ax.broken_barh(spans, (row - 0.4, 0.8), facecolors=colour)
    ax.set_yticks(range(len(names)), names)
    ax.invert_yaxis()
    ax.set_xlabel("time since start of the run (s)")
    ax.set_title(f"Compaction risk over time ({run.risk_classes})")
    ax.legend(handles=[Patch(color=c, label=n) for c, n in zip(LEVEL_COLOURS, LEVEL_NAMES,
                                                                 strict=True)],
              loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    ax.grid(axis="x", alpha=0.3)
    return _save(fig, path)


def plot_loads(run: Run, path: Path) -> Path | None:
    """Total vertical load per gear over time (kN)."""
    if not run.load_t_s.size:
        return None
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(9, 4))
    for i, name in enumerate(run.gear_names):
        ax.plot(_elapsed(run, run.load_t_s), run.load_n[:, i] * KPA, label=name)
    ax.set_xlabel("time since start of the run (s)")
    ax.set_ylabel("vertical load (kN)")
    ax.set_title("Load on each running gear")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, ncol=min(4, len(run.gear_names)))
    return _save(fig, path)


def plot_field_map(run: Run, path: Path) -> Path | None:
    """Plot the field map: worst level per cell and the vehicle's tracks (with worked cells)."""
    if run.field_map is None or run.field_map.bounds is None:
        return None
    from soilcomp_ros.mapping.outputs import picture

    fig, ax = _pyplot().subplots(figsize=(9, 7))
    picture(run.field_map, run.risk_classes, ax)
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    fig.set_size_inches(9, min(9.0, max(2.5, 7.5 * abs(y1 - y0) / abs(x1 - x0) + 1.5)))
    return _save(fig, path)


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    _pyplot().close(fig)
    return path


# --- html ------------------------------------------------------------------------------------

def _html_table(header, rows) -> str:
    head = "".join(f"<th>{html.escape(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in row) + "</tr>"
                   for row in rows)
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def render_html(summary: RunSummary, pngs) -> str:
    """Return the report page: title, tables, warnings and the PNGs embedded as base64."""
    parts = [f"<h1>soilcomp_ros run report</h1><p>{html.escape(_title(summary))}</p>"]
    for title, (header, rows) in _sections(summary):
        parts.append(f"<h2>{html.escape(title)}</h2>{_html_table(header, rows)}")
    if summary.advice:
        moment, *said = summary.advice
        items = "".join(f"<li>{html.escape(line)}</li>" for line in said)
        parts.append(f"<h2>What would help</h2><p>{html.escape(moment)}</p><ul>{items}</ul>")
    if summary.field_map:
        lines = "\n".join(summary.field_map)
        parts.append(f"<h2>Field map</h2><pre>{html.escape(lines)}</pre>")
    if summary.warnings:
        items = "".join(f"<li>{html.escape(w)}</li>" for w in summary.warnings)
        parts.append(f"<h2>Warnings</h2><ul>{items}</ul>")
    for png in pngs:
        data = base64.b64encode(Path(png).read_bytes()).decode("ascii")
        parts.append(f'<figure><img alt="{html.escape(Path(png).stem)}" '
                     f'src="data:image/png;base64,{data}"><figcaption>'
                     f"{html.escape(Path(png).name)}</figcaption></figure>")
    style = ("body{font-family:sans-serif;max-width:1000px;margin:2em auto;color:#222}"
             "table{border-collapse:collapse;margin:0.5em 0}td,th{border:1px solid #bbb;"
             "padding:3px 8px;text-align:right}td:first-child,th:first-child{text-align:left}"
             "th{background:#eee}img{max-width:100%}")
    return (f'<!DOCTYPE html><html lang="en"><head><meta charset="utf-8">'
            f"<title>soilcomp_ros run report</title><style>{style}</style></head><body>"
            + "\n".join(parts) + "</body></html>\n")


def write_report(run: Run, summary: RunSummary, out_dir) -> list[Path]:
    """Write the plots, summary.txt and report.html into ``out_dir`` (created if needed).

    Parameters
    ----------
    run : Run
        The time series.
    summary : RunSummary
        Its summary.
    out_dir : path
        Output directory.

    Returns
    -------
    list of Path
        Files written: depth_profile.png, gauge_stress.png (with gauges), risk_timeline.png
        (with verdicts), loads.png (with loads), field_map.png and the map's GeoJSON and
        GeoTIFF (with a field map), summary.txt, report.html.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    pngs = [plot_depth_profile(run, summary, out / FILES["depth"]),
            plot_gauges(run, out / FILES["gauges"]),
            plot_risk_timeline(run, out / FILES["risk"]),
            plot_loads(run, out / FILES["loads"]),
            plot_field_map(run, out / FILES["map"])]
    pngs = [p for p in pngs if p is not None]
    maps = []
    if run.field_map is not None and run.field_map.bounds is not None:
        from soilcomp_ros.mapping.outputs import write_outputs

        maps = write_outputs(run.field_map, run.risk_classes, out)
    text = out / FILES["text"]
    text.write_text(format_summary(summary) + "\n")
    page = out / FILES["html"]
    page.write_text(render_html(summary, pngs))
    return [*pngs, *maps, text, page]
