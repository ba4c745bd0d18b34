"""A season of bags (no ROS): one task per bag on Dask distributed, one table, one Parquet file.

Each bag is analysed as ``soilcomp analyze`` analyses one
(:func:`soilcomp_ros.bag.analysis.analyse`), in a task of its own (:func:`analyse_bag`): on a
local cluster bound to 127.0.0.1, on an existing scheduler (:func:`open_client`), or in this
process (``workers=0``). The outcomes come back in any order and are put in the order of the
bags given, so the season table (:func:`season_table`) and the per-sample Parquet file
(:data:`SAMPLE_SCHEMA`) are the same however the tasks were spread; so are the field maps,
each field's bags' maps merged into one (:func:`field_maps`). A bag that cannot be
analysed is a row of the table with its error; a worker that dies while analysing a bag has
its task run again on another (``distributed.scheduler.allowed-failures`` times). Outputs are
written atomically: a reader sees the old file or the new one, never a part.
"""
from __future__ import annotations

import logging
import math
import os
import shutil
import sys
from collections.abc import Callable, Iterable
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from soilcomp_ros.bag.common import (
    EXIT_ERROR,
    EXIT_INTERRUPTED,
    EXIT_OK,
    EXIT_USAGE,
    BagError,
    BagReadError,
    is_url,
)
from soilcomp_ros.bag.run import LEVELS, NOT_ASSESSED, Run
from soilcomp_ros.bag.summary import RunSummary
from soilcomp_ros.mapping.field_map import FieldMap, FieldMapError, merged

LOG = logging.getLogger("soilcomp_ros.bag.season")

LOOPBACK = "127.0.0.1"
"""The only address a local cluster's scheduler, nanny and worker processes listen on."""
LEVEL_NAMES = ("no risk", "risk", "high risk", "not assessed")
STAMP_MATCH_S = 1e-6
"""Outputs of one sample carry one stamp: a load, contact or verdict this close (s) to a
profile's stamp belongs to its sample."""
TRACK_MATCH_S = 0.01
"""A position of the vehicle's track this close (s) to a sample is the sample's position (the
track keeps its times in single precision)."""
FILES = {"table": "season.txt", "csv": "season.csv", "samples": "samples.parquet"}
PARTS = ".samples-parts"
"""Folder of ``--out`` where the tasks write their bags' samples until samples.parquet is
written from them."""
NO_FIELD = "(no position)"
"""The field of bags without a field map (no GNSS, or no verdict with a position)."""


DEPTHS = pa.list_(pa.field("element", pa.float64()))
"""A list of float64 as Parquet names its items (so that the schema reads back equal)."""


def _field(name, type_, unit, text):
    return pa.field(name, type_, metadata={"unit": unit, "description": text})


SAMPLE_SCHEMA = pa.schema([
    _field("bag", pa.string(), "", "name of the bag (its directory or file name)"),
    _field("time", pa.timestamp("ns", tz="UTC"), "", "the sample's stamp (header stamp, UTC)"),
    _field("t_s", pa.float64(), "s", "time since the run's first stamp"),
    _field("gear", pa.string(), "", "running gear (tire or track) of the vehicle file"),
    _field("latitude_deg", pa.float64(), "deg", "WGS 84 latitude of the vehicle's body origin; "
           "null without a mapped position"),
    _field("longitude_deg", pa.float64(), "deg", "WGS 84 longitude, as latitude_deg"),
    _field("load_n", pa.float64(), "N", "total vertical load on the gear"),
    _field("contact_stress_pa", pa.float64(), "Pa", "mean stress of the gear's contact patch"),
    _field("depths_m", DEPTHS, "m", "the profile depths (+ down)"),
    _field("sigma_z_pa", DEPTHS, "Pa", "vertical stress under the gear at "
           "each of depths_m, the largest across the lateral grid"),
    _field("ratio", pa.float64(), "-", "the verdict's worst sigma_z / Pc of the gear (at and "
           "below risk_min_depth); null when not assessed"),
    _field("level", pa.int8(), "", "risk level of the gear: 0 no risk, 1 risk, 2 high risk, "
           "3 not assessed"),
], metadata={"soilcomp.schema": "samples 1",
             "description": "one row per profile sample and running gear of each bag"})
