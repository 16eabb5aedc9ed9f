"""Runs inside a network namespace that has a second, non-loopback interface and a PID namespace that
ends every process started here (see test_ray_loopback.py).

    python ray_loopback.py started OUT.json    Ray started in-process by the engine; OUT.json: the
                                               namespace's listening sockets read inside a cell, the
                                               interfaces' addresses and whether token auth was on
    python ray_loopback.py imported OUT.json   ray imported before the engine; OUT.json: the error
"""
import json
import subprocess
import sys

from psofnn import engine


def sockets(_cell):
    """The namespace's listening TCP and bound UDP sockets (ss, with their processes) while Ray runs."""
    from ray._private.authentication import authentication_utils

    listening = subprocess.run(["ss", "-ltunpH"], capture_output=True, text=True, check=True).stdout
    return {"sockets": listening.splitlines(), "token_auth": authentication_utils.is_token_auth_enabled()}


def main(mode, out):
    report = {"addresses": subprocess.run(["ip", "-brief", "addr"], capture_output=True, text=True).stdout}
    if mode == "imported":
        import ray  # noqa: F401  (before the engine could configure it)
    try:
        report.update(engine.run_cells(sockets, [0], engine="ray", progress=False)[0])
    except RuntimeError as e:
        report["error"] = str(e)
    with open(out, "w") as f:
        json.dump(report, f)


if __name__ == "__main__":
    main(*sys.argv[1:])
