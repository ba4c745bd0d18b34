"""The offline analysis builds the field map of a bag with GNSS (the bundled field day)."""
import numpy as np
import pytest

from soilcomp_ros.bag.offline import offline
from soilcomp_ros.bag.synthesize import FIELD_ORIGIN_DEG
from soilcomp_ros.graph import bags_dir
from soilcomp_ros.mapping import outputs
from soilcomp_ros.pipeline.mapper import NO_POSITION


@pytest.fixture(scope="module")
def run():
    return offline(bags_dir() / "field_day", progress=False)


def test_the_field_day_map_has_its_overlap_its_second_pass_and_its_gap(run):
    field_map = run.field_map
    assert field_map.crs == "EPSG:32653"
    lat, lon = field_map.projection.to_wgs84(*field_map.origin_m)
    assert (lat, lon) == pytest.approx(FIELD_ORIGIN_DEG, abs=0.01)
    stats = outputs.statistics(field_map, run.risk_classes)
    # passes 1 and 5 on one track, pass 3's right wheels over pass 1's left: up to 3 passes
    assert stats.max_passes == 3 and stats.passed_more_than_once_m2 > 100.0
    assert stats.level_area_m2[1] > stats.level_area_m2[0] > 0.0      # mostly "risk"
    # the 8 s outage: about 80 samples unmapped, and said so
    assert any(w.startswith("8") and NO_POSITION in w for w in run.warnings)
    cells = field_map.cells()
    east = (cells.column + 0.5) * field_map.cell_m - field_map.projection.to_metres(
        *FIELD_ORIGIN_DEG)[0]
    north = (cells.row + 0.5) * field_map.cell_m - field_map.projection.to_metres(
        *FIELD_ORIGIN_DEG)[1]
    # the third pass's left wheels (1.65 + 0.95 m north) have a gap where the fixes were lost
    left_of_third = np.abs(north - 2.6) < 0.3      # cells the 0.48 m tire covers, no other
    assert left_of_third.any()
    along = np.sort(east[left_of_third])
    assert np.diff(along).max() > 8.0


def test_the_summary_lines_of_the_field_day(run):
    lines = outputs.summary_lines(run.field_map, run.risk_classes)
    assert "area per level: no risk" in lines[1] and "passed more than once" in lines[2]
    assert len(lines) == 3 + run.field_map.depths_m.size
