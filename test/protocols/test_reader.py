"""The reader thread: sinks, queue overflow, failing callbacks and failing transports."""

import queue
import threading
import time

import can
import pytest

from soilcomp_ros.protocols.can_reader import CanReader
from soilcomp_ros.protocols.dbc import encode_frame, load_dbc
from soilcomp_ros.protocols.reader import ThreadedReader
from soilcomp_ros.protocols.records import ErrorKind, ProtocolError
from soilcomp_ros.protocols.tpms import TirePressureSample, TpmsDecoder


class ScriptedReader(ThreadedReader):
    """Replays a script of record lists or exceptions, then idles."""

    def __init__(self, script, sink):
        super().__init__(sink, source="scripted", retry_s=0.01)
        self._script = list(script)
        self.done = threading.Event()
        self.closed = False
        self.failures = 0

    def read_once(self):
        if not self._script:
            self.done.set()
            time.sleep(0.005)
            return []
        step = self._script.pop(0)
        if isinstance(step, Exception):
            raise step
        return step

    def failed(self):
        self.failures += 1

    def close(self):
        self.closed = True


def test_full_queue_drops_oldest_and_counts():
    out = queue.Queue(maxsize=2)
    with ScriptedReader([[1, 2, 3], [4]], out) as reader:
        assert reader.done.wait(2)
    assert [out.get_nowait(), out.get_nowait()] == [3, 4]
    assert reader.dropped == 2 and reader.closed


def test_transport_exception_becomes_record_and_loop_continues():
    got = []
    with ScriptedReader([OSError("cable unplugged"), ["after"]], got.append) as reader:
        assert reader.done.wait(2)
    err, after = got
    assert isinstance(err, ProtocolError) and err.kind is ErrorKind.TRANSPORT
    assert "OSError: cable unplugged" in err.detail
    assert after == "after"
    assert reader.failures == 1, "the reader is told of its failure"


def test_failing_callback_is_counted_not_fatal():
    seen = []

    def sink(record):
        seen.append(record)
        if record == "boom":
            raise RuntimeError("consumer bug")

    with ScriptedReader([["boom"], ["ok"]], sink) as reader:
        assert reader.done.wait(2)
        assert reader.running
    assert seen == ["boom", "ok"] and reader.callback_errors == 1
    assert not reader.running


def test_start_returns_immediately_and_sink_is_validated():
    reader = ScriptedReader([], queue.Queue())
    t0 = time.monotonic()
    reader.start()
    assert time.monotonic() - t0 < 0.1 and reader.running
    reader.stop()
    with pytest.raises(ValueError, match="sink"):
        ScriptedReader([], "not a sink")


def test_can_error_frame_is_reported(can_pair):
    tx, rx = can_pair
    out = queue.Queue()
    _, data = encode_frame(load_dbc("soilcomp_sensors"), "TPMS_TIRE", {
        "TireIndex": 0, "Pressure": 80_000, "Temperature": 10, "SensorFault": 0,
        "LowBattery": 0, "RapidLeak": 0, "Counter": 0})
    with CanReader(rx, [TpmsDecoder()], out, filter_ids=False):
        tx.send(can.Message(is_error_frame=True))
        tx.send(can.Message(arbitration_id=0x4F0, data=data, is_extended_id=False))
        err, tire = out.get(timeout=2), out.get(timeout=2)
    assert err.kind is ErrorKind.TRANSPORT and "error frame" in err.detail
    assert isinstance(tire, TirePressureSample) and tire.pressure_pa == 80_000


class _RaisingTpms(TpmsDecoder):
    """A decoder with a bug on one tire: the reader must not take it for the bus."""

    def decode(self, frame_id, data, stamp_s, *, extended_id=False):
        if data[0] == 3:
            raise KeyError("Pressure")
        return super().decode(frame_id, data, stamp_s, extended_id=extended_id)


def test_a_decoder_exception_costs_its_frame_alone(can_pair):
    tx, rx = can_pair
    out = queue.Queue()
    frames = [encode_frame(load_dbc("soilcomp_sensors"), "TPMS_TIRE", {
        "TireIndex": tire, "Pressure": 80_000, "Temperature": 10, "SensorFault": 0,
        "LowBattery": 0, "RapidLeak": 0, "Counter": 0})[1] for tire in (2, 3, 4)]
    with CanReader(rx, [_RaisingTpms()], out) as reader:
        for data in frames:
            tx.send(can.Message(arbitration_id=0x4F0, data=data, is_extended_id=False))
        got = [out.get(timeout=2) for _ in frames]
        assert reader.running
    assert [getattr(r, "tire_index", None) for r in got] == [2, None, 4]
    assert got[1].kind is ErrorKind.MALFORMED and "decoder raised KeyError" in got[1].detail
    assert got[1].raw == frames[1]
