"""The advice in plain words (no ROS): the sentences of the summary, the report and the message.

:func:`advice_lines` turns an :class:`~soilcomp_ros.physics.advice.Advice` into sentences such
as "Rear tires at 1.8 bar: subsoil at risk at 0.30 m. At 1.0 bar (allowed for 38 kN at 8 km/h):
no risk." or "Inflation cannot help below 0.3 m: take 9 kN off each rear wheel, or wait until
suction reaches 30 kPa." Gears whose advice reads the same and whose names share their first
word (rear_left, rear_right) are said once ("Rear tires", "each rear wheel").
"""
from __future__ import annotations

import math

from soilcomp_ros.physics.advice import SUBSOIL_DEPTH_M, Advice, AdviceReason, GearAdvice
from soilcomp_ros.physics.risk import RiskLevel

LEVEL_WORDS = {RiskLevel.NO_RISK: "no risk", RiskLevel.RISK: "at risk",
               RiskLevel.HIGH_RISK: "at high risk"}
AT_RISK = (AdviceReason.INFLATION_CANNOT_HELP, AdviceReason.RAISE_INFLATION,
           AdviceReason.TIRE_OVERLOADED, AdviceReason.NO_TIRE_DATA, AdviceReason.TRACK)
"""Reasons after which a gear still at risk gets load (and timing) advice."""


def bar(pa: float) -> str:
    """Return a pressure in bar as set on a tire: "1.8 bar", "1.0 bar", "1.12 bar"."""
    text = f"{pa / 1e5:.2f}"
    return f"{text[:-1] if text.endswith('0') else text} bar"


def kn(n: float) -> str:
    """Return a force in kN: whole above 10 kN, one decimal below."""
    return f"{n / 1e3:.0f} kN" if abs(n) >= 10e3 else f"{n / 1e3:.1f} kN"


def kpa(pa: float) -> str:
    """Return a pressure or stress in kPa (three significant digits)."""
    return f"{pa / 1e3:.3g} kPa"


def _where(depth_m: float) -> str:
    return "subsoil" if depth_m >= SUBSOIL_DEPTH_M - 1e-9 else "topsoil"


def _label(name: str) -> str:
    return name.replace("_", " ")


def _groups(gears) -> list[tuple[str, list[GearAdvice]]]:
    """Return the gears in order, those of one first word (rear_*) and equal advice together."""
    groups: list[tuple[str, list[GearAdvice]]] = []
    for gear in gears:
        first = gear.name.split("_")[0]
        for key, members in groups:
            if key == first and _same(members[0], gear):
                members.append(gear)
                break
        else:
            groups.append((first, [gear]))
    return groups


def _same(a: GearAdvice, b: GearAdvice) -> bool:
    """Return whether two gears' sentences would read the same."""
    def words(g: GearAdvice):
        lost = g.load_n - g.max_load_n[RiskLevel.NO_RISK]
        return (g.reason, g.level, bar(g.inflation_pa) if not g.is_track else "",
                bar(g.advised_inflation_pa) if g.has_inflation_advice else "",
                g.advised_level, kn(g.load_n), f"{g.limiting_depth_m:.2f}",
                kn(lost) if math.isfinite(lost) else "")
    return words(a) == words(b)


def _subject(first: str, members: list[GearAdvice]) -> tuple[str, str]:
    """Return ("Rear tires", "each rear wheel") of a group, or one gear's."""
    track = members[0].is_track
    if len(members) > 1:
        return (f"{first.capitalize()} {'tracks' if track else 'tires'}",
                f"each {first} {'track' if track else 'wheel'}")
    name = _label(members[0].name)
    noun = "" if track and name.endswith("track") else (" track" if track else " tire")
    wheel = "" if track and name.endswith("track") else (" track" if track else " wheel")
    return f"{name.capitalize()}{noun}", f"the {name}{wheel}"


def _state(gear: GearAdvice) -> str:
    """Return 'subsoil at risk at 0.30 m' of a gear as it runs."""
    if gear.level == RiskLevel.NO_RISK:
        return "no risk"
    return f"{_where(gear.limiting_depth_m)} {LEVEL_WORDS[gear.level]} at " \
           f"{gear.limiting_depth_m:.2f} m"


def _allowed(gear: GearAdvice, speed_mps: float) -> str:
    return f"allowed for {kn(gear.load_n)} at {speed_mps * 3.6:.0f} km/h"


def _gear_sentences(subject: str, gear: GearAdvice, speed_mps: float) -> list[str]:
    """Return what one gear (or a group reading the same) is told about its inflation."""
    reason = gear.reason
    if reason == AdviceReason.LIFTED:
        return [f"{subject}: off the ground."]
    if reason == AdviceReason.NO_ACTION:
        return []
    if reason in (AdviceReason.TRACK, AdviceReason.NO_TIRE_DATA) and \
            gear.level == RiskLevel.NO_RISK:
        return []
    if reason == AdviceReason.TRACK:
        return [f"{subject}: {_state(gear)}."]
    if reason == AdviceReason.NO_TIRE_DATA:
        return [f"{subject} at {bar(gear.inflation_pa)}: {_state(gear)}; no load/inflation "
                "table for the tire: load advice only."]
    if reason == AdviceReason.TIRE_OVERLOADED:
        return [f"{subject} at {bar(gear.inflation_pa)}: {_state(gear)}; overloaded: "
                f"{gear.note}."]
    advised = LEVEL_WORDS[gear.advised_level]
    if reason == AdviceReason.RAISE_INFLATION:
        return [f"{subject} at {bar(gear.inflation_pa)}: {_state(gear)}; {gear.note}. Raise to "
                f"{bar(gear.advised_inflation_pa)} ({_allowed(gear, speed_mps)}): "
                f"{advised} ({gear.advised_ratio:.2f} x Pc)."]
    head = f"{subject} at {bar(gear.inflation_pa)}: {_state(gear)}"
    if gear.note:
        head += f", {gear.note}"
    if reason == AdviceReason.LOWER_INFLATION:
        return [f"{head}. At {bar(gear.advised_inflation_pa)} ({_allowed(gear, speed_mps)}): "
                f"{advised}."]
    return [f"{head}. At {bar(gear.advised_inflation_pa)}, the lowest "
            f"{_allowed(gear, speed_mps)}: still {advised} ({gear.advised_ratio:.2f} x Pc)."]


