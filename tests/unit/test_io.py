"""Atomic JSON/npz writing: non-finite numbers become null (strict JSON), nothing half-written."""

import json
import math

import numpy as np
import pytest

from rotorgym.io import write_json, write_npz


def test_write_json_writes_non_finite_numbers_as_null(tmp_path):
    path = write_json(tmp_path / "r.json", {"rms": {"a": float("nan"), "b": 1.5}, "inf": [math.inf, -np.inf],
                                            "array": np.array([1.0, np.nan]), "scalar": np.float64(np.nan),
                                            "count": np.int64(3), "flag": True})
    text = path.read_text()
    assert "NaN" not in text and "Infinity" not in text  # strict JSON: other readers accept it
    assert json.loads(text) == {"rms": {"a": None, "b": 1.5}, "inf": [None, None], "array": [1.0, None],
                                "scalar": None, "count": 3, "flag": True}


def test_a_failed_write_leaves_neither_a_partial_file_nor_a_temporary(tmp_path):
    write_json(tmp_path / "r.json", {"old": 1})
    with pytest.raises(TypeError):
        write_json(tmp_path / "r.json", {"new": object()})
    assert json.loads((tmp_path / "r.json").read_text()) == {"old": 1}
    write_npz(tmp_path / "a.npz", x=np.arange(3))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.npz", "r.json"]
