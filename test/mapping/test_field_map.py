"""The field map's core: projection, the cells each gear marks, passes, soil memory, files."""
import json
import math

import numpy as np
import pytest
import rasterio
import shapely
from pyproj import Transformer
from shapely.geometry import shape

from soilcomp_ros.mapping import outputs
from soilcomp_ros.mapping.field_map import TILE, FieldMap, FieldMapError, merged
from soilcomp_ros.mapping.footprint import Pose, body_pose
from soilcomp_ros.mapping.projection import FieldProjection, crs_metres, utm_crs
from soilcomp_ros.pipeline.mapper import NO_POSITION, FieldMapper, MapSettings

from . import drive

NORTH, EAST = math.pi / 2, 0.0


def new_map(**kwargs) -> FieldMap:
    args = dict(cell_m=0.5, depths_m=[0.3, 0.5], pc0_pa=[100e3, 120e3], compression=None,
                pass_gap_s=10.0, epoch_s=drive.T0)
    args.update(kwargs)
    return FieldMap.at_fix("north field", drive.LAT0, drive.LON0, **args)


def mapper(**settings) -> FieldMapper:
    return FieldMapper(drive.model(), MapSettings(**settings))


# --- projection --------------------------------------------------------------------------
@pytest.mark.parametrize("lat, lon, crs", [(52.0, 10.0, "EPSG:32632"), (-33.4, -70.6,
                                                                          "EPSG:32719"),
                                           (0.0, 179.9, "EPSG:32660"), (45.0, -180.0,
                                                                        "EPSG:32601")])
def test_the_utm_zone_of_a_fix(lat, lon, crs):
    assert utm_crs(lat, lon) == crs


def test_no_utm_zone_near_the_poles():
    with pytest.raises(ValueError, match="no UTM zone"):
        utm_crs(85.0, 0.0)


def test_projection_round_trip_and_the_grid_convergence():
    projection = FieldProjection("EPSG:32632", crs_metres("EPSG:32632", 52.0, 10.0))
    e, n = projection.to_metres(52.0, 10.0)
    lat, lon = projection.to_wgs84(e, n)
    assert (lat, lon) == pytest.approx((52.0, 10.0), abs=1e-9)
    # 10 E is east of the zone's 9 E meridian: true north points west of grid north there,
    # counter-clockwise from it by about (lon - lon0) sin(lat)
    assert projection.convergence_rad == pytest.approx(math.radians(1.0 * math.sin(
        math.radians(52.0))), abs=2e-4)
    # a step true north, projected, goes along the grid yaw of ENU north
    e2, n2 = projection.to_metres(52.001, 10.0)
    assert math.atan2(n2 - n, e2 - e) == pytest.approx(projection.grid_yaw(NORTH), abs=1e-5)


def test_the_body_pose_puts_the_antenna_where_the_fix_is():
    pose = body_pose(100.0, 200.0, NORTH, 1.5, 0.2)
    assert pose.place(1.5, 0.2) == pytest.approx((100.0, 200.0))
    assert (pose.easting_m, pose.northing_m) == pytest.approx((100.2, 198.5))


# --- the cells a gear marks ------------------------------------------------------------
def test_each_wheel_marks_the_cells_under_its_own_patch_not_the_vehicle_centre():
    m = mapper()
    drive.drive(m, drive.T0, 0.0, 0.0, EAST, 20.0)
    m.flush()
    _, across = drive.cell_offsets(m.map, m.map.cells(), EAST)
    # the wheels run 0.95 m left and right of the body's line, tires 0.42-0.48 m wide: a cell
    # they cover has its centre within half a tire and half a cell's diagonal of that line
    reach = 0.24 + 0.25 * math.sqrt(2)
    assert np.all(np.abs(np.abs(across) - 0.95) <= reach)
    assert np.any(across > 0) and np.any(across < 0)    # both sides, nothing in between


def test_the_patch_is_turned_with_the_heading():
    m = mapper()
    drive.drive(m, drive.T0, 0.0, 0.0, NORTH, 20.0)
    m.flush()
    along, across = drive.cell_offsets(m.map, m.map.cells(), NORTH)
    assert np.all(np.abs(np.abs(across) - 0.95) <= 0.24 + 0.25 * math.sqrt(2))
    assert np.ptp(along) > 19