"""Columns of samples.parquet: one row per stress-profile sample (10 Hz) and running gear."""


@dataclass(frozen=True)
class BagOptions:
    """How every bag of a season is analysed: the options of ``soilcomp analyze``.

    ``scenario``: one scenario.yaml for all bags; None: each bag's own.
    """

    offline: bool = False
    scenario: str | None = None
    vehicle: str | None = None
    soil: str | None = None
    gauges: str | None = None
    params: str | None = None
    namespace: str = "/"


@dataclass(frozen=True)
class FieldArea:
    """A run's field map in numbers: the field's name and the worked area per level (m^2)."""

    field: str
    worked_m2: float
    level_m2: tuple[float, float, float]


@dataclass(frozen=True)
class BagOutcome:
    """What the task of one bag gives back: its summary and samples, or why there are none.

    Attributes
    ----------
    bag : str
        The bag as given.
    summary : RunSummary or None
        None when the bag could not be analysed.
    samples : pyarrow.Table or None
        Rows of :data:`SAMPLE_SCHEMA`; None when the task wrote them to ``samples_file``.
    samples_file : str
        The Parquet part the task wrote its samples to ("" when they came back here).
    field_map : FieldMap or None
        The run's field map (None without one, or without a worked cell).
    risk_classes : str
        The risk classes the run's verdicts and its map's levels were judged with.
    error : str
        One line: why the bag has no summary ("" when it has).
    exit_code : int
        What ``soilcomp analyze`` exits with for that bag alone.
    """

    bag: str
    summary: RunSummary | None = None
    samples: pa.Table | None = None
    samples_file: str = ""
    field_map: FieldMap | None = None
    risk_classes: str = ""
    error: str = ""
    exit_code: int = EXIT_OK

    @property
    def name(self) -> str:
        """The bag's name (directory or file name)."""
        return Path(self.bag).name

    @property
    def area(self) -> FieldArea | None:
        """The run's field map in numbers; None without a map."""
        return field_area(self.field_map, self.risk_classes)


# --- one bag ---------------------------------------------------------------------------------

def analyse_bag(bag, options: BagOptions = BagOptions(), samples_dir=None) -> BagOutcome:
    """Analyse one bag as ``soilcomp analyze BAG`` does (no report); never raises for the bag.

    A bag that cannot be read, lacks its topics or has a bad scenario gives an outcome with
    ``error`` and the command's exit code for it; so does an unexpected failure (exit code 1).
    With ``samples_dir`` (a folder the task can write to) the samples are written there as a
    Parquet part (:func:`part_path`, atomically) instead of coming back in the outcome.
    """
    from soilcomp_ros.bag.analysis import analyse

    try:
        with fetched(bag) as local:
            run, summary = analyse(SimpleNamespace(bags=[str(local)], no_progress=True,
                                                   **vars(options)))
    except BagError as err:
        return BagOutcome(str(bag), error=_one_line(err), exit_code=err.exit_code)
    except ValueError as err:       # ScenarioError, ConfigError
        return BagOutcome(str(bag), error=_one_line(err), exit_code=EXIT_USAGE)
    except Exception as err:        # a failure of the analysis itself: one bag, not the season
        LOG.exception("analysis of %s failed", bag)
        return BagOutcome(str(bag), error=f"analysis failed: {type(err).__name__}: "
                                          f"{_one_line(err)}", exit_code=EXIT_ERROR)
    worked = run.field_map is not None and run.field_map.bounds is not None
    samples, samples_file = sample_table(run, Path(bag).name), ""
    if samples_dir is not None:
        samples_file = str(write_atomically(part_path(samples_dir, bag), lambda p: pq.write_table(
            samples, p, compression="zstd")))
        samples = None
    return BagOutcome(str(bag), summary, samples, samples_file,
                      run.field_map if worked else None, run.risk_classes)


