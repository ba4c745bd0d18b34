"""Summary text, plots (PNG) and one self-contained HTML page of an analysed run.

:func:`format_summary` prints a :class:`~soilcomp_ros.bag.summary.RunSummary`: a verdict in
plain words per running gear, what was run (vehicle, soil, field, date, bag), then the
tables; :func:`write_report` writes the depth profile, the risk along the run, the stress at
the gauges and the loads as PNG (matplotlib, Agg) and ``report.html``: the verdicts, the
pictures with captions, what sigma_z, Pc and the risk classes are and where they come from,
then the tables, with the PNGs embedded (base64), so the page can be mailed or archived alone.
"""
from __future__ import annotations

import base64
import datetime
import html
import math
from pathlib import Path

import numpy as np

from soilcomp_ros.bag.common import shown_path
from soilcomp_ros.bag.run import NOT_ASSESSED, Run
from soilcomp_ros.bag.summary import RunSummary, hold_durations
from soilcomp_ros.physics.risk import RISK_CLASSES, TERRANIMO

REPORT_DEPTHS_M = (0.1, 0.2, 0.3, 0.5, 0.8)
"""Depths of the summary table (m)."""
LEVEL_NAMES = ("no risk", "risk", "high risk", "not assessed")
LEVEL_COLOURS = ("#4caf50", "#ff9800", "#d32f2f", "#9e9e9e")
BAND_ALPHA = 0.18
"""Opacity of the shaded risk bands behind the curves."""
KPA = 1e-3
RISK_MIN_DEPTH_M = 0.3
"""risk_min_depth of a run that does not say its own (the comparator's default, m)."""
NEAR_CURVES = 0.02
"""Curves closer than this share of their largest value are drawn as one, both named."""
SIDES = ("left", "right")
"""Words of a gear name that say its side: gears differing only in them form a pair."""
DPI = 110
FILES = {"depth": "depth_profile.png", "gauges": "gauge_stress.png",
         "risk": "risk_timeline.png", "loads": "loads.png", "html": "report.html",
         "text": "summary.txt", "map": "field_map.png"}
SOURCES = {
    "sigma_z": "sigma_z is the vertical stress the machine causes in the soil at a depth. It "
               "is predicted under every running gear from its load and contact patch (tires: "
               "Keller 2005; tracks: the pressure along the support surface, seed 001 "
               "eq. 1-4), spread down by Frohlich's point-load summation with the soil's "
               "concentration factor (seed 000 eq. 14 and 21); 'vehicle' superposes all gears.",
    "Pc": "Pc, the precompression stress, is the largest stress the soil has carried so far: "
          "a stress above it compacts the soil further, and lastingly. Its profile is the "
          "soil description's (measured, assumed, or from a pedotransfer function: Severiano "
          "et al. 2013, Schjonning and Lamande 2018), or the live one of a moisture reading.",
    "terranimo": "Risk classes of Terranimo (Stettler et al. 2014, as the R package "
                 "soilphysics transcribes them): sigma_z below 0.5 x Pc no risk, from 0.5 to "
                 "1.1 x Pc risk, 1.1 x Pc and above high risk.",
    "horn_fleige": "Risk classes after Horn and Fleige: sigma_z below 0.66 x Pc no risk, from "
                   "0.66 to 1.25 x Pc risk (stress approaching or just exceeding Pc, within "
                   "the uncertainty of Pc), 1.25 x Pc and above high risk.",
}
"""What the report's quantities are and where they come from (the physics docstrings)."""
CAPTIONS = {
    "depth": "Peak vertical stress sigma_z over the run against depth, per running gear, "
             "before the soil's precompression stress Pc. The shaded bands are the risk "
             "classes; the grey layer at the top is not assessed (above risk_min_depth).",
    "risk": "Compaction risk along the run: sigma_z / Pc at the worst assessed depth, per "
            "running gear, over the shaded risk classes; grey: no verdict.",
    "gauges": "Stress at the buried gauges over time: measured (solid) and predicted "
              "(dashed), one panel per depth.",
    "loads": "Vertical load on each running gear over time.",
    "map": "Field map: the worst risk level in every cell the running gears passed, and the "
           "vehicle's track.",
}
"""Caption of every picture of the report."""


