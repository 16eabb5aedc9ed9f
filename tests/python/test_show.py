import pathlib

import numpy as np
import pytest
from PIL import Image

import psofnn as pf
from psofnn import cli, show

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def saved_plan(tmp_path_factory):
    folder = tmp_path_factory.mktemp("show")
    plan = pf.Planner(pf.robots.paper3(), method="pid", particles=3, iterations=2).plan(**pf.PAPER3_MOVE)
    plan.save(str(folder / "plan.yaml"))
    return folder / "plan.yaml"


def test_show_writes_the_figures_and_an_animation_of_the_whole_run(saved_plan, tmp_path, capsys):
    assert cli.main(["show", str(saved_plan), "--out", str(tmp_path)]) == 0
    assert "first fault: none" in capsys.readouterr().out
    for name in ("tracking", "vibration", "torques"):
        with open(tmp_path / show.FILES[name], "rb") as f:
            assert f.read(8) == b"\x89PNG\r\n\x1a\n", name
    with Image.open(tmp_path / show.FILES["animation"]) as gif:
        assert gif.format == "GIF"
        assert gif.n_frames == 45  # every 67th of the 3,001 cycles: 15 frames per simulated second


def test_show_names_a_missing_plan(tmp_path, capsys):
    assert cli.main(["show", str(tmp_path / "nothing.yaml"), "--out", str(tmp_path)]) == 2
    assert "nothing.yaml" in capsys.readouterr().err


def test_the_tool_is_compared_with_the_reference_of_the_tool_point_not_of_the_flange(tmp_path):
    text = (ROOT / "data" / "paper3.yaml").read_text().replace("tool: [0.0, 0.0, 0.0]", "tool: [0.107, 0.0, 0.0]")
    robot = pf.Robot.from_yaml_string(text)
    plan = pf.Planner(robot, method="pid", particles=2, iterations=1, threads=1).plan(**pf.PAPER3_MOVE)
    run = show._run(plan)
    # At rest at the start the tool is on its reference; the flange is 107 mm away from it.
    assert np.linalg.norm(run["tool"][0] - run["tool_ref"][0]) < 1e-9
    assert np.linalg.norm(run["tool_ref"][0] - run["links"][0, -1]) == pytest.approx(0.107)


@pytest.mark.parametrize("path, offset", [("tests/data/urdf/iiwa14_like_flex.yaml", 0.145),
                                          ("tests/data/urdf/kuka_lbr_iiwa_flex.yaml", 0.1),
                                          ("examples/panda/panda_flex.yaml", 0.212)])
def test_a_urdf_arm_is_compared_at_its_tool_point(path, offset, recwarn):
    robot = pf.Robot.from_yaml(ROOT / path)  # a ModelWarning names the gripper's fingers, where it has them
    start = np.clip(np.zeros(7), robot.limits["q_min"] + 0.5, robot.limits["q_max"] - 0.5)  # the Panda's elbow
    move = {"q_start": start, "q_goal": start + (0.3, -0.2, 0.25, 0.3, -0.2, 0.3, 0.2), "duration": 1.0, "hold": 0.2}
    plan = pf.Planner(robot, method="pid", particles=2, iterations=1, threads=1).plan(**move)
    run = show._run(plan)
    assert np.linalg.norm(run["tool"][0] - run["tool_ref"][0]) < 1e-9
    assert np.linalg.norm(run["tool_ref"][0] - run["links"][0, -1]) == pytest.approx(offset)