@contextmanager
def fetched(bag):
    """Yield the bag as a local path: a URL's bag fetched into a scratch folder, removed after.

    A URL is read with fsspec (``s3://`` needs s3fs, ``gs://`` gcsfs, ``file://`` and
    ``memory://`` nothing more); its bag is a folder (metadata.yaml and its files) or one
    .mcap file. A local path is yielded as it is.

    Raises
    ------
    BagReadError
        The URL's bag cannot be fetched (no such bag, no filesystem for the protocol...).
    """
    if not is_url(bag):
        yield bag
        return
    import tempfile

    from fsspec.core import url_to_fs

    with tempfile.TemporaryDirectory(prefix="soilcomp-bag-") as scratch:
        try:
            fs, path = url_to_fs(str(bag))
            path = path.rstrip("/")
            local = Path(scratch) / (Path(path).name or "bag")
            if fs.isdir(path):
                fs.get(path + "/", str(local), recursive=True)
            elif fs.isfile(path):
                fs.get(path, str(local))
            else:
                raise FileNotFoundError("no such folder or file")
        except (ImportError, ValueError, OSError) as err:
            raise BagReadError(f"cannot fetch bag {bag}: {_one_line(err)}") from err
        yield local


def part_path(samples_dir, bag) -> Path:
    """Return the Parquet part of a bag's samples in ``samples_dir``.

    Named by the bag's name and a hash of its path: two bags of one name get two parts.
    """
    import hashlib

    digest = hashlib.sha256(str(bag).encode()).hexdigest()[:12]
    return Path(samples_dir) / f"{Path(bag).name}-{digest}.parquet"


def _one_line(err: BaseException) -> str:
    return " ".join(str(err).split())


def _nearest(stamps: np.ndarray, t: np.ndarray, tolerance_s: float):
    """Return (index, hit) per stamp of ``t`` (s): its nearest in the sorted ``stamps``.

    ``hit`` says whether that one is within ``tolerance_s``.
    """
    if not stamps.size:
        return np.zeros(t.size, np.intp), np.zeros(t.size, bool)
    index = np.clip(np.searchsorted(stamps, t), 0, stamps.size - 1)
    before = np.clip(index - 1, 0, stamps.size - 1)
    index = np.where(np.abs(stamps[before] - t) < np.abs(stamps[index] - t), before, index)
    return index, np.abs(stamps[index] - t) <= tolerance_s