# --- verdicts in plain words -----------------------------------------------------------------

def _classes(name: str):
    return RISK_CLASSES.get(name, TERRANIMO)


def _min_depth(summary: RunSummary) -> float:
    value = summary.info.get("risk_min_depth_m")
    return RISK_MIN_DEPTH_M if value is None else float(value)


def _percent(part: float, whole: float) -> str:
    share = 100.0 * part / whole if whole > 0 else 0.0
    if 0 < share < 1:
        return "<1 %"
    if 99 < share < 100:
        return ">99 %"
    return f"{share:.0f} %"


def _depth_range(summary: RunSummary, name: str, level: int) -> str:
    """Assessed depths where the peak sigma_z of ``name`` reaches ``level`` ("0.30-0.45 m")."""
    classes = _classes(summary.risk_classes)
    if name not in summary.peak_stress_pa or not summary.pc_pa.size:
        return ""
    bound = next(b for b, lv in zip(classes.bounds, classes.levels[1:], strict=True)
                 if lv >= level)
    depths = summary.depths_m
    hit = depths[(depths >= _min_depth(summary) - 1e-9)
                 & (summary.peak_stress_pa[name] >= bound * summary.pc_pa)]
    if not hit.size:
        return ""
    return f"{hit[0]:.2f} m" if hit[0] == hit[-1] else f"{hit[0]:.2f}-{hit[-1]:.2f} m"


def _gear_verdict(summary: RunSummary, name: str) -> str:
    """Return the verdict of one gear (or "overall") without its subject."""
    seconds = summary.time_at_level_s[name]
    total = float(np.sum(seconds))
    worst = summary.worst_level[name]
    if worst < 0:
        return ": not assessed (no verdict)."
    unassessed = f" ({_percent(seconds[NOT_ASSESSED], total)} of the run not assessed)" \
        if seconds[NOT_ASSESSED] > 0 else ""
    if worst == 0:
        return f": no risk{' where assessed' if unassessed else ''}{unassessed}."
    layer = "the subsoil" if _min_depth(summary) > 0 else "the soil"
    parts = []
    for level in range(1, worst + 1):
        at_least = float(np.sum(seconds[level:NOT_ASSESSED]))
        depths = _depth_range(summary, name, level)
        parts.append((LEVEL_NAMES[level], f" at {depths}" if depths else "",
                      _percent(at_least, total)))
    if seconds[1] == 0 and worst == 2:
        parts = parts[1:]
    (level_name, where, share), *more = parts
    text = f" put {layer} at {level_name}{where} for {share} of the run"
    text += "".join(f", at {n}{w} for {s}" for n, w, s in more)
    return text + f"{unassessed}."


def _gear_label(names: list[str], summary: RunSummary) -> str:
    """'Rear tires' for rear_left and rear_right, 'Tracks', 'Front left tire', ..."""
    words = names[0].split("_")
    kind = "track" if _is_track(names[0], summary) else "tire"
    if len(names) > 1:
        stem = [w for w in words if w not in (*SIDES, kind)]
        return " ".join([*stem, kind + "s"]).capitalize()
    return " ".join([*(w for w in words if w != kind), kind]).capitalize()


def _is_track(gear: str, summary: RunSummary) -> bool:
    """Whether a gear is a crawler track: by its contact patches' model, else by its name.

    The run knows a gear's kind from its patches (``info["tracks"]``, ``info["tires"]``); a
    gear no patch told of (none recorded, or only lifted ones) is a track when a word of its
    name is "track".
    """
    if gear in summary.info.get("tracks", ()):
        return True
    return gear not in summary.info.get("tires", ()) and "track" in gear.split("_")


