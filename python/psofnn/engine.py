"""Run independent cells of a study on a local process pool or on Ray, results in cell order.

``run_cells(fn, cells)`` calls ``fn(cell)`` once for every cell; ``fn`` must be a top-level (picklable)
function whose result depends only on its cell, so the engine and the number of workers never change a
result. A worker process that dies mid-cell (killed, out of memory) is replaced and its cell run again,
up to ``MAX_RETRIES`` times; an exception raised by ``fn`` itself is not retried: it stops the run.

Engines:
  ``local``: a process pool on this machine's cores. Workers are started with ``spawn`` (never
  ``fork``: a forked child of a process whose OpenMP pool is running can deadlock) and run one OpenMP
  thread each (``OMP_NUM_THREADS=1``), so ``workers`` processes use ``workers`` cores. They stay in
  the caller's process group (Ctrl-C reaches them) and, on Linux, die with it: each asks for SIGKILL
  when its parent dies (``PR_SET_PDEATHSIG``), so even a caller killed with SIGKILL leaves no worker.
  ``ray``: Ray tasks (``pip install psofnn[ray]``), one CPU each. Without ``address`` Ray starts
  in-process on this machine, on the loopback interface only and with token authentication: before Ray
  is imported ``RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER=0`` is set (Ray reads it once, at import, to choose
  the node's address), the node is started on 127.0.0.1 without a dashboard under ``RAY_AUTH_MODE=token``
  with a random token held in this process's environment only, and the run is refused (RuntimeError)
  when Ray was imported before that or the started node reports any address but loopback. With
  ``address`` it joins a running cluster (``ray start --head`` on the head node, ``ray start
  --address=HEAD:PORT`` on the others) configured by whoever started it: every node of that cluster
  runs the cells' code, and anyone who can reach its ports can run code on it unless its nodes were
  started with ``RAY_AUTH_MODE=token`` (or listen on loopback only).
"""
import concurrent.futures as cf
import contextlib
import ctypes
import ipaddress
import logging
import multiprocessing
import os
import secrets
import signal
import sys

from tqdm import tqdm

_log = logging.getLogger(__name__)

__all__ = ["ENGINES", "MAX_RETRIES", "run_cells", "iter_cells", "default_workers"]

ENGINES = ("local", "ray")
#: How often a cell whose worker died is run again before the run fails.
MAX_RETRIES = 3
#: The environment of every local worker process: one OpenMP thread, the cores go to the workers.
WORKER_ENV = {"OMP_NUM_THREADS": "1"}
_PR_SET_PDEATHSIG = 1  # linux/prctl.h


