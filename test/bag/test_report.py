"""Report: plain verdicts, summary text, PNG plots of sensible size, one HTML page.

The page is rendered in headless Chromium (Debian's package): no console errors, every image
loaded, a screenshot in out/test_report_browser/screenshot.png.
"""
import base64
import html
import struct
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from soilcomp_ros.bag import report
from soilcomp_ros.bag.offline import offline
from soilcomp_ros.bag.report import FILES, format_summary, verdict_lines, write_report
from soilcomp_ros.bag.summary import summarize

from .browser import CHROMIUM, WIDTH_PX, render
from .test_analysis import hand_run, input_bag, input_events, layout, write  # noqa: F401

ROOT = Path(__file__).resolve().parents[2]
BROWSER_OUT = ROOT / "out" / "test_report_browser"
"""Where the browser test leaves its screenshot (screenshot.png) and chromium.log."""


def png_size(path):
    """Return (width, height) of a PNG from its IHDR chunk; fail on anything else."""
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and data[12:16] == b"IHDR", f"{path} is no PNG"
    return struct.unpack(">II", data[16:24])


def test_summary_text_of_the_hand_made_run():
    text = format_summary(summarize(hand_run()))
    lines = text.splitlines()
    # gear a: levels 0, 1, 1, 2, 0 held 0.1, 0.1, 0.1, 0.2, 0.1 s; its peak reaches 0.5 x Pc
    # at 0.5 m (45 >= 40 kPa), 1.1 x Pc nowhere at or below risk_min_depth (0.3 m)
    assert lines[:2] == ["A tire puts the subsoil at risk at 0.50 m for 67 % of the run, at "
                         "high risk for 33 %.", "B tire puts the subsoil at risk for 33 % of "
                         "the run."]
    assert lines[3] == "Vehicle: not recorded (the nodes' /diagnostics name it). Soil: not " \
        "recorded (the nodes' /diagnostics name it). Field: no field map (no GNSS positions)."
    assert lines[4] == "Date: 1970-01-01 00:00 UTC, 5.0 s." and lines[5] == \
        "Bag: hand (recording of the live graph)."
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
    assert text.startswith("A tire: not assessed (no verdict).\nB tire: not assessed")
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
    assert "Peak vertical stress" in done.stdout and done.stdout.endswith("no plotting\n")


def test_report_files_of_an_offline_run(tmp_path, input_bag, layout):  # noqa: F811
    run = offline(input_bag, gauge_layout=str(layout))
    summary = summarize(run)
    paths = write_report(run, summary, tmp_path / "out")
    assert [p.name for p in paths] == [FILES[k] for k in
                                      ("depth", "risk", "gauges", "loads", "text", "html")]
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
    write_report(hand_run(), summarize(hand_run()), tmp_path)     # an earlier report, whole
    assert (tmp_path / FILES["gauges"]).exists() and (tmp_path / FILES["risk"]).exists()
    run = replace(hand_run(), gauges={}, risk_t_s=np.zeros(0),
                  risk_level=np.zeros((0, 3), np.int8), risk_ratio=np.zeros((0, 3)))
    paths = write_report(run, summarize(run), tmp_path)
    assert [p.name for p in paths] == [FILES[k] for k in ("depth", "loads", "text", "html")]
    assert png_size(paths[0])[0] > 600
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(p.name for p in paths)


@pytest.mark.parametrize("name", ["html", "text"])
def test_report_overwrites_an_existing_directory(tmp_path, name):
    run = hand_run()
    write_report(run, summarize(run), tmp_path)
    (tmp_path / FILES[name]).write_text("old")
    write_report(run, summarize(run), tmp_path)
    assert (tmp_path / FILES[name]).read_text() != "old"


@pytest.fixture(scope="module")
def gnss_report(tmp_path_factory):
    """Return the 6 km/h bag's offline run, summary and report files (fixes and headings)."""
    run = offline(ROOT / "bags" / "seed000_6kmh", progress=False)
    summary = summarize(run)
    out = tmp_path_factory.mktemp("seed000_6kmh")
    return run, summary, {p.name: p for p in write_report(run, summary, out)}


def test_a_run_with_gnss_reports_its_field_map(gnss_report):
    # the page, the text, a picture and the GIS files
    import rasterio

    run, summary, paths = gnss_report
    assert {FILES["map"], "field.geojson", "field.tif"} <= set(paths)
    width, height = png_size(paths[FILES["map"]])
    assert width > 4 * height    # one straight pass east: a wide strip, no white space above
    text = paths[FILES["text"]].read_text()
    assert "Field map:\nfield map 'field' (EPSG:32653, 0.5 m cells)" in text
    assert "Field: field (EPSG:32653)." in text
    assert "risk" in summary.field_map[1] and "<h2>Field map</h2>" in paths[FILES["html"]] \
        .read_text()
    with rasterio.open(paths["field.tif"]) as tif:
        assert tif.count == len(run.field_map.depths_m) and tif.crs.to_epsg() == 32653