def verdict_lines(summary: RunSummary) -> list[str]:
    """Return one plain-language verdict per running gear (a pair of sides as one).

    E.g. "Rear tires put the subsoil at high risk at 0.30-0.45 m for 100 % of the run.",
    "Front tires: no risk."; the depths are those at and below risk_min_depth where the peak
    sigma_z reaches the level's bound; the share is of the whole run. A gear is a
    tire or a track as its contact patches say (by its name when no patch said). When the
    gears' superposed stress is worse than every gear alone, a line says so.
    """
    gears = [n for n in summary.time_at_level_s if n != "overall"]
    if not gears:
        return ["No verdict: the run has no risk assessment."]
    verdicts = {name: _gear_verdict(summary, name) for name in gears}
    groups: dict[tuple, list[str]] = {}
    for name in gears:
        stem = tuple(w for w in name.split("_") if w not in SIDES)
        groups.setdefault((stem, verdicts[name]), []).append(name)
    lines = []
    for (_, verdict), names in groups.items():
        subject = _gear_label(names, summary)
        if verdict.startswith(" put") and len(names) == 1:
            verdict = verdict.replace(" put", " puts", 1)
        lines.append(subject + verdict)
    overall = summary.worst_level.get("overall", -1)
    if overall > max(summary.worst_level[n] for n in gears) and "vehicle" in \
            summary.peak_stress_pa:
        depths = _depth_range(summary, "vehicle", overall)
        lines.append(f"All gears together (their stresses superposed): {LEVEL_NAMES[overall]}"
                     f"{f' at {depths}' if depths else ''}.")
    return lines


def about_lines(summary: RunSummary) -> list[str]:
    """Return what was run: vehicle, soil, field, date, length, bag(s) and the expectation."""
    info = summary.info
    date = "unknown"
    if math.isfinite(summary.start_s):
        moment = datetime.datetime.fromtimestamp(summary.start_s, datetime.UTC)
        date = moment.strftime("%Y-%m-%d %H:%M UTC")
    travelled = f", {summary.distance_m:.1f} m travelled" \
        if math.isfinite(summary.distance_m) else ""
    source = "recording of the live graph" if summary.source == "recorded" \
        else "offline analysis of the sensor inputs"
    unknown = "not recorded (the nodes' /diagnostics name it)"
    lines = [f"Vehicle: {info.get('vehicle', unknown)}. Soil: {info.get('soil', unknown)}. "
             f"Field: {summary.field or 'no field map (no GNSS positions)'}.",
             f"Date: {date}, {_number(summary.duration_s)} s{travelled}.",
             f"Bag: {', '.join(shown_path(b) for b in summary.bags)} ({source})."]
    if info.get("name"):
        expected = f", expected {info['expected_risk'].replace('_', ' ')}" \
            if info.get("expected_risk") else ""
        lines.append(f"Scenario: {info['name']}{expected}; overall worst: "
                     f"{_worst_text(summary)}.")
    return lines


def _worst_text(summary: RunSummary) -> str:
    worst = summary.worst_level.get("overall", -1)
    return LEVEL_NAMES[worst] if worst >= 0 else "no assessed verdict"


def explanation_lines(summary: RunSummary) -> list[str]:
    """Return what sigma_z, Pc and the run's risk classes are, with their sources."""
    classes = summary.risk_classes or _classes(summary.risk_classes).name
    lines = [SOURCES["sigma_z"], SOURCES["Pc"]]
    if classes in SOURCES:
        lines.append(SOURCES[classes])
    lines.append(f"Risk is judged at {_min_depth(summary):.2f} m (risk_min_depth) and deeper: "
                 "the plough layer above is loosened every season, and its stress is shown "
                 "but not assessed.")
    return lines


# --- tables ----------------------------------------------------------------------------------

def _number(value: float, digits: int = 1) -> str:
    return "-" if value is None or not math.isfinite(value) else f"{value:.{digits}f}"


def _table_depths(summary: RunSummary) -> list[float]:
    depths = summary.depths_m
    return [d for d in REPORT_DEPTHS_M if depths.size and depths[0] <= d <= depths[-1]]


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


def gaps_table(summary: RunSummary) -> tuple[list[str], list[list[str]]]:
    """Header and rows: every interval without a verdict, then their total."""
    header = ["from (s)", "length (s)", "reason"]
    rows = [[_number(g.start_s), _number(g.length_s), g.reason] for g in summary.gaps]
    rows.append(["total", _number(summary.unassessed_s),
                 f"{100 * summary.unassessed_s / summary.duration_s:.1f} % of the run"
                 if summary.duration_s > 0 else ""])
    return header, rows


