"""A Ray started in-process by the engine listens on 127.0.0.1 only, with token authentication, even on a
machine with a network interface and a default route (where Ray would otherwise take that interface's
address), and with none of Ray's variables set beforehand. Runs in a network namespace made here (a veth
pair, both ends inside it, so nothing reaches the machine's network) and a PID namespace that ends every
process it started."""
import importlib.util
import json
import os
import subprocess
import sys

import pytest

HELPER = os.path.join(os.path.dirname(__file__), "ray_loopback.py")
#: A documentation address (RFC 5737): it names no host anywhere.
ADDRESS, GATEWAY = "192.0.2.2/24", "192.0.2.1"

pytestmark = pytest.mark.skipif(importlib.util.find_spec("ray") is None,
                                reason="Ray is not installed here (pip install 'psofnn[ray]')")


def ip(*args):
    return subprocess.run(["ip", *args], capture_output=True, text=True, check=True)


@pytest.fixture
def namespace():
    """A network namespace with lo, a veth pair (one end addressed) and a default route over it."""
    name = f"psofnn-ray-{os.getpid()}"
    try:
        ip("netns", "add", name)
    except (OSError, subprocess.CalledProcessError) as e:
        pytest.fail(f"cannot create a network namespace (ip netns add needs root and iproute2): {e}")
    try:
        ip("-n", name, "link", "set", "lo", "up")
        ip("-n", name, "link", "add", "psofnn0", "type", "veth", "peer", "name", "psofnn1")
        ip("-n", name, "addr", "add", ADDRESS, "dev", "psofnn0")
        ip("-n", name, "link", "set", "psofnn0", "up")
        ip("-n", name, "link", "set", "psofnn1", "up")
        ip("-n", name, "route", "add", "default", "via", GATEWAY)
        yield name
    finally:
        subprocess.run(["ip", "netns", "del", name], capture_output=True)


def run_helper(namespace, mode, tmp_path):
    """ray_loopback.py in the namespace, with no RAY_* variable of this process's environment."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("RAY_")}
    env["RAY_USAGE_STATS_ENABLED"] = "0"  # no report attempted from the namespace
    out = tmp_path / f"{mode}.json"
    done = subprocess.run(["ip", "netns", "exec", namespace, "unshare", "--pid", "--fork", "--mount-proc",
                           sys.executable, HELPER, mode, str(out)], env=env, stdin=subprocess.DEVNULL,
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    return json.loads(out.read_text())


def local_host(line):
    """The local address of one `ss -ltunpH` line, without port, brackets, zone or IPv4-mapped prefix."""
    local = line.split()[4]
    host = local.rsplit(":", 1)[0].strip("[]").split("%")[0]
    return host.removeprefix("::ffff:")


def test_an_in_process_ray_listens_on_loopback_only_with_token_authentication(namespace, tmp_path):
    report = run_helper(namespace, "started", tmp_path)
    assert ADDRESS.split("/")[0] in report["addresses"], report["addresses"]
    assert "error" not in report, report["error"]
    assert report["sockets"], "no listening socket seen while Ray ran"
    assert any("gcs_server" in line for line in report["sockets"]), report["sockets"]
    assert [line for line in report["sockets"] if local_host(line) != "127.0.0.1"] == [], report["sockets"]
    assert report["token_auth"] is True


def test_an_in_process_ray_is_refused_when_ray_was_imported_first(namespace, tmp_path):
    report = run_helper(namespace, "imported", tmp_path)
    assert "sockets" not in report
    assert "Ray was imported before psofnn" in report["error"], report
    assert "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER=0" in report["error"]


def test_the_loopback_check_names_every_other_address():
    from psofnn import engine

    assert engine._not_loopback(["127.0.0.1", "::1", "[::1]", "127.0.0.5", "localhost"]) == []
    assert engine._not_loopback(["127.0.0.1", "192.0.2.2", "myhost", "0.0.0.0"]) == ["0.0.0.0", "192.0.2.2",
                                                                                     "myhost"]
