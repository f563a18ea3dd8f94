"""mka-sim-visibility: the share of task contacts the cell camera sees."""
from __future__ import annotations

import json

import pytest
import yaml
from mka_msgs_py.config import resolve_config

from mka_sim.visibility import main, summarise_visibility


def test_the_summary_counts_each_role_and_all_three():
    summary = summarise_visibility([[True, True, True], [True, False, True],
                                    [False, False, True], [True, True, False]])
    assert summary["trials"] == 4
    assert summary["seen_percent"] == {"functional_finger": 75.0, "little_finger": 50.0,
                                       "wrist": 75.0}
    assert summary["all_seen_percent"] == 25.0


def test_a_camera_looking_away_from_the_table_sees_no_contact(tmp_path, capsys):
    calibration = yaml.safe_load(resolve_config("cell_calibration.yaml").read_text())
    # optical z along +z of base_link: the camera looks at the ceiling
    calibration["camera_extrinsic"]["quaternion_xyzw"] = [0.0, 0.0, 0.0, 1.0]
    path = tmp_path / "ceiling_camera.yaml"
    path.write_text(yaml.safe_dump(calibration))
    output = tmp_path / "visibility.json"
    assert main(["--tasks", "Hold Bottle", "--trials", "2", "--seed", "5",
                 "--calibration", str(path), "--output", str(output)]) == 0
    printed = capsys.readouterr().out
    assert f"calibration: {path}" in printed  # the override is named in the report
    document = json.loads(output.read_text())
    assert document["summary"]["Hold Bottle"]["all_seen_percent"] == 0.0
    assert document["seen"]["Hold Bottle"] == [[False, False, False]] * 2


def test_the_shipped_oblique_camera_sees_the_functional_contacts_of_the_paper_tasks(tmp_path):
    """The shipped mount (chosen on seed 7777) sees the trigger / switch pad in most placements
    of another seed; the earlier top-down mount 0.8 m above (0.5, 0, 0) never saw the drill's
    trigger, which lies under the drill body."""
    tasks = ["Press Drill", "Click Flashlight", "Press Spraybottle"]
    output = tmp_path / "visibility.json"
    assert main(["--tasks", *tasks, "--trials", "10", "--seed", "5", "--output", str(output)]) == 0
    summary = json.loads(output.read_text())["summary"]
    for task in tasks:
        assert summary[task]["seen_percent"]["functional_finger"] >= 50.0, task
    calibration = yaml.safe_load(resolve_config("cell_calibration.yaml").read_text())
    calibration["camera_extrinsic"]["xyz"] = [0.5, 0.0, 0.8]
    calibration["camera_extrinsic"]["quaternion_xyzw"] = [0.7071067811865476, -0.7071067811865476,
                                                          0.0, 0.0]
    top_down = tmp_path / "top_down_camera.yaml"
    top_down.write_text(yaml.safe_dump(calibration))
    assert main(["--tasks", "Press Drill", "--trials", "10", "--seed", "5", "--calibration",
                 str(top_down), "--output", str(output)]) == 0
    assert json.loads(output.read_text())["summary"]["Press Drill"]["seen_percent"][
        "functional_finger"] == 0.0


@pytest.mark.parametrize("argv", [["--trials", "0"], ["--tasks", "Juggle Drill", "--trials", "1"],
                                  ["--calibration", "no_such_calibration.yaml"]])
def test_bad_input_is_a_clear_error(argv, capsys):
    assert main(argv) == 1
    assert "mka-sim-visibility:" in capsys.readouterr().err