def _gauge_title(summary: RunSummary) -> str:
    """Return the gauge table's title, citing the paper of the vehicle's kind (tires/tracks)."""
    gears = [n for n in summary.peak_stress_pa if n != "vehicle"]
    if gears and all(_is_track(n, summary) for n in gears):
        depths = "/".join(f"{100 * d:.0f}" for d in sorted({g.depth_m
                                                             for g in summary.gauges.values()}))
        return (f"Gauges under the tracks at {depths} cm: predicted against measured stress "
                "(seed 001 Table 1 measured a crawler so)")
    return "Gauges: predicted against measured stress (r and bias, as seed 000 Tables 2-4)"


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
        sections.append((_gauge_title(summary), gauge_table(summary)))
    return sections


def format_summary(summary: RunSummary) -> str:
    """Return the summary as text: verdicts, what was run, tables (kPa, m, s), advice.

    Parameters
    ----------
    summary : RunSummary
        From :func:`soilcomp_ros.bag.summary.summarize`.

    Returns
    -------
    str
        One verdict per running gear in plain words (:func:`verdict_lines`), vehicle, soil,
        field, date and bag (:func:`about_lines`), then peak stress per gear at
        0.1/0.2/0.3/0.5/0.8 m with Pc and the class lines, time at each risk level, gauge
        agreement, what would help, the field map, warnings.
    """
    parts = [*verdict_lines(summary), "", *about_lines(summary)]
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


def _same_curves(curves: dict) -> list[tuple[str, np.ndarray]]:
    """Group curves that would hide one another: [(label, values), ...] in order.

    Equal curves (NaN equal to NaN) get the label "a = b"; curves within NEAR_CURVES of
    their largest value everywhere "a ≈ b (within 2 %)"; each group is drawn once.
    """
    groups: list[list] = []
    for name, values in curves.items():
        group = next((g for g in groups if _near(g[1], values)), None)
        if group is None:
            groups.append([[name], values, True])
        else:
            group[0].append(name)
            group[2] = group[2] and np.array_equal(group[1], values, equal_nan=True)
    return [(" = ".join(names) if exact else
             f"{' ≈ '.join(names)} (within {100 * NEAR_CURVES:g} %)", values)
            for names, values, exact in groups]


def _near(a: np.ndarray, b: np.ndarray) -> bool:
    if a.shape != b.shape or not np.array_equal(np.isfinite(a), np.isfinite(b)):
        return False
    finite = np.isfinite(a)
    if not finite.any():
        return True
    scale = float(np.max(np.abs(a[finite])))
    return bool(np.all(np.abs(a[finite] - b[finite]) <= NEAR_CURVES * scale))


def _legend_outside(ax, **kwargs) -> None:
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0,
              fontsize=8, **kwargs)


MARKERS = ("o", "s", "^", "D", "v", "P", "X")
LINES = ("-", "--", ":", "-.")
"""Line styles in turn: a curve over another one still shows the one below."""


def _class_bands(summary: RunSummary, min_depth: float):
    """Yield (level, depths, lower, upper) in Pa of every class band, from ``min_depth`` down."""
    classes = _classes(summary.risk_classes)
    depths = summary.depths_m
    below = depths > min_depth
    d = np.concatenate([[min_depth], depths[below]])
    pc = np.concatenate([[summary.pc_at(min_depth)], summary.pc_pa[below]])
    edges = [0.0, *classes.bounds, math.inf]
    for level, lo, hi in zip(classes.levels, edges[:-1], edges[1:], strict=True):
        yield level, d, lo * pc, hi * pc


