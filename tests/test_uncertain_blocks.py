"""BlockStructure: parsing, sizes, ranges, assembly and validation."""

from __future__ import annotations

import numpy as np
import pytest

from robustctl import Block, BlockStructure
from robustctl.errors import DimensionError, UncertaintyError


def test_sizes_follow_mussv_conventions():
    # MATLAB mussv: a full [2 3] block is a 2x3 Δ_i; M is (Σ cols) x (Σ rows).
    bs = BlockStructure([("real", 1), ("complex", 1), ("full", 2, 3), ("repeated", 3)])
    assert bs.delta_shape == (1 + 1 + 2 + 3, 1 + 1 + 3 + 3)
    assert bs.m_shape == (8, 7)
    assert [b.kind for b in bs] == ["real", "complex", "full", "complex"]
    assert bs[3].repeats == 3 and bs[2].repeats == 1
    assert bs.has_real and not bs.is_complex
    assert bs.complexified().is_complex


def test_ranges_partition_delta():
    bs = BlockStructure([("real", 2), ("full", 1, 3)])
    assert bs.delta_rows() == [slice(0, 2), slice(2, 3)]
    assert bs.delta_cols() == [slice(0, 2), slice(2, 5)]


def test_assemble_split_round_trip():
    rng = np.random.default_rng(0)
    bs = BlockStructure([("real", 2), ("complex", 1), ("full", 2, 1)], names=["a", "b", "c"])
    full = rng.standard_normal((2, 1)) + 1j * rng.standard_normal((2, 1))
    delta = bs.assemble([0.5, 0.3 - 0.1j, full])
    assert delta.shape == bs.delta_shape
    np.testing.assert_array_equal(delta[:2, :2], 0.5 * np.eye(2))
    parts = bs.split(delta)
    assert parts[0] == 0.5 and parts[1] == 0.3 - 0.1j
    np.testing.assert_array_equal(parts[2], full)
    assert bs.index("c") == 2


def test_with_performance_appends_full_block():
    bs = BlockStructure([("real", 1), ("real", 1)]).with_performance(1, 2)
    assert bs[-1] == Block("full", 1, 2, "perf")
    assert bs.m_shape == (4, 3)


@pytest.mark.parametrize(
    ("spec", "match"),
    [
        ([], "at least one block"),
        ([("bogus", 1)], "unknown block kind"),
        ([("real", 0)], "positive integer"),
        ([("real", 2, 3)], r"scalar block is \('real', n\)"),
        ([("full", 1, 2, 3)], "full block is"),
    ],
)
def test_bad_structures_raise(spec, match):
    with pytest.raises(UncertaintyError, match=match):
        BlockStructure(spec)


def test_rectangular_scalar_block_is_rejected():
    with pytest.raises(UncertaintyError, match="square"):
        Block("complex", 2, 3)


def test_check_m_names_shape_and_finiteness():
    bs = BlockStructure([("full", 1, 2)])
    with pytest.raises(DimensionError, match=r"needs \(2, 1\)"):
        bs.check_m(np.zeros((1, 2)))
    with pytest.raises(DimensionError, match="NaN"):
        bs.check_m(np.array([[np.nan], [0.0]]))
    with pytest.raises(UncertaintyError, match="real"):
        BlockStructure([("real", 1)]).assemble([1j])
