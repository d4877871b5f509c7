"""The one rule for the arrays igprm reads: bool or real numbers, in a shape the reader uses.

Every reader of array data (``.npy`` maps, cost maps and layers through
:func:`igprm.mapio.read_npy`, roadmap and dataset ``.npz`` files, cached vectors) and the
in-memory checks (:class:`igprm.grid.Grid`, :func:`igprm.costmap.check_cost_map`) call
:func:`check_plain_array`, so an array of objects, strings, records, dates, time spans or
complex numbers is refused the same way everywhere, with one line naming the file and the
dtype. It works on a dtype and a shape, so ``.npy`` readers call it on the header before
any data is read. Kept free of igprm imports beyond :mod:`igprm.errors`.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from igprm.errors import IgprmError, MapError

#: numpy dtype kinds igprm reads: bool, signed and unsigned integers, floats.
PLAIN_KINDS = "biuf"
_KIND_WORDS = {"O": "Python objects", "S": "byte strings", "U": "text", "V": "raw bytes", "M": "dates",
               "m": "time spans", "c": "complex numbers"}


def dtype_words(dtype: np.dtype) -> str:
    """What a dtype holds, in words ("byte strings", "records with fields a, b", ...)."""
    if dtype.fields is not None:
        return "records with fields " + ", ".join(str(name) for name in dtype.names or ())
    if dtype.subdtype is not None:
        return f"sub-arrays of {dtype.subdtype[0]}"
    return _KIND_WORDS.get(dtype.kind, "numbers" if dtype.kind in PLAIN_KINDS else "unknown values")


def check_plain_array(dtype: np.dtype, shape: Sequence[int], what: str, error: type[IgprmError] = MapError, *,
                      ndim: int | None = None) -> None:
    """Raise ``error`` unless an array of ``dtype`` and ``shape`` is one igprm can use.

    Args:
        dtype: the array's dtype (from a ``.npy`` header or a loaded array).
        shape: its shape.
        what: the array, as the message starts (e.g. ``"costs.npy: .npy cost map file"``).
        error: the IgprmError subclass to raise.
        ndim: the number of dimensions required, each of size >= 1 (2 for an (H, W) map,
            cost map or layer), or None for any shape.

    Raises:
        ``error``: a dtype other than bool / integer / float (objects, strings, structured
            records, sub-arrays, dates, time spans, complex numbers), or another number of
            dimensions or an empty one; one line naming ``what`` and the dtype.
    """
    dtype = np.dtype(dtype)
    if dtype.kind not in PLAIN_KINDS or dtype.fields is not None or dtype.subdtype is not None:
        raise error(f"{what} has dtype {dtype} ({dtype_words(dtype)}); only arrays of bool or real numbers "
                    "(integer or float) are read")
    dims = tuple(int(n) for n in shape)
    if ndim is not None and (len(dims) != ndim or min(dims, default=1) < 1):
        want = "a non-empty 2-D (H, W) array" if ndim == 2 else f"{ndim} dimension(s), each of size >= 1"
        raise error(f"{what} has shape {dims} (dtype {dtype}); expected {want}")
