"""The repaired wheel (make wheel) on a machine without the project's Debian libraries: installed into
a fresh virtual environment and run in a mount namespace where every Debian library the plain build
links (KDL, urdfdom and its parts, yaml-cpp, libgomp, ...) is replaced by an empty file."""
import os
import pathlib
import re
import subprocess

from test_install import PRESET_CONFIG, built_wheel, fresh_venv, run

ROOT = pathlib.Path(__file__).resolve().parents[2]
# The libraries the wheel must carry (auditwheel grafts them as psofnn.libs/<name>-<hash>.so.*).
CARRIED = ("liborocos-kdl", "liburdfdom", "libyaml-cpp", "libgomp")


def hidden_libraries(site):
    """The Debian files of the libraries the wheel carries: auditwheel copies <base>.so.X.Y as
    psofnn.libs/<base>-<8 hex>.so.X.Y; the plain build (build/py) loads <base>.so.X.Y from the system."""
    carried = {re.sub(r"-[0-9a-f]{8}(\.so)", r"\1", path.name) for path in (site / "psofnn.libs").iterdir()}
    plain = resolved(next((ROOT / "build" / "py").rglob("_core*.so")), dict(os.environ))
    files = {os.path.realpath(path) for path in plain.values() if path.startswith("/")}
    return sorted(path for path in files if os.path.basename(path) in carried)


def resolved(binary, env):
    """{library name: the path the loader resolves it to} for the binary's dynamic dependencies."""
    out = {}
    for line in run(["ldd", str(binary)], env=env).splitlines():
        parts = line.split("=>")
        if len(parts) == 2:
            out[parts[0].strip()] = parts[1].split("(")[0].strip()
    return out


def test_the_repaired_wheel_runs_with_the_debian_libraries_hidden(tmp_path):
    wheel = built_wheel("psofnn-*-manylinux*.whl")
    bin_dir, env = fresh_venv(tmp_path / "venv")
    run([str(bin_dir / "pip"), "install", "-q", str(wheel)], env=env)
    site = pathlib.Path(run([str(bin_dir / "python"), "-c", "import sysconfig; print(sysconfig.get_paths()['platlib'])"],
                            env=env).strip())
    core = next((site / "psofnn").glob("_core*.so"))
    executable = next(p for p in site.glob("psofnn*/psofnn_rt") if p.is_file())
    for binary, needed in ((core, CARRIED), (executable, ("liborocos-kdl", "liburdfdom", "libyaml-cpp"))):
        libs = resolved(binary, env)
        for name in needed:
            assert any(lib.startswith(name) for lib in libs), f"{binary.name} does not link {name}"
        outside = {lib: path for lib, path in libs.items() if lib.startswith(CARRIED) and not path.startswith(str(site))}
        assert not outside, f"{binary.name} loads these from outside the wheel: {outside}"
    hidden = hidden_libraries(site)
    assert all(any(os.path.basename(path).startswith(name) for path in hidden) for name in CARRIED), hidden
    script = "\n".join([*(f"mount --bind /dev/null {path}" for path in hidden),
                        f"test ! -s {hidden[0]}",  # the Debian library is really an empty file now
                        "psofnn reproduce --quick --no-progress --out results > reproduce.log",
                        "psofnn_rt results/plan_pso_nn.yaml > rt.log",
                        "psofnn_rt preset.yaml --steps 5 > preset.log"])
    (tmp_path / "preset.yaml").write_text(PRESET_CONFIG)
    done = subprocess.run(["unshare", "--mount", "sh", "-ec", script], env=env, cwd=tmp_path,
                          capture_output=True, text=True, stdin=subprocess.DEVNULL, timeout=900)
    log = tmp_path / "reproduce.log"
    assert done.returncode == 0, done.stderr[-3000:] + (log.read_text()[-2000:] if log.exists() else "")
    assert (tmp_path / "rt.log").read_text().startswith("cycles 3001")
    assert (tmp_path / "preset.log").read_text().startswith("cycles 5")  # the wheel's presets, found from psofnn.scripts
    assert (tmp_path / "results" / "results.csv").is_file()
