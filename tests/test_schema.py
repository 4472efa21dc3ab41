"""Config mappings become the dataclasses' canonical values: one config, one checkpoint, one metadata text."""

from __future__ import annotations

import json
from dataclasses import dataclass

import pytest

from prlearn.errors import PrlearnError
from prlearn.learn.model import ModelConfig
from prlearn.schema import build


@dataclass(frozen=True)
class _Settings:
    gain: float = 1.0
    limit: float | None = None
    count: int = 1
    either: int | float = 1
    range_px: tuple[float, float] = (0.5, 1.5)
    sizes: tuple[int, ...] = (1, 2)


def test_an_integer_given_for_a_number_becomes_a_float_and_lists_become_tuples():
    s = build(_Settings, {"gain": 3, "limit": 2, "count": 4, "either": 5, "range_px": [1, 2], "sizes": [3, 4]}, "s")
    assert (type(s.gain), type(s.limit), type(s.count), type(s.either)) == (float, float, int, int)
    assert s.range_px == (1.0, 2.0) and all(type(v) is float for v in s.range_px)
    assert s.sizes == (3, 4) and all(type(v) is int for v in s.sizes)


def test_a_model_config_given_an_integer_noise_floor_serialises_as_one_given_a_float():
    as_int, as_float = (ModelConfig.from_dict({"noise_floor": v}) for v in (3, 3.0))
    assert json.dumps(as_int.as_dict()) == json.dumps(as_float.as_dict())


def test_a_float_for_an_integer_field_is_still_refused():
    with pytest.raises(PrlearnError, match=r"^s\.count: must be an integer, got 2\.5$"):
        build(_Settings, {"count": 2.5}, "s")