def _timing(advice: Advice) -> str:
    """Return 'wait until suction reaches 30 kPa', or the firmer soil needed, or ''."""
    if math.isfinite(advice.required_suction_pa):
        return f"wait until suction reaches {kpa(advice.required_suction_pa)}"
    if math.isnan(advice.suction_pa):
        return (f"wait for a firmer soil (Pc {kpa(advice.required_pc_pa)} at "
                f"{advice.limiting_depth_m:.2f} m; now {kpa(advice.pc_pa)})")
    return ""


def _load_sentence(subject_each: str, gear: GearAdvice, advice: Advice) -> str:
    """Return 'Inflation cannot help below 0.3 m: take 9 kN off each rear wheel, ...'."""
    limit = gear.max_load_n[RiskLevel.NO_RISK]
    take = f"take {kn(gear.load_n - limit)} off {subject_each}" if math.isfinite(limit) \
        else "no load on it is at no risk"
    timing = _timing(advice)
    where = f"below {SUBSOIL_DEPTH_M:g} m" if gear.limiting_depth_m >= SUBSOIL_DEPTH_M - 1e-9 \
        else "within its table"
    opening = {AdviceReason.INFLATION_CANNOT_HELP: f"Inflation cannot help {where}",
               AdviceReason.RAISE_INFLATION: "Its table allows no lower pressure",
               AdviceReason.TIRE_OVERLOADED: "No pressure carries the load",
               AdviceReason.NO_TIRE_DATA: "Load advice",
               AdviceReason.TRACK: "Load advice"}[gear.reason]
    return f"{opening}: {take}{', or ' + timing if timing else ''}."


def _plan_pressures(advice: Advice) -> str:
    """Return ', the rear left tire at 1.0 bar' for the tires the load plan sets anew."""
    groups: dict[tuple[str, str], list[str]] = {}
    for g in advice.gears:
        if not g.is_track and abs(g.plan_inflation_pa - g.inflation_pa) > 1e3:
            groups.setdefault((g.name.split("_")[0], bar(g.plan_inflation_pa)), []).append(
                g.name)
    changed = [f"the {first} tires at {pressure}" if len(names) > 1 else
               f"the {_label(names[0])} tire at {pressure}"
               for (first, pressure), names in groups.items()]
    return f", {' and '.join(changed)}" if changed else ""


def _vehicle_load(advice: Advice) -> str:
    site = advice.load_site.replace("_", " ")
    no_risk = advice.load_change_n[RiskLevel.NO_RISK]
    risk = advice.load_change_n[RiskLevel.RISK]
    carried = advice.site_load_n
    now = f" ({kn(carried)} on it now)" if carried is not None and math.isfinite(carried) else ""
    tires = _plan_pressures(advice)
    if math.isfinite(no_risk):
        if no_risk >= 0.0:
            return (f"The {site} could carry {kn(no_risk)} more{now} and the machine stay at "
                    f"no risk{tires}.")
        return f"Take {kn(-no_risk)} off the {site}{now} for no risk{tires}."
    note = advice.load_change_note
    text = note[:1].upper() + note[1:]
    if advice.level == RiskLevel.HIGH_RISK and math.isfinite(risk) and risk < 0.0:
        text += f"{'; t' if text else 'T'}aking {kn(-risk)} off the {site} brings the machine " \
                f"to risk{tires}"
    return f"{text}." if text else ""


def advice_lines(advice: Advice) -> list[str]:
    """Return the advice in plain words, one sentence (or two) per line.

    The overall verdict first; then, per gear or group of gears reading the same, its
    inflation and, while it stays at risk, the load to take off it or the timing (the
    suction, or the firmer soil, at which the machine would be at no risk); then the load
    change at the vehicle's load site; the speed note when the tire tables were read at an
    assumed speed.
    """
    lines = [f"Overall {LEVEL_WORDS[advice.level]}: sigma_z {advice.worst_ratio:.2f} x Pc at "
             f"{advice.limiting_depth_m:.2f} m ({advice.classes.name})."]
    for first, members in _groups(advice.gears):
        subject, each = _subject(first, members)
        gear = members[0]
        lines += _gear_sentences(subject, gear, advice.speed_mps)
        still = gear.advised_level if gear.has_inflation_advice else gear.level
        if gear.reason in AT_RISK and still > RiskLevel.NO_RISK:
            lines.append(_load_sentence(each, gear, advice))
    vehicle = _vehicle_load(advice)
    if vehicle:
        lines.append(vehicle)
    if advice.level > RiskLevel.NO_RISK and advice.moisture_note and \
            math.isfinite(advice.suction_pa):
        lines.append(f"Drier soil: {advice.moisture_note}.")
    if advice.speed_note:
        lines.append(f"Note: {advice.speed_note}.")
    return lines
