import numpy as np
import pytest

from stsbio.geometry import segment_distance


def _brute(a0, a1, b0, b1, n=401):
    s = np.linspace(0, 1, n)[:, None]
    p = a0 + s * (a1 - a0)
    q = b0 + s * (b1 - b0)
    return np.min(np.linalg.norm(p[:, None, :] - q[None, :, :], axis=2))


def test_known_distances():
    # skew perpendicular segments 1 apart
    assert segment_distance([0, 0, 0], [1, 0, 0], [0.5, -1, 1], [0.5, 1, 1]) == pytest.approx(1.0)
    # parallel, overlapping
    assert segment_distance([0, 0, 0], [2, 0, 0], [1, 3, 0], [3, 3, 0]) == pytest.approx(3.0)
    # end to end along a line
    assert segment_distance([0, 0, 0], [1, 0, 0], [3, 0, 0], [4, 0, 0]) == pytest.approx(2.0)
    # a point against a segment, and two points
    assert segment_distance([0, 2, 0], [0, 2, 0], [-1, 0, 0], [1, 0, 0]) == pytest.approx(2.0)
    assert segment_distance([0, 0, 0], [0, 0, 0], [3, 4, 0], [3, 4, 0]) == pytest.approx(5.0)


def test_never_above_sampling_and_close_to_it():
    rng = np.random.default_rng(3)
    for _ in range(200):
        a0, a1, b0, b1 = rng.normal(size=(4, 3))
        exact = segment_distance(a0, a1, b0, b1)
        brute = _brute(a0, a1, b0, b1)
        assert exact <= brute + 1e-12
        assert brute - exact < 0.02
