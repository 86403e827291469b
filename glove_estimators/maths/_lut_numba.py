"""The compiled bilinear look-up: :func:`~glove_estimators.maths.lut_lookup` as numba loops.

Imported only when numba is installed (the ``fast`` extra) and the numba
look-up backend runs. It performs the float operations of the numpy kernel
``_lut._numpy_lookup`` in the same order, with numpy's ``clip`` results, so
both give the same float64 bits; ``tests/maths/test_lut_kernels.py`` checks
that.
"""

from __future__ import annotations

import numba
import numpy as np

# Readings per block: the block's coordinates and cells stay in L1 between the two passes.
_BLOCK = 256


@numba.njit(inline="always")
def _at_least(x, lo):
    """``np.maximum``'s result for ordered x (and ``lo`` for NaN, which callers keep apart)."""
    return x if x > lo else lo


@numba.njit(inline="always")
def _at_most(x, hi):
    return x if x < hi else hi


# fastmath stays off: no contraction into FMA and no reassociation, so the bits are numpy's.
@numba.njit(cache=True, nogil=True, boundscheck=False, fastmath=False, error_model="numpy")
def lookup(coefficients, n_left, n_right, lo_left, hi_left, lo_right, hi_right, left_scale, right_scale, clamp,
           nan_outside, s_left, s_right, out):
    """Fill ``out[i]`` with S0 at ``(s_left[i], s_right[i])``; arguments as ``_lut._numpy_lookup`` takes them.

    Each block runs in two passes: cell coordinates (branch-free, so it
    vectorises), then the patch evaluation (a gather per coefficient).
    """
    twist, along_right, along_left, corner = coefficients[0], coefficients[1], coefficients[2], coefficients[3]
    top_left, top_right = float(n_left - 1), float(n_right - 1)
    last_cell_left, last_cell_right = float(n_left - 2), float(n_right - 2)
    stride = n_right - 1
    t_block, u_block = np.empty(_BLOCK), np.empty(_BLOCK)
    cell_block = np.empty(_BLOCK, np.intp)
    for start in range(0, out.size, _BLOCK):
        size = min(_BLOCK, out.size - start)
        readings_left, readings_right = s_left[start:start + size], s_right[start:start + size]
        values = out[start:start + size]
        for j in range(size):
            t = (np.float64(readings_left[j]) - lo_left) * left_scale
            u = (np.float64(readings_right[j]) - lo_right) * right_scale
            if clamp:  # np.clip keeps NaN
                t = t if t != t else _at_most(_at_least(t, 0.0), top_left)
                u = u if u != u else _at_most(_at_least(u, 0.0), top_right)
            # numpy's clipped floor, except that NaN gives cell 0 here (numpy: NaN, then any
            # valid cell); t and u stay NaN either way, and so does the value.
            cell_left = _at_most(_at_least(np.floor(t), 0.0), last_cell_left)
            cell_right = _at_most(_at_least(np.floor(u), 0.0), last_cell_right)
            t_block[j] = t - cell_left
            u_block[j] = u - cell_right
            cell_block[j] = int(cell_left) * stride + int(cell_right)
        for j in range(size):
            cell, t = cell_block[j], t_block[j]
            value = twist[cell] * t
            value += along_right[cell]
            value *= u_block[j]
            value += along_left[cell] * t
            value += corner[cell]
            values[j] = value
        if nan_outside:  # decided on the readings, as in numpy
            for j in range(size):
                left, right = np.float64(readings_left[j]), np.float64(readings_right[j])
                if left < lo_left or left > hi_left or right < lo_right or right > hi_right:
                    values[j] = np.nan
