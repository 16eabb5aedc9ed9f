"""A seeded mutation fuzzer over the Python-side readers (sweep specs, ``psofnn plan`` configs; the
corpus seeds in tests/data/fuzz), as tests/cpp/test_fuzz.cpp is over the C++ ones. Every mutated file
must be read or refused with a one-line ValueError; any other exception fails, reported with the seed
and the case that reproduce it:
    PSOFNN_FUZZ_SEED=<seed> PSOFNN_FUZZ_CASES=<n> pytest tests/python/test_fuzz_files.py
"""
import os
import pathlib
import random

import pytest

from psofnn.cli import read_plan_config
from psofnn.sweeps import load_spec

CORPUS = pathlib.Path(__file__).resolve().parents[1] / "data" / "fuzz"
SEED = int(os.environ.get("PSOFNN_FUZZ_SEED", "1"))
CASES = int(os.environ.get("PSOFNN_FUZZ_CASES", "300"))
READERS = {"sweep_spec": load_spec, "plan_config": read_plan_config}

# Tokens the readers treat specially: numbers at the edges, YAML structure and tags, names that clash.
TOKENS = [
    ".inf", "-.inf", ".nan", "1e308", "1e400", "-0", "-1", "0x10", "0o17", "012", "2147483648", "9e15",
    "18446744073709551616", "true", "yes", "no", "~", "null", "[", "]", "{", "}", ":", ": ", ", ", "- ", "\n",
    "\n  ", "\t", "&a ", "*a", "<<: *a", "!!binary ", "!!python/object:os.system ", "!!set ", "!!timestamp ",
    "? ", "'", '"', "#", "|", ">", "%YAML 1.1\n---\n", "---\n", "\xff", "\xc3\xa9", "\x00", "[[[[[[[[",
    "{a: {a: {a: ", "seeds: [0, 0]", "seeds: [-1]", "seeds: [1e9]", "methods: [lqr]", "robots: [/dev/zero]",
    "robots: [../../etc/passwd]", "names: [a/b, a_b]", "particles: 0", "iterations: 1e12", "duration: 0",
    "hold: -1", "q_goal: []", "goal_pose: [[1]]", "out: /dev/null", "held_out: /dev/zero",
]


def mutate(rng, data):
    """One to four edits of the bytes: a token inserted, a span deleted, duplicated or overwritten."""
    data = bytearray(data)
    for _ in range(rng.randint(1, 4)):
        at = rng.randint(0, len(data))
        kind = rng.randrange(4)
        if kind == 0:
            data[at:at] = rng.choice(TOKENS).encode("utf-8", "surrogateescape")
        elif kind == 1:
            del data[at:at + rng.randint(1, 16)]
        elif kind == 2:
            data[at:at] = data[at:at + rng.randint(1, 64)]
        else:
            data[at:at + 1] = bytes([rng.randrange(256)])
    return bytes(data)


@pytest.mark.parametrize("reader", sorted(READERS))
def test_mutated_files_are_read_or_refused_in_one_line(reader, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # relative names in the mutants resolve inside the test's folder
    rng = random.Random(f"{SEED}:{reader}")
    seed_text = (CORPUS / f"{reader}.yaml").read_bytes()
    path = tmp_path / f"{reader}.yaml"
    refused = 0
    for case in range(CASES):
        data = mutate(rng, seed_text)
        path.write_bytes(data)
        try:
            READERS[reader](str(path))
        except ValueError as e:
            refused += 1
            assert "\n" not in str(e), f"seed {SEED} case {case}: a message of several lines: {e!r}"
        except Exception as e:  # noqa: BLE001 - any other exception is the finding
            pytest.fail(f"seed {SEED} case {case}: {type(e).__name__}: {e}\n--- input ---\n{data!r}")
    assert 0 < refused < CASES, f"{refused} of {CASES} refused: the mutations test nothing"