def default_workers():
    """The cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def _check(engine, address, workers):
    if engine not in ENGINES:
        raise ValueError(f"engine: unknown engine '{engine}' (known: {', '.join(ENGINES)})")
    if address is not None and engine != "ray":
        raise ValueError(f"address: '{address}' needs engine 'ray' (engine is '{engine}')")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise ValueError(f"workers: must be a positive integer, got {workers!r}")


def run_cells(fn, cells, *, engine="local", address=None, workers=None, progress=True, desc=None):
    """``[fn(cell) for cell in cells]``, computed in parallel on ``engine``; see the module's docstring.

    workers: processes (local; default: the usable cores) or the most cells in flight at once (ray;
    default: as many as the cluster schedules). progress: a tqdm bar counting finished cells.
    """
    cells = list(cells)
    results = [None] * len(cells)
    for i, result in iter_cells(fn, cells, engine=engine, address=address, workers=workers, progress=progress,
                                desc=desc):
        results[i] = result
    return results


def iter_cells(fn, cells, *, engine="local", address=None, workers=None, progress=True, desc=None):
    """Like run_cells, but yields ``(index, fn(cells[index]))`` as each cell finishes, so a caller can
    keep every result the moment it exists (a resumable study)."""
    _check(engine, address, workers)
    cells = list(cells)
    if not cells:
        return
    _log.info("%d cells on engine '%s'%s", len(cells), engine,
              f" with {workers or default_workers()} workers" if engine == "local" else "")
    runner = _run_local(fn, cells, workers or default_workers()) if engine == "local" else \
        _run_ray(fn, cells, address, workers)
    with tqdm(total=len(cells), desc=desc or "cells", unit="cell", disable=not progress) as bar, \
            contextlib.closing(runner):
        for done, (i, result) in enumerate(runner, 1):
            bar.update(1)
            _log.debug("cell %d finished (%d of %d)", i, done, len(cells))
            yield i, result


@contextlib.contextmanager
def _environment(values):
    """``values`` set in os.environ (and so inherited by spawned children) inside the block only."""
    saved = {key: os.environ.get(key) for key in values}
    os.environ.update(values)
    try:
        yield
    finally:
        for key, value in saved.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value


def _run_local(fn, cells, workers):
    pending = list(range(len(cells)))
    deaths = [0] * len(cells)
    context = multiprocessing.get_context("spawn")
    while pending:
        broken = []
        yield from _local_round(fn, cells, pending, min(workers, len(pending)), context, deaths, broken)
        pending = sorted(broken)


def _die_with(parent):
    """A local worker's first act: SIGKILL when its parent dies (Linux), and an exit now if it already has."""
    if sys.platform.startswith("linux"):
        libc = ctypes.CDLL(None, use_errno=True)
        if libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0) != 0:
            raise OSError(ctypes.get_errno(), "prctl(PR_SET_PDEATHSIG) failed")
    if os.getppid() != parent:  # the parent died before the signal was armed
        os._exit(1)


def _local_round(fn, cells, pending, workers, context, deaths, broken):
    """Runs ``pending`` on one pool, yielding results; appends to ``broken`` the cells to run again
    because a worker died."""
    executor = cf.ProcessPoolExecutor(max_workers=workers, mp_context=context, initializer=_die_with,
                                      initargs=(os.getpid(),))
    try:
        with _environment(WORKER_ENV):  # workers are spawned on submit
            futures = {executor.submit(fn, cells[i]): i for i in pending}
        for future in cf.as_completed(futures):
            i = futures[future]
            try:
                result = future.result()
            except cf.process.BrokenProcessPool as e:
                deaths[i] += 1  # every cell still pending when a worker dies: which one it ran is unknown
                if deaths[i] > MAX_RETRIES:
                    raise RuntimeError(f"cell {i}: a worker died (killed, out of memory or crashed) {deaths[i]} "
                                       f"times while it was pending; giving up") from e
                _log.warning("cell %d: a worker died while it was pending; running it again (%d of %d retries)",
                             i, deaths[i], MAX_RETRIES)
                broken.append(i)
                continue
            yield i, result
    except BaseException:  # GeneratorExit too: a caller that stops early stops the workers
        _stop(executor)
        raise
    executor.shutdown(wait=True)


def _stop(executor):
    """Ends the pool's workers now (an error or Ctrl-C in the caller: nothing more is wanted)."""
    processes = list((getattr(executor, "_processes", None) or {}).values())
    executor.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        if process.is_alive():
            process.terminate()
    for process in processes:
        process.join(timeout=5)


#: Set before Ray is imported when it starts in-process: Ray reads it once, at import, and otherwise
#: registers the node under the machine's network address (its ports open to the network).
LOOPBACK_ENV = {"RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER": "0"}
#: Token authentication for a Ray started in-process; the token itself is drawn once per process.
AUTH_ENV = {"RAY_AUTH_MODE": "token"}
_auth_token = None


def _ray(address=None):
    """Ray, imported after LOOPBACK_ENV is set when it is to start in-process (``address`` None)."""
    if address is None and "ray" not in sys.modules:
        os.environ.update(LOOPBACK_ENV)
    try:
        import ray
    except ImportError as e:
        raise RuntimeError("engine 'ray' needs Ray: pip install 'psofnn[ray]'") from e
    return ray


