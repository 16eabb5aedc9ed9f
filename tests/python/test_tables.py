import math

import numpy as np
import pytest

from psofnn import tables


def test_quartiles_interpolate_linearly_as_numpy_does():
    values = [0.3, 1e-3, 7.0, 2.5, 0.11]
    assert tables.quartiles(values) == tuple(np.percentile(values, (25, 50, 75)))
    assert tables.quartiles([4.0]) == (4.0, 4.0, 4.0)


@pytest.mark.parametrize("values, expected", [
    ([1.358, math.inf], (1.358, 1.358, math.inf)),  # a settling time that never came
    ([1.0, 2.0, math.inf], (1.0, 2.0, math.inf)),
    ([1.0, 2.0, 3.0, math.inf], (2.0, 3.0, 3.0)),  # the finite quartiles take the nearest rank too
    ([math.inf, math.inf], (math.inf, math.inf, math.inf)),
])
def test_quartiles_over_an_infinite_value_take_the_nearest_rank(values, expected):
    assert tables.quartiles(values) == expected


@pytest.mark.parametrize("value, digits, text", [
    (None, 3, "-"), (True, 3, "yes"), (False, 3, "no"), (3, 3, "3"), ("a", 3, "a"), (1234.5678, 3, "1.23e+03"),
    (0.012345, 2, "0.012"), (np.float64(2.0 / 3.0), 3, "0.667"), (math.inf, 3, "inf"), (math.nan, 3, "nan"),
])
def test_fmt(value, digits, text):
    assert tables.fmt(value, digits) == text


def test_csv_text_and_write_csv_write_the_same_bytes(tmp_path):
    rows = [{"a": 1, "b": 0.1}, {"a": "x,y", "b": math.inf}]
    assert tables.csv_text(rows) == 'a,b\r\n1,0.1\r\n"x,y",inf\r\n'
    tables.write_csv(tmp_path / "t.csv", rows)
    assert (tmp_path / "t.csv").read_bytes() == tables.csv_text(rows).encode()
    # named columns; a row without one of them gets restval
    assert tables.csv_text([{"a": 1}, {"a": 2, "b": 3}], ["a", "b"], restval="") == "a,b\r\n1,\r\n2,3\r\n"