def test_the_page_opens_with_the_verdicts_then_pictures_then_tables(gnss_report):
    run, summary, paths = gnss_report
    page = paths[FILES["html"]].read_text()
    body = page[page.index("<body>"):]
    verdicts = verdict_lines(summary)
    # seed000_6kmh: both rear tires alike, both front tires alike
    assert len(verdicts) == 2 and verdicts[0].startswith("Rear tires ") \
        and verdicts[1].startswith("Front tires")
    first = body.index('<p class="verdict">')
    assert first < body.index("Vehicle: seed000_tractor. Soil: black_soil_sandy_loam.") \
        < body.index("<figure>")
    assert body.rindex("</figure>") < body.index("How to read this") < body.index("<table>")
    assert body.count("<figcaption>") == body.count("<img ") == 5
    for caption in report.CAPTIONS.values():
        assert html.escape(caption) in body
    assert "Bag: bags/seed000_6kmh (offline analysis" in body
    assert str(ROOT) not in page and "/install/" not in page    # no absolute paths
    assert "Stettler et al. 2014" in body and "Keller 2005" in body


def test_a_crawler_s_gauges_are_not_titled_with_the_tractor_paper_s_tables():
    tractor = summarize(hand_run())
    crawler = replace(tractor, peak_stress_pa={"left_track": tractor.peak_stress_pa["a"],
                                               "right_track": tractor.peak_stress_pa["b"],
                                               "vehicle": tractor.peak_stress_pa["vehicle"]})
    assert "seed 000 Tables 2-4" in format_summary(tractor)
    text = format_summary(crawler)
    assert "seed 000" not in text and "seed 001 Table 1" in text