# --- passes and the soil memory ----------------------------------------------------------
def test_pass_counts_on_the_overlap_of_two_parallel_passes():
    m = mapper()
    end = drive.drive(m, drive.T0, 0.0, 0.0, EAST, 30.0)
    # back west 1.4 m further north: its right wheels run 0.45 m beside the first pass's left
    end = drive.drive(m, end + 20.0, 30.0, 1.4, math.pi, 30.0)
    m.flush()
    cells = m.map.cells()
    _, across = drive.cell_offsets(m.map, cells, EAST)
    assert cells.passes.max() == 2
    # the first pass's left wheels at 0.95 m, the second's right wheels at 1.4 - 0.95 m
    twice = across[cells.passes == 2]
    assert twice.size and np.all((twice > 0.45 - 0.6) & (twice < 0.95 + 0.6))
    assert np.all(cells.passes[across < -0.3] == 1)     # the first pass's right wheels
    assert np.all(cells.passes[across > 2.0] == 1)      # the second pass's left wheels


def test_one_pass_counts_once_however_many_samples_and_gears_load_a_cell():
    m = mapper()
    end = drive.drive(m, drive.T0, 0.0, 0.0, EAST, 20.0, speed_mps=0.5)
    m.flush()
    assert m.map.cells().passes.max() == 1       # front then rear wheel, several samples each
    # the same track again later: a second pass, same load: Pc met, nothing compacted more
    first = m.map.cells()
    drive.drive(m, end + 60.0, 0.0, 0.0, EAST, 20.0, speed_mps=0.5)
    m.flush()
    again = m.map.cells()
    along, _ = drive.cell_offsets(m.map, again, EAST)
    assert np.all(again.passes[np.abs(along - 10.0) < 5.0] == 2)
    np.testing.assert_array_equal(again.ratio, first.ratio)
    np.testing.assert_array_equal(again.pc_pa, first.pc_pa)


def test_a_heavier_third_pass_compacts_the_cells_the_first_two_left():
    m = mapper()
    end = drive.drive(m, drive.T0, 0.0, 0.0, EAST, 20.0, load_factor=1.6)
    end = drive.drive(m, end + 60.0, 0.0, 0.0, EAST, 20.0, load_factor=1.6)
    m.flush()
    two = m.map.cells()
    assert (two.pc_pa > m.pc0_pa).any()                   # the first pass compacted
    drive.drive(m, end + 60.0, 0.0, 0.0, EAST, 20.0, load_factor=2.2)
    m.flush()
    three = m.map.cells()
    assert three.passes.max() == 3
    raised = three.pc_pa > two.pc_pa
    assert raised.any()
    density_two, density_three = (m.map.bulk_density(c.pc_pa) for c in (two, three))
    assert np.all(density_three[raised] > density_two[raised])
    assert np.all(density_three[~raised] == density_two[~raised])


def test_a_second_pass_judged_on_the_state_the_first_left():
    fm = new_map()
    e, n = fm.projection.to_metres(drive.LAT0, drive.LON0)
    stress = np.array([[150e3, 60e3]])
    fm.mark(drive.T0, [e], [n], stress)
    fm.mark(drive.T0 + 60, [e], [n], stress)
    cells = fm.cells()
    assert cells.passes.tolist() == [2]
    np.testing.assert_allclose(cells.ratio, [[1.5, 0.5]])
    np.testing.assert_allclose(cells.pc_pa, [[150e3, 120e3]])
    fm.mark(drive.T0 + 120, [e], [n], np.array([[180e3, 60e3]]))
    np.testing.assert_allclose(fm.cells().ratio, [[1.5, 0.5]])          # 180 / 150 = 1.2
    np.testing.assert_allclose(fm.cells().pc_pa, [[180e3, 120e3]])


def test_maps_of_two_runs_merge_cell_by_cell_in_any_order():
    first, second = new_map(), new_map(epoch_s=drive.T0 + 3600)
    e, n = first.projection.to_metres(drive.LAT0, drive.LON0)
    first.mark(drive.T0 + 5, [e, e + 1.0], [n, n], np.array([[150e3, 60e3], [50e3, 60e3]]))
    first.add_to_track(drive.T0 + 5, e, n)
    second.mark(drive.T0 + 3610, [e, e + 40.0], [n, n], np.array([[90e3, 180e3],
                                                                  [30e3, 30e3]]))
    second.add_to_track(drive.T0 + 3610, e + 40.0, n)
    both = merged([first, second])
    cells = both.cells()
    order = np.lexsort((cells.row, cells.column))
    assert cells.passes[order].tolist() == [2, 1, 1]       # the shared cell, then one each
    np.testing.assert_allclose(cells.ratio[order], [[1.5, 1.5], [0.5, 0.5], [0.3, 0.25]])
    np.testing.assert_allclose(cells.pc_pa[order][0], [150e3, 180e3])
    np.testing.assert_allclose(cells.last_s[order], [3610, 5, 3610])    # from the earlier epoch
    assert both.epoch_s == drive.T0 and len(both.track) == 2
    assert both.bounds == (first.bounds[0], first.bounds[1], second.bounds[2], first.bounds[3])
    assert outputs.statistics(both, "terranimo").worked_area_m2 == 3 * 0.25  # not 4: one shared
    again = merged([second, first]).cells()
    for name in ("ratio", "pc_pa", "passes", "last_s"):
        np.testing.assert_array_equal(getattr(again, name)[np.lexsort((again.row,
                                                                       again.column))],
                                      getattr(cells, name)[order])


