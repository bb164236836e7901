"""kinegraph.vectors: the one unit-row helper the other packages share."""

import numpy as np

from kinegraph.vectors import unit_rows


def test_unit_rows_scales_rows_and_zeroes_directionless_ones_or_uses_the_fallback():
    v = np.array([[3.0, 0.0, 4.0], [0.0, 0.0, 0.0], [1e-150, 0.0, 0.0], [-2.0, 2.0, 1.0],
                  [1e-200, 0.0, 0.0]])
    out = unit_rows(v)
    np.testing.assert_allclose(out[[0, 2, 3]], [[0.6, 0.0, 0.8], [1.0, 0.0, 0.0],
                                                [-2 / 3, 2 / 3, 1 / 3]], rtol=1e-15)
    # no direction: zero (a row too short to square counts as zero)
    assert out[[1, 4]].tolist() == [[0.0, 0.0, 0.0]] * 2 and not np.shares_memory(out, v)
    with_up = unit_rows(v, fallback=(0.0, 0.0, 1.0))
    assert with_up[[1, 4]].tolist() == [[0.0, 0.0, 1.0]] * 2
    np.testing.assert_array_equal(with_up[[0, 2, 3]], out[[0, 2, 3]])
    # any number of columns, as exact as numpy's norm
    rng = np.random.default_rng(2)
    for dim in (1, 2, 4, 7):
        w = rng.normal(size=(50, dim))
        np.testing.assert_allclose(unit_rows(w), w / np.linalg.norm(w, axis=1)[:, None],
                                   rtol=1e-15)
