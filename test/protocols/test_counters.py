"""Rolling counters: repeats, steps, regressions and jumps, and a confirmed restart."""

import pytest

from soilcomp_ros.protocols.counters import CounterStep, RollingCounter

NEXT, REPEATED, BACKWARD, JUMP = (CounterStep.NEXT, CounterStep.REPEATED, CounterStep.BACKWARD,
                                  CounterStep.JUMP)


def steps(counter, values):
    return [counter.step(v) for v in values]


def test_steps_within_the_limit_and_wrapping_are_next():
    c = RollingCounter(modulus=65536, max_step=3)
    assert steps(c, [65534, 65535, 0, 3, 3, 4]) == [NEXT, NEXT, NEXT, NEXT, REPEATED, NEXT]
    assert c.last == 4


def test_a_single_odd_value_is_refused_and_the_sequence_goes_on():
    c = RollingCounter(modulus=65536, max_step=3)
    assert steps(c, [100, 50, 101, 20_000, 20_000, 102]) == [NEXT, BACKWARD, NEXT, JUMP,
                                                               REPEATED, NEXT]
    assert c.last == 102


def test_a_restart_is_accepted_once_the_next_value_confirms_it():
    c = RollingCounter(modulus=256, max_step=5)
    assert steps(c, [200, 150, 150, 151, 152]) == [NEXT, BACKWARD, REPEATED, NEXT, NEXT]
    assert c.last == 152
    c.reset()
    assert c.step(90) is NEXT


def test_backward_and_jump_split_the_circle_in_halves():
    c = RollingCounter(modulus=16, max_step=2)
    assert steps(c, [0, 9, 0, 8]) == [NEXT, BACKWARD, REPEATED, JUMP]


@pytest.mark.parametrize(("modulus", "max_step"), [(1, 1), (16, 0), (16, 8), (2.5, 1)])
def test_bad_parameters(modulus, max_step):
    with pytest.raises(ValueError):
        RollingCounter(modulus=modulus, max_step=max_step)