def _at(stamps: np.ndarray, values: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Return ``values`` (rows by ``stamps``) at the stamps ``t``; NaN rows where none matches."""
    out = np.full((t.size, *values.shape[1:]), math.nan)
    index, hit = _nearest(stamps, t, STAMP_MATCH_S)
    out[hit] = values[index[hit]]
    return out


def _positions(run: Run, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Return latitude and longitude (deg) of the vehicle at stamps ``t``; NaN where unmapped."""
    lat, lon = np.full(t.size, math.nan), np.full(t.size, math.nan)
    fmap = run.field_map
    tracks = fmap.track if fmap is not None else []
    if not tracks:
        return lat, lon
    track = np.concatenate(tracks)
    track = track[np.argsort(track[:, 0], kind="stable")]
    index, hit = _nearest(track[:, 0], t - fmap.epoch_s, TRACK_MATCH_S)
    if hit.any():
        lat[hit], lon[hit] = fmap.projection.to_wgs84(track[index[hit], 1], track[index[hit], 2])
    return lat, lon


def sample_table(run: Run, bag_name: str) -> pa.Table:
    """Return the run's samples as a table of :data:`SAMPLE_SCHEMA` (sample-major, gear-minor).

    The samples are the stress profiles' stamps; each gear's load, contact stress and verdict
    of the same stamp join them (null where the run has none).
    """
    t = run.stress_t_s
    gears = run.gear_names
    n, g = t.size, len(gears)
    profiles = [run.profile_names.index(name) for name in gears]
    load = _at(run.load_t_s, run.load_n, t).reshape(n, g)
    contact = _at(run.contact_t_s, run.contact_stress_pa, t).reshape(n, g)
    risk_columns = [run.risk_names.index(name) for name in gears]
    ratio = _at(run.risk_t_s, run.risk_ratio[:, risk_columns], t).reshape(n, g)
    level = _at(run.risk_t_s, run.risk_level[:, risk_columns].astype(float), t).reshape(n, g)
    level = np.where(np.isfinite(level), level, NOT_ASSESSED).astype(np.int8)
    lat, lon = _positions(run, t)
    depths = run.depths_m.tolist()
    sigma = run.peak_stress_pa[:, profiles, :].reshape(n * g, len(depths))
    stamps_ns = np.rint(t * 1e9).astype(np.int64)
    columns = {
        "bag": pa.array([bag_name] * (n * g), pa.string()),
        "time": pa.array(np.repeat(stamps_ns, g), pa.timestamp("ns", tz="UTC")),
        "t_s": pa.array(np.repeat(t - run.start_s, g)),
        "gear": pa.array(list(gears) * n, pa.string()),
        "latitude_deg": pa.array(np.repeat(lat, g), from_pandas=True),
        "longitude_deg": pa.array(np.repeat(lon, g), from_pandas=True),
        "load_n": pa.array(load.ravel(), from_pandas=True),
        "contact_stress_pa": pa.array(contact.ravel(), from_pandas=True),
        "depths_m": pa.array([depths] * (n * g), DEPTHS),
        "sigma_z_pa": pa.ListArray.from_arrays(
            pa.array(np.arange(0, n * g + 1) * len(depths), pa.int32()),
            pa.array(sigma.ravel(), from_pandas=True), type=DEPTHS),
        "ratio": pa.array(ratio.ravel(), from_pandas=True),
        "level": pa.array(level.ravel(), pa.int8()),
    }
    return pa.Table.from_pydict(columns, schema=SAMPLE_SCHEMA)


def field_area(field_map: FieldMap | None, classes: str) -> FieldArea | None:
    """Return a field map in numbers, its levels judged with ``classes``; None without one."""
    if field_map is None or field_map.bounds is None:
        return None
    from soilcomp_ros.mapping.outputs import statistics

    stats = statistics(field_map, classes)
    return FieldArea(field_map.field, stats.worked_area_m2, stats.level_area_m2)


# --- many bags ---------------------------------------------------------------------------------

@contextmanager
def open_client(workers: int, scheduler: str | None = None):
    """Yield a dask.distributed Client: of ``scheduler``, else of a local cluster.

    The local cluster has ``workers`` worker processes of one thread each, its scheduler,
    nannies and workers listen on 127.0.0.1 only (the scheduler's HTTP server too, on a free
    port: its dashboard when bokeh is installed); it is closed on exit.
    """
    from distributed import Client, LocalCluster

    if scheduler:
        with Client(scheduler, timeout="30s") as client:
            yield client
        return
    # the scheduler runs in this process, and Dask's own logging set-up prints its every
    # step (INFO) on stderr: only its warnings and errors are of use to a season's reader
    scheduler_log = logging.getLogger("distributed")
    level = scheduler_log.level
    scheduler_log.setLevel(logging.WARNING)
    try:
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               host=LOOPBACK, scheduler_port=0,
                               dashboard_address=f"{LOOPBACK}:0", worker_dashboard_address=None,
                               silence_logs=logging.ERROR)
        with cluster, Client(cluster) as client:
            yield client
    finally:
        scheduler_log.setLevel(level)


