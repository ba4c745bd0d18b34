"""gauge_bridge against a pymodbus server on 127.0.0.1 (TCP) and on a pty (RTU)."""

import math
from pathlib import Path

import pytest
import yaml

from soilcomp_ros.msg import EarthPressureScan
from soilcomp_ros.nodes.common import ERROR, OK, STALE, WARN
from soilcomp_ros.nodes.gauge_bridge import GaugeBridge
from soilcomp_ros.physics.config import ConfigError
from soilcomp_ros.physics.gauge import load_gauge_layout
from soilcomp_ros.protocols.vtn416 import ChannelStatus, GaugeChannelReading, Vtn416RegisterMap

from ..protocols.conftest import ModbusLoopbackServer
from . import bridge_harness as harness
from .bridge_harness import SUCCESS

probe = harness.probe  # fixture
FAILURE = harness.TransitionCallbackReturn.FAILURE
LAYOUT = Path(__file__).resolve().parents[2] / "config" / "fields" / "seed000_gauges.yaml"
FILE = yaml.safe_load(LAYOUT.read_text())
GAUGES = sorted(FILE["gauges"], key=lambda g: g["channel"])
MAP = Vtn416RegisterMap(len(GAUGES))
T = 12.5  # degC, a cool spring soil


class RecordingServer(ModbusLoopbackServer):
    """The loopback collector, noting the Modbus function code of every request."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.functions = []

    async def _action(self, func_code, *args):
        self.functions.append(func_code)
        await super()._action(func_code, *args)


def frequency(gauge):
    """Return a loaded wire's frequency: f0 + 250 Hz on the 0.01 Hz register grid."""
    return round(gauge["f0_hz"] + 250.0, 2)


def expected_stress_pa(gauge, f_hz, t_degc):
    """Seed 000 eq. 22 in the paper's units (MPa), converted to Pa."""
    p_mpa = (gauge["k_mpa_per_hz2"] * (f_hz**2 - gauge["f0_hz"] ** 2)
             + gauge["kt_mpa_per_degc"] * (t_degc - gauge["t0_degc"]))
    return p_mpa * 1e6


def scan(counter, faults=None, frequencies=None):
    faults, frequencies = faults or {}, frequencies or {}
    readings = [GaugeChannelReading(g["channel"], frequencies.get(g["channel"], frequency(g)), T,
                                    faults.get(g["channel"], ChannelStatus.OK)) for g in GAUGES]
    return MAP.encode(readings, counter)


@pytest.fixture
def server():
    s = RecordingServer(MAP.register_count, device_id=3).start()
    yield s
    s.stop()


def tcp_params(server, **extra):
    return {"gauge_layout": str(LAYOUT), "transport": "tcp", "host": "127.0.0.1",
            "port": server.port, "device_id": 3, "period": 0.04, "modbus_timeout": 0.2,
            "gauge_timeout": 0.4, "gauge_rate": 0.0, **extra}


@pytest.fixture
def bridge(probe, server):
    server.bank[:] = scan(1)
    node = probe.build(GaugeBridge, **tcp_params(server))
    received = probe.listen(EarthPressureScan, "soil/earth_pressure")  # before the first scan
    return probe.activate(node), received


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


def test_one_scan_message_with_eq22_stress_depths_offsets_in_the_layout_frame(probe, bridge):
    node, received = bridge
    assert probe.spin_until(lambda: received)
    probe.spin_for(0.2)
    assert len(received) == 1, "one message per scan (the counter did not move)"
    msg = received[0]
    assert msg.header.frame_id == load_gauge_layout(LAYOUT).name
    assert list(msg.gauge_ids) == [g["id"] for g in GAUGES]
    for i, gauge in enumerate(GAUGES):
        assert msg.depths[i] == pytest.approx(float(gauge["depth"].split()[0]) / 100.0)
        assert msg.lateral_offsets[i] == pytest.approx(
            float(FILE["lines"][gauge["line"]].split()[0]))
        assert msg.frequency[i] == pytest.approx(frequency(gauge))
        assert msg.temperature[i] == pytest.approx(T)
        assert msg.stress[i] == pytest.approx(expected_stress_pa(gauge, frequency(gauge), T),
                                              rel=1e-9)
    # by hand, gauge 1: K (f^2 - f0^2) = 2.84e-7 x 250 x (2 x 1812.4 + 250) = 0.2751108 MPa,
    # Kt (T - T0) = -1.2e-4 x (12.5 - 20) = +0.0009 MPa: 276.0108 kPa, a tire stress at 10 cm
    assert msg.stress[0] == pytest.approx(276_010.8, rel=1e-9)


