"""Sweep specs and `psofnn plan` configs are read as strictly as psofnn's own files: one finding of the
hostile-input audit per test, each an error of one line (exit status 2 from the CLI) or the value
psofnn's C++ readers would read."""
import os
import subprocess
import sys

import pytest
import yaml

import psofnn as pf
from psofnn import cli, sweeps, yaml_files

SPEC = "methods: [pid]\nseeds: [0]\nbudgets: {tiny: {particles: 2, iterations: 1}}\nheld_out: none\n"
PLAN = "move: {q_start: [0, 0.3, -0.6], q_goal: [1.0, 0.9, -1.2], duration: 0.2, hold: 0.1}\n" \
       "options: {method: pid, particles: 2, iterations: 1}\n"


def cli_error(capsys, *argv):
    """The one line that `psofnn ARGV` writes to stderr, checking exit status 2 and no traceback."""
    assert cli.main(list(argv)) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and err.count("\n") == 1, err
    return err


def spec_error(capsys, tmp_path, text):
    path = tmp_path / "spec.yaml"
    path.write_text(text)
    return cli_error(capsys, "sweep", str(path), "--out", str(tmp_path / "out"), "--no-progress")


def plan_error(capsys, tmp_path, text):
    path = tmp_path / "config.yaml"
    path.write_text(text)
    return cli_error(capsys, "plan", str(path), "--out", str(tmp_path / "plan.yaml"), "--no-progress")


def test_a_duplicated_budget_name_is_an_error_naming_the_key_and_both_lines(capsys, tmp_path):
    err = spec_error(capsys, tmp_path, "methods: [pid]\nbudgets:\n  tiny: {particles: 2, iterations: 1}\n"
                                       "  tiny: {particles: 30, iterations: 1500}\n")
    assert "spec.yaml: line 4, column 3: duplicate key 'tiny' (first on line 3)" in err


def test_a_duplicated_methods_key_is_an_error(capsys, tmp_path):
    err = spec_error(capsys, tmp_path, "methods: [pid]\nseeds: [0]\nmethods: [zvd]\n")
    assert "line 3, column 1: duplicate key 'methods' (first on line 1)" in err


@pytest.mark.parametrize("names, message", [
    ("1: {}\n  '1': {}", "scenarios: the names 1 and '1' are the same in the cell ids ('1')"),
    ("'a b': {}\n  a_b: {}", "scenarios: the names 'a b' and 'a_b' are the same in the cell ids ('a_b')"),
    ("~: {}\n  'None': {}", "line 3, column 3: a key must be a name (a string or an integer), got None"),
])
def test_names_that_would_share_a_cell_id_are_an_error_naming_both(capsys, tmp_path, names, message):
    assert message in spec_error(capsys, tmp_path, f"methods: [pid]\nscenarios:\n  {names}\n")


def test_yes_and_true_stay_two_names_as_in_yaml_1_2(tmp_path):
    path = tmp_path / "spec.yaml"
    path.write_text("methods: [pid]\nscenarios: {yes: {}, 'True': {}, off: {}}\n")
    spec, _ = sweeps.load_spec(str(path))
    assert list(spec["scenarios"]) == ["yes", "True", "off"]


def test_exponent_numbers_are_numbers_and_a_whole_one_is_a_seed(tmp_path):
    path = tmp_path / "spec.yaml"
    path.write_text("methods: [pid]\nseeds: [1e9, 012]\noptions: {weights: {jitter_peak: 2e-5}}\n")
    spec, _ = sweeps.load_spec(str(path))
    assert spec["seeds"] == [1_000_000_000, 12] and all(type(s) is int for s in spec["seeds"])
    assert spec["options"]["weights"]["jitter_peak"] == 2e-5
    assert sweeps.cells_of(spec)[0]["axes"]["seed"] == 1_000_000_000


@pytest.mark.parametrize("seed", [2**63 - 1, sweeps.MAX_SEED + 1, 1.5, -1])
def test_seeds_beyond_what_a_plan_carries_are_an_error(capsys, tmp_path, seed):
    err = spec_error(capsys, tmp_path, f"methods: [pid]\nseeds: [{seed}]\n")
    assert f"seeds: must be a non-empty list of integers 0 to {sweeps.MAX_SEED}, got {seed!r}" in err