def _local_environment():
    """The environment of an in-process Ray: token authentication with this process's token."""
    global _auth_token
    if _auth_token is None:
        _auth_token = secrets.token_hex(32)
    return {**AUTH_ENV, "RAY_AUTH_TOKEN": _auth_token}


def _check_local_ray(ray):
    """Refuses an in-process start that could not stay on loopback (Ray imported before _ray set
    LOOPBACK_ENV) or would not authenticate (a Ray without token authentication)."""
    from ray._private import ray_constants

    if ray_constants.ENABLE_RAY_CLUSTER:
        raise RuntimeError("engine 'ray': Ray was imported before psofnn could keep an in-process Ray on the "
                           "loopback interface (it would listen on the machine's network address); set "
                           "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER=0 before importing ray, or start a head yourself "
                           "and pass its address")
    try:
        from ray._private.authentication import authentication_utils
    except ImportError as e:
        raise RuntimeError(f"engine 'ray': Ray {ray.__version__} has no token authentication; psofnn starts Ray "
                           "in-process only with it (Ray >= 2.52)") from e
    return authentication_utils


def _node_addresses(ray):
    """Every address the running Ray reports: its GCS, each node manager and this driver's node."""
    addresses = {ray.get_runtime_context().gcs_address.rsplit(":", 1)[0]}
    for node in ray.nodes():
        addresses.add(node["NodeManagerAddress"])
    addresses.add(ray._private.worker.global_worker.node.node_ip_address)
    return addresses


def _not_loopback(addresses):
    """The addresses among ``addresses`` that are not loopback IPs (names count as not loopback)."""
    wrong = []
    for address in addresses:
        try:
            loopback = ipaddress.ip_address(str(address).strip("[]")).is_loopback
        except ValueError:
            loopback = address == "localhost"
        if not loopback:
            wrong.append(str(address))
    return sorted(wrong)


def _start_ray(ray, address, workers):
    """Connects to ``address``, or starts Ray in-process on loopback with token authentication; returns
    whether we started it (RuntimeError, Ray stopped, when the node is not on loopback only)."""
    if ray.is_initialized():
        return False
    if address is not None:
        _log.info("Ray: connecting to the cluster at %s", address)
        ray.init(address=address, log_to_driver=False, configure_logging=False)
        return True
    _log.info("Ray: starting in this process on 127.0.0.1 with token authentication")
    authentication = _check_local_ray(ray)
    ray.init(num_cpus=workers or default_workers(), include_dashboard=False, log_to_driver=False,
             configure_logging=False, _node_ip_address="127.0.0.1")
    wrong = _not_loopback(_node_addresses(ray))
    if wrong or not authentication.is_token_auth_enabled():
        ray.shutdown()
        raise RuntimeError(f"engine 'ray': the in-process Ray node reported addresses {wrong} (only loopback "
                           "is allowed)" if wrong else "engine 'ray': the in-process Ray node started without "
                           "token authentication")
    return True


def _run_ray(fn, cells, address, workers):
    ray = _ray(address)
    with _environment(_local_environment() if address is None else {}):
        started = _start_ray(ray, address, workers)
        try:
            yield from _ray_tasks(ray, fn, cells, workers)
        finally:
            if started:
                ray.shutdown()


def _ray_tasks(ray, fn, cells, workers):
    task = ray.remote(num_cpus=1, max_retries=MAX_RETRIES, retry_exceptions=False)(fn)
    limit = workers or len(cells)
    queue = list(range(len(cells)))
    running = {}
    while queue or running:
        while queue and len(running) < limit:
            i = queue.pop(0)
            running[task.remote(cells[i])] = i
        done, _ = ray.wait(list(running), num_returns=1)
        for ref in done:
            yield running.pop(ref), ray.get(ref)
