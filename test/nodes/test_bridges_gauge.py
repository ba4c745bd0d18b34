"""gauge_bridge against a pymodbus TCP server on 127.0.0.1; the field set-up loader."""

import math
from pathlib import Path

import pytest
import yaml

from soilcomp_ros.msg import EarthPressure
from soilcomp_ros.nodes.common import ERROR, OK, WARN
from soilcomp_ros.nodes.gauge_bridge import GaugeBridge
from soilcomp_ros.physics.config import ConfigError
from soilcomp_ros.physics.gauge import load_gauge_layout
from soilcomp_ros.protocols.vtn416 import ChannelStatus, GaugeChannelReading, Vtn416RegisterMap

from ..protocols.conftest import ModbusLoopbackServer
from . import bridge_harness as harness

probe = harness.probe  # fixture
LAYOUT = Path(__file__).resolve().parents[2] / "config" / "fields" / "seed000_gauges.yaml"
FILE = yaml.safe_load(LAYOUT.read_text())
GAUGES = FILE["gauges"]
MAP = Vtn416RegisterMap(len(GAUGES))
T = 12.5  # degC, a cool spring soil


def frequency(gauge):
    """Return a loaded wire's frequency: f0 + 250 Hz on the 0.01 Hz register grid."""
    return round(gauge["f0_hz"] + 250.0, 2)


def expected_stress_pa(gauge, f_hz, t_degc):
    """Seed 000 eq. 22 in the paper's units (MPa), converted to Pa."""
    p_mpa = (gauge["k_mpa_per_hz2"] * (f_hz**2 - gauge["f0_hz"] ** 2)
             + gauge["kt_mpa_per_degc"] * (t_degc - gauge["t0_degc"]))
    return p_mpa * 1e6


def scan(counter, faults=None):
    faults = faults or {}
    readings = [GaugeChannelReading(g["channel"], frequency(g), T, faults.get(g["channel"],
                ChannelStatus.OK)) for g in sorted(GAUGES, key=lambda g: g["channel"])]
    return MAP.encode(readings, counter)


@pytest.fixture
def server():
    s = ModbusLoopbackServer(MAP.register_count, device_id=3).start()
    yield s
    s.stop()


@pytest.fixture
def bridge(probe, server):
    server.bank[:] = scan(1)
    node = probe.start(GaugeBridge, layout_file=str(LAYOUT), transport="tcp",
                       host="127.0.0.1", port=server.port, device_id=3, period_s=0.04,
                       modbus_timeout_s=0.2, timeout_s=0.4)
    return node, probe.listen(EarthPressure, "/soil/earth_pressure")


def test_layout_file_holds_the_seed000_setup():
    layout = load_gauge_layout(LAYOUT)
    assert (layout.gear, len(layout.sites)) == ("rear_left", 9)
    assert sorted({s.calibration.depth_m for s in layout.sites}) == pytest.approx(
        [0.10, 0.20, 0.30])
    offsets = {s.line: s.calibration.lateral_m for s in layout.sites}
    assert offsets == {"inner": -0.16, "mid": 0.0, "outer": 0.16}  # tire on the left: inner -y
    first = layout.sites[0].calibration
    assert first.k_pa_per_hz2 == pytest.approx(GAUGES[0]["k_mpa_per_hz2"] * 1e6)  # MPa -> Pa
    assert first.kt_pa_per_degc == pytest.approx(GAUGES[0]["kt_mpa_per_degc"] * 1e6)
    assert {s.along_track_m for s in layout.sites} == {30.0}


@pytest.mark.parametrize(("edit", "key", "reason"), [
    (lambda d: d["gauges"][2].update(line="left"), "gauges[2].line", "expected one of"),
    (lambda d: d["gauges"][4].update(channel=1), "gauges[4].channel", "duplicate"),
    (lambda d: d["gauges"][1].update(id="gauge_10cm_inner"), "gauges[1].id", "duplicate"),
    (lambda d: d["gauges"][0].update(depth="10 kg"), "gauges[0].depth", "not a length"),
    (lambda d: d["gauges"][3].update(k_mpa_per_hz2=-2e-7), "gauges[3].k_mpa_per_hz2", "> 0"),
    (lambda d: d["gauges"][5].pop("f0_hz"), "gauges[5].f0_hz", "missing"),
    (lambda d: d["gauges"][6].update(colour="red"), "gauges[6].colour", "unknown key"),
    (lambda d: d["lines"].update(mid="0"), "lines.mid", "<number> <unit>"),
])
def test_layout_errors_name_file_and_key(tmp_path, edit, key, reason):
    data = yaml.safe_load(LAYOUT.read_text())
    edit(data)
    path = tmp_path / "gauges.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError, match=reason) as err:
        load_gauge_layout(path)
    assert str(err.value).startswith(f"{path}: {key}:")