def run_tasks(client, function: Callable, items: list, *args, progress: bool | None = None,
              on_lost: Callable | None = None, priorities=None) -> list:
    """Run ``function(item, *args)`` for every item on the cluster; return the results in order.

    One task per item (none is run twice for its result: ``pure=False``, one key each), those
    of higher ``priorities`` (one number per item) first. Results are taken as tasks
    complete, under a progress bar over the tasks (stderr; None: on a terminal). A task whose
    workers died more often than the scheduler allows gives ``on_lost(item, error)`` instead
    (raises when ``on_lost`` is None).
    """
    from distributed import as_completed
    from tqdm import tqdm

    priorities = [0] * len(items) if priorities is None else priorities
    futures = [client.submit(function, item, *args, pure=False, priority=priority,
                             key=f"{getattr(function, '__name__', 'task')}-{i}")
               for i, (item, priority) in enumerate(zip(items, priorities, strict=True))]
    index = {future.key: i for i, future in enumerate(futures)}
    results = [None] * len(items)
    with tqdm(total=len(items), file=sys.stderr, unit="bag", desc="season", leave=False,
              disable=None if progress is None else not progress) as bar:
        for future in as_completed(futures):
            i = index[future.key]
            try:
                results[i] = future.result()
            except Exception as err:   # KilledWorker: the task's workers kept dying
                if on_lost is None:
                    raise
                results[i] = on_lost(items[i], err)
            bar.update()
    return results


def largest_first(bags) -> list[int]:
    """Return a priority per bag: its size in bytes (0 for a bag that is not there, or a URL).

    The longest tasks start first and the short ones fill the workers at the end.
    """

    def size(bag) -> int:
        if is_url(bag):
            return 0            # not asked of the object store, one request per bag
        path = Path(bag)
        files = path.rglob("*") if path.is_dir() else [path]
        return sum(f.stat().st_size for f in files if f.is_file()) if path.exists() else 0

    return [size(bag) for bag in bags]


def _lost(bag, err) -> BagOutcome:
    return BagOutcome(str(bag), error=f"no result: {type(err).__name__}: {_one_line(err)}",
                      exit_code=EXIT_ERROR)


def analyse_season(bags: Iterable, options: BagOptions = BagOptions(), workers: int = 2,
                   scheduler: str | None = None, progress: bool | None = None,
                   samples_dir=None) -> list[BagOutcome]:
    """Analyse every bag, one task each; return the outcomes in the order of ``bags``.

    ``workers`` 0 (and no ``scheduler``): one after the other in this process. With
    ``samples_dir`` each task writes its bag's samples there (a folder its worker can
    write to) and only the summary and the map come back.
    """
    bags = [str(b) for b in bags]
    if scheduler is None and workers == 0:
        from tqdm import tqdm

        return [analyse_bag(bag, options, samples_dir) for bag in
                tqdm(bags, file=sys.stderr, unit="bag", desc="season", leave=False,
                     disable=None if progress is None else not progress)]
    with open_client(workers, scheduler) as client:
        return run_tasks(client, analyse_bag, bags, options, samples_dir, progress=progress,
                         on_lost=_lost, priorities=largest_first(bags))


# --- the season table --------------------------------------------------------------------------

@dataclass(frozen=True)
class SeasonRow:
    """One line of the season table: a bag, or a field (its bags together)."""

    kind: str                  # "bag" or "field"
    name: str
    field: str
    vehicle: str
    hours: float
    time_share: tuple          # no risk, risk, high risk, not assessed (-)
    worst_level: int           # -1: none assessed
    worst_ratio: float
    worst_depth_m: float
    worked_m2: float
    area_share: tuple          # no risk, risk, high risk (-), NaN without a map
    gauges: int
    gauge_r: float             # median Pearson r over the gauges (NaN without pairs)
    gauge_bias_pa: float       # median bias over the gauges (Pa)
    status: str                # "ok", or the error


