"""Where a replay writes: only inside OUT/<bag name>, the bag checked before anything is removed."""
from pathlib import Path

import pytest

from soilcomp_ros import cli
from soilcomp_ros.bag.common import EXIT_BAG_UNREADABLE
from soilcomp_ros.bag.replay import output_dir


def test_the_output_folder_is_the_resolved_bag_name_inside_out(tmp_path):
    out = tmp_path / "out"
    assert output_dir(out, tmp_path / "bags" / "x" / "..") == out / "bags"
    with pytest.raises(ValueError, match="gives no output folder inside"):
        output_dir(out, Path("/"))


def test_a_bag_path_ending_in_dotdot_removes_and_writes_nothing_in_the_working_directory(
        tmp_path, monkeypatch, capsys, caplog):
    (tmp_path / "recording").mkdir()
    (tmp_path / "recording" / "keep.mcap").write_bytes(b"recorded")
    (tmp_path / "somewhere").mkdir()
    monkeypatch.chdir(tmp_path)
    before = sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*"))
    # "somewhere/.." is the working directory itself: no bag (no metadata.yaml)
    assert cli.main(["replay", "somewhere/..", "-o", ".", "--fast"]) == EXIT_BAG_UNREADABLE
    assert "bag somewhere/.. has no metadata.yaml" in caplog.text
    assert sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*")) == before
    assert (tmp_path / "recording" / "keep.mcap").read_bytes() == b"recorded"
    assert cli.main(["replay", "/", "-o", ".", "--fast"]) == 2
    assert "gives no output folder inside" in capsys.readouterr().err
