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


def test_collecting_records_the_call_deep_inside_and_the_recompute_finds_its_answer():
    from MTMWorkbench.errors import GeometryError

    made = []

    def front(points, h=1.0):
        made.append(h)
        if h < 0:
            raise GeometryError("mesh", "the advancing front got stuck")
        return {"n": len(points), "h": h}

    def computation(points, h):  # OCC work, then the pure call, then more work on its answer
        answer = precomputed.call(front, points * 2.0, h=h)
        answer["scaled"] = True  # the caller may change what it gets
        return answer

    precomputed.discard()
    points = np.ones((5, 3))
    with precomputed.collecting() as calls:
        with pytest.raises(precomputed.Deferred):
            computation(points, 0.5)
    assert made == [] and len(calls) == 1
    function, args, kwargs = calls[0]
    precomputed.keep([precomputed.job_keeping_errors(function, *args, **kwargs)()])
    assert made == [0.5]
    with precomputed.collecting() as calls:  # a kept answer serves a collection, unchanged by it
        assert computation(points, 0.5) == {"n": 5, "h": 0.5, "scaled": True}
    assert calls == [] and precomputed.pending() == 1
    assert computation(points, 0.5) == {"n": 5, "h": 0.5, "scaled": True} and made == [0.5]
    assert precomputed.pending() == 0
    # an error of the worker's call is raised where the call is made, as it would have been
    precomputed.keep([precomputed.job_keeping_errors(front, points * 2.0, h=-1.0)()])
    with pytest.raises(GeometryError, match="stuck"):
        computation(points, -1.0)
    assert made == [0.5, -1.0]
    # arguments without a content key: nothing was made ahead, the call is made here
    assert precomputed.call(lambda thing: 7, object()) == 7