def test_the_largest_seed_gives_a_plan_that_loads_back(tmp_path):
    spec, base = sweeps.load_spec(yaml.safe_load(SPEC) | {"seeds": [sweeps.MAX_SEED]})
    row = sweeps.run_cell(sweeps.cells_of(spec, base)[0])
    (tmp_path / "plan.yaml").write_text(row["plan_yaml"])
    pf.Plan.load(str(tmp_path / "plan.yaml"))
    saved = yaml.safe_load(row["plan_yaml"])
    assert (saved["sensors"]["seed"], saved["disturbances"]["seed"]) == (sweeps.MAX_SEED, sweeps.MAX_SEED + 1)


@pytest.mark.parametrize("text, message", [
    ("methods: [pid\n", "line 2, column 1: invalid YAML: while parsing a flow sequence"),
    ("methods: !!python/object/apply:os.system ['true']\n", "line 1, column 10: the tag "
                                                             "'tag:yaml.org,2002:python/object/apply:os.system' is "
                                                             "not allowed"),
    ("methods: !!set {pid}\n", "the tag 'tag:yaml.org,2002:set' is not allowed"),
    ("methods: [pid]\nseeds: !!int 1.5\n", "line 2, column 8: '1.5' is not an integer"),
    ("methods: [pid]\n---\nseeds: [0]\n", "expected a single document"),
    ("[pid]\n", "a sweep spec is a mapping, got list"),
    ("methods: [pid]\nbudgets: {b: {particles: many, iterations: 1}}\n", "options.particles: 'many' has the "
                                                                          "wrong type"),
    ("methods: [pid]\nmoves: {m: {q_start: x, q_goal: [1, 1, 1], duration: 1}}\n", "moves.m.q_start: must be a "
                                                                                    "list of numbers, got 'x'"),
    ("methods: [pid]\nmoves: {m: {q_start: [0, 0, 0], q_goal: [1, 1, 1], duration: yes}}\n",
     "moves.m.duration: must be a number, got 'yes'"),
    ("methods: [pid]\noptions: {threads: two}\n", "options.threads: 'two' has the wrong type"),
    ("methods: [pid]\noptions: {1: 2}\n", "options: unknown option 1"),
    ("methods: [pid]\nheld_out: 3\n", "held_out: default, none or a cases file, got 3"),
    ("methods: [pid]\nbudgets: {[a]: {}}\n", "a key must be a name, got a list"),
])
def test_bad_specs_are_one_line_errors_with_exit_status_2(capsys, tmp_path, text, message):
    assert message in spec_error(capsys, tmp_path, text)


def alias_bomb(levels):
    lines = ["a0: &a0 [x, x, x, x, x, x, x, x, x]"]
    lines += [f"a{k}: &a{k} [{', '.join([f'*a{k - 1}'] * 9)}]" for k in range(1, levels + 1)]
    return "methods: [pid]\noptions:\n  ignored:\n" + "".join(f"    {line}\n" for line in lines)


def test_an_alias_bomb_is_refused_before_it_is_expanded(capsys, tmp_path):
    text = alias_bomb(7)
    assert len(text) < 700
    assert f"aliases expand the document by more than {yaml_files.MAX_ALIAS_NODES} nodes" in \
        spec_error(capsys, tmp_path, text)
    assert "options: unknown option 'ignored'" in spec_error(capsys, tmp_path, alias_bomb(2))  # small: read


def test_nesting_deeper_than_the_limit_is_refused(capsys, tmp_path):
    deep = "[" * (yaml_files.MAX_DEPTH + 1) + "]" * (yaml_files.MAX_DEPTH + 1)
    assert f"collections nested deeper than {yaml_files.MAX_DEPTH} levels" in \
        spec_error(capsys, tmp_path, f"methods: [pid]\noptions: {{x: {deep}}}\n")
    anchored = "methods: [pid]\na: &a " + "[" * 40 + "]" * 40 + "\noptions: {x: " + "[" * 30 + "*a" + "]" * 30 + "}\n"
    assert f"alias '*a' nests collections deeper than {yaml_files.MAX_DEPTH} levels" in \
        spec_error(capsys, tmp_path, anchored)


