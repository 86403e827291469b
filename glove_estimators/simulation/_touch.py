"""Poses whose thumb tip touches a fingertip, solved for every frame of a motion at once.

The simulated user of physics ``"v4"`` really touches: for each frame the
solver finds the angles nearest a desired pose (in a weighted metric) that put
the thumb tip exactly on the fingertip of the user's own :class:`HandModel`.
The desired pose carries the motion (a sweep, a roll of the thumb, the tremor);
the solve comes last, so nothing after it can open the contact again.
"""

from __future__ import annotations

import numpy as np

from ..hand._model import HandModel

#: The thumb's joints a touching contact solves, with the finger's MPJ and PIJ (and the palm arch for ring and pinky).
TOUCH_JOINTS = ("thumb_rotation", "thumb_abduction", "thumb_mpj", "thumb_ij")
#: A contact frame whose thumb tip is further than this (mm) from the fingertip is solved again with less motion.
TOUCH_MM = 0.01
#: Finite-difference step of the numerical Jacobian, in degrees.
_STEP_DEG = 1e-4
#: The distance in mm below which a frame counts as touching, for stopping early.
_TOLERANCE_MM = 1e-3
#: The largest change of any angle in the last iteration, in degrees, below which the solve has settled.
_STILL_DEG = 1e-3
#: The largest change of any angle in one iteration, in degrees (a trust region for the batched steps).
_MAX_STEP_DEG = 6.0


def thumb_tip_gap(hand: HandModel, angles: dict, finger: str) -> np.ndarray:
    """The vector from the fingertip of ``finger`` to the thumb tip, in mm, shape (n, 3), from the two chains alone
    (the default hand and the foreign hand each compute it without their other fingers)."""
    return hand.thumb_tip_gap(angles, finger)


def solve_touch(hand: HandModel, angles: dict, finger: str, names, desired, weights, bounds, start=None,
                follow=None, iterations=60):
    """Angles ``names`` per frame that put the thumb tip on the fingertip, nearest ``desired``.

    For every frame independently, the pose ``x`` within ``bounds`` that touches (thumb tip on the
    fingertip) and is nearest ``desired`` in the metric ``sum(w * (x - desired)^2)``. Each
    iteration is a Gauss-Newton step of that constrained problem, for all frames at once: with
    ``J`` the numerical Jacobian of the gap ``g`` (thumb tip minus fingertip, mm) at ``x``, the
    next pose minimises the weighted distance to ``desired`` subject to ``g + J (x' - x) = 0``;
    an angle that would leave its bounds is held at the bound and the others solve again (an
    active set). A frame that cannot touch within the bounds comes as near as it can.

    Parameters
    ----------
    hand : HandModel
        The hand whose fingertips must meet.
    angles : dict of str to ndarray of shape (n,)
        Every other angle of the frames (they stay as given).
    finger : str
        The finger whose tip the thumb tip touches.
    names : sequence of str
        The ``k`` angles to solve.
    desired : ndarray of shape (n, k)
        The pose each frame would take if it did not have to touch, in degrees.
    weights : array-like of shape (k,)
        How firmly each angle keeps to its desired value (relative; larger keeps closer).
    bounds : ndarray of shape (k, 2)
        Lowest and highest angle of each name.
    start : ndarray of shape (n, k), optional
        Where the iterations start (a warm start); by default ``desired`` within the bounds.
    follow : callable, optional
        ``follow(frame)`` sets, in place, the angles of ``frame`` (a dict of flat arrays, ``m``
        copies of the ``n`` frames one after another) that follow the solved ones (a DIJ
        that follows its PIJ); it is called in every evaluation.
    iterations : int

    Returns
    -------
    x : ndarray of shape (n, k)
    gap_mm : ndarray of shape (n,)
        The remaining thumb-tip-to-fingertip distance of each frame.

    Examples
    --------
    >>> import numpy as np
    >>> from glove_estimators.hand import HandModel
    >>> names = ["thumb_rotation", "thumb_abduction", "thumb_mpj", "thumb_ij", "index_mpj", "index_pij"]
    >>> x, gap = solve_touch(HandModel(), {}, "index", names, [[45.0, 10.0, 35.0, 45.0, 45.0, 55.0]],
    ...                      [1.0] * 6, [(0, 60), (0, 70), (0, 50), (0, 80), (0, 90), (0, 100)])
    >>> bool(gap[0] < 0.01)
    True
    """
    names = list(names)
    desired = np.atleast_2d(np.asarray(desired, dtype=float))
    n, k = desired.shape
    bounds = np.asarray(bounds, dtype=float)
    low, high = bounds[:, 0], bounds[:, 1]
    inverse_weight = 1.0 / np.asarray(weights, dtype=float)
    x = np.clip(desired if start is None else np.asarray(start, dtype=float), low, high)
    eye = np.eye(k)

    def gaps(points):
        """Gap vectors of ``points`` (m, n, k) evaluated in one forward-kinematics call: (m, n, 3)."""
        m = points.shape[0]
        frame = {a: np.tile(np.broadcast_to(v, (n,)), m) for a, v in angles.items()}
        for j, name in enumerate(names):
            frame[name] = points[:, :, j].ravel()
        if follow is not None:
            follow(frame)
        return thumb_tip_gap(hand, frame, finger).reshape(m, n, 3)

    for _iteration in range(iterations):
        g = gaps(np.concatenate([x[None], x[None] + _STEP_DEG * eye[:, None, :]], axis=0))
        gap, jac = g[0], np.moveaxis((g[1:] - g[:1]) / _STEP_DEG, 0, -1)  # (n, 3), (n, 3, k)
        held = np.zeros((n, k), dtype=bool)
        target = np.clip(desired, low, high)
        for _pass in range(k):
            step = _constrained_step(jac, gap, target - x, np.where(held, 0.0, inverse_weight))
            out = ~held & ((x + step < low - 1e-9) | (x + step > high + 1e-9))
            if not out.any():
                break
            held |= out
            target = np.where(out, np.clip(x + step, low, high), target)
        step *= np.minimum(1.0, _MAX_STEP_DEG / np.maximum(np.abs(step).max(axis=1, keepdims=True), 1e-12))
        x = np.clip(x + step, low, high)
        if np.abs(step).max() < _STILL_DEG and np.linalg.norm(gap, axis=1).max() < _TOLERANCE_MM:
            break
    return x, np.linalg.norm(gaps(x[None])[0], axis=1)


def _constrained_step(jac, gap, toward, inverse_weight):
    """Per frame, the step ``d`` nearest ``toward`` (metric ``1 / inverse_weight``) with ``gap + jac d = 0``.

    An angle of zero ``inverse_weight`` takes exactly its ``toward``; a tiny ridge keeps frames whose
    free angles cannot move the tip in some direction solvable (they come as near as they can).
    """
    scaled = jac * inverse_weight[..., None, :]
    normal = np.einsum("nik,njk->nij", scaled, jac) + 1e-9 * np.eye(3)
    rhs = np.einsum("nik,nk->ni", jac, toward) + gap
    multiplier = np.linalg.solve(normal, rhs[..., None])[..., 0]
    return toward - np.einsum("nik,ni->nk", scaled, multiplier)
