"""Fuzzing every decoder with hypothesis (generators and judge: soilcomp_ros.protocols.fuzzing).

Any input gives records or error records, never an exception, and no record outside its
documented physical range; a checksummed input hit by one error is refused or means the same.
"""

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from soilcomp_ros.protocols.fuzzing import (
    TARGETS,
    accepted,
    changed_meaning,
    judge_burst,
    range_problems,
)
from soilcomp_ros.protocols.records import ErrorKind, ProtocolError

BY_NAME = {t.name: t for t in TARGETS}
CAN_TARGETS = [BY_NAME[n] for n in ("vbox_can", "tpms_can", "load_pin_can")]
per_target = pytest.mark.parametrize("target", TARGETS, ids=lambda t: t.name)
EXAMPLES = settings(max_examples=150, deadline=None)


@per_target
@EXAMPLES
@given(rnd=st.randoms(use_true_random=False))
def test_garbage_gives_records_or_errors_in_range(target, rnd):
    decoder = target.new()  # one decoder for several bursts: its state carries over
    for _ in range(3):
        _, problems = judge_burst(target, decoder, target.garbage(rnd))
        assert problems == []


@per_target
@EXAMPLES
@given(rnd=st.randoms(use_true_random=False))
def test_valid_inputs_decode_to_samples(target, rnd):
    records, problems = judge_burst(target, target.new(), target.valid(rnd))
    assert problems == []
    refused = {r.kind for r in records if isinstance(r, ProtocolError)}
    assert refused <= {ErrorKind.SENSOR_FAULT}  # the generators send faults now and then
    assert accepted(records) or refused


@per_target
@EXAMPLES
@given(rnd=st.randoms(use_true_random=False))
def test_one_error_is_refused_or_means_the_same(target, rnd):
    valid = target.valid(rnd)
    mutated = target.mutate(rnd, valid)
    assert mutated != valid
    _, problems = judge_burst(target, target.new(), mutated)
    assert problems == []
    if target.checksummed:
        assert changed_meaning(target, valid, mutated) == []


@settings(max_examples=300, deadline=None)
@given(line=st.one_of(st.binary(max_size=120), st.text(max_size=120),
                      st.text(max_size=100).map(lambda t: "$GPRMC," + t)))
def test_any_bytes_or_text_to_nmea(line):
    _, problems = judge_burst(BY_NAME["nmea"], BY_NAME["nmea"].new(), [line])
    assert problems == []


@pytest.mark.parametrize("target", CAN_TARGETS, ids=lambda t: t.name)
@settings(max_examples=100, deadline=None)
@given(frames=st.lists(st.tuples(st.integers(0, 0x1FFFFFFF) | st.integers(0x300, 0x610),
                                 st.booleans(), st.binary(max_size=16)), max_size=5))
def test_any_frames_to_can_decoders(target, frames):
    _, problems = judge_burst(target, target.new(), frames)
    assert problems == []


@settings(max_examples=200, deadline=None)
@given(registers=st.lists(st.integers(-(1 << 17), 1 << 17), max_size=40))
def test_any_register_block(registers):
    target = BY_NAME["vtn416_registers"]
    _, problems = judge_burst(target, target.new(), [registers])
    assert problems == []


def test_the_judge_sees_the_garbage_of_the_findings():
    from soilcomp_ros.protocols.load_pins import HitchForceSample, PinForce
    from soilcomp_ros.protocols.records import GnssFix

    left, right = PinForce(0.0, 480e3, 0.0, False), PinForce(0.0, -430e3, 0.0, False)
    pair = HitchForceSample(0.0, "load_pin_can", left, right, 50e3, 0.0, False)
    assert range_problems(pair) == ["left.force_x_n=480000.0 outside [-200000.0, 200000.0]",
                                    "right.force_x_n=-430000.0 outside [-200000.0, 200000.0]"]
    assert range_problems(GnssFix(0.0, "nmea", 95.6, 181.0)) == [
        "latitude_deg=95.6 outside [-90.0, 90.0]", "longitude_deg=181.0 outside [-180.0, 180.0]"]
    target = BY_NAME["tpms_can"]
    frame = target.valid(__import__("random").Random(1))[0]
    extended = (frame[0], True, frame[2])
    assert target.foreign(target.new(), extended) and not target.foreign(target.new(), frame)