def test_a_file_over_64_mib_is_refused_unread(capsys, tmp_path):
    path = tmp_path / "spec.yaml"
    with open(path, "wb") as f:
        f.truncate(yaml_files.MAX_FILE_BYTES + 1)
    err = cli_error(capsys, "sweep", str(path), "--out", str(tmp_path / "out"))
    assert "is larger than the limit of 64 MiB" in err


def test_a_device_is_refused(capsys, tmp_path):
    err = cli_error(capsys, "sweep", "/dev/zero", "--out", str(tmp_path / "out"))
    assert "sweep spec '/dev/zero': is not a regular file (a character device)" in err
    assert "plan config '/dev/null': is not a regular file" in cli_error(capsys, "plan", "/dev/null")


@pytest.mark.parametrize("command", ["sweep", "plan", "held_out"])
def test_a_fifo_is_refused_at_once(tmp_path, command):
    fifo = tmp_path / "fifo.yaml"
    os.mkfifo(fifo)
    target = fifo
    if command == "held_out":
        target = tmp_path / "spec.yaml"
        target.write_text("methods: [pid]\nheld_out: fifo.yaml\n")
    argv = {"plan": ["plan", str(target)]}.get(command, ["sweep", str(target), "--out", str(tmp_path / "out")])
    done = subprocess.run([sys.executable, "-m", "psofnn.cli", *argv], capture_output=True, text=True, timeout=120,
                          stdin=subprocess.DEVNULL)
    assert done.returncode == 2, done.stderr
    assert "is not a regular file (a FIFO)" in done.stderr and "Traceback" not in done.stderr


def test_more_cells_than_the_cap_need_the_override(capsys, tmp_path):
    many = tmp_path / "many.yaml"
    many.write_text("methods: [pid, zvd, fnn]\nseeds: [" + ", ".join(map(str, range(1000))) + "]\n"
                    "scenarios: {" + ", ".join(f"s{k}: {{}}" for k in range(350)) + "}\n")
    assert os.path.getsize(many) < 10_000
    err = cli_error(capsys, "sweep", str(many), "--out", str(tmp_path / "out"))
    assert f"the spec has 1050000 cells, more than the limit of {sweeps.MAX_CELLS}" in err
    spec, base = sweeps.load_spec(yaml.safe_load(SPEC) | {"seeds": list(range(sweeps.MAX_CELLS + 1))})
    with pytest.raises(ValueError, match="more than the limit"):
        sweeps.cells_of(spec, base)
    assert len(sweeps.cells_of(spec, base, max_cells=sweeps.MAX_CELLS + 1)) == sweeps.MAX_CELLS + 1


@pytest.mark.parametrize("text, message", [
    (PLAN + "options: {method: zvd}\n", "duplicate key 'options' (first on line 2)"),
    ("robot: !!python/name:os.system\n", "the tag 'tag:yaml.org,2002:python/name:os.system' is not allowed"),
    ("robot: [paper3]\n", "robot: must be a name, got ['paper3']"),
    ("move: {q_start: [0, a, 0], q_goal: [1, 1, 1], duration: 1}\n", "move.q_start: must be a list of numbers"),
    ("move: {q_start: [0, 0, 0], goal_pose: 3, duration: 1}\n", "move.goal_pose: must be rows of numbers"),
    ("move: [1, 2]\n", "move: must be a mapping"),
    ("move: {q_start: [0, 0, 0\n", "invalid YAML"),
    ("- robot\n", "a plan config is a mapping, got list"),
])
def test_bad_plan_configs_are_one_line_errors_with_exit_status_2(capsys, tmp_path, text, message):
    assert message in plan_error(capsys, tmp_path, text)


def test_a_plan_config_reads_exponents_as_numbers(capsys, tmp_path):
    config = tmp_path / "config.yaml"
    config.write_text(PLAN.replace("duration: 0.2", "duration: 1.5e0"))
    assert cli.main(["plan", str(config), "--out", str(tmp_path / "plan.yaml"), "--no-progress"]) == 0
    assert pf.Plan.load(str(tmp_path / "plan.yaml")).duration == 1.5
