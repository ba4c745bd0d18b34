"""The advisor's messages: ContactPatches in as an operating point, the advice out as Advice.

Reading uses ``convert.estimate_from_msg`` (every patch checked, as the stress node reads
them); the loads and shifts come from the same ContactPatch fields.
"""
from __future__ import annotations

import math

from std_msgs.msg import Header

from soilcomp_ros.msg import Advice, ContactPatches, GearAdvice, RiskAssessment
from soilcomp_ros.nodes import convert
from soilcomp_ros.physics.advice import OperatingPoint
from soilcomp_ros.physics.risk import RiskLevel
from soilcomp_ros.pipeline.advisor import AdviceSample
from soilcomp_ros.pipeline.chain import stamp_seconds


def point_from_msg(msg: ContactPatches, vehicle) -> tuple[float, OperatingPoint | None, str,
                                                          str]:
    """Return (stamp s, operating point or None, degraded reason, not-assessed reason).

    The point holds each gear's load, load shifts and inflation and the checked patches; None
    (with the reason) when the sample was not assessed or its patches are unusable.
    """
    estimate = convert.estimate_from_msg(msg, vehicle)
    if estimate.not_assessed_reason:
        return estimate.stamp_s, None, estimate.degraded_reason, estimate.not_assessed_reason
    gears = msg.patches
    inflation = {p.gear_name: p.inflation_pressure for p in gears
                 if math.isfinite(p.inflation_pressure)}
    point = OperatingPoint([p.load for p in gears], [p.lateral_shift for p in gears],
                           [p.longitudinal_shift for p in gears], inflation, None,
                           estimate.patches)
    return stamp_seconds(msg.header), point, estimate.degraded_reason, ""


def _level(level: RiskLevel | None) -> int:
    return RiskAssessment.NOT_ASSESSED if level is None else int(level)


def _gear_msg(gear) -> GearAdvice:
    allowed = gear.allowed
    return GearAdvice(
        name=gear.name, is_track=gear.is_track, reason=int(gear.reason), note=gear.note,
        load=gear.load_n, inflation=gear.inflation_pa, level=int(gear.level),
        worst_ratio=gear.worst_ratio, limiting_depth=gear.limiting_depth_m,
        min_inflation=allowed.low_pa if allowed is not None else math.nan,
        max_inflation=allowed.high_pa if allowed is not None else math.nan,
        advised_inflation=gear.advised_inflation_pa, advised_level=int(gear.advised_level),
        advised_ratio=gear.advised_ratio,
        max_load_no_risk=gear.max_load_n[RiskLevel.NO_RISK],
        max_load_risk=gear.max_load_n[RiskLevel.RISK],
        plan_load=gear.plan_load_n, plan_inflation=gear.plan_inflation_pa)


def advice_msg(head: Header, sample: AdviceSample, classes_name: str) -> Advice:
    """Return the Advice message of an AdviceSample (NOT_ASSESSED, with the reason, if none)."""
    nan = math.nan
    msg = Advice(header=head, risk_classes=classes_name, summary=list(sample.lines),
                 degraded=bool(sample.degraded_reason), degraded_reason=sample.degraded_reason,
                 not_assessed_reason=sample.not_assessed_reason)
    advice = sample.advice
    if advice is None:
        msg.level = msg.advised_level = msg.plan_level = RiskAssessment.NOT_ASSESSED
        for name in ("worst_ratio", "limiting_depth", "speed", "advised_ratio", "site_load",
                     "load_change_no_risk", "load_change_risk", "pc", "required_pc",
                     "suction", "required_suction"):
            setattr(msg, name, nan)
        return msg
    msg.level, msg.worst_ratio = _level(advice.level), advice.worst_ratio
    msg.limiting_depth = advice.limiting_depth_m
    msg.gears = [_gear_msg(g) for g in advice.gears]
    msg.speed, msg.speed_note = advice.speed_mps, advice.speed_note
    msg.advised_level, msg.advised_ratio = _level(advice.advised_level), advice.advised_ratio
    msg.load_site = advice.load_site
    msg.site_load = nan if advice.site_load_n is None else advice.site_load_n
    msg.load_change_no_risk = advice.load_change_n[RiskLevel.NO_RISK]
    msg.load_change_risk = advice.load_change_n[RiskLevel.RISK]
    msg.load_change_note = advice.load_change_note
    msg.plan_level = _level(advice.plan_level)
    msg.pc, msg.required_pc, msg.pc_source = advice.pc_pa, advice.required_pc_pa, \
        advice.pc_source
    msg.suction, msg.required_suction = advice.suction_pa, advice.required_suction_pa
    msg.moisture_note = advice.moisture_note
    return msg