def _bag_row(outcome: BagOutcome) -> SeasonRow:
    nan4, nan3 = (math.nan,) * 4, (math.nan,) * 3
    s = outcome.summary
    if s is None:
        return SeasonRow("bag", outcome.name, "", "", math.nan, nan4, -1, math.nan, math.nan,
                         math.nan, nan3, 0, math.nan, math.nan,
                         f"failed (exit {outcome.exit_code}): {outcome.error}")
    seconds = s.time_at_level_s.get("overall", np.zeros(len(LEVELS)))
    total = float(np.sum(seconds))
    area = outcome.area
    gauges = list(s.gauges.values())
    return SeasonRow(
        "bag", outcome.name, area.field if area else NO_FIELD, s.info.get("vehicle", ""),
        s.duration_s / 3600.0,
        tuple(float(x) / total if total else math.nan for x in seconds),
        s.worst_level.get("overall", -1), s.worst_ratio.get("overall", math.nan),
        s.worst_depth_m.get("overall", math.nan),
        area.worked_m2 if area else math.nan,
        tuple(a / area.worked_m2 for a in area.level_m2) if area and area.worked_m2 else nan3,
        len(gauges), _median([g.r for g in gauges]), _median([g.bias_pa for g in gauges]),
        "ok")


def _median(values) -> float:
    finite = [v for v in values if math.isfinite(v)]
    return float(np.median(finite)) if finite else math.nan


def field_maps(outcomes: list[BagOutcome]) -> dict[str, tuple[FieldMap | None, str]]:
    """Return per field its bags' maps merged (:func:`~soilcomp_ros.mapping.field_map.merged`).

    Each value is (map, classes): the levels judged with the classes of the field's first
    bag; (None, why) when the field's maps could not be merged (another soil or grid under one
    field name). Fields are in the order of their first bag; the maps do not depend on the
    order in which the tasks completed.
    """
    fields: dict[str, list[BagOutcome]] = {}
    for outcome in outcomes:
        if outcome.field_map is not None:
            fields.setdefault(outcome.field_map.field, []).append(outcome)
    result = {}
    for name, members in fields.items():
        try:
            result[name] = (merged([o.field_map for o in members]), members[0].risk_classes)
        except FieldMapError as err:
            result[name] = (None, _one_line(err))
    return result


def _field_rows(outcomes: list[BagOutcome], maps: dict) -> list[SeasonRow]:
    """Return one row per field of the analysed bags.

    Time is summed over the field's bags; the areas are those of the field's merged map (a
    cell worked in two bags counts once); the worst is that of its worst bag, the gauge
    figures the median over all its gauges. ``maps``: :func:`field_maps` of the outcomes.
    """
    fields: dict[str, list[BagOutcome]] = {}
    for outcome in outcomes:
        if outcome.summary is not None:
            fields.setdefault(outcome.field_map.field if outcome.field_map else NO_FIELD,
                              []).append(outcome)
    rows = []
    for name, members in fields.items():
        seconds = np.sum([o.summary.time_at_level_s.get("overall", np.zeros(len(LEVELS)))
                          for o in members], axis=0)
        total = float(seconds.sum())
        worst = max(members, key=lambda o: (o.summary.worst_level.get("overall", -1),
                                            _finite(o.summary.worst_ratio.get("overall"))))
        field_map, classes_or_why = maps.get(name, (None, ""))
        area = field_area(field_map, classes_or_why)
        status = f"{len(members)} bag(s)" if field_map is not None or name not in maps else \
            f"{len(members)} bag(s); maps not merged: {classes_or_why}"
        gauges = [g for o in members for g in o.summary.gauges.values()]
        vehicles = sorted({o.summary.info.get("vehicle", "") for o in members} - {""})
        rows.append(SeasonRow(
            "field", name, name, ", ".join(vehicles),
            sum(o.summary.duration_s for o in members) / 3600.0,
            tuple(float(x) / total if total else math.nan for x in seconds),
            max(o.summary.worst_level.get("overall", -1) for o in members),
            max(_finite(o.summary.worst_ratio.get("overall")) for o in members),
            worst.summary.worst_depth_m.get("overall", math.nan),
            area.worked_m2 if area else math.nan,
            tuple(a / area.worked_m2 for a in area.level_m2) if area and area.worked_m2
            else (math.nan,) * 3,
            len(gauges), _median([g.r for g in gauges]), _median([g.bias_pa for g in gauges]),
            status))
    return rows


