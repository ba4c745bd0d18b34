"""Report: summary text tables, PNG plots of sensible size, one HTML page embedding them."""
import base64
import struct
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest

from soilcomp_ros.bag.offline import offline
from soilcomp_ros.bag.report import FILES, format_summary, write_report
from soilcomp_ros.bag.summary import summarize

from .test_analysis import hand_run, input_bag, input_events, layout, write  # noqa: F401


def png_size(path):
    """Return (width, height) of a PNG from its IHDR chunk; fail on anything else."""
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and data[12:16] == b"IHDR", f"{path} is no PNG"
    return struct.unpack(">II", data[16:24])


def test_summary_text_of_the_hand_made_run():
    text = format_summary(summarize(hand_run()))
    lines = text.splitlines()
    assert "recorded run of hand" in lines[0] and "overall worst: high risk" in lines[0]
    header = next(line for line in lines if line.startswith("depth (m)"))
    assert header.split()[2:] == ["0.10", "0.20", "0.30", "0.50", "0.80"]
    # peak of gear a at 0.5 m: 45 kPa; at 0.1 m linear between 120 and 45 kPa: 105 kPa
    row_a = next(line for line in lines if line.startswith("a "))
    assert row_a.split()[1] == "105.0" and row_a.split()[4] == "45.0"
    pc = next(line for line in lines if line.startswith("Pc "))
    assert pc.split()[1:] == ["64.0", "68.0", "72.0", "80.0", "92.0"]
    high = next(line for line in lines if line.startswith("1.1 x Pc"))
    assert high.split()[3] == "70.4"
    overall = next(line for line in lines if line.startswith("overall"))
    assert overall.split()[1:6] == ["0.2", "0.2", "0.2", "0.0", "high"]
    # the 1 s step before the last verdict, 0.8 s of it without a verdict
    gap = next(line for line in lines if line.startswith("0.5 ") and "verdict" in line)
    assert gap.split()[1] == "0.8" and "no verdict came" in gap
    gauge = next(line for line in lines if line.startswith("g "))
    assert gauge.split()[3:6] == ["3", "0.971", "-9.0"]


def test_summary_lists_warnings_and_no_verdicts():
    run = replace(hand_run(), risk_t_s=np.zeros(0), risk_level=np.zeros((0, 3), np.int8),
                  risk_ratio=np.zeros((0, 3)), warnings=["no messages on /soilcomp/risk"])
    text = format_summary(summarize(run))
    assert "overall worst: no assessed verdict" in text
    assert "no verdict came" in text
    assert "Warnings:\n  - no messages on /soilcomp/risk" in text


def test_the_summary_alone_imports_no_plotting(input_bag):  # noqa: F811
    # --no-report prints the summary without importing matplotlib (it costs more than the
    # analysis of a bag); a fresh interpreter, as the command runs
    code = ("import sys; from soilcomp_ros.bag.analysis import main; "
            f"code = main([{str(input_bag)!r}, '--no-report', '--no-progress']); "
            "print('plotting imported' if 'matplotlib' in sys.modules else 'no plotting'); "
            "sys.exit(code)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    assert "overall worst" in done.stdout and done.stdout.endswith("no plotting\n")


def test_report_files_of_an_offline_run(tmp_path, input_bag, layout):  # noqa: F811
    run = offline(input_bag, gauge_layout=str(layout))
    summary = summarize(run)
    paths = write_report(run, summary, tmp_path / "out")
    assert [p.name for p in paths] == [FILES[k] for k in
                                      ("depth", "gauges", "risk", "loads", "text", "html")]
    for png in paths[:4]:
        width, height = png_size(png)
        assert 600 <= width <= 1400 and 300 <= height <= 1200, (png, width, height)
        assert png.stat().st_size > 10_000  # drawn, not blank
    page = (tmp_path / "out" / "report.html").read_text()
    assert page.startswith("<!DOCTYPE html>") and page.count("data:image/png;base64,") == 4
    for png in paths[:4]:
        assert base64.b64encode(png.read_bytes()).decode() in page
    assert "<table>" in page and "g30in" in page and "rear_left" in page
    assert (tmp_path / "out" / "summary.txt").read_text().strip() == format_summary(summary)


def test_report_without_gauges_or_verdicts(tmp_path):
    run = replace(hand_run(), gauges={}, risk_t_s=np.zeros(0),
                  risk_level=np.zeros((0, 3), np.int8), risk_ratio=np.zeros((0, 3)))
    paths = write_report(run, summarize(run), tmp_path)
    assert [p.name for p in paths] == [FILES[k] for k in ("depth", "loads", "text", "html")]
    assert png_size(paths[0])[0] > 600


@pytest.mark.parametrize("name", ["html", "text"])
def test_report_overwrites_an_existing_directory(tmp_path, name):
    run = hand_run()
    write_report(run, summarize(run), tmp_path)
    (tmp_path / FILES[name]).write_text("old")
    write_report(run, summarize(run), tmp_path)
    assert (tmp_path / FILES[name]).read_text() != "old"


def test_a_run_with_gnss_reports_its_field_map(tmp_path):
    # the 6 km/h bag carries fixes and headings: the page, the text, a picture and the GIS files
    from pathlib import Path

    import rasterio

    bag = Path(__file__).resolve().parents[2] / "bags" / "seed000_6kmh"
    run = offline(bag, progress=False)
    summary = summarize(run)
    paths = {p.name: p for p in write_report(run, summary, tmp_path)}
    assert {FILES["map"], "field.geojson", "field.tif"} <= set(paths)
    width, height = png_size(paths[FILES["map"]])
    assert width > 2 * height                     # one straight pass east: a wide strip
    text = paths[FILES["text"]].read_text()
    assert "Field map:\nfield map 'field' (EPSG:32653, 0.5 m cells)" in text
    assert "risk" in summary.field_map[1] and "<h2>Field map</h2>" in paths[FILES["html"]] \
        .read_text()
    with rasterio.open(paths["field.tif"]) as tif:
        assert tif.count == len(run.field_map.depths_m) and tif.crs.to_epsg() == 32653


def test_the_report_says_what_would_help_at_the_run_s_worst_moment(tmp_path):
    # the overload run: its highest verdict (1.21 x Pc at 25.2 s) gets the advisor's words
    from pathlib import Path

    from soilcomp_ros.bag.offline import find_scenario

    bag = Path(__file__).resolve().parents[2] / "bags" / "seed000_overload"
    run = offline(bag, find_scenario(bag), progress=False)
    worst = float(np.nanmax(run.risk_ratio[:, run.risk_names.index("overall")]))
    assert run.advice[0] == f"Overall at high risk: sigma_z {worst:.2f} x Pc at 0.30 m " \
        "(terranimo)."
    summary = summarize(run)
    assert summary.advice[0].startswith(f"At {run.advice_t_s - run.start_s:.1f} s, the run's")
    assert any(line.startswith("No pressure carries the load: take ") for line in run.advice)
    paths = {p.name: p for p in write_report(run, summary, tmp_path)}
    text = paths[FILES["text"]].read_text()
    assert "What would help:\n  " + summary.advice[0] in text
    page = paths[FILES["html"]].read_text()
    assert "<h2>What would help</h2>" in page and "off the hitch" in page


def test_a_run_without_advice_has_no_such_section():
    run = hand_run()
    assert run.advice == () and summarize(run).advice == ()
    assert "What would help" not in format_summary(summarize(run))
