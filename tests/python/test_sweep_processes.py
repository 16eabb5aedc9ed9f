"""A sweep's processes and folder: killing the driver (SIGKILL) leaves no worker behind, and a second sweep
into a folder in use is refused while the first ends with every record and plan complete."""
import json
import os
import signal
import subprocess
import sys
import time

import pytest

import psofnn as pf
from psofnn import sweeps

# Cells of about a second on 2 workers, so the driver is killed while both run one.
SPEC = "methods: [pid, zvd]\nseeds: [0, 1, 2, 3]\nbudgets: {small: {particles: 8, iterations: 12}}\nheld_out: none\n"


def sweep_process(spec, out, *extra):
    """`psofnn sweep` in a process of its own; its output goes to a file (a pipe would stay open as long as
    any process that inherited it)."""
    log = open(f"{out}.{len(os.listdir(os.path.dirname(out)))}.log", "w+")
    process = subprocess.Popen([sys.executable, "-m", "psofnn.cli", "sweep", str(spec), "--out", str(out),
                                "--no-progress", *extra], stdin=subprocess.DEVNULL, stdout=log, stderr=log)
    process.log = log
    return process


def finish(process, timeout):
    """Waits for the process; returns its output."""
    process.wait(timeout=timeout)
    process.log.seek(0)
    text = process.log.read()
    process.log.close()
    return text


def parents():
    """pid -> parent pid of every live (not zombie) process."""
    table = {}
    for entry in filter(str.isdigit, os.listdir("/proc")):
        try:
            with open(f"/proc/{entry}/stat") as f:
                fields = f.read().rsplit(")", 1)[1].split()
        except (OSError, ValueError, IndexError):
            continue
        if fields[0] != "Z":
            table[int(entry)] = int(fields[1])
    return table


def descendants(pid):
    table, found, frontier = parents(), set(), {pid}
    while frontier:
        frontier = {child for child, parent in table.items() if parent in frontier} - found
        found |= frontier
    return found


def wait_for(condition, timeout, what):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = condition()
        if value:
            return value
        time.sleep(0.05)
    pytest.fail(f"timed out waiting for {what}")


def _cmdline(pid):
    try:
        with open(f"/proc/{pid}/cmdline", "rb") as f:
            return f.read().decode(errors="replace")
    except OSError:
        return ""


def pool_workers(pid):
    """The spawned pool workers among pid's descendants, once there are two."""
    found = {p for p in descendants(pid) if "spawn_main" in _cmdline(p)}
    return found if len(found) >= 2 else None


def test_a_killed_driver_leaves_no_process_behind(tmp_path):
    spec = tmp_path / "spec.yaml"
    spec.write_text(SPEC)
    driver = sweep_process(spec, tmp_path / "out", "--workers", "2")
    try:
        workers = wait_for(lambda: pool_workers(driver.pid), 120, "the pool's two workers")
        left = descendants(driver.pid)  # the workers and the pool's helpers
        assert workers <= left
        driver.send_signal(signal.SIGKILL)
    finally:
        driver.kill()
        finish(driver, 30)
    wait_for(lambda: not (left & set(parents())), 30, f"the driver's processes {sorted(left)} to end")


def test_a_second_sweep_into_a_folder_in_use_is_refused_and_the_first_completes(tmp_path):
    spec, out = tmp_path / "spec.yaml", tmp_path / "out"
    spec.write_text(SPEC)
    first = sweep_process(spec, out, "--workers", "1")
    wait_for(lambda: (out / "cells").is_dir(), 120, "the first sweep to take the folder")
    second = sweep_process(spec, out, "--workers", "1")
    err = finish(second, 120)
    assert second.returncode == 2, err
    assert f"{out}: another sweep is writing to this folder" in err and "Traceback" not in err
    err = finish(first, 300)
    assert first.returncode == 0, err
    cells = sweeps.cells_of(sweeps.load_spec(str(spec))[0])
    assert sorted(os.listdir(out / "cells")) == sorted(f"{c['id']}.json" for c in cells)
    assert sorted(os.listdir(out / "plans")) == sorted(f"{c['id']}.yaml" for c in cells)
    for cell in cells:
        record = json.loads((out / "cells" / f"{cell['id']}.json").read_text())
        plan = pf.Plan.load(str(out / "plans" / f"{cell['id']}.yaml"))
        assert record["tool_rms_mm"] == plan.metrics.tool_rms_mm
    again = sweep_process(spec, out)
    err = finish(again, 120)
    assert again.returncode == 0, err
    assert json.loads((out / "sweep.json").read_text())["ran"] == 0


def records(out):
    return [n for n in os.listdir(out / "cells") if n.endswith(".json")] if (out / "cells").is_dir() else []


def test_a_killed_sweep_leaves_no_record_without_its_plan_and_a_rerun_completes(tmp_path):
    spec, out = tmp_path / "spec.yaml", tmp_path / "out"
    spec.write_text(SPEC)
    driver = sweep_process(spec, out, "--workers", "2")
    wait_for(lambda: records(out), 300, "a first record")
    driver.kill()
    finish(driver, 30)
    (out / "plans" / f"stale.{driver.pid}.tmp").write_text("half a plan")  # as a kill mid-write leaves it
    for name in records(out):
        json.loads((out / "cells" / name).read_text())
        pf.Plan.load(str(out / "plans" / name.replace(".json", ".yaml")))
    rerun = sweep_process(spec, out, "--workers", "2")
    err = finish(rerun, 300)
    assert rerun.returncode == 0, err
    assert not [n for folder in ("cells", "plans") for n in os.listdir(out / folder) if n.endswith(".tmp")]
    assert len(os.listdir(out / "cells")) == len(os.listdir(out / "plans")) == 8
