"""Results of pure computations made ahead of a recompute, e.g. in a worker thread while the
GUI stays live, and picked up by the objects' ``execute`` for exactly the same inputs.

A document object computes in ``execute``, which FreeCAD runs on the GUI thread. Where the
work is pure numpy (a flattening), a command can run the same call in a worker first (a
:func:`job`, whose answer :func:`keep` stores); ``execute`` then makes it through
:func:`call`, which returns the stored result when every argument is the same (compared by
content: arrays by their bytes) and computes it otherwise. A result is used once.

Where the pure call sits deep inside an object's computation (a Piece mesh's advancing
front, after the OCC work that feeds it), the command first runs that computation under
:func:`collecting`: the call is recorded instead of made (:class:`Deferred` stops the
computation there), the command runs the recorded calls in a worker, and the recompute
finds their answers. A call whose arguments cannot be keyed by content is simply made.
"""

import contextlib
import copy
import dataclasses
import hashlib
import threading

import numpy as np

from MTMWorkbench.errors import MTMError

_results = {}
_lock = threading.Lock()


def _digest(value, sha):
    if isinstance(value, np.ndarray):
        sha.update(f"array{value.dtype.str}{value.shape}".encode())
        sha.update(np.ascontiguousarray(value).tobytes())
    elif isinstance(value, (list, tuple)):
        sha.update(f"{type(value).__name__}{len(value)}(".encode())
        for item in value:
            _digest(item, sha)
        sha.update(b")")
    elif isinstance(value, dict):
        sha.update(f"dict{len(value)}(".encode())
        for k in sorted(value, key=repr):
            sha.update(repr(k).encode())
            _digest(value[k], sha)
        sha.update(b")")
    elif value is None or isinstance(value, (bool, int, float, str)):
        sha.update(repr(value).encode())
    elif callable(getattr(value, "content_key", None)):  # e.g. a prepared body
        sha.update(f"{type(value).__name__}:{value.content_key()}".encode())
    elif dataclasses.is_dataclass(value) and not isinstance(value, type):
        sha.update(f"{type(value).__name__}(".encode())
        for item in dataclasses.fields(value):
            sha.update(item.name.encode())
            _digest(getattr(value, item.name), sha)
        sha.update(b")")
    else:
        raise TypeError(f"cannot key a {type(value).__name__} by its content")


def key(function, args, kwargs):
    """The content key of the call ``function(*args, **kwargs)``."""
    sha = hashlib.sha256(f"{function.__module__}.{function.__qualname__}".encode())
    _digest(list(args), sha)
    _digest(dict(kwargs), sha)
    return sha.hexdigest()


def job(function, *args, **kwargs):
    """The call as a job for a worker: a function of no arguments returning ``(key, result)``
    for :func:`keep` (nothing is stored until then, so a cancelled run leaves nothing)."""
    def run():
        return key(function, args, kwargs), function(*args, **kwargs)

    return run


class _Raised:
    """What a job kept that raised: :func:`call` raises it again where the call is made."""

    def __init__(self, error):
        self.error = error


def job_keeping_errors(function, *args, **kwargs):
    """:func:`job`, but a job whose call raises one of the project's errors (a mesher
    that gets stuck) keeps the error as its answer: the recompute raises it where the call
    is made, as it would have raised it there (a caller may catch it and try again)."""
    def run():
        try:
            result = function(*args, **kwargs)
        except MTMError as exc:
            result = _Raised(exc)
        return key(function, args, kwargs), result

    return run


class Deferred(Exception):
    """Raised by :func:`call` under :func:`collecting` for a call not made yet."""


_collecting = threading.local()


@contextlib.contextmanager
def collecting():
    """Record, instead of making, the calls :func:`call` is asked for (on this thread):
    the first call without a kept answer raises :class:`Deferred`, kept answers are used
    but not used up. Yields the list of ``(function, args, kwargs)`` recorded."""
    calls = []
    _collecting.calls = calls
    try:
        yield calls
    finally:
        _collecting.calls = None


def run_ahead(computations, run_jobs):
    """Make ahead, in ``run_jobs`` (a worker, see ``commands.background.run_jobs``), the
    pure calls inside ``computations`` ((label, function of no arguments) each: an object's
    computation, touching nothing): each runs under :func:`collecting` up to its first call
    not made yet, which the worker makes, errors kept (:func:`job_keeping_errors`); what
    follows it is left to the object's recompute, as is a computation that fails before."""
    jobs = []
    for label, compute in computations:
        with collecting() as calls:
            try:
                compute()
            except (Deferred, MTMError):
                pass
        jobs += [(label, job_keeping_errors(f, *args, **kwargs)) for f, args, kwargs in calls]
    keep(run_jobs(jobs))


def keep(answers):
    """Store the ``(key, result)`` pairs of finished jobs for :func:`call`."""
    with _lock:
        _results.update(answers)


def call(function, *args, **kwargs):
    """The result kept for this very call, else the call made here (under
    :func:`collecting`: recorded, and :class:`Deferred` raised)."""
    try:
        digest = key(function, args, kwargs)
    except TypeError:  # an argument without a content key: nothing can have been made ahead
        return function(*args, **kwargs)
    calls = getattr(_collecting, "calls", None)
    with _lock:
        result = _results.get(digest) if calls is not None else _results.pop(digest, None)
    if result is None and calls is not None:
        calls.append((function, args, kwargs))
        raise Deferred(function.__qualname__)
    if result is None:
        return function(*args, **kwargs)
    if isinstance(result, _Raised):
        raise result.error
    # collecting, the answer stays kept for the recompute: the caller may change its copy
    return copy.deepcopy(result) if calls is not None else result


def pending():
    """How many results are kept and not yet used."""
    with _lock:
        return len(_results)


def discard():
    """Forget every kept result (a cancelled command's)."""
    with _lock:
        _results.clear()