def test_channel_faults_and_implausible_stress_leave_the_gauge_out(probe, bridge, server):
    node, received = bridge
    assert probe.spin_until(lambda: received)
    received.clear()
    server.bank[:] = scan(2, {5: ChannelStatus.OPEN_WIRE, 7: ChannelStatus.THERMISTOR_FAULT},
                          {1: 6500.0})  # 6.5 kHz on gauge 1: about 11 MPa
    assert probe.spin_until(lambda: received)
    msg = received[0]
    ids = list(msg.gauge_ids)
    assert len(ids) == 7 and "gauge_20cm_mid" not in ids and GAUGES[0]["id"] not in ids
    g7 = next(g for g in GAUGES if g["channel"] == 7)
    i7 = ids.index(g7["id"])
    assert math.isnan(msg.temperature[i7])  # published uncorrected (T = T0), flagged
    assert msg.stress[i7] == pytest.approx(expected_stress_pa(g7, frequency(g7), g7["t0_degc"]))
    message = probe.wait_check(node, "gauges", WARN, "OPEN_WIRE")[1]
    assert "gauge_20cm_mid (channel 5): OPEN_WIRE, left out" in message
    assert f"{GAUGES[0]['id']} (channel 1): gauge_bridge: stress_pa" in message
    assert f"{g7['id']} (channel 7): no temperature, stress not temperature-corrected" in message
    assert all(math.isfinite(s) for s in msg.stress)
    server.bank[:] = scan(3)
    probe.wait_check(node, "gauges", OK, "every configured gauge reads")


def test_a_jumping_scan_counter_is_a_sequence_warning(probe, bridge, server):
    node, received = bridge
    assert probe.spin_until(lambda: received)
    server.bank[:] = scan(500)  # 499 scans ahead: more than max_counter_step
    probe.wait_check(node, "sequence", WARN, "scan counter jumped from 1 to 500")
    count = len(received)
    server.bank[:] = scan(501)  # continues the new count: the collector restarted
    assert probe.spin_until(lambda: len(received) > count)
    probe.wait_check(node, "sequence", OK)


def test_lost_collector_is_a_transport_error_then_stale_and_read_again(probe, bridge, server):
    node, received = bridge
    assert probe.spin_until(lambda: received)
    probe.wait_check(node, "transport", OK)
    server.stop()
    probe.wait_check(node, "transport", ERROR, "transport:")
    probe.wait_check(node, "earth_pressure", STALE, "last valid sample is")
    back = RecordingServer(MAP.register_count, device_id=3, port=server.port).start()
    try:
        back.bank[:] = scan(1)  # restarted, counting anew: read again
        count = len(received)
        assert probe.spin_until(lambda: len(received) > count, 10.0)
        probe.statuses.clear()
        probe.wait_check(node, "transport", OK)
    finally:
        node.trigger_shutdown()
        back.stop()


def test_only_input_registers_are_read(probe, server):
    server.bank[:] = scan(1)
    node = probe.build(GaugeBridge, **tcp_params(server))
    received = probe.listen(EarthPressureScan, "soil/earth_pressure")  # before the first scan
    probe.activate(node)
    for counter in range(1, 6):
        server.bank[:] = scan(counter)
        assert probe.spin_until(lambda c=counter: len(received) >= c)
    assert node.trigger_deactivate() == SUCCESS and node.trigger_cleanup() == SUCCESS
    assert len(server.functions) >= 5 and set(server.functions) == {4}  # read input registers


def test_modbus_rtu_over_a_serial_line(probe):
    server = RecordingServer(MAP.register_count, device_id=2, transport="rtu").start()
    try:
        server.bank[:] = scan(7)
        node = probe.build(GaugeBridge, gauge_layout=str(LAYOUT), transport="rtu",
                           serial_port=server.serial_port, serial_baud=115200, device_id=2,
                           frame_id="field_1")
        received = probe.listen(EarthPressureScan, "soil/earth_pressure")
        probe.activate(node)
        assert probe.spin_until(lambda: received, 10.0)
        assert received[0].header.frame_id == "field_1" and len(received[0].gauge_ids) == 9
        assert node.hardware_id() == f"modbus-rtu:{server.serial_port}#2"
    finally:
        for node in probe.bridges:
            node.trigger_shutdown()
        server.stop()
    assert set(server.functions) == {4}


def test_no_host_refuses_to_configure_with_one_message(probe, capfd):
    node = probe.build(GaugeBridge)  # the packaged defaults: no collector address
    assert node.get_parameter("host").value == ""
    assert node.trigger_configure() == FAILURE
    errors = [line for line in capfd.readouterr().err.splitlines() if "[ERROR]" in line]
    assert len(errors) == 1 and "parameter host is empty: set the address of the gauge " \
        "collector" in errors[0]


def test_unreachable_collector_and_bad_layout_fail_configure(probe, capfd, tmp_path):
    closed = ModbusLoopbackServer(MAP.register_count)  # a free port, nobody listening
    node = probe.build(GaugeBridge, gauge_layout=str(LAYOUT), host="127.0.0.1",
                       port=closed.port, modbus_timeout=0.2)
    assert node.trigger_configure() == FAILURE
    assert f"cannot open modbus-tcp:127.0.0.1:{closed.port}#1: ConnectionError" in \
        capfd.readouterr().err
    node = probe.build(GaugeBridge, gauge_layout=str(tmp_path / "none.yaml"), host="127.0.0.1")
    assert node.trigger_configure() == FAILURE
    err = capfd.readouterr().err
    assert "configure refused:" in err and "none.yaml" in err


def test_unknown_transport_stops_the_node(ros):
    from rclpy.parameter import Parameter
    with pytest.raises(ValueError, match="transport: 'udp' is not one of tcp, rtu"):
        GaugeBridge(parameter_overrides=[Parameter("transport", value="udp")])
