"""Runs inside a network and PID namespace of its own (see test_ray.py): only the loopback interface
exists, and every process started here ends with the namespace.

    python ray_cluster.py SPEC OUT_DIR   ->   OUT_DIR/{inprocess,cluster,killed}/ and OUT_DIR/report.json

1. the sweep on Ray started in-process (no address), and the node address it ran on;
2. a Ray head on 127.0.0.1 (`ray start --head`, a port of its own, 2 CPUs), the sweep through --address;
3. the sweep again while one Ray worker running a cell is killed (SIGKILL);
4. `psofnn reproduce` through --address (REPRODUCE: its arguments);
5. the head stopped.
"""
import json
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time

from psofnn import engine

RAY = os.path.join(os.path.dirname(sys.executable), "ray")


def node_address(_cell):
    import ray

    return ray.util.get_node_ip_address()


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


#: A tiny `psofnn reproduce` (the pipeline, not the methods); test_ray.py runs it locally too.
REPRODUCE = ["reproduce", "--quick", "--seeds", "2", "--particles", "3", "--iterations", "2", "--methods", "pid",
             "--no-progress"]


def psofnn(*args):
    return subprocess.Popen([sys.executable, "-m", "psofnn.cli", *args], stdout=subprocess.DEVNULL)


def sweep(spec, out, *extra):
    return psofnn("sweep", spec, "--out", out, "--engine", "ray", "--no-progress", *extra)


def cell_workers():
    """Pids of Ray workers running a sweep cell (Ray names a busy worker's process ray::<function>)."""
    pids = []
    for entry in os.listdir("/proc"):
        try:
            with open(f"/proc/{entry}/cmdline", "rb") as f:
                if f.read().startswith(b"ray::run_cell"):
                    pids.append(int(entry))
        except (OSError, ValueError):
            continue
    return pids


def kill_one_worker(process, timeout=120.0):
    """SIGKILLs the first worker seen running a cell; returns its pid (None: the sweep ended first)."""
    deadline = time.monotonic() + timeout
    while process.poll() is None and time.monotonic() < deadline:
        pids = cell_workers()
        if pids:
            time.sleep(0.2)  # well inside the cell
            os.kill(pids[0], signal.SIGKILL)
            return pids[0]
        time.sleep(0.01)
    return None


def main(spec, out):
    report = {"interfaces": sorted(name for _, name in socket.if_nameindex())}
    report["inprocess_nodes"] = sorted(set(engine.run_cells(node_address, range(2), engine="ray", progress=False)))
    report["inprocess_rc"] = sweep(spec, os.path.join(out, "inprocess")).wait(timeout=300)
    port = free_port()
    address = f"127.0.0.1:{port}"
    temp = tempfile.mkdtemp(prefix="psr")  # short: Ray's socket paths must fit 107 characters
    subprocess.run([RAY, "start", "--head", f"--port={port}", "--num-cpus=2", "--node-ip-address=127.0.0.1",
                    "--include-dashboard=false", "--disable-usage-stats", f"--temp-dir={temp}"], check=True,
                   timeout=120)
    try:
        report["cluster_rc"] = sweep(spec, os.path.join(out, "cluster"), "--address", address).wait(timeout=300)
        killed = sweep(spec, os.path.join(out, "killed"), "--address", address, "--workers", "2")
        report["killed_pid"] = kill_one_worker(killed)
        report["killed_rc"] = killed.wait(timeout=300)
        report["reproduce_rc"] = psofnn(*REPRODUCE, "--out", os.path.join(out, "reproduce"), "--engine", "ray",
                                        "--address", address).wait(timeout=300)
    finally:
        report["stop_rc"] = subprocess.run([RAY, "stop", "--force"], timeout=120).returncode
    with open(os.path.join(out, "report.json"), "w") as f:
        json.dump(report, f)


if __name__ == "__main__":
    main(*sys.argv[1:])
