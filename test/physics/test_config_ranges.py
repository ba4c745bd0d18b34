"""Descriptions beyond physics: a unit slip or a typo is refused, naming the file and the key."""
from pathlib import Path

import pytest
import yaml

from soilcomp_ros.physics.config import ConfigError, load_soil, load_vehicle
from soilcomp_ros.physics.gauge import load_gauge_layout

CONFIG = Path(__file__).resolve().parents[2] / "config"
TRACTOR = CONFIG / "vehicles" / "seed000_tractor.yaml"
CRAWLER = CONFIG / "vehicles" / "t170_crawler.yaml"
SOIL = CONFIG / "soils" / "seed000_black_soil.yaml"
FIELD = CONFIG / "fields" / "seed000_gauges.yaml"


def variant(tmp_path, source, edit):
    """Write ``source`` changed by ``edit`` into tmp_path (files it names stay where they are)."""
    data = yaml.safe_load(source.read_text())
    if "tire_tables" in data:
        data["tire_tables"] = str(source.parent / data["tire_tables"])
    edit(data)
    path = tmp_path / source.name
    path.write_text(yaml.safe_dump(data))
    return path


@pytest.mark.parametrize(("source", "edit", "key"), [
    (TRACTOR, lambda d: d.update(mass="1e30 kg"), "mass"),
    (TRACTOR, lambda d: d.update(mass="400 t"), "mass"),
    (TRACTOR, lambda d: d["cog"].update(height="50 m"), "cog.height"),
    (TRACTOR, lambda d: d["cog"].update(x="1 km"), "cog.x"),
    (TRACTOR, lambda d: d["hitch"].update(height="-20 m"), "hitch.height"),
    (TRACTOR, lambda d: d["implement"].update(mass="1e6 kg"), "implement.mass"),
    (TRACTOR, lambda d: d["gears"][0].update(y="30 m"), "gears[0].y"),
    (TRACTOR, lambda d: d["gears"][1].update(inflation="180 bar"), "gears[1].inflation"),
    (TRACTOR, lambda d: d["gears"][2].update(recommended_inflation="1e9 Pa"),
     "gears[2].recommended_inflation"),
    (TRACTOR, lambda d: d.update(imu={"yaw": "720 deg"}), "imu.yaw"),
    (CRAWLER, lambda d: d["gears"][0].update(length="100 m"), "gears[0].length"),
    (CRAWLER, lambda d: d["gears"][0].update(width="51 m"), "gears[0].width"),
    (CRAWLER, lambda d: d["gears"][1]["rollers"].__setitem__(2, "26 m"), "gears[1].rollers[2]"),
    (SOIL, lambda d: d.update(n=30), "n"),
    (SOIL, lambda d: d.update(cohesion="50 MPa"), "cohesion"),
    (SOIL, lambda d: d.update(kphi="1e12 kN/m^(n+2)"), "kphi"),
    (SOIL, lambda d: d.update(concentration_factor=50), "concentration_factor"),
    (SOIL, lambda d: d["precompression"]["pc"].__setitem__(2, "1 GPa"), "precompression.pc[2]"),
    (SOIL, lambda d: d["precompression"]["depths"].__setitem__(3, "50 m"),
     "precompression.depths[3]"),
    (FIELD, lambda d: d["gauges"][0].update(depth="50 m"), "gauges[0].depth"),
    (FIELD, lambda d: d["lines"].update(outer="100 m"), "lines.outer"),
    (FIELD, lambda d: d.update(along_track="1e6 m"), "along_track"),
    (FIELD, lambda d: d["gauges"][1].update(f0_hz=1e6), "gauges[1].f0_hz"),
    (FIELD, lambda d: d["gauges"][2].update(t0_degc=500.0), "gauges[2].t0_degc"),
    (FIELD, lambda d: d["gauges"][3].update(kt_mpa_per_degc=5.0), "gauges[3].kt_mpa_per_degc"),
])
def test_a_value_beyond_its_physical_range_is_refused_naming_file_and_key(tmp_path, source, edit,
                                                                          key):
    load = {TRACTOR: load_vehicle, CRAWLER: load_vehicle, SOIL: load_soil,
            FIELD: load_gauge_layout}[source]
    load(source)                                   # the packaged description is in range
    path = variant(tmp_path, source, edit)
    with pytest.raises(ConfigError) as info:
        load(path)
    assert info.value.key == key and str(path) in str(info.value)