def _finite(value) -> float:
    return value if value is not None and math.isfinite(value) else -math.inf


def season_rows(outcomes: list[BagOutcome], maps: dict | None = None) -> list[SeasonRow]:
    """Return the season table's rows: every bag in the order given, then every field.

    ``maps``: :func:`field_maps` of the outcomes, when merged already (else merged here).
    """
    maps = field_maps(outcomes) if maps is None else maps
    return [_bag_row(o) for o in outcomes] + _field_rows(outcomes, maps)


COLUMNS = ("", "name", "field", "vehicle", "hours", *(f"time {n} %" for n in LEVEL_NAMES),
           "worst", "max sigma/Pc", "worst depth (m)", "worked (m2)",
           *(f"area {n} %" for n in LEVEL_NAMES[:3]), "gauges", "gauge r", "gauge bias (kPa)",
           "status")


def _cells(row: SeasonRow) -> list[str]:
    def num(value, digits):
        return "-" if value is None or not math.isfinite(value) else f"{value:.{digits}f}"

    return [row.kind, row.name, row.field or "-", row.vehicle or "-", num(row.hours, 4),
            *(num(100 * x, 1) for x in row.time_share),
            LEVEL_NAMES[row.worst_level] if row.worst_level >= 0 else "-",
            num(row.worst_ratio, 3), num(row.worst_depth_m, 2), num(row.worked_m2, 0),
            *(num(100 * x, 1) for x in row.area_share), str(row.gauges), num(row.gauge_r, 3),
            num(row.gauge_bias_pa * 1e-3, 1), row.status]


def season_table(rows: list[SeasonRow]) -> str:
    """Return the season table (:func:`season_rows`) as text: one line per bag, then field."""
    table = [list(COLUMNS), *(_cells(r) for r in rows)]
    widths = [max(len(row[i]) for row in table) for i in range(len(COLUMNS))]
    lines = ["  ".join(cell.ljust(w) if i < 4 or i == len(COLUMNS) - 1 else cell.rjust(w)
                       for i, (cell, w) in enumerate(zip(row, widths, strict=True))).rstrip()
             for row in table]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def season_csv(rows: list[SeasonRow]) -> str:
    """Return the season table (:func:`season_rows`) as CSV: the text table's cells."""
    import csv
    import io

    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(["kind", *COLUMNS[1:]])
    writer.writerows(_cells(r) for r in rows)
    return buffer.getvalue()


def season_samples(outcomes: list[BagOutcome]) -> pa.Table:
    """Return the samples of every analysed bag, in the order of the bags (all in memory)."""
    tables = [_samples_of(o) for o in outcomes if o.samples is not None or o.samples_file]
    return pa.concat_tables(tables) if tables else SAMPLE_SCHEMA.empty_table()


def _samples_of(outcome: BagOutcome) -> pa.Table:
    return outcome.samples if outcome.samples is not None else \
        pq.read_table(outcome.samples_file, schema=SAMPLE_SCHEMA)


def write_samples(outcomes: list[BagOutcome], path: Path) -> None:
    """Write every analysed bag's samples to one Parquet file, in the order of the bags.

    One bag's samples are in memory at a time (a row group or more each): those in the
    outcomes, or read from the parts the tasks wrote.
    """
    with pq.ParquetWriter(path, SAMPLE_SCHEMA, compression="zstd") as writer:
        for outcome in outcomes:
            if outcome.samples is not None or outcome.samples_file:
                writer.write_table(_samples_of(outcome))


# --- outputs -----------------------------------------------------------------------------------

