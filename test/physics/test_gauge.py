import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from soilcomp_ros.physics.gauge import GaugeCalibration, gauge_frequency, gauge_stress

# A plausible 1 MPa earth-pressure cell: K = 2.5e-7 MPa/Hz^2, f0 = 800 Hz, K_t = -1e-4 MPa/degC.
CAL = GaugeCalibration.from_datasheet(
    "inner_10cm",
    k_mpa_per_hz2=2.5e-7,
    f0_hz=800.0,
    kt_mpa_per_degc=-1e-4,
    t0_degc=20.0,
    depth_m=0.10,
    lateral_m=0.12,
)


def test_datasheet_units_are_converted_to_si():
    assert CAL.k_pa_per_hz2 == pytest.approx(0.25)
    assert CAL.kt_pa_per_degc == pytest.approx(-100.0)
    assert (CAL.depth_m, CAL.lateral_m, CAL.gauge_id) == (0.10, 0.12, "inner_10cm")


def test_eq22_golden():
    # P = K (f^2 - f0^2) + K_t (T - T0) = 0.25 (900^2 - 800^2) - 100 (25 - 20) = 42500 - 500 Pa
    assert gauge_stress(CAL, 900.0, 25.0) == pytest.approx(42000.0)
    assert gauge_stress(CAL, 900.0) == pytest.approx(42500.0)  # no temperature: T = T0
    assert gauge_stress(CAL, 800.0, 20.0) == 0.0


def test_vectorised_over_frequency_and_temperature():
    f = np.array([[800.0, 900.0, 1000.0]])
    t = np.array([[20.0], [30.0]])
    p = gauge_stress(CAL, f, t)
    assert p.shape == (2, 3)
    np.testing.assert_allclose(p[1] - p[0], -1000.0)
    np.testing.assert_allclose(gauge_frequency(CAL, p, t), np.broadcast_to(f, (2, 3)))


@given(
    st.floats(100.0, 5000.0), st.floats(-30.0, 60.0), st.floats(0.01, 10.0), st.floats(100.0, 3000)
)
def test_inverse_of_forward_is_identity(f_hz, temp, k_pa, f0):
    cal = GaugeCalibration("g", k_pa_per_hz2=k_pa, f0_hz=f0, kt_pa_per_degc=-50.0, t0_degc=20.0)
    stress = gauge_stress(cal, f_hz, temp)
    assert gauge_frequency(cal, stress, temp) == pytest.approx(f_hz, rel=1e-9)


@pytest.mark.parametrize("bad", [0.0, -5.0, np.nan, np.inf])
def test_bad_frequency(bad):
    with pytest.raises(ValueError, match="frequency_hz"):
        gauge_stress(CAL, [900.0, bad])


def test_bad_temperature_and_unreachable_stress():
    with pytest.raises(ValueError, match="temperature_degc"):
        gauge_stress(CAL, 900.0, np.nan)
    with pytest.raises(ValueError, match="below the reading"):
        gauge_frequency(CAL, -0.25 * 800.0**2 - 1.0)
    with pytest.raises(ValueError, match="stress_pa"):
        gauge_frequency(CAL, np.nan)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"k_pa_per_hz2": 0.0}, "k_pa_per_hz2 must be > 0"),
        ({"f0_hz": -1.0}, "f0_hz must be > 0"),
        ({"kt_pa_per_degc": np.nan}, "kt_pa_per_degc must be finite"),
        ({"depth_m": -0.1}, "depth_m must be >= 0"),
    ],
)
def test_bad_calibration(kwargs, match):
    base = {"gauge_id": "g", "k_pa_per_hz2": 0.25, "f0_hz": 800.0}
    with pytest.raises(ValueError, match=match):
        GaugeCalibration(**(base | kwargs))