def test_maps_of_other_fields_or_soils_are_not_merged():
    with pytest.raises(FieldMapError, match="differ in pc0_pa"):
        merged([new_map(), new_map(pc0_pa=[100e3, 130e3])])
    with pytest.raises(FieldMapError, match="differ in cell_m"):
        merged([new_map(), new_map(cell_m=1.0)])
    with pytest.raises(ValueError, match="no field map"):
        merged([])


# --- bad input ---------------------------------------------------------------------------
def test_a_gnss_outage_keeps_the_gap_and_counts_the_samples():
    m = mapper()
    drive.drive(m, drive.T0, 0.0, 0.0, EAST, 40.0, outage=(5.0, 10.0))
    m.flush()
    assert m.unmapped[NO_POSITION] >= 45
    along, _ = drive.cell_offsets(m.map, m.map.cells(), EAST)
    assert not np.any((along > 12.5) & (along < 18.0))     # 10-20 m driven without fixes
    assert np.any(along > 25.0) and np.any(along < 8.0)
    assert "verdicts go on without position" in m.status().message
    assert any("not mapped: no position" in w for w in m.warnings())


def test_a_fix_far_from_the_field_is_refused():
    m = mapper(max_field_distance_m=500.0)
    end = drive.drive(m, drive.T0, 0.0, 0.0, EAST, 10.0)
    m.fix(drive.fix(end + 0.1, *drive.latlon(5.0, 3000.0)))
    assert m.fix_health.rejected == 1
    assert "from field 'field'" in m.fix_health.last_rejection
    m.fix(drive.fix(end + 0.2, drive.LAT0, drive.LON0, status=-1))
    assert m.fix_health.last_rejection == "status -1: no fix"


def test_the_map_does_not_depend_on_the_order_the_topics_arrive_in():
    # a sample 5 s (50 fixes) behind its fix: a fast replay's graph lags its player so
    maps = []
    for order, lag in (("fix first", 0), ("sample first", 0), ("profiles first", 0),
                       ("fix first", 50)):
        m = mapper()
        drive.drive(m, drive.T0, 0.0, 0.0, EAST, 20.0, order=order, lag=lag)
        m.flush()
        assert m.mapped == 101 and not m.unmapped, (order, lag, m.unmapped)
        maps.append(m.map.cells())
    for other in maps[1:]:
        for name in ("column", "row", "ratio", "pc_pa", "passes", "last_s"):
            np.testing.assert_array_equal(getattr(maps[0], name), getattr(other, name))


# --- outputs -----------------------------------------------------------------------------
@pytest.fixture(scope="module")
def field():
    """Two passes with an overlap, and a map of them."""
    m = mapper()
    end = drive.drive(m, drive.T0, 0.0, 0.0, EAST, 30.0)
    drive.drive(m, end + 20.0, 30.0, 1.4, math.pi, 30.0, load_factor=1.6)
    m.flush()
    return m.map


def test_the_geotiff_puts_a_known_fix_in_the_expected_pixel(field, tmp_path):
    fm = new_map()
    lat, lon = drive.latlon(12.3, 4.56)
    e, n = fm.projection.to_metres(lat, lon)
    fm.mark(drive.T0, [e], [n], np.array([[80e3, 90e3]]))
    fm.mark(drive.T0, [e + 3.0], [n - 2.0], np.array([[10e3, 10e3]]))
    path = outputs.write_geotiff(fm, tmp_path / "map.tif")
    with rasterio.open(path) as tif:
        assert tif.crs.to_string() == "EPSG:32632" and tif.count == 2
        assert tif.res == (0.5, 0.5)
        x, y = Transformer.from_crs("EPSG:4326", tif.crs, always_xy=True).transform(lon, lat)
        row, col = tif.index(x, y)
        bands = tif.read()
        assert bands[:, row, col].tolist() == pytest.approx([0.8, 0.75])
        assert np.count_nonzero(~np.isnan(bands[0])) == 2
        assert tif.descriptions[1] == "largest sigma_z / Pc at 0.50 m"