def write_atomically(path: Path, write: Callable[[Path], None]) -> Path:
    """Write ``path`` through ``write(temporary path)`` then rename it into place (atomic)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    temporary = path.with_name(f".{path.name}.{os.getpid()}.part")
    try:
        write(temporary)
        os.replace(temporary, path)
    finally:
        temporary.unlink(missing_ok=True)
    return path


def write_field_maps(maps: dict, folder: Path) -> list[Path]:
    """Write each field's merged map (:func:`field_maps`) into ``folder``: .geojson, .tif, .npz.

    ``<field>.npz`` is the map a later run on the field continues (``field_map``
    parameter).
    """
    from soilcomp_ros.mapping.outputs import file_stem, write_geojson, write_geotiff

    written = []
    for field_map, classes in maps.values():
        if field_map is None:
            continue
        path = Path(folder) / file_stem(field_map.field)
        written += [
            write_atomically(path.with_name(f"{path.name}.geojson"),
                             lambda p, m=field_map, c=classes: write_geojson(m, c, p)),
            write_atomically(path.with_name(f"{path.name}.tif"),
                             lambda p, m=field_map: write_geotiff(m, p)),
            field_map.save(path.with_name(f"{path.name}.npz"))]
    return written


def write_season(outcomes: list[BagOutcome], out: Path, maps: dict,
                 rows: list[SeasonRow]) -> list[Path]:
    """Write the season's table (text, CSV), samples and merged maps into ``out``.

    ``maps`` and ``rows`` are the outcomes' :func:`field_maps` and :func:`season_rows`.
    Returns the paths: season.txt, season.csv, samples.parquet, then ``maps/``'s files.
    """
    out = Path(out)
    table, csv_text = season_table(rows) + "\n", season_csv(rows)
    return [write_atomically(out / FILES["table"], lambda p: p.write_text(table)),
            write_atomically(out / FILES["csv"], lambda p: p.write_text(csv_text)),
            write_atomically(out / FILES["samples"], lambda p: write_samples(outcomes, p)),
            *write_field_maps(maps, out / "maps")]


def exit_code(outcomes: list[BagOutcome]) -> int:
    """Return 0 when every bag was analysed, else the exit code of the first that was not."""
    return next((o.exit_code for o in outcomes if o.summary is None), EXIT_OK)


def bag_options(args) -> BagOptions:
    """Return the BagOptions of a parsed ``soilcomp analyze`` command line."""
    return BagOptions(args.offline, args.scenario, args.vehicle, args.soil, args.gauges,
                      args.params, args.namespace)


def run_command(args) -> int:
    """Analyse the bags of a parsed ``soilcomp analyze`` as a season; print and write the table.

    Exit code: 0, or that of the first bag that could not be analysed (the table is written
    all the same, with that bag's error in it).
    """
    progress = False if args.no_progress else None
    where = f"scheduler {args.scheduler}" if args.scheduler else "a local cluster"
    out = Path(args.out or "season")
    # tasks on this machine write their samples beside the outputs; a remote cluster's
    # workers may not see this folder, so theirs come back with the summaries
    parts = None if args.scheduler else out / PARTS
    try:
        outcomes = analyse_season(args.bags, bag_options(args), args.workers, args.scheduler,
                                  progress, parts)
    except KeyboardInterrupt:
        return EXIT_INTERRUPTED
    except OSError as err:      # no scheduler at the address, or no port for a local one
        LOG.error("cannot run the season on %s: %s", where, _one_line(err))
        return EXIT_ERROR
    try:
        maps = field_maps(outcomes)              # merged once for the table and the files
        rows = season_rows(outcomes, maps)
        print(season_table(rows))
        for path in write_season(outcomes, out, maps, rows):
            print(f"wrote {path}")
        if parts is not None:
            shutil.rmtree(parts, ignore_errors=True)   # all in samples.parquet now
    except KeyboardInterrupt:
        return EXIT_INTERRUPTED
    except OSError as err:
        LOG.error("cannot write the season: %s", err)
        return EXIT_ERROR
    for outcome in outcomes:
        if outcome.summary is None:
            LOG.error("%s", outcome.error)
    return exit_code(outcomes)