def test_every_gauge_arrives_with_eq22_stress_depth_and_offset(probe, bridge):
    node, received = bridge
    assert probe.spin_until(lambda: len(received) >= 9)
    probe.spin_for(0.2)
    assert len(received) == 9, "one message per gauge per scan (the counter did not move)"
    by_id = {m.gauge_id: m for m in received}
    for gauge in GAUGES:
        msg = by_id[gauge["id"]]
        line_offset = yaml.safe_load(LAYOUT.read_text())["lines"][gauge["line"]]
        assert msg.header.frame_id == gauge["id"]
        assert msg.depth == pytest.approx(float(gauge["depth"].split()[0]) / 100.0)
        assert msg.lateral_offset == pytest.approx(float(line_offset.split()[0]))
        assert msg.frequency == pytest.approx(frequency(gauge))
        assert msg.temperature == pytest.approx(T)
        assert msg.stress == pytest.approx(expected_stress_pa(gauge, frequency(gauge), T),
                                           rel=1e-9)
    # by hand, gauge 1: K (f^2 - f0^2) = 2.84e-7 x 250 x (2 x 1812.4 + 250) = 0.2751108 MPa,
    # Kt (T - T0) = -1.2e-4 x (12.5 - 20) = +0.0009 MPa: 276.0108 kPa, a tire stress at 10 cm
    assert by_id["gauge_10cm_inner"].stress == pytest.approx(276_010.8, rel=1e-9)


def test_channel_faults_publish_nothing_for_that_gauge(probe, bridge, server):
    node, received = bridge
    assert probe.spin_until(lambda: len(received) >= 9)
    received.clear()
    server.bank[:] = scan(2, {5: ChannelStatus.OPEN_WIRE, 7: ChannelStatus.THERMISTOR_FAULT})
    probe.wait_check(node, "sensor", WARN, "gauge_20cm_mid (channel 5): OPEN_WIRE")
    assert probe.spin_until(lambda: len(received) >= 8)
    probe.spin_for(0.2)
    ids = {m.gauge_id for m in received}
    assert len(received) == 8 and "gauge_20cm_mid" not in ids
    no_thermistor = next(m for m in received if m.gauge_id == "gauge_30cm_inner")
    assert math.isnan(no_thermistor.temperature)  # published uncorrected (T = T0), flagged
    g7 = next(g for g in GAUGES if g["channel"] == 7)
    assert no_thermistor.stress == pytest.approx(
        expected_stress_pa(g7, frequency(g7), g7["t0_degc"]))
    probe.wait_check(node, "sensor", WARN, "not temperature-corrected")
    assert all(math.isfinite(m.stress) for m in received)


def test_implausible_stress_is_dropped(probe, bridge, server):
    node, received = bridge
    assert probe.spin_until(lambda: len(received) >= 9)
    received.clear()
    g1 = next(g for g in GAUGES if g["channel"] == 1)
    readings = [GaugeChannelReading(c, 6500.0 if c == 1 else frequency(g), T, ChannelStatus.OK)
                for c, g in sorted((g["channel"], g) for g in GAUGES)]
    server.bank[:] = MAP.encode(readings, 3)  # 6.5 kHz on gauge 1: about 11 MPa
    probe.wait_check(node, "values", WARN, "stress_pa")
    assert probe.spin_until(lambda: len(received) >= 8)
    probe.spin_for(0.2)
    assert g1["id"] not in {m.gauge_id for m in received} and len(received) == 8


def test_lost_collector_is_a_transport_error_then_silent(probe, bridge, server):
    node, received = bridge
    assert probe.spin_until(lambda: len(received) >= 9)
    probe.wait_check(node, "transport", OK)
    server.stop()
    probe.wait_check(node, "transport", ERROR, "transport:")
    probe.wait_check(node, "device", WARN, "last valid sample is")


def test_unknown_transport_and_bad_layout_stop_the_node(ros, tmp_path):
    from rclpy.parameter import Parameter
    with pytest.raises(ValueError, match="transport must be one of"):
        GaugeBridge(parameter_overrides=[Parameter("transport", value="udp"),
                                         Parameter("layout_file", value=str(LAYOUT))])
    with pytest.raises(ConfigError, match="cannot read"):
        GaugeBridge(parameter_overrides=[Parameter("layout_file",
                                                   value=str(tmp_path / "none.yaml"))])
