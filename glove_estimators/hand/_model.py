"""The kinematic hand of the paper's Fig. 1, its static constraints and forward kinematics.

Joint angles are named like the calibrated glove columns (``index_mpj``,
``middle_index_abduction``, ...) and given in degrees. The palm frame has its
origin at the wrist, +x towards the fingers, +y towards the thumb of a right
hand, and +z out of the back of the hand; a left hand is the mirror image in y.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from types import MappingProxyType

import numpy as np
import pandas as pd

from ._layouts import FINGERS

HAND_FINGERS = ("thumb",) + FINGERS


@dataclass(frozen=True)
class JointLimit:
    """The static constraint of one joint angle (paper section 3), in degrees."""

    low: float
    high: float
    source: str


_GONIOMETRY = "typical adult active range of motion, rounded, as in clinical goniometry tables (AAOS)"
_SPREAD = "our estimate of a comfortable maximal spread; measure it with a wedge when it matters"
_OURS = "our estimate; no published norm matches this CyberGlove sensor"

#: Default static hand constraints, per calibrated angle, with where each comes from.
DEFAULT_LIMITS = MappingProxyType({
    "thumb_rotation": JointLimit(0.0, 60.0, _OURS),
    "thumb_mpj": JointLimit(0.0, 50.0, _GONIOMETRY),
    "thumb_ij": JointLimit(0.0, 80.0, _GONIOMETRY),
    "thumb_abduction": JointLimit(0.0, 70.0, _GONIOMETRY),
    **{f"{f}_mpj": JointLimit(0.0, 90.0, _GONIOMETRY) for f in FINGERS},
    **{f"{f}_pij": JointLimit(0.0, 100.0, _GONIOMETRY) for f in FINGERS},
    **{f"{f}_dij": JointLimit(0.0, 80.0, _GONIOMETRY) for f in FINGERS},
    "middle_index_abduction": JointLimit(0.0, 30.0, _SPREAD),
    "ring_middle_abduction": JointLimit(0.0, 20.0, _SPREAD),
    "pinky_ring_abduction": JointLimit(0.0, 30.0, _SPREAD),
    "palm_arch": JointLimit(0.0, 30.0, _OURS),
    "wrist_pitch": JointLimit(-70.0, 80.0, _GONIOMETRY + "; flexion positive"),
    "wrist_yaw": JointLimit(-30.0, 20.0, _GONIOMETRY + "; radial deviation positive"),
})

_BUCHHOLZ = ("segment-length ratios to hand length after Buchholz, Armstrong and Goldstein (1992), "
             "J. Biomech. 25(2), scaled to a 190 mm hand")

#: Default link lengths in mm (proximal, middle, distal; thumb: metacarpal, proximal, distal).
DEFAULT_LINK_LENGTHS = MappingProxyType({
    "thumb": (47.7, 37.2, 30.0),
    "index": (46.6, 27.2, 18.4),
    "middle": (50.5, 32.3, 20.5),
    "ring": (46.4, 31.4, 20.3),
    "pinky": (38.8, 22.2, 17.7),
})
LINK_LENGTH_SOURCE = _BUCHHOLZ

#: Finger-base transforms for a right hand: joint position (mm) in the palm
#: frame and the base yaw (degrees) at zero abduction. Our estimates, placed so
#: that the middle fingertip lands one hand length (190 mm) from the wrist.
DEFAULT_FINGER_BASES = MappingProxyType({
    "thumb": ((25.0, 22.0, -12.0), 35.0),
    "index": ((84.0, 24.0, 0.0), 4.0),
    "middle": ((87.0, 4.0, 0.0), 0.0),
    "ring": ((82.0, -14.0, 0.0), -4.0),
    "pinky": ((74.0, -31.0, 0.0), -9.0),
})
FINGER_BASE_SOURCE = "our estimates for a 190 mm adult hand (middle finger base 87 mm from the wrist)"

#: The ratio DIJ/PIJ used when a glove has no DIJ sensor (a common animation coupling).
DIJ_PER_PIJ = 2.0 / 3.0


#: The 21 hand keypoints in MediaPipe's order (its ``HandLandmark``), as vision datasets and robot-hand
#: retargeters take them: the wrist, then four points per finger from the thumb to the little finger,
#: base joint first, so the tips are 4, 8, 12, 16 and 20.
KEYPOINT_NAMES = ("wrist",) + tuple(
    f"{finger}_{joint}" for finger, joints in (("thumb", ("cmc", "mcp", "ip", "tip")),
                                               *((f, ("mcp", "pip", "dip", "tip")) for f in FINGERS))
    for joint in joints)
#: The columns of :meth:`HandPose.keypoints_frame`: ``wrist_x``, ``wrist_y``, ..., ``pinky_tip_z``.
KEYPOINT_COLUMNS = tuple(f"{name}_{axis}" for name in KEYPOINT_NAMES for axis in "xyz")
#: MANO's joints in its native order (its joint regressor: the wrist, then three joints each of the index,
#: middle, little, ring finger and thumb), then the five fingertips, thumb to little finger, as MANO layers
#: that add the tips (manopth, for one) append them.
MANO_KEYPOINT_ORDER = ("wrist",) + tuple(
    f"{finger}_{joint}" for finger, joints in (
        ("index", ("mcp", "pip", "dip")), ("middle", ("mcp", "pip", "dip")), ("pinky", ("mcp", "pip", "dip")),
        ("ring", ("mcp", "pip", "dip")), ("thumb", ("cmc", "mcp", "ip")))
    for joint in joints) + tuple(f"{finger}_tip" for finger in HAND_FINGERS)
#: Per keypoint in MediaPipe's order, its position in :data:`MANO_KEYPOINT_ORDER`:
#: ``mano_joints[:, MANO_TO_MEDIAPIPE]`` is in MediaPipe's order.
MANO_TO_MEDIAPIPE = tuple(MANO_KEYPOINT_ORDER.index(name) for name in KEYPOINT_NAMES)


@dataclass(frozen=True)
class HandPose:
    """Joint positions from :meth:`HandModel.forward_kinematics`.

    Attributes
    ----------
    joints : ndarray of shape (n_samples, 5, 4, 3)
        Per finger (thumb, index, middle, ring, pinky): base joint, the next
        two joints and the fingertip, in mm in the palm frame.

    Examples
    --------
    >>> from glove_estimators import HandModel
    >>> pose = HandModel().forward_kinematics({"index_mpj": [0.0, 90.0]})
    >>> pose.keypoints().shape
    (2, 21, 3)
    >>> pose.keypoints_frame()[["index_tip_x", "index_tip_z"]].round(4)
       index_tip_x  index_tip_z
    0        0.176       0.0000
    1        0.084      -0.0922
    """

    joints: np.ndarray

    def keypoints(self) -> np.ndarray:
        """The 21 hand keypoints in MediaPipe's order (:data:`KEYPOINT_NAMES`), in metres in the wrist frame.

        The frame is the hand model's palm frame: origin at the wrist (keypoint
        0), +x towards the fingers, +y towards the thumb of a right hand (the
        little finger of a left one, which is the right hand's mirror image),
        +z out of the back of the hand. It is right-handed for both hands.
        The thumb's keypoints are its CMC (the base of its metacarpal), MCP,
        IP and tip; each finger's its MCP, PIP, DIP and tip.

        Returns
        -------
        ndarray of shape (n_samples, 21, 3)
        """
        n = self.joints.shape[0]
        points = np.zeros((n, len(KEYPOINT_NAMES), 3))
        points[:, 1:] = self.joints.reshape(n, -1, 3) / 1000.0  # mm to m
        return points

    def keypoints_frame(self, index=None) -> pd.DataFrame:
        """:meth:`keypoints` as a DataFrame, one row per sample, columns :data:`KEYPOINT_COLUMNS` in metres.

        Parameters
        ----------
        index : pandas.Index, optional
            The rows' index (the calibrated frame's time stamps, say); by default 0..n-1.
        """
        points = self.keypoints()
        return pd.DataFrame(points.reshape(len(points), -1), columns=list(KEYPOINT_COLUMNS), index=index)

    @property
    def fingertips(self) -> np.ndarray:
        """Fingertip positions, shape (n_samples, 5, 3)."""
        return self.joints[:, :, -1, :]

    def thumb_tip_distances(self) -> np.ndarray:
        """Distance from the thumb tip to each fingertip (index..pinky), shape (n_samples, 4)."""
        tips = self.fingertips
        return np.linalg.norm(tips[:, 1:, :] - tips[:, :1, :], axis=-1)


@dataclass(frozen=True)
class HandModel:
    """The articulated hand of the paper's Fig. 1.

    Each finger has a proximal link with flexion and abduction, and middle and
    distal links with flexion only. The middle finger has no abduction: the
    CyberGlove measures only relative spreads, so the index, ring and pinky
    abduct relative to it. The thumb has abduction (yaw in the palm plane),
    rotation (tipping the metacarpal out of the palm plane towards the palm,
    which opposes the thumb), two flexions across the palm and a non-measured
    twist about its metacarpal.

    Parameters
    ----------
    limits : dict, optional
        Overrides of the static constraints, ``{angle: (low, high)}``.
    link_lengths : dict, optional
        Overrides of :data:`DEFAULT_LINK_LENGTHS`, ``{finger: (l1, l2, l3)}``.
    finger_bases : dict, optional
        Overrides of :data:`DEFAULT_FINGER_BASES`.
    handedness : {"right", "left"}
    thumb_twist_per_rotation : float
        The non-measured thumb twist, as a fraction of the thumb rotation.

    Examples
    --------
    >>> import pandas as pd
    >>> from glove_estimators import HandModel
    >>> hand = HandModel()
    >>> hand.limit("index_mpj")
    (0.0, 90.0)
    >>> pose = hand.forward_kinematics(pd.DataFrame({"index_mpj": [0.0, 90.0]}))
    >>> pose.fingertips.shape
    (2, 5, 3)
    >>> import numpy as np
    >>> round(float(np.linalg.norm(pose.fingertips[0, 1] - pose.joints[0, 1, 0])), 1)  # straight index
    92.2
    """

    limits: dict = field(default_factory=dict)
    link_lengths: dict = field(default_factory=dict)
    finger_bases: dict = field(default_factory=dict)
    handedness: str = "right"
    thumb_twist_per_rotation: float = 0.0

    def __post_init__(self):
        if self.handedness not in ("right", "left"):
            raise ValueError(f"handedness must be 'right' or 'left', got {self.handedness!r}")
        for name, (low, high) in self.limits.items():
            if name not in DEFAULT_LIMITS:
                raise ValueError(f"unknown joint angle {name!r} in limits; known: {', '.join(DEFAULT_LIMITS)}")
            if not (np.isfinite(low) and np.isfinite(high) and low < high):
                raise ValueError(f"limit of {name!r} must be finite with low < high, got ({low}, {high})")

    def limit(self, name: str) -> tuple[float, float]:
        """Static constraint ``(low, high)`` of an angle in degrees, user overrides first."""
        if name in self.limits:
            low, high = self.limits[name]
            return float(low), float(high)
        try:
            lim = DEFAULT_LIMITS[name]
        except KeyError:
            raise KeyError(f"no static constraint for {name!r}; known: {', '.join(DEFAULT_LIMITS)}") from None
        return lim.low, lim.high

    def scaled(self, factor: float, palm: bool = True) -> HandModel:
        """The same hand ``factor`` times as large: every link length and finger-base position scaled.

        The angles, limits and handedness stay. With ``palm=False`` only the
        links of the fingers and the thumb grow and the finger bases stay
        where they are: the link scale that
        :class:`~glove_estimators.ThumbContactCalibrator` can fit (a uniform
        scale of the whole hand changes no contact).

        Examples
        --------
        >>> from glove_estimators import HandModel
        >>> HandModel().scaled(1.1).link_lengths["index"]
        (51.26, 29.92, 20.24)
        """
        factor = float(factor)
        if not (np.isfinite(factor) and factor > 0):
            raise ValueError(f"a hand's scale factor must be a positive number, got {factor!r}")
        links = {f: tuple(round(float(v) * factor, 10) for v in self._links(f)) for f in HAND_FINGERS}
        if not palm:
            return replace(self, link_lengths=links)
        bases = {}
        for f in HAND_FINGERS:
            position, yaw = self.finger_bases.get(f, DEFAULT_FINGER_BASES[f])
            bases[f] = (tuple(round(float(v) * factor, 10) for v in position), float(yaw))
        return replace(self, link_lengths=links, finger_bases=bases)

    def _links(self, finger):
        return np.asarray(self.link_lengths.get(finger, DEFAULT_LINK_LENGTHS[finger]), dtype=float)

    def _base(self, finger):
        position, yaw = self.finger_bases.get(finger, DEFAULT_FINGER_BASES[finger])
        return np.asarray(position, dtype=float), np.deg2rad(yaw)

    def forward_kinematics(self, angles) -> HandPose:
        """Joint and fingertip positions for N samples of joint angles.

        Parameters
        ----------
        angles : pandas.DataFrame or mapping of str to array-like
            Angles in degrees, columns named like the calibrated glove
            columns. Missing angles are taken as 0, except a missing DIJ,
            which follows its PIJ (:data:`DIJ_PER_PIJ`), as on 18-sensor gloves.

        Returns
        -------
        HandPose
        """
        angle, n = self._angles(angles)
        joints = np.empty((n, 5, 4, 3))
        joints[:, 0] = self._thumb_chain(angle)
        for k, finger in enumerate(FINGERS, start=1):
            joints[:, k] = self._finger_chain(finger, angle, n)
        if self.handedness == "left":
            joints[..., 1] *= -1.0
        return HandPose(joints)

    def thumb_tip_gap(self, angles, finger: str) -> np.ndarray:
        """The vector from the tip of ``finger`` to the thumb tip, mm, shape (n, 3): the same numbers as
        :meth:`forward_kinematics` gives, from the two chains alone (the touch solver's inner loop)."""
        angle, n = self._angles(angles)
        gap = self._thumb_chain(angle)[:, -1] - self._finger_chain(finger, angle, n)[:, -1]
        if self.handedness == "left":
            gap[:, 1] *= -1.0
        return gap

    def _angles(self, angles):
        """``angle(name)`` in radians for every frame (0 where missing; a missing DIJ follows its PIJ), and the
        number of frames."""
        columns, n = angle_columns(angles)

        def angle(name):
            if name.endswith("_dij") and name not in columns:
                return DIJ_PER_PIJ * angle(name[:-4] + "_pij")
            return np.deg2rad(np.broadcast_to(columns.get(name, 0.0), (n,)))

        return angle, n

    def _finger_chain(self, finger, angle, n):
        """The finger's MCP, PIP, DIP and tip, shape (n, 4, 3)."""
        # The palm arch curls the ulnar side of the palm: the pinky base rolls by the whole angle, the ring by half.
        if finger == "index":
            abduction, roll = angle("middle_index_abduction"), np.zeros(n)
        elif finger == "middle":
            abduction, roll = np.zeros(n), np.zeros(n)
        elif finger == "ring":
            abduction, roll = -angle("ring_middle_abduction"), angle("palm_arch") / 2
        else:
            abduction, roll = -(angle("ring_middle_abduction") + angle("pinky_ring_abduction")), angle("palm_arch")
        flex = np.cumsum(np.stack([angle(f"{finger}_mpj"), angle(f"{finger}_pij"), angle(f"{finger}_dij")], axis=1),
                         axis=1)
        base, yaw0 = self._base(finger)
        return _planar_chain(base, yaw0 + abduction, roll, flex, self._links(finger))

    def _thumb_chain(self, angle):
        base, yaw0 = self._base("thumb")
        yaw = yaw0 + angle("thumb_abduction")
        rotation = angle("thumb_rotation")
        twist = self.thumb_twist_per_rotation * rotation
        flex = np.cumsum(np.stack([np.zeros_like(yaw), angle("thumb_mpj"), angle("thumb_ij")], axis=1), axis=1)
        # Thumb frame: twist about the metacarpal, rotation tipping the metacarpal out of the palm plane
        # towards the palm (opposition), then abduction as yaw in the palm plane. The links flex about
        # the local z axis, across the palm towards the fingers.
        local = np.stack([np.cos(flex), -np.sin(flex), np.zeros_like(flex)], axis=-1)  # (n, 3, 3)
        local = _rotate_x(local, twist[:, None])
        local = _rotate_y(local, rotation[:, None])
        local = _rotate_z(local, yaw[:, None])
        lengths = self._links("thumb")
        steps = local * lengths[None, :, None]
        return base + np.concatenate([np.zeros((len(yaw), 1, 3)), np.cumsum(steps, axis=1)], axis=1)


def angle_columns(angles) -> tuple[dict, int]:
    """Each angle's values as a float array, and the number of frames, from a DataFrame or a mapping of arrays."""
    if isinstance(angles, pd.DataFrame):
        return {c: angles[c].to_numpy(dtype=float) for c in angles.columns}, len(angles)
    columns = {k: np.atleast_1d(np.asarray(v, dtype=float)) for k, v in angles.items()}
    return columns, max((len(v) for v in columns.values()), default=1)


def _rotate_x(v, a):
    c, s = np.cos(a), np.sin(a)
    return np.stack([v[..., 0], c * v[..., 1] - s * v[..., 2], s * v[..., 1] + c * v[..., 2]], axis=-1)


def _rotate_y(v, a):
    """Rotation about y that turns +x towards -z (palmwards) for a > 0."""
    c, s = np.cos(a), np.sin(a)
    return np.stack([c * v[..., 0] + s * v[..., 2], v[..., 1], -s * v[..., 0] + c * v[..., 2]], axis=-1)


def _rotate_z(v, a):
    c, s = np.cos(a), np.sin(a)
    return np.stack([c * v[..., 0] - s * v[..., 1], s * v[..., 0] + c * v[..., 1], v[..., 2]], axis=-1)


def _planar_chain(base, yaw, roll, cumulative_flex, lengths):
    """Joints of a finger whose links flex in one plane, turned by ``yaw`` about z and ``roll`` about x."""
    n = len(yaw)
    # In the finger's own plane flexion bends the links towards the palm (-z).
    local = np.stack([np.cos(cumulative_flex), np.zeros_like(cumulative_flex), -np.sin(cumulative_flex)], axis=-1)
    local = _rotate_z(local, yaw[:, None])
    local = _rotate_x(local, roll[:, None])
    steps = local * lengths[None, :, None]
    return base + np.concatenate([np.zeros((n, 1, 3)), np.cumsum(steps, axis=1)], axis=1)
