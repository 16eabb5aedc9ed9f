"""What a user gets from `pip install .` in a fresh virtual environment: the psofnn command and the
psofnn_rt executable it points to, on the environment's PATH. `pip install .` builds the wheel that
`pip wheel .` builds and installs it; the test installs the one `make wheel` built (dist/raw), so the
extension is compiled once."""
import os
import pathlib
import subprocess
import sys

import pytest
import yaml

ROOT = pathlib.Path(__file__).resolve().parents[2]
MOVE = {"robot": "paper3", "out": "plan.yaml",
        "move": {"q_start": [0.0, 0.3, -0.6], "q_goal": [0.5, 0.6, -0.9], "duration": 1.0, "hold": 0.5},
        "options": {"method": "pid", "particles": 3, "iterations": 2}}


PRESET_CONFIG = ("robot: arm7\ncontroller: {type: pid, kp: 100, kd: 5}\n"
                 "reference: {type: quintic, q0: [0, 0, 0, 0, 0, 0, 0], qf: [0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1], "
                 "duration: 1}\n")


def run(command, **options):
    done = subprocess.run(command, capture_output=True, text=True, stdin=subprocess.DEVNULL, **options)
    assert done.returncode == 0, f"{command}: {done.stdout[-2000:]}{done.stderr[-2000:]}"
    return done.stdout


def built_wheel(pattern):
    """The newest wheel of `make wheel` under dist/ whose path matches pattern."""
    wheels = sorted((ROOT / "dist").glob(pattern), key=os.path.getmtime)
    if not wheels:
        pytest.fail(f"no dist/{pattern}: run `make wheel` (make test does)")
    return wheels[-1]


def fresh_venv(path):
    run([sys.executable, "-m", "venv", str(path)])
    bin_dir = path / "bin"
    # The venv's bin first, as after `source bin/activate`; nothing of the developer's venv.
    env = {k: v for k, v in os.environ.items() if k not in ("PSOFNN_RT", "PSOFNN_DATA_DIR", "VIRTUAL_ENV", "PYTHONPATH")}
    env["PATH"] = f"{bin_dir}{os.pathsep}/usr/bin{os.pathsep}/bin"
    return bin_dir, env


def run_a_preset(env, folder):
    """psofnn_rt on a loop config that names a robot preset, without --data-dir or $PSOFNN_DATA_DIR."""
    (folder / "preset.yaml").write_text(PRESET_CONFIG)
    return run(["psofnn_rt", "preset.yaml", "--steps", "5"], env=env, cwd=folder)


def plan_then_run(bin_dir, env, folder):
    config = folder / "move.yaml"
    config.write_text(yaml.safe_dump(MOVE))
    out = run(["psofnn", "plan", str(config), "--no-progress"], env=env, cwd=folder)
    assert f"psofnn_rt {folder / 'plan.yaml'}" in out
    return run(["psofnn_rt", str(folder / "plan.yaml"), "--csv", str(folder / "log.csv")], env=env, cwd=folder)


def test_pip_install_puts_psofnn_rt_next_to_psofnn_and_the_plan_runs(tmp_path):
    bin_dir, env = fresh_venv(tmp_path / "venv")
    run([str(bin_dir / "pip"), "install", "-q", str(built_wheel("raw/psofnn-*.whl"))], env=env)
    assert (bin_dir / "psofnn_rt").is_file()
    assert "psofnn_rt" in run(["psofnn_rt", "--help"], env=env)
    plan_then_run(bin_dir, env, tmp_path)  # exit status 0: ran without a fault
    assert len((tmp_path / "log.csv").read_text().splitlines()) == 1 + 1501
    assert run_a_preset(env, tmp_path).startswith("cycles 5")  # the installed package's presets