def test_bags_are_named_by_relative_paths_never_by_install_paths(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    installed = "/opt/ws/install/soilcomp_ros/share/soilcomp_ros/bags/seed000_6kmh"
    summary = replace(summarize(hand_run()), bags=(str(tmp_path / "out" / "recording"),
                                                   installed, "/elsewhere/run7"))
    assert report.about_lines(summary)[2] == "Bag: out/recording, bags/seed000_6kmh, " \
        "/elsewhere/run7 (recording of the live graph)."


def hand_summary(times, worst, peaks_kpa, min_depth=0.3):
    """Return the hand run's summary with these gears, times, worst levels and peaks."""
    base = summarize(hand_run())
    depths = np.array([0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6])
    return replace(base, depths_m=depths, pc_pa=np.full(depths.size, 100e3),
                   peak_stress_pa={n: np.asarray(p) * 1e3 for n, p in peaks_kpa.items()},
                   time_at_level_s={n: np.asarray(t, float) for n, t in times.items()},
                   worst_level=worst, info={"risk_min_depth_m": min_depth})


def test_verdicts_word_the_sides_of_an_axle_as_one_and_name_the_depths():
    rear = [300, 250, 200, 150, 120, 100, 40]       # kPa; Pc 100 kPa everywhere
    front = [90, 60, 45, 30, 20, 15, 10]
    summary = hand_summary(
        {"overall": [0, 0, 10, 0], "rear_left": [0, 0, 10, 0], "rear_right": [0, 0, 10, 0],
         "front_left": [10, 0, 0, 0], "front_right": [9, 0, 0, 1]},
        {"overall": 2, "rear_left": 2, "rear_right": 2, "front_left": 0, "front_right": 0},
        {"rear_left": rear, "rear_right": rear, "front_left": front, "front_right": front,
         "vehicle": rear})
    # high risk (>= 1.1 Pc) at 0.30 and 0.40 m; 0.0-0.2 m lie above risk_min_depth
    assert verdict_lines(summary) == [
        "Rear tires put the subsoil at high risk at 0.30-0.40 m for 100 % of the run.",
        "Front left tire: no risk.",
        "Front right tire: no risk where assessed (10 % of the run not assessed)."]


def test_verdicts_say_risk_and_high_risk_and_what_the_superposed_stress_adds():
    left = [200, 150, 120, 90, 80, 60, 55]
    summary = hand_summary(
        {"overall": [0, 4, 6, 0], "left_track": [0, 8, 2, 0], "right_track": [4, 6, 0, 0]},
        {"overall": 2, "left_track": 2, "right_track": 1},
        {"left_track": left, "right_track": [100, 80, 60, 55, 50, 40, 30],
         "vehicle": [300, 250, 200, 150, 120, 100, 60]}, min_depth=0.2)
    assert verdict_lines(summary) == [
        "Left track puts the subsoil at risk at 0.20-0.60 m for 100 % of the run, at high "
        "risk at 0.20 m for 20 %.",   # the 1.1 x Pc bound: 110 kPa
        "Right track puts the subsoil at risk at 0.20-0.40 m for 60 % of the run."]
    summary = replace(summary, worst_level={**summary.worst_level, "left_track": 1})
    assert verdict_lines(summary)[-1] == "All gears together (their stresses superposed): " \
        "high risk at 0.20-0.40 m."


def test_a_gear_is_a_tire_or_a_track_as_its_patches_said_and_by_its_name_only_without():
    peaks = {"left": [200, 150, 120, 90, 80, 60, 55], "right": [200, 150, 120, 90, 80, 60, 55],
             "vehicle": [300, 250, 200, 150, 120, 100, 60]}
    summary = hand_summary({"overall": [0, 0, 10, 0], "left": [0, 0, 10, 0],
                            "right": [0, 0, 10, 0]},
                           {"overall": 2, "left": 2, "right": 2}, peaks)
    assert verdict_lines(summary)[0].startswith("Tires put the subsoil at high risk")
    assert "seed 000 Tables 2-4" in report._gauge_title(summary)
    crawler = replace(summary, info={**summary.info, "tracks": ("left", "right")})
    assert verdict_lines(crawler)[0].startswith("Tracks put the subsoil at high risk")
    assert "seed 001 Table 1" in report._gauge_title(crawler)
    # a wheel whose name says track is a tire when its patches say so
    named = {"rear_track": peaks["left"], "vehicle": peaks["vehicle"]}
    wheel = hand_summary({"overall": [0, 0, 10, 0], "rear_track": [0, 0, 10, 0]},
                         {"overall": 2, "rear_track": 2}, named)
    assert verdict_lines(wheel)[0].startswith("Rear track puts")      # by its name alone
    wheel = replace(wheel, info={**wheel.info, "tires": ("rear_track",)})
    assert verdict_lines(wheel)[0].startswith("Rear track tire puts")


@pytest.fixture
def figures(monkeypatch):
    """Keep the figures the report draws open instead of saving them (name -> Figure)."""
    import matplotlib.pyplot as plt

    kept = {}

    def keep(fig, path):
        kept[Path(path).name] = fig
        return Path(path)

    monkeypatch.setattr(report, "_save", keep)
    yield kept
    for fig in kept.values():
        plt.close(fig)


def _outside(fig, ax) -> bool:
    fig.canvas.draw()
    legend = ax.get_legend().get_window_extent()
    return not legend.overlaps(ax.get_window_extent())


def test_the_depth_profile_shows_every_curve_whole_and_greys_the_layer_not_assessed(
        figures, tmp_path):
    run = hand_run()
    summary = summarize(replace(run, peak_stress_pa=run.peak_stress_pa[:, [0, 0, 2]]))
    report.plot_depth_profile(run, summary, tmp_path / FILES["depth"])
    fig = figures[FILES["depth"]]
    ax = fig.axes[0]
    labels = [line.get_label() for line in ax.get_lines()]
    assert "peak sigma_z a = b" in labels          # equal curves drawn once, both named
    assert not any(label == "peak sigma_z b" for label in labels)
    assert ax.get_xlim()[1] >= 120.0                # the surface peak (120 kPa) is not clipped
    assert ax.get_ylim()[0] >= 1.0 and ax.get_ylim()[1] <= 0.0
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "not assessed (above risk_min_depth 0.30 m)" in legend
    assert {"no risk (class band)", "risk (class band)", "high risk (class band)"} <= \
        set(legend)
    assert _outside(fig, ax)
    # judged from the surface down: no layer is greyed as not assessed
    surface = replace(summary, info={**summary.info, "risk_min_depth_m": 0.0})
    report.plot_depth_profile(run, surface, tmp_path / "surface.png")
    ax = figures["surface.png"].axes[0]
    assert not any("not assessed" in t.get_text()
                   for t in [*ax.get_legend().get_texts(), *ax.texts])


def test_the_risk_plot_runs_along_the_distance_travelled(figures, tmp_path, input_bag,  # noqa: F811
                                                         layout):  # noqa: F811
    run = offline(input_bag, gauge_layout=str(layout))
    assert run.distance_at([run.end_s])[0] == pytest.approx(1.5 * 1.5, rel=0.05)  # 1.5 m/s
    report.plot_risk_timeline(run, tmp_path / FILES["risk"])
    ax = figures[FILES["risk"]].axes[0]
    assert ax.get_xlabel() == "distance travelled (m)"
    assert 1.5 < ax.get_xlim()[1] <= 2.4
    assert _outside(figures[FILES["risk"]], ax)
    without_speed = replace(run, speed_t_s=np.zeros(0), speed_mps=np.zeros(0))
    report.plot_risk_timeline(without_speed, tmp_path / "time.png")
    assert figures["time.png"].axes[0].get_xlabel() == "time since start of the run (s)"


@pytest.mark.skipif(not Path(CHROMIUM).exists(),
                    reason=f"no {CHROMIUM} (scripts/setup.sh installs Debian's chromium)")
def test_the_report_renders_in_headless_chromium(gnss_report):
    # the 6 km/h report: every picture loads, nothing goes to the console as an error
    page = render(gnss_report[2][FILES["html"]], BROWSER_OUT)
    assert page.errors == []
    assert len(page.images) == 5 and all(i["complete"] and i["width"] > 600 and
                                         i["height"] > 200 for i in page.images), page.images
    width, height = png_size(page.screenshot)
    assert width == WIDTH_PX and height > 3000      # the whole page, not the first screen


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
