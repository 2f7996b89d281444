"""The one range checker (launchopt/checks.py): the words every number is refused with."""

from __future__ import annotations

import math

import numpy as np
import pytest

from launchopt.checks import check_range, check_whole
from launchopt.errors import ParameterError, ParameterTypeError


def test_a_number_in_range_comes_back_as_float():
    assert check_range("v", 3, 0.0, 5.0) == 3.0 and isinstance(check_range("v", 3, 0.0, 5.0), float)
    assert check_range("v", np.float64(0.5), 0.0, 1.0) == 0.5
    assert check_range("v", 5.0, 0.0, 5.0) == 5.0  # closed ends are in
    assert check_range("v", -1e300) == -1e300  # unbounded by default


@pytest.mark.parametrize(
    "value, kwargs, words",
    [
        (0.0, {"low_open": True}, "v: expected a value in (0, 5] m, got 0 m"),
        (5.0, {"high_open": True}, "v: expected a value in [0, 5) m, got 5 m"),
        (7.0, {}, "v: expected a value in [0, 5] m, got 7 m"),
        (math.nan, {}, "v: expected a finite number, got nan"),
        (math.inf, {}, "v: expected a finite number, got inf"),
    ],
)
def test_out_of_range_names_the_field_the_range_and_the_unit(value, kwargs, words):
    with pytest.raises(ParameterError) as info:
        check_range("v", value, 0.0, 5.0, "m", **kwargs)
    assert str(info.value) == words and info.value.field == "v"


def test_without_a_unit_no_stray_spaces():
    with pytest.raises(ParameterError, match=r"^v: expected a value in \[0, 5\], got 7$"):
        check_range("v", 7.0, 0.0, 5.0)


@pytest.mark.parametrize("value", [True, "3", None, 1j, [1.0]])
def test_not_a_number_is_a_type_error(value):
    with pytest.raises(ParameterTypeError, match="expected a number, got") as info:
        check_range("v", value, 0.0, 5.0)
    assert isinstance(info.value, TypeError) and isinstance(info.value, ParameterError)


def test_whole_numbers():
    assert check_whole("count", 3, 0, 8, "burners") == 3
    with pytest.raises(ParameterError, match=r"expected a whole number of burners in \[0, 8\], got 9"):
        check_whole("count", 9, 0, 8, "burners")
    with pytest.raises(ParameterError, match=r"expected a whole number of burners >= 1, got True"):
        check_whole("burners", True, 1, what="burners")
    with pytest.raises(ParameterError, match=r"expected a whole number in \[4, 2000\], got 2.0"):
        check_whole("intervals", 2.0, 4, 2000)