def plot_depth_profile(run: Run, summary: RunSummary, path: Path) -> Path:
    """Peak sigma_z against depth per gear over the shaded risk classes of Pc; save to path.

    Equal curves (the two sides of an axle) are drawn once with all their names; the layer
    above risk_min_depth is greyed as not assessed; the stress axis holds every curve whole.
    """
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(10, 6.5), layout="constrained")
    depths = summary.depths_m
    xmax = _stress_axis_kpa(summary)
    min_depth = _min_depth(summary)
    if summary.pc_pa.size:
        shaded = set()
        for level, d, lower, upper in _class_bands(summary, min_depth):
            label = None if level in shaded else f"{LEVEL_NAMES[level]} (class band)"
            shaded.add(level)
            ax.fill_betweenx(d, lower * KPA, np.minimum(upper * KPA, xmax), lw=0,
                             color=LEVEL_COLOURS[level], alpha=BAND_ALPHA, label=label)
    if min_depth > 0.0:
        ax.axhspan(0.0, min_depth, color=LEVEL_COLOURS[NOT_ASSESSED], alpha=0.35, lw=0,
                   label=f"not assessed (above risk_min_depth {min_depth:.2f} m)")
        ax.text(0.99 * xmax, min_depth / 2, "not assessed", ha="right", va="center",
                fontsize=9, color="0.25")
    colours = plt.get_cmap("tab10")
    curves = {n: p for n, p in summary.peak_stress_pa.items() if n != "vehicle"}
    if "vehicle" in summary.peak_stress_pa:     # a wide halo: a gear curve on it stays seen
        ax.plot(summary.peak_stress_pa["vehicle"] * KPA, depths, color="black", lw=6.0,
                alpha=0.2, solid_capstyle="butt",
                label="peak sigma_z vehicle (all gears superposed)")
    for i, (names, peak) in enumerate(_same_curves(curves)):
        ax.plot(peak * KPA, depths, color=colours(i), lw=1.8, ls=LINES[i % len(LINES)],
                marker=MARKERS[i % len(MARKERS)], markersize=5, markevery=2,
                label=f"peak sigma_z {names}")
    if summary.pc_pa.size:
        ax.plot(summary.pc_pa * KPA, depths, color="saddlebrown", lw=2.2, label="Pc")
        for bound in _classes(summary.risk_classes).bounds:
            ax.plot(bound * summary.pc_pa * KPA, depths, color="saddlebrown", ls=":", lw=1.0)
    gauges = [g for g in summary.gauges.values() if math.isfinite(g.peak_measured_pa)]
    if gauges:
        ax.scatter([g.peak_measured_pa * KPA for g in gauges], [g.depth_m for g in gauges],
                   marker="o", facecolors="none", edgecolors="crimson", s=45, zorder=5,
                   label="peak measured at gauges")
    bottom = depths[-1] if depths.size else 1.0
    ax.set_ylim(bottom + 0.02, -0.02)
    ax.set_xlim(0.0, xmax)
    ax.set_xlabel("vertical stress (kPa)")
    ax.set_ylabel("depth (m)")
    ax.set_title("Peak vertical stress over the run against precompression stress Pc "
                 "(dotted: the class bounds)", fontsize=10)
    ax.grid(alpha=0.3)
    _legend_outside(ax)
    return _save(fig, path)


def _stress_axis_kpa(summary: RunSummary) -> float:
    """Upper stress limit (kPa) that holds every curve whole: the largest value, plus 5 %."""
    values = [*summary.peak_stress_pa.values(),
              max(_classes(summary.risk_classes).bounds) * summary.pc_pa,
              [g.peak_measured_pa for g in summary.gauges.values()]]
    finite = np.concatenate([np.ravel(v) for v in values])
    finite = finite[np.isfinite(finite)]
    return 1.05 * KPA * float(finite.max()) if finite.size and finite.max() > 0 else 1.0


def plot_gauges(run: Run, path: Path) -> Path | None:
    """Measured and predicted stress over time at every gauge, one panel per depth."""
    if not run.gauges:
        return None
    depths = sorted({g.depth_m for g in run.gauges.values()})
    plt = _pyplot()
    fig, axes = plt.subplots(len(depths), 1, figsize=(10, 2.6 * len(depths) + 0.8),
                             sharex=True, squeeze=False, layout="constrained")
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
        _legend_outside(ax)
    if predicted_t:
        first = min(t.min() for t in predicted_t)
        last = max(t.max() for t in predicted_t)
        axes[0, 0].set_xlim(*_elapsed(run, [first - 1.0, last + 1.0]))
    axes[-1, 0].set_xlabel("time since start of the run (s)")
    fig.suptitle("Stress at the buried gauges: measured (solid) and predicted (dashed)")
    return _save(fig, path)