def test_the_geojson_is_valid_wgs84_with_the_cells_areas(field, tmp_path):
    data = json.loads(outputs.write_geojson(field, "terranimo", tmp_path / "m.geojson")
                      .read_text())
    assert data["type"] == "FeatureCollection" and data["features"]
    to_utm = Transformer.from_crs("EPSG:4326", field.crs, always_xy=True)
    total = 0.0
    for feature in data["features"]:
        polygon = shape(feature["geometry"])
        assert polygon.is_valid
        lon, lat = polygon.exterior.coords[0]
        assert abs(lat - drive.LAT0) < 0.01 and abs(lon - drive.LON0) < 0.01
        area = shapely.transform(polygon, lambda xy: np.column_stack(
            to_utm.transform(xy[:, 0], xy[:, 1]))).area
        # the degrees are rounded to 1e-8 (about 1 mm): 0.2 % of a 0.5 m cell's area
        assert area == pytest.approx(feature["properties"]["area_m2"], rel=3e-3)
        total += area
        p = feature["properties"]
        assert p["level_name"] == outputs.LEVEL_NAMES[p["level"]] and p["passes"] >= 1
        assert set(p["worst_ratio"]) == {f"{d:.2f}" for d in field.depths_m}
    stats = outputs.statistics(field, "terranimo")
    assert total == pytest.approx(stats.worked_area_m2, rel=1e-3)
    assert {f["properties"]["passes"] for f in data["features"]} == {1, 2}


def test_statistics_and_the_occupancy_grid(field):
    stats = outputs.statistics(field, "terranimo")
    assert sum(stats.level_area_m2) == pytest.approx(stats.worked_area_m2)
    assert 0 < stats.passed_more_than_once_m2 < stats.worked_area_m2
    assert stats.level_area_m2[1] > 0 and stats.max_passes == 2
    grid = outputs.occupancy(field, "terranimo")
    assert grid.data.size == grid.width * grid.height
    assert set(np.unique(grid.data).tolist()) <= {-1, 0, 50, 100}
    assert np.count_nonzero(grid.data >= 0) == stats.cells
    lines = outputs.summary_lines(field, "terranimo")
    assert "area per level" in lines[1] and "passed more than once" in lines[2]


def test_the_picture_draws_cells_and_tracks(field):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    outputs.picture(field, "terranimo", ax)
    assert len(ax.images) == 1 and len(ax.lines) == 1          # one run, one track
    plt.close(fig)


# --- the file ----------------------------------------------------------------------------
def test_the_next_run_loads_the_file_and_continues(tmp_path):
    m = mapper()
    drive.drive(m, drive.T0, 0.0, 0.0, EAST, 20.0)
    m.flush()
    path = m.map.save(tmp_path / "north.npz")
    loaded = FieldMap.load(path, "field", **m.expected())
    for name in ("column", "row", "ratio", "pc_pa", "passes", "last_s"):
        np.testing.assert_array_equal(getattr(loaded.cells(), name),
                                      getattr(m.map.cells(), name))
    assert loaded.bounds == m.map.bounds and len(loaded.track) == 1
    again = FieldMapper(drive.model(), MapSettings(), loaded)
    drive.drive(again, drive.T0 + 3600, 0.0, 0.0, EAST, 20.0)
    again.flush()
    assert again.map.cells().passes.max() == 2 and len(again.map.track) == 2


def test_a_file_of_another_field_or_crs_is_refused_naming_both(tmp_path):
    m = mapper()
    drive.drive(m, drive.T0, 0.0, 0.0, EAST, 5.0)
    path = m.map.save(tmp_path / "north.npz")
    with pytest.raises(FieldMapError, match="of field 'field' in EPSG:32632; this run maps "
                                            "field 'south'"):
        FieldMap.load(path, "south", **m.expected())
    with pytest.raises(FieldMapError, match="in EPSG:32632; this run maps field 'field' in "
                                            "EPSG:32633"):
        FieldMap.load(path, "field", "EPSG:32633", **m.expected())
    with pytest.raises(FieldMapError, match="cell_m 0.5 m; this run has 1.0 m"):
        FieldMap.load(path, "field", **{**m.expected(), "cell_m": 1.0})
    with pytest.raises(FieldMapError, match="pc0_pa"):
        FieldMap.load(path, "field", **{**m.expected(), "pc0_pa": m.pc0_pa * 2})
    (tmp_path / "bad.npz").write_bytes(b"not a map")
    with pytest.raises(FieldMapError, match="cannot read it"):
        FieldMap.load(tmp_path / "bad.npz", "field", **m.expected())


def test_tiles_are_made_only_where_driven():
    fm = new_map()
    e, n = fm.projection.to_metres(drive.LAT0, drive.LON0)
    fm.mark(drive.T0, [e, e + 5000.0], [n, n], np.full((2, 2), 1e3))
    assert len(fm.tiles) == 2 and TILE * fm.cell_m == 32.0
    assert isinstance(Pose(0, 0, 0), Pose)
