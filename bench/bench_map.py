"""Speed and memory of the field map (budgets of issue "GNSS position and a field map").

1. Map update per 10 Hz sample, seed 000 tractor (4 wheels), 0.5 m cells, monitor.yaml's
   model: the FieldMapper's fix + heading + patches + profiles + placing and marking (CPU time),
   and FieldMap.mark alone. Budget 1 ms.
2. The field-day bag mapped offline: the map stage alone on the chain's samples of the bag
   (collected once), against the bag's duration; and the whole offline analysis (chain and
   map) for comparison. Budget 100x real time for the map.
3. Memory of a 100 ha field at 0.5 m (4 million cells, every cell driven on): the tiles'
   arrays, and the peak of traced allocations while the map is filled. Budget 300 MB.

Run: ``python bench/bench_map.py`` (about a minute).
"""
from __future__ import annotations

import math
import sys
import time
import tracemalloc
from collections import Counter
from contextlib import closing
from pathlib import Path

import numpy as np

from soilcomp_ros.bag.common import build_typestore, open_bag
from soilcomp_ros.bag.offline import chain_of, offline, offline_params
from soilcomp_ros.bag.reading import connections, messages
from soilcomp_ros.bag.run import GNSS_TOPICS, INPUT_TOPICS
from soilcomp_ros.graph import bags_dir
from soilcomp_ros.mapping.field_map import FieldMap
from soilcomp_ros.pipeline.mapper import FieldMapper, MapSettings

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))   # the tests' tractor drive
from test.mapping import drive  # noqa: E402

SAMPLES = 3000


def per_sample() -> tuple[float, float]:
    """Return (ms per sample of the FieldMapper, ms per FieldMap.mark) over a straight drive."""
    model = drive.model()
    loads, patches, profiles = drive.sample()
    from soilcomp_ros.pipeline.chain import Estimate, StressEstimate

    inputs = []
    for k in range(SAMPLES):
        t = drive.T0 + k / 10
        lat, lon = drive.latlon(0.25 * k, 0.0)                   # 9 km/h
        inputs.append((drive.fix(t, lat, lon), drive.heading(t, 0.0),
                       Estimate(t, loads, patches, {}), StressEstimate(t, profiles)))
    mapper = FieldMapper(model, MapSettings())
    marks = []
    field_map_mark = FieldMap.mark

    def timed_mark(self, *args):
        start = time.process_time()
        result = field_map_mark(self, *args)
        marks.append(time.process_time() - start)
        return result

    FieldMap.mark = timed_mark
    try:
        start = time.process_time()
        for fix, heading, estimate, stress in inputs:
            mapper.fix(fix)
            mapper.heading(heading)
            mapper.patches(estimate)
            mapper.stress(stress)
        mapper.flush()
        total = time.process_time() - start
    finally:
        FieldMap.mark = field_map_mark
    assert mapper.mapped == SAMPLES
    return total / SAMPLES * 1e3, float(np.mean(marks)) * 1e3


def field_day() -> tuple[float, float, float]:
    """Return (bag s, map stage s, whole offline analysis s) of the field-day bag."""
    bag = bags_dir() / "field_day"
    params, _ = offline_params(bag / "scenario.yaml")
    chain = chain_of(params)
    samples = []                                 # what the map stage is handed, in order
    store = build_typestore()
    with closing(open_bag(bag)) as reader:
        found = connections(reader, bag, {**INPUT_TOPICS, **GNSS_TOPICS},
                            required=("vehicle/imu",))
        routes = {"vehicle/imu": chain.loads.imu, "vehicle/ground_speed": chain.loads.speed,
                  "vehicle/hitch_force": chain.loads.hitch,
                  "vehicle/tire_pressure": chain.loads.tire_pressure}
        counts = Counter()
        for topic, msg in messages(reader, found, bag, store, counts, False, reader.start_time,
                                   skipped=Counter()):
            if topic in GNSS_TOPICS:
                samples.append((topic, msg))
            elif topic in routes:
                estimate = routes[topic](msg)
                if topic == "vehicle/imu" and estimate is not None:
                    samples.append(("estimate", estimate))
                    samples.append(("stress", chain.stress(estimate)))
        duration = (reader.end_time - reader.start_time) * 1e-9
    mapper = FieldMapper(chain.loads.model, chain.mapper.settings)
    calls = {"vehicle/fix": mapper.fix, "vehicle/heading": mapper.heading,
             "estimate": mapper.patches, "stress": mapper.stress}
    start = time.process_time()
    for kind, item in samples:
        calls[kind](item)
    mapper.flush()
    map_s = time.process_time() - start
    start = time.process_time()
    offline(bag, progress=False)
    return duration, map_s, time.process_time() - start


def hundred_hectares() -> tuple[int, float, float]:
    """Return (cells, MB of the tiles' arrays, MB traced peak) of 100 ha at 0.5 m, all driven."""
    tracemalloc.start()
    fm = FieldMap.at_fix("big", drive.LAT0, drive.LON0, cell_m=0.5,
                         depths_m=np.arange(0.3, 1.0001, 0.1), pc0_pa=np.full(8, 100e3),
                         compression=None, pass_gap_s=10.0, epoch_s=drive.T0)
    e0, n0 = fm.origin_m
    side = 2000                                          # cells: 1000 m at 0.5 m
    columns = (np.arange(side) + 0.5) * 0.5
    stress = np.full((side, 8), 50e3)
    for row in range(side):
        fm.mark(drive.T0 + row, e0 + columns, np.full(side, n0 + (row + 0.5) * 0.5), stress)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    cells = fm.cells().passes.size
    arrays = sum(sum(getattr(t, n).nbytes for n in ("ratio", "pc", "passes", "last_s"))
                 for t in fm.tiles.values())
    return cells, arrays / 1e6, peak / 1e6


def main() -> None:
    sample_ms, mark_ms = per_sample()
    print(f"map update per 10 Hz sample (tractor, 0.5 m cells): {sample_ms:.3f} ms "
          f"(FieldMap.mark {mark_ms:.3f} ms of it); budget 1 ms: "
          f"{1.0 / sample_ms:.1f}x under")
    duration, map_s, whole_s = field_day()
    print(f"field_day bag, {duration:.1f} s: map stage {map_s:.2f} s = "
          f"{duration / map_s:.0f}x real time (budget 100x); whole offline analysis "
          f"(chain + map) {whole_s:.1f} s = {duration / whole_s:.1f}x real time")
    cells, arrays_mb, peak_mb = hundred_hectares()
    print(f"100 ha at 0.5 m: {cells} cells, tiles {arrays_mb:.0f} MB "
          f"({arrays_mb * 1e6 / cells:.0f} B per cell at 8 depths), traced peak "
          f"{peak_mb:.0f} MB; budget 300 MB: {300 / peak_mb:.2f}x under")
    assert math.isfinite(peak_mb)


if __name__ == "__main__":
    main()