def plot_risk_timeline(run: Run, path: Path) -> Path | None:
    """sigma_z / Pc per gear along the run (distance, else time) over the shaded classes.

    The x axis is the distance travelled when the run has ground speed, else the time; the
    intervals without a verdict are grey; gears with equal ratios are drawn once.
    """
    if not run.risk_t_s.size:
        return None
    order = np.argsort(run.risk_t_s, kind="stable")
    t = run.risk_t_s[order]
    held = hold_durations(t)
    distance = run.distance_at(t)
    if distance is None:
        x, x_end = _elapsed(run, t), _elapsed(run, t + held)
        xlabel = "time since start of the run (s)"
    else:
        x, x_end = distance, run.distance_at(t + held)
        xlabel = "distance travelled (m)"
    ratio = run.risk_ratio[order]
    levels = run.risk_level[order]
    classes = _classes(run.risk_classes)
    top = max(1.15 * float(np.nanmax(ratio)) if np.isfinite(ratio).any() else 0.0,
              1.3 * max(classes.bounds))
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(10, 4.2), layout="constrained")
    edges = [0.0, *classes.bounds, top]
    shaded = set()
    for level, lo, hi in zip(classes.levels, edges[:-1], edges[1:], strict=True):
        ax.axhspan(lo, hi, color=LEVEL_COLOURS[level], alpha=BAND_ALPHA, lw=0,
                   label=None if level in shaded else LEVEL_NAMES[level])
        shaded.add(level)
    unassessed = levels[:, 0] == NOT_ASSESSED
    for i, (start, end) in enumerate(zip(x[unassessed], x_end[unassessed], strict=True)):
        ax.axvspan(start, end, color=LEVEL_COLOURS[NOT_ASSESSED], alpha=0.5, lw=0,
                   label="no verdict" if i == 0 else None)
    colours = plt.get_cmap("tab10")
    curves = {n: ratio[:, i] for i, n in enumerate(run.risk_names) if n != "overall"}
    if "overall" in run.risk_names:             # a wide halo, as in the depth profile
        ax.plot(x, ratio[:, run.risk_names.index("overall")], color="black", lw=6.0,
                alpha=0.2, label="overall (with the gears superposed)")
    for i, (names, values) in enumerate(_same_curves(curves)):
        ax.plot(x, values, color=colours(i), lw=1.4, ls=LINES[i % len(LINES)], label=names)
    ax.set_ylim(0.0, top)
    ax.set_xlim(float(x[0]), float(max(x_end[-1], x[-1])))
    ax.set_xlabel(xlabel)
    ax.set_ylabel("sigma_z / Pc at the worst depth")
    ax.set_title(f"Compaction risk along the run ({run.risk_classes or classes.name} classes)",
                 fontsize=10)
    ax.grid(alpha=0.3)
    _legend_outside(ax)
    return _save(fig, path)


