"""A season on Dask: a 2-worker local cluster against the serial run.

A corrupt bag among the bundled ones, a worker that dies, the Parquet samples against the
summaries, the command line.
"""
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import cloudpickle
import numpy as np
import pyarrow.parquet as pq
import pytest
import rasterio

from soilcomp_ros.bag import analysis, season
from soilcomp_ros.bag.common import EXIT_BAG_UNREADABLE, EXIT_USAGE
from soilcomp_ros.bag.summary import hold_durations
from soilcomp_ros.graph import bags_dir

cloudpickle.register_pickle_by_value(sys.modules[__name__])   # workers need not import tests

GNSS_BAG, CRAWLER_BAG = "seed000_6kmh", "t170_0kN"


def corrupt_copy(tmp_path, name="seed000_9kmh"):
    """Return a copy of a bundled bag whose MCAP file lost its second half."""
    bag = shutil.copytree(bags_dir() / name, tmp_path / f"{name}_truncated")
    mcap = next(bag.glob("*.mcap"))
    mcap.write_bytes(mcap.read_bytes()[: mcap.stat().st_size // 2])
    return bag


@pytest.fixture(scope="module")
def bags(tmp_path_factory):
    return [bags_dir() / GNSS_BAG, corrupt_copy(tmp_path_factory.mktemp("season")),
            bags_dir() / CRAWLER_BAG]


@pytest.fixture(scope="module")
def serial(bags):
    return season.analyse_season(bags, workers=0, progress=False)


@pytest.fixture(scope="module")
def client():
    with season.open_client(2) as client:
        yield client


@pytest.fixture(scope="module")
def on_cluster(client, bags):
    return season.run_tasks(client, season.analyse_bag, bags, season.BagOptions(),
                            progress=False)


def test_two_workers_give_the_serial_table_and_samples(serial, on_cluster, bags):
    assert [o.bag for o in on_cluster] == [str(b) for b in bags]
    assert season.season_table(season.season_rows(on_cluster)) == \
        season.season_table(season.season_rows(serial))
    assert season.season_samples(on_cluster).equals(season.season_samples(serial))
    maps = [season.field_maps(outcomes)["field"][0].cells() for outcomes in (on_cluster, serial)]
    for name in ("column", "row", "ratio", "pc_pa", "passes", "last_s"):
        assert np.array_equal(getattr(maps[0], name), getattr(maps[1], name))


def test_a_corrupt_bag_is_a_row_and_the_others_complete(on_cluster):
    gnss, corrupt, crawler = season.season_rows(on_cluster)[:3]
    assert corrupt.status.startswith(f"failed (exit {EXIT_BAG_UNREADABLE})")
    assert "truncated" in corrupt.status and math.isnan(corrupt.hours)
    assert gnss.status == crawler.status == "ok"
    assert gnss.worst_level == 1 and crawler.worst_level == 0     # bags/README.md: risk, none
    assert gnss.field == "field" and 0 < gnss.worked_m2 and math.isclose(sum(gnss.area_share), 1)
    assert gnss.worst_depth_m == pytest.approx(0.3) and gnss.gauges == 9
    assert crawler.field == season.NO_FIELD and math.isnan(crawler.worked_m2)
    assert season.exit_code(on_cluster) == EXIT_BAG_UNREADABLE
    fields = {r.name: r for r in season.season_rows(on_cluster) if r.kind == "field"}
    assert fields["field"].hours == gnss.hours and fields[season.NO_FIELD].hours == crawler.hours


def test_tasks_write_their_samples_as_parts_and_the_client_reads_them_back(client, on_cluster,
                                                                           tmp_path):
    bag = bags_dir() / GNSS_BAG
    [outcome] = season.run_tasks(client, season.analyse_bag, [bag], season.BagOptions(),
                                 tmp_path / "parts", progress=False)
    assert outcome.samples is None and outcome.summary.worst_ratio == \
        on_cluster[0].summary.worst_ratio
    assert outcome.samples_file == str(season.part_path(tmp_path / "parts", bag))
    assert season.season_samples([outcome]).equals(on_cluster[0].samples)
    season.write_samples([outcome, on_cluster[2]], tmp_path / "both.parquet")
    assert pq.read_table(tmp_path / "both.parquet").equals(
        season.season_samples([on_cluster[0], on_cluster[2]]))


def test_bags_given_as_urls_are_fetched_and_analysed_as_local_ones(serial, tmp_path):
    import fsspec

    local = bags_dir() / GNSS_BAG
    fsspec.filesystem("memory").put(f"{local}/", f"/season/{GNSS_BAG}", recursive=True)
    mcap = next(local.glob("*.mcap"))
    urls = [f"memory://season/{GNSS_BAG}", f"file://{local}", f"file://{mcap}",
            "memory://season/nothing_here", "nosuchfs://bucket/season/bag1"]
    scratch = set(Path(tempfile.gettempdir()).glob("soilcomp-bag-*"))
    outcomes = season.analyse_season(urls, workers=0, progress=False)
    for outcome in outcomes[:2]:
        assert outcome.summary.worst_ratio == serial[0].summary.worst_ratio
        assert outcome.samples.equals(serial[0].samples)
    assert outcomes[2].summary is not None and outcomes[2].name == mcap.name
    missing, unknown = outcomes[3:]
    assert missing.exit_code == unknown.exit_code == EXIT_BAG_UNREADABLE
    assert missing.error == "cannot fetch bag memory://season/nothing_here: no such folder or file"
    assert unknown.error.startswith("cannot fetch bag nosuchfs://bucket/season/bag1: ")
    assert set(Path(tempfile.gettempdir()).glob("soilcomp-bag-*")) <= scratch, "scratch removed"


def test_the_bags_of_a_field_make_one_map(serial, tmp_path):
    again = season.analyse_bag(shutil.copytree(bags_dir() / GNSS_BAG, tmp_path / "again"))
    outcomes = [serial[0], again]
    one, two, field = season.season_rows(outcomes)
    assert field.kind == "field" and field.hours == pytest.approx(2 * one.hours)
    assert field.worked_m2 == one.worked_m2 == two.worked_m2 > 0    # the same cells, once
    assert field.area_share == one.area_share and field.status == "2 bag(s)"
    merged, classes = season.field_maps(outcomes)["field"]
    assert classes == serial[0].risk_classes
    alone, both = serial[0].field_map.cells(), merged.cells()
    assert np.array_equal(both.passes, 2 * alone.passes)        # each pass twice
    assert np.array_equal(both.ratio, alone.ratio)
    written = season.write_field_maps(season.field_maps(outcomes), tmp_path / "maps")
    assert [p.name for p in written] == ["field.geojson", "field.tif", "field.npz"]
    with rasterio.open(written[1]) as tif:
        assert tif.count == merged.depths_m.size and tif.crs.to_string() == merged.crs
    features = json.loads(written[0].read_text())["features"]
    assert {f["properties"]["passes"] for f in features} >= {2}


def test_maps_of_one_field_name_that_do_not_merge_say_so(serial):
    from dataclasses import replace

    from soilcomp_ros.mapping.field_map import FieldMap

    mine = serial[0].field_map
    lat, lon = mine.projection.to_wgs84(*mine.origin_m)
    coarse = FieldMap.at_fix(mine.field, lat, lon, cell_m=1.0, depths_m=mine.depths_m,
                             pc0_pa=mine.pc0_pa, compression=None, pass_gap_s=10.0,
                             epoch_s=mine.epoch_s)
    coarse.mark(mine.epoch_s, [mine.origin_m[0]], [mine.origin_m[1]],
                np.full((1, mine.depths_m.size), 1e3))
    field = season.season_rows([serial[0], replace(serial[0], field_map=coarse)])[-1]
    assert field.kind == "field" and math.isnan(field.worked_m2)
    assert field.status.startswith("2 bag(s); maps not merged: ") and "cell_m" in field.status


def die_once(marker):
    """Kill the worker process the first time (no marker yet), return the second time."""
    if not os.path.exists(marker):
        open(marker, "w").close()
        os._exit(1)
    return "ran again"


def test_a_task_whose_worker_dies_runs_again(client, tmp_path):
    marker = str(tmp_path / "died")
    assert season.run_tasks(client, die_once, [marker], progress=False) == ["ran again"]


def test_parquet_samples_read_back_match_the_summaries(on_cluster, tmp_path):
    maps = season.field_maps(on_cluster)
    paths = season.write_season(on_cluster, tmp_path / "out", maps,
                                season.season_rows(on_cluster, maps))
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == \
        sorted([*season.FILES.values(), "maps"])
    assert (tmp_path / "out" / "season.txt").read_text() == \
        season.season_table(season.season_rows(on_cluster)) + "\n"
    table = pq.read_table(paths[2])
    assert table.schema.equals(season.SAMPLE_SCHEMA, check_metadata=True)
    frame = table.to_pydict()
    for outcome in (on_cluster[0], on_cluster[2]):
        s = outcome.summary
        rows = [i for i, b in enumerate(frame["bag"]) if b == outcome.name]
        gears = s.peak_load_n.keys()
        assert len(rows) == outcome.samples.num_rows > 0
        for gear in gears:
            mine = [i for i in rows if frame["gear"][i] == gear]
            sigma = np.array([frame["sigma_z_pa"][i] for i in mine])
            assert np.array_equal(np.nanmax(sigma, axis=0), s.peak_stress_pa[gear])
            assert frame["depths_m"][mine[0]] == s.depths_m.tolist()
            for column, peak in (("load_n", s.peak_load_n), ("ratio", s.worst_ratio),
                                 ("contact_stress_pa", s.peak_contact_stress_pa)):
                assert max(frame[column][i] for i in mine if frame[column][i] is not None) \
                    == peak[gear]
            t = np.array([frame["t_s"][i] for i in mine])
            levels = np.array([frame["level"][i] for i in mine])
            held = hold_durations(t)
            assert np.allclose([held[levels == lv].sum() for lv in range(4)],
                               s.time_at_level_s[gear], atol=1e-9)
    gnss_lat = [frame["latitude_deg"][i] for i, b in enumerate(frame["bag"]) if b == GNSS_BAG]
    mapped = [v for v in gnss_lat if v is not None]
    assert len(mapped) > len(gnss_lat) / 2 and all(47.19 < v < 47.21 for v in mapped)
    assert all(frame["latitude_deg"][i] is None for i, b in enumerate(frame["bag"])
               if b == CRAWLER_BAG)


def test_command_line_of_a_season(tmp_path, capfd):
    bad = corrupt_copy(tmp_path)
    out = tmp_path / "out"
    code = analysis.main([str(bad), str(tmp_path / "nowhere"), "--workers", "0", "--out",
                          str(out), "--no-progress"])
    assert code == EXIT_BAG_UNREADABLE
    printed = capfd.readouterr()
    assert "nowhere does not exist" in printed.out and "Traceback" not in printed.err
    assert (out / "samples.parquet").is_file() and pq.read_table(out / "samples.parquet") \
        .num_rows == 0
    assert not (out / season.PARTS).exists()
    # on a local cluster, in a process of its own (as a user runs it): the table, and none
    # of the scheduler's INFO lines
    child = subprocess.run([sys.executable, "-m", "soilcomp_ros.bag.analysis", str(bad),
                            "--workers", "2", "--out", str(out), "--no-progress"],
                           capture_output=True, text=True, timeout=120)
    assert child.returncode == EXIT_BAG_UNREADABLE and "truncated" in child.stdout
    assert "INFO" not in child.stderr, child.stderr
    assert analysis.main([str(bad), "--one-run", "--workers", "2"]) == EXIT_USAGE
    # a URL, kept as it is (not a Path), is a season of its own
    url = analysis.build_parser().parse_args(["nosuchfs://bucket//bag1"])
    assert url.bags == ["nosuchfs://bucket//bag1"] and analysis.is_season(url)
    assert analysis.main(["nosuchfs://bucket/bag1", "--workers", "0", "--out", str(out),
                          "--no-progress"]) == EXIT_BAG_UNREADABLE
    help_text = analysis.build_parser().format_help()
    assert "bundled bags: field_day" in help_text and "--scheduler" in help_text
