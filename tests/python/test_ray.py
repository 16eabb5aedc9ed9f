"""Sweeps on a real Ray head, inside a network namespace that has only the loopback interface and a PID
namespace that ends every process the test started (ray_cluster.py does the work there)."""
import csv
import importlib.util
import json
import os
import secrets
import subprocess
import sys

import pytest
import yaml

import ray_cluster
from psofnn import cli, sweeps

HELPER = os.path.join(os.path.dirname(__file__), "ray_cluster.py")
NAMESPACE = ["unshare", "--net", "--pid", "--fork", "--mount-proc"]
# Cells of about a second, so the killed worker dies inside one.
SPEC = {"methods": ["pid", "computed_torque"], "seeds": [0, 1], "budgets": {"small": {"particles": 8, "iterations": 12}}}

# serial: the Ray cluster is given both cores of the CI machine.
pytestmark = [pytest.mark.skipif(importlib.util.find_spec("ray") is None,
                                 reason="Ray is not installed here (pip install 'psofnn[ray]')"),
              pytest.mark.serial]


def rows_of(out):
    with open(out / "sweep.csv") as f:
        return [{k: v for k, v in r.items() if k not in sweeps.TIMING_COLUMNS} for r in csv.DictReader(f)]


def results_of(out):
    with open(out / "results.csv") as f:
        return [{k: v for k, v in r.items() if k != "seconds"} for r in csv.DictReader(f)]


def plans_of(out):
    folder = out / "plans"
    return {name: (folder / name).read_text() for name in sorted(os.listdir(folder))}


def test_ray_sweeps_on_loopback_match_the_local_engine_bit_for_bit_and_survive_a_killed_worker(tmp_path):
    if subprocess.run([*NAMESPACE, "true"], capture_output=True).returncode != 0:
        pytest.fail("cannot create a network namespace (unshare --net needs root): the Ray test must not run "
                    "on the machine's network")
    spec = tmp_path / "spec.yaml"
    spec.write_text(yaml.safe_dump(SPEC, sort_keys=False))
    sweeps.sweep(str(spec), str(tmp_path / "local"), workers=2, progress=False, echo=lambda *_: None)
    token = tmp_path / "ray_token"
    token.write_text(secrets.token_hex(32))
    # The head of `ray start` authenticates with this token; the engine configures an in-process Ray itself.
    env = {k: v for k, v in os.environ.items() if not k.startswith("RAY_")}
    env.update(RAY_AUTH_MODE="token", RAY_AUTH_TOKEN_PATH=str(token), RAY_USAGE_STATS_ENABLED="0")
    script = 'ip link set lo up && exec "$0" "$@"'
    done = subprocess.run([*NAMESPACE, "sh", "-c", script, sys.executable, HELPER, str(spec), str(tmp_path)],
                          env=env, stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    report = json.loads((tmp_path / "report.json").read_text())
    assert report["interfaces"] == ["lo"]
    assert report["inprocess_nodes"] == ["127.0.0.1"]
    assert report["killed_pid"] is not None, "no worker was seen running a cell"
    assert [report[f"{step}_rc"] for step in ("inprocess", "cluster", "killed", "reproduce", "stop")] == [0] * 5
    local = rows_of(tmp_path / "local")
    assert len(local) == 4
    for run in ("inprocess", "cluster", "killed"):
        assert rows_of(tmp_path / run) == local, run
        assert plans_of(tmp_path / run) == plans_of(tmp_path / "local"), run
    assert cli.main([*ray_cluster.REPRODUCE, "--out", str(tmp_path / "reproduce_local")]) == 0
    assert results_of(tmp_path / "reproduce") == results_of(tmp_path / "reproduce_local")
    assert plans_of(tmp_path / "reproduce") == plans_of(tmp_path / "reproduce_local")
