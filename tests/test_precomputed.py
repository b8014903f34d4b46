"""Results made ahead (in a worker) are picked up by the very same call, once, compared by
content; anything else is computed where it is called."""

import numpy as np
import pytest

from MTMWorkbench.cad import precomputed


def test_a_result_made_ahead_serves_the_same_call_once_and_no_other():
    calls = []

    def area(points, scale=1.0, names=()):
        calls.append(len(points))
        return float(np.abs(points).sum()) * scale

    points = np.arange(12.0).reshape(4, 3)
    precomputed.discard()
    job = precomputed.job(area, points, scale=2.0, names=("a", "b"))
    assert calls == []  # a job runs when the worker runs it
    precomputed.keep([job()])
    assert calls == [4]
    # equal content (a new array, a list for the tuple would differ), the same keywords: kept
    assert precomputed.call(area, points.copy(), scale=2.0, names=("a", "b")) == 132.0 and calls == [4]
    # used once: the next identical call computes
    assert precomputed.call(area, points, scale=2.0, names=("a", "b")) == 132.0 and calls == [4, 4]
    precomputed.keep([precomputed.job(area, points, scale=2.0)()])
    changed = points.copy()
    changed[0, 0] = 1e-12
    assert precomputed.call(area, changed, scale=2.0) == pytest.approx(132.0) and calls == [4, 4, 4, 4]
    assert precomputed.call(area, points, scale=2.0) == 132.0 and calls == [4, 4, 4, 4]  # still kept for this one
    precomputed.keep([precomputed.job(area, points)()])
    precomputed.discard()  # a cancelled command's results go
    precomputed.call(area, points)
    assert calls == [4, 4, 4, 4, 4, 4]


def test_keys_tell_dtype_shape_and_order_apart_and_refuse_what_they_cannot_compare():
    def f(*args, **kwargs):
        return None

    a = np.zeros((2, 3))
    keys = {precomputed.key(f, (x,), {}) for x in (a, a.reshape(3, 2), a.astype(np.float32), [a], (a,))}
    assert len(keys) == 5
    assert precomputed.key(f, (), {"x": 1, "y": 2}) == precomputed.key(f, (), {"y": 2, "x": 1})
    with pytest.raises(TypeError, match="cannot key a object"):
        precomputed.key(f, (object(),), {})
