"""Results of pure computations made ahead of a recompute, e.g. in a worker thread while the
GUI stays live, and picked up by the objects' ``execute`` for exactly the same inputs.

A document object computes in ``execute``, which FreeCAD runs on the GUI thread. Where the
work is pure numpy (a flattening), a command can run the same call in a worker first (a
:func:`job`, whose answer :func:`keep` stores); ``execute`` then makes it through
:func:`call`, which returns the stored result when every argument is the same (compared by
content: arrays by their bytes) and computes it otherwise. A result is used once.
"""

import hashlib
import threading

import numpy as np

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


def keep(answers):
    """Store the ``(key, result)`` pairs of finished jobs for :func:`call`."""
    with _lock:
        _results.update(answers)


def call(function, *args, **kwargs):
    """The result kept for this very call, else the call made here."""
    with _lock:
        result = _results.pop(key(function, args, kwargs), None)
    return function(*args, **kwargs) if result is None else result


def pending():
    """How many results are kept and not yet used."""
    with _lock:
        return len(_results)


def discard():
    """Forget every kept result (a cancelled command's)."""
    with _lock:
        _results.clear()