def plot_loads(run: Run, path: Path) -> Path | None:
    """Total vertical load per gear over time (kN)."""
    if not run.load_t_s.size:
        return None
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(10, 4), layout="constrained")
    curves = {name: run.load_n[:, i] for i, name in enumerate(run.gear_names)}
    for i, (names, values) in enumerate(_same_curves(curves)):
        ax.plot(_elapsed(run, run.load_t_s), values * KPA, ls=LINES[i % len(LINES)],
                marker=MARKERS[i % len(MARKERS)],
                markevery=max(1, values.size // 12), markersize=4, label=names)
    ax.set_xlabel("time since start of the run (s)")
    ax.set_ylabel("vertical load (kN)")
    ax.set_title("Load on each running gear")
    ax.grid(alpha=0.3)
    _legend_outside(ax)
    return _save(fig, path)


def plot_field_map(run: Run, path: Path) -> Path | None:
    """Plot the field map: worst level per cell and the vehicle's tracks (with worked cells)."""
    if run.field_map is None or run.field_map.bounds is None:
        return None
    from soilcomp_ros.mapping.outputs import picture

    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(9, 7), layout="constrained")
    picture(run.field_map, run.risk_classes, ax)
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    fig.set_size_inches(9, min(9.0, max(2.5, 7.5 * abs(y1 - y0) / abs(x1 - x0) + 1.5)))
    return _save(fig, path, tight=True)     # the equal aspect leaves a narrow field white space


def _save(fig, path: Path, tight: bool = False) -> Path:
    """Save ``fig`` as PNG to ``path`` and close it; ``tight``: cropped to what is drawn."""
    fig.savefig(path, dpi=DPI, bbox_inches="tight" if tight else None)
    _pyplot().close(fig)
    return path


# --- html ------------------------------------------------------------------------------------

def _html_table(header, rows) -> str:
    head = "".join(f"<th>{html.escape(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in row) + "</tr>"
                   for row in rows)
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def _paragraphs(lines, css: str = "") -> str:
    cls = f' class="{css}"' if css else ""
    return "".join(f"<p{cls}>{html.escape(line)}</p>" for line in lines)


def _caption(png: Path) -> str:
    key = next((k for k, name in FILES.items() if name == Path(png).name), "")
    return CAPTIONS.get(key, Path(png).stem)


def render_html(summary: RunSummary, pngs) -> str:
    """Return the report page: verdicts, what was run, advice, pictures, sources, tables.

    The PNGs are embedded as base64, each in a figure with its caption.
    """
    parts = ["<h1>Soil compaction report</h1>",
             f'<section id="verdict">{_paragraphs(verdict_lines(summary), "verdict")}'
             "</section>",
             f'<section id="about">{_paragraphs(about_lines(summary))}</section>']
    if summary.advice:
        moment, *said = summary.advice
        items = "".join(f"<li>{html.escape(line)}</li>" for line in said)
        parts.append(f"<h2>What would help</h2><p>{html.escape(moment)}</p><ul>{items}</ul>")
    for png in pngs:
        data = base64.b64encode(Path(png).read_bytes()).decode("ascii")
        caption = html.escape(_caption(png))
        parts.append(f'<figure><img alt="{caption}" src="data:image/png;base64,{data}">'
                     f"<figcaption>{caption} ({html.escape(Path(png).name)})</figcaption>"
                     "</figure>")
    parts.append(f"<h2>How to read this report</h2>{_paragraphs(explanation_lines(summary))}")
    for title, (header, rows) in _sections(summary):
        parts.append(f"<h2>{html.escape(title)}</h2>{_html_table(header, rows)}")
    if summary.field_map:
        lines = "\n".join(summary.field_map)
        parts.append(f"<h2>Field map</h2><pre>{html.escape(lines)}</pre>")
    if summary.warnings:
        items = "".join(f"<li>{html.escape(w)}</li>" for w in summary.warnings)
        parts.append(f"<h2>Warnings</h2><ul>{items}</ul>")
    style = ("body{font-family:sans-serif;max-width:1150px;margin:2em auto;color:#222}"
             "p.verdict{font-size:1.25em;font-weight:bold;margin:0.3em 0}"
             "#about{color:#444;margin-bottom:1em}"
             "table{border-collapse:collapse;margin:0.5em 0}td,th{border:1px solid #bbb;"
             "padding:3px 8px;text-align:right}td:first-child,th:first-child{text-align:left}"
             "th{background:#eee}img{max-width:100%}figure{margin:1.5em 0}"
             "figcaption{color:#444;font-size:0.95em}")
    return (f'<!DOCTYPE html><html lang="en"><head><meta charset="utf-8">'
            f"<title>Soil compaction report</title><style>{style}</style></head><body>"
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
        Files written: depth_profile.png, risk_timeline.png (with verdicts), field_map.png
        (with a field map), gauge_stress.png (with gauges), loads.png (with loads), the
        map's GeoJSON and GeoTIFF (with a field map), summary.txt, report.html. A plot the
        run has none for is removed from ``out_dir`` (an earlier report's).
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    pngs = [plot_depth_profile(run, summary, out / FILES["depth"]),
            plot_risk_timeline(run, out / FILES["risk"]),
            plot_field_map(run, out / FILES["map"]),
            plot_gauges(run, out / FILES["gauges"]),
            plot_loads(run, out / FILES["loads"])]
    for name, p in zip(("depth", "risk", "map", "gauges", "loads"), pngs, strict=True):
        if p is None:                       # none in this run: not an earlier run's either
            (out / FILES[name]).unlink(missing_ok=True)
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
