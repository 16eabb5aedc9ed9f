"""Fixtures shared by the Python tests: the test data, log comparison, the paper3 robot and the psofnn_rt executable."""
import os
import pathlib
import signal
import subprocess

import numpy as np
import pytest

import psofnn as pf

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def test_data():
    """tests/data: the Pinocchio reference values and the loop configs of tests/data/control."""
    return ROOT / "tests" / "data"


@pytest.fixture(scope="session")
def control_config(test_data):
    """The path of a loop config in tests/data/control by its name, e.g. control_config("paper3_pid")."""
    return lambda name: test_data / "control" / f"{name}.yaml"


@pytest.fixture(scope="session")
def log_fields():
    """The per-cycle arrays of a LoopLog."""
    return ("t", "q_ref", "qd_ref", "q", "qd", "theta", "tau", "tool", "links", "faults")


@pytest.fixture(scope="session")
def assert_same_log(log_fields):
    """assert_same_log(a, b): two LoopLogs hold the same rows bit for bit and name the same first fault."""
    def check(a, b):
        assert (a.size, a.first_fault, a.fault_cycle) == (b.size, b.first_fault, b.fault_cycle)
        for name in log_fields:
            assert np.array_equal(getattr(a, name), getattr(b, name)), name
    return check


@pytest.fixture(scope="module")
def robot():
    """The paper3 preset (data/paper3.yaml)."""
    return pf.robots.paper3()


@pytest.fixture(scope="session")
def psofnn_rt():
    """The psofnn_rt executable: $PSOFNN_RT, else the newest build/*/cpp/apps/psofnn_rt; skips without one."""
    if os.environ.get("PSOFNN_RT"):
        found = pathlib.Path(os.environ["PSOFNN_RT"])
    else:
        built = sorted(ROOT.glob("build/*/cpp/apps/psofnn_rt"), key=lambda p: p.stat().st_mtime)
        found = built[-1] if built else None
    if found is None or not found.exists():
        pytest.skip("psofnn_rt is not built (make cpp, or set PSOFNN_RT)")
    return found


@pytest.fixture
def sigint_raises():
    """SIGINT raises KeyboardInterrupt during the test, whatever handler the process started with
    (a shell's background job starts with SIGINT ignored)."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


@pytest.fixture
def interrupt_after(sigint_raises):
    """interrupt_after(seconds): SIGINT to this process after `seconds`, sent by another process (a
    Python thread could not send it while a call holds the GIL, as a long C++ call does)."""
    senders = []
    yield lambda seconds: senders.append(subprocess.Popen(["sh", "-c", f"sleep {seconds}; kill -INT {os.getpid()}"]))
    for sender in senders:
        sender.wait()
