import logging
import multiprocessing
import os
import signal
import time

import pytest

from psofnn import engine


def square_with_env(cell):
    return cell * cell, os.environ.get("OMP_NUM_THREADS"), os.getpid()


def square_once_both_workers_run(cell):
    """square_with_env after both workers have checked in: one fast worker cannot take every cell."""
    value, folder = cell
    open(os.path.join(folder, str(os.getpid())), "w").close()
    deadline = time.monotonic() + 60.0
    while len(os.listdir(folder)) < 2 and time.monotonic() < deadline:
        time.sleep(0.005)
    return square_with_env(value)


def die_once(cell):
    """Kills its own worker the first time it sees a cell with a marker path."""
    value, marker = cell
    if marker is not None and not os.path.exists(marker):
        open(marker, "w").close()
        os.kill(os.getpid(), signal.SIGKILL)
    return 10 * value


def die_always(cell):
    os.kill(os.getpid(), signal.SIGKILL)


def fail_on_three(cell):
    if cell == 3:
        raise ValueError("cell three is bad")
    return cell


def sleep_long(cell):
    time.sleep(60)
    return cell


def plan_cost(seed):
    """A real plan: the result must not depend on where it runs."""
    import psofnn as pf

    planner = pf.Planner(pf.robots.paper3(), method="pid", particles=4, iterations=2, pso_seed=seed)
    plan = planner.plan(**pf.PAPER3_MOVE)
    return plan.cost.total, plan.decision.tolist()


@pytest.fixture(autouse=True)
def no_thread_setting(monkeypatch):
    monkeypatch.delenv("OMP_NUM_THREADS", raising=False)


def test_local_results_come_back_in_cell_order_from_one_thread_workers(tmp_path):
    results = engine.run_cells(square_once_both_workers_run, [(c, str(tmp_path)) for c in range(7)], workers=2,
                               progress=False)
    assert [r[0] for r in results] == [c * c for c in range(7)]
    assert {r[1] for r in results} == {"1"}
    assert len({r[2] for r in results}) == 2 and os.getpid() not in {r[2] for r in results}
    assert "OMP_NUM_THREADS" not in os.environ  # set for the workers only


def test_a_killed_worker_is_replaced_and_its_cell_run_again(tmp_path, caplog):
    cells = [(i, str(tmp_path / "killed") if i == 2 else None) for i in range(6)]
    with caplog.at_level(logging.DEBUG, logger="psofnn.engine"):
        assert engine.run_cells(die_once, cells, workers=2, progress=False) == [0, 10, 20, 30, 40, 50]
    assert (tmp_path / "killed").exists()
    messages = [(r.levelname, r.getMessage()) for r in caplog.records]
    assert messages[0] == ("INFO", "6 cells on engine 'local' with 2 workers")
    assert any(level == "WARNING" and "a worker died while it was pending; running it again" in text
               for level, text in messages)
    assert sum(text.startswith("cell ") and " finished (" in text for _, text in messages) == 6


def test_a_cell_that_always_kills_its_worker_fails_with_a_clear_error():
    with pytest.raises(RuntimeError, match=r"cell 0: a worker died .* 4 times"):
        engine.run_cells(die_always, [0], workers=1, progress=False)


def test_an_exception_in_a_cell_stops_the_run_with_that_exception():
    with pytest.raises(ValueError, match="cell three is bad"):
        engine.run_cells(fail_on_three, range(5), workers=2, progress=False)


def test_ctrl_c_stops_the_run_and_ends_its_workers(interrupt_after):
    interrupt_after(5)  # after both workers have started
    started = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        engine.run_cells(sleep_long, range(4), workers=2, progress=False)
    assert time.monotonic() - started < 30  # not after the cells' 60 s
    # The pool's own thread may still be reaping a terminated worker for a moment.
    deadline = time.monotonic() + 10
    while multiprocessing.active_children() and time.monotonic() < deadline:
        time.sleep(0.05)
    assert multiprocessing.active_children() == []


def test_plans_are_identical_on_one_and_two_workers_and_in_process():
    inline = [plan_cost(seed) for seed in (1, 2, 3)]
    assert engine.run_cells(plan_cost, (1, 2, 3), workers=1, progress=False) == inline
    assert engine.run_cells(plan_cost, (1, 2, 3), workers=2, progress=False) == inline


def test_no_cells_no_work():
    assert engine.run_cells(square_with_env, [], progress=False) == []


@pytest.mark.parametrize("options, message", [
    ({"engine": "dask"}, "engine: unknown engine 'dask'"),
    ({"workers": 0}, "workers: must be a positive integer, got 0"),
    ({"workers": 1.5}, "workers: must be a positive integer, got 1.5"),
    ({"address": "127.0.0.1:6379"}, "address: '127.0.0.1:6379' needs engine 'ray'"),
])
def test_bad_options_are_named(options, message):
    with pytest.raises(ValueError, match=message):
        engine.run_cells(square_with_env, [1], progress=False, **options)
