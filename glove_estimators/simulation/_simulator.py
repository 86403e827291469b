"""A seeded simulator of a user wearing a glove and recording the paper's calibration protocol.

The simulator is what every calibrator is judged on until real recordings
exist, so its physics is written down in one frozen place
(:class:`GlovePhysics`, registered by name in :data:`PHYSICS`) and every
parameter says what real effect it stands for. The user performs the steps
of :data:`glove_estimators.protocol.PROTOCOL` and moves only the joints a
step's instruction asks for, plus the involuntary motion a real hand has:
a tremor of every joint, the small flexion and drift of a finger asked to
stay still, the wobble of a pair's abduction around zero.

Physics versions:

``"v4"`` (the default)
    ``"v3"`` and the thumb as a real test of a thumb calibration. Each user
    has a hand of their own (:attr:`GloveSimulator.hand`): the library's
    default hand scaled by a factor drawn around 1 (5 % standard deviation),
    each link length 4 % apart on top of that, the thumb base moved by 4 mm
    and the finger bases by 2 mm per coordinate; a drawn hand whose thumb
    cannot reach every fingertip within the static limits is drawn again
    (about a third are). The thumb sensors cross-couple,
    in counts per degree (8-bit scale) added in the direction of the sensor's
    own angle: the abduction sensor reads -0.35 of the thumb rotation, the
    rotation sensor 0.3 of the thumb abduction and 0.25 of the thumb MPJ
    flexion (the thumb gains are about 1.4; see :class:`GlovePhysics`). The
    user records the protocol's ``pinch`` steps, and ``contact`` and
    ``pinch`` are solved frame by frame, after the tremor, in the user's own
    hand: the true thumb tip is on the fingertip (well within 1 mm) on every
    such frame, for the angles the session's true columns hold (a glove
    without a thumb rotation sensor gets ``true_thumb_rotation`` too). In a
    ``pinch`` the finger curls in and out twice by 25 degrees either side of
    the contact pose and the thumb's abduction and rotation roll by 15
    degrees, as far as the contact and the limits let them. A
    two-point thumb calibration leaves those contacts tens of millimetres
    open in the default hand.
``"v3"``
    ``"v2"`` and, at the end of every repetition, the held-out test motion
    ``zero_deep`` of each pair (:data:`~glove_estimators.protocol.TEST_STEPS`):
    all four fingers clench ``past_range_flex`` times as far as the user's
    fist at zero abduction, past the range the zero trajectories cover (the
    MPJ joints stop 5 degrees past their static limit).
``"v2"``
    The user follows the protocol definition: no joint moves that the
    instruction does not ask for, and the thumb and wrist steps are recorded.
``"v1"``
    The simulator before the protocol became one definition. Its sensor
    parameters are those of ``"v2"``, but its user moved the wrist, thumb
    and palm arch in steps whose instructions never ask for it (``free``,
    ``hold_still``, the thumb in ``zero_both``) and recorded no thumb or
    wrist step. Those motions left the code with the protocol's second copy,
    so ``"v1"`` now only labels numbers measured then (recordings whose
    metadata says ``"physics": "v1"``); the simulator refuses to run it.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from types import MappingProxyType

import numpy as np
import pandas as pd
from scipy.optimize import least_squares

from ..hand._layouts import FINGERS, PAIR_FINGERS, PAIR_SENSORS, PAIRS, GloveLayout, get_layout
from ..hand._model import DEFAULT_LIMITS, DIJ_PER_PIJ, HAND_FINGERS, HandModel
from ..protocol._labels import TRUE_PREFIX
from ..protocol._labels import WEDGE_MOTIONS
from ..protocol._steps import JOINTS, PROTOCOL, TEST_STEPS, ProtocolStep, ProtocolTiming, n_frames
from ._touch import solve_touch

#: Every joint angle the simulated hand has, named like the 22-sensor glove columns.
ANGLES = JOINTS


@dataclass(frozen=True)
class GlovePhysics:
    """How the simulated glove turns joint angles into counts (8-bit scale).

    Counts are given for an 8-bit glove; a 12-bit glove scales them by its
    count range. Per-donning draws vary gains and offsets; the directions come
    from the layout.

    Attributes
    ----------
    noise_counts : float
        Standard deviation of the electrical noise, before quantisation.
    flex_gain : dict
        Counts per degree by joint family; the paper's Table 1 workspaces
        (118-135 counts for 90 degrees of MPJ) give about 1.4.
    gain_variation : float
        Relative standard deviation of every gain between donnings.
    flex_abduction_coupling : float
        MPJ counts per degree of that finger's abduction: the flex sensor is
        stretched a little when the finger spreads (paper section 4.1).
    flex_neighbour_coupling : float
        MPJ counts per degree of the neighbouring fingers' mean MPJ flexion.
    abduction_gain : float
        Abduction counts per degree of spread at zero flexion.
    abduction_gain_flex_drop : float
        Fraction by which the abduction gain falls at 90 degrees of mean
        neighbour flexion: the taut sensor over bent knuckles responds less.
        This is outside (s_abd, s_left, s_right), so no calibration built on
        those three readings can be exact away from zero abduction.
    stretch_linear, stretch_quadratic, stretch_interaction : float
        The abduction sensor's stretch by its two neighbouring MPJ flexions,
        ``l*(tL+tR) + q*(tL^2+tR^2) + i*tL*tR`` counts (t in degrees).
    stretch_scale : dict
        Per pair, scales the stretch to match the paper's Table 3 spread of
        couplings (index-middle much weaker than the other two).
    stretch_asymmetry : float
        Relative standard deviation of the left/right stretch terms between donnings.
    pij_coupling : float
        Abduction counts per degree of the two neighbouring PIJ flexions:
        another input the isosurface cannot see.
    still_finger_leak : float
        Fraction of the moving finger's flexion that the finger asked to stay
        still follows anyway (paper section 4.1: "one tends to unwillingly change").
    still_finger_drift_deg : float
        Amplitude of the slow wander of a finger held still.
    abduction_wobble_deg : float
        Standard deviation of the true abduction around its nominal value
        during zero and wedge trajectories.
    tremor_deg : float
        Amplitude of the slow tremor of every joint of a hand at rest.
    rest_thumb_deg : float
        A relaxed thumb rests up to this far from the zero of each of its
        joints (drawn once per user).
    sweep_flex_drift_deg : float
        Amplitude of the flexion the straight fingers drift by while they spread.
    past_range_flex : float
        MPJ amplitude of the held-out ``zero_deep`` test trajectory relative
        to the user's fist (the zero trajectories reach 0.92-1.0 of it); 0
        records no such motion.
    pinch_steps : bool
        Whether the user records the protocol's ``pinch`` steps; the
        versions up to ``"v3"`` predate them, so their sessions stay as they were.
    hand_scale_sd : float
        Relative standard deviation of the user's overall hand size: every
        link length and finger base of the library's default hand times one
        factor drawn around 1 (:meth:`HandModel.scaled`). Hand length varies
        by about 5 % of its mean among adults of one sex (anthropometric
        surveys such as ANSUR II: men 194 +/- 10 mm, women 180 +/- 9 mm).
    link_length_sd : float
        Relative standard deviation of each of the 15 link lengths on top of
        the overall size: segment-to-hand-length ratios differ between people
        by a few percent (Buchholz, Armstrong and Goldstein 1992 report their
        spread).
    thumb_base_sd_mm, finger_base_sd_mm : float
        Standard deviation, per coordinate, of where the thumb's and each
        finger's base joint sits in the palm, after scaling (our estimates:
        the thumb's carpometacarpal joint is the least certain of them).
        All four geometry fields 0 give the library's default hand.
    thumb_abduction_per_rotation : float
        Counts (8-bit scale, per degree) that the thumb abduction sensor reads
        of the thumb rotation, counted in the direction of its own angle (a
        negative value reads as less abduction): the sensor over the thumb's
        web relaxes as the metacarpal tips towards the palm.
    thumb_rotation_per_abduction, thumb_rotation_per_mpj : float
        Counts per degree that the thumb rotation sensor reads of the thumb
        abduction and of the thumb MPJ flexion, in the direction of its own
        angle: it runs across the thenar, which both stretch. The thumb
        sensors read, with ``g`` the gains and ``d`` the directions::

            abduction = offset + d_abd * (g_abd * abd + thumb_abduction_per_rotation * rot)
            rotation  = offset + d_rot * (g_rot * rot + thumb_rotation_per_abduction * abd
                                          + thumb_rotation_per_mpj * mpj)

        A two-point line per sensor cannot undo either coupling.
    touching_contacts : bool
        Whether ``contact`` and ``pinch`` are solved, frame by frame and after
        every involuntary motion, in the user's own hand so that the thumb tip
        really touches the fingertip (within micrometres) and the angles stay
        within the static limits. A joint the glove has no sensor for is then
        set the way :meth:`HandModel.forward_kinematics` fills it in when its
        column is missing (a DIJ follows its PIJ), except the thumb rotation,
        without which no thumb reaches a fingertip: on a glove without a thumb
        rotation sensor (the 5DT 16) ``y`` holds ``true_thumb_rotation`` as
        well, so that the true columns always describe a pose that touches.
        Without it, the contact pose is solved once in the default hand and
        the rest position and a jitter are added to it, as in ``"v2"``.
    pinch_curl_deg : float
        How far the finger's MPJ and PIJ flexions curl in and stretch out
        around the contact pose during ``pinch`` (degrees either side).
    pinch_roll_deg : float
        How far the thumb's abduction and rotation roll around the contact
        pose during ``pinch`` while its tip stays on the fingertip.
    """

    noise_counts: float = 0.6
    flex_gain: dict = field(default_factory=lambda: {
        "mpj": 1.45, "pij": 1.2, "dij": 1.1, "thumb": 1.4, "palm": 1.5, "wrist": 0.9})
    gain_variation: float = 0.08
    flex_abduction_coupling: float = 0.35
    flex_neighbour_coupling: float = 0.04
    abduction_gain: float = 3.75
    abduction_gain_flex_drop: float = 0.4
    stretch_linear: float = 0.6
    stretch_quadratic: float = 0.004
    stretch_interaction: float = 0.006
    stretch_scale: dict = field(default_factory=lambda: {
        "index_middle": 0.33, "middle_ring": 0.38, "ring_pinky": 0.66})
    stretch_asymmetry: float = 0.15
    pij_coupling: float = 0.05
    still_finger_leak: float = 0.04
    still_finger_drift_deg: float = 1.5
    abduction_wobble_deg: float = 0.5
    tremor_deg: float = 0.3
    rest_thumb_deg: float = 4.0
    sweep_flex_drift_deg: float = 1.0
    past_range_flex: float = 0.0
    pinch_steps: bool = False
    hand_scale_sd: float = 0.0
    link_length_sd: float = 0.0
    thumb_base_sd_mm: float = 0.0
    finger_base_sd_mm: float = 0.0
    thumb_abduction_per_rotation: float = 0.0
    thumb_rotation_per_abduction: float = 0.0
    thumb_rotation_per_mpj: float = 0.0
    touching_contacts: bool = False
    pinch_curl_deg: float = 25.0
    pinch_roll_deg: float = 15.0


#: Named physics versions (see the module's notes). A change to what the
#: simulator does gets a new name; accuracy tests pin the name they measured.
PHYSICS = MappingProxyType({
    "v2": GlovePhysics(),
    "v3": GlovePhysics(past_range_flex=1.15),
    "v4": GlovePhysics(past_range_flex=1.15, pinch_steps=True, hand_scale_sd=0.05, link_length_sd=0.04,
                       thumb_base_sd_mm=4.0, finger_base_sd_mm=2.0, thumb_abduction_per_rotation=-0.35,
                       thumb_rotation_per_abduction=0.3, thumb_rotation_per_mpj=0.25, touching_contacts=True,
                       pinch_curl_deg=25.0, pinch_roll_deg=15.0),
})
#: The default physics version.
DEFAULT_PHYSICS = "v4"
_RETIRED_PHYSICS = {
    "v1": "its user moved the wrist, thumb and palm arch where the protocol's instructions do not ask for it, "
          "and no code reproduces those motions any more",
}


def _physics(physics) -> tuple[GlovePhysics, str]:
    if isinstance(physics, GlovePhysics):
        return physics, "custom"
    if physics in _RETIRED_PHYSICS:
        raise ValueError(f"simulator physics {physics!r} is retired: {_RETIRED_PHYSICS[physics]}; it only labels "
                         f"numbers measured then. Use one of {', '.join(map(repr, PHYSICS))}")
    if physics not in PHYSICS:
        raise ValueError(f"unknown simulator physics {physics!r}; use one of {', '.join(map(repr, PHYSICS))} "
                         f"or a GlovePhysics")
    return PHYSICS[physics], physics


class GloveSimulator:
    """One simulated user wearing one simulated glove (one donning).

    Parameters
    ----------
    layout : str or GloveLayout
    handedness : {"right", "left"}
    seed : int
        Seeds the user, the donning and every recording, so that the same
        arguments always give the same samples.
    physics : str or GlovePhysics
        A name of :data:`PHYSICS` (``"v4"``, the default) or a custom
        :class:`GlovePhysics`.
    sample_rate_hz : float

    Attributes
    ----------
    hand : HandModel
        The user's own hand geometry, which the contacts are solved in: under
        ``"v4"`` it differs from the library's default :class:`HandModel` in
        its link lengths and finger bases; under ``"v2"`` and ``"v3"`` it is
        the default model.

    Examples
    --------
    >>> from glove_estimators.simulation import GloveSimulator
    >>> sim = GloveSimulator("cyberglove_18", seed=1)
    >>> X, y = sim.record_session(n_repetitions=1)
    >>> X.shape[1], sorted(set(y["motion"]))[:3]
    (18, ['abduct_sweep', 'contact', 'fist'])
    >>> bool(X.min().min() >= 1 and X.max().max() <= 254)
    True

    The user's own hand is not the library's default one (under ``"v4"``):

    >>> from glove_estimators import HandModel
    >>> sim.hand == HandModel(), GloveSimulator(seed=1, physics="v3").hand == HandModel()
    (False, True)
    """

    def __init__(self, layout="cyberglove_22", handedness="right", seed=0, physics=DEFAULT_PHYSICS,
                 sample_rate_hz=100.0):
        self.layout: GloveLayout = get_layout(layout, handedness)
        self.physics, self.physics_name = _physics(physics)
        self.seed = int(seed)
        self.sample_rate_hz = float(sample_rate_hz)
        # The user's own hand, from a stream of its own so that the other draws do not depend on it.
        self.hand: HandModel = _draw_hand(np.random.default_rng([self.seed, 3]), handedness, self.physics)
        rng = np.random.default_rng([self.seed, 0])
        self.user = _draw_user(rng, self.physics)
        self.donning = _draw_donning(rng, self.layout, self.physics)

    @property
    def true_columns(self) -> tuple[str, ...]:
        """The joints whose true angles a session writes (``true_<joint>``): the glove's sensors, and under
        touching contacts the thumb rotation too when the glove has no sensor for it."""
        extra = ("thumb_rotation",) if self.physics.touching_contacts and "thumb_rotation" not in self.layout else ()
        return self.layout.names + extra

    # -- the sensor model -------------------------------------------------

    @property
    def count_scale(self) -> float:
        """Counts of this glove per 8-bit count."""
        return self.layout.count_scale

    def noise_free_counts(self, angles: dict[str, np.ndarray]) -> pd.DataFrame:
        """Sensor readings without noise, quantisation or clipping, for true angles in degrees."""
        p, d = self.physics, self.donning
        out = {}
        for sensor in self.layout.sensors:
            name = sensor.name
            if sensor.neighbours is None:
                value = d["offset"][name] + sensor.direction * d["gain"][name] * angles[name]
                if name.endswith("_mpj") and name.split("_")[0] in FINGERS:
                    finger = name.split("_")[0]
                    coupling = (p.flex_abduction_coupling * np.abs(_finger_abduction(angles, finger))
                                + p.flex_neighbour_coupling * _neighbour_flexion(angles, finger))
                    value = value + sensor.direction * coupling
                elif sensor.kind == "thumb":
                    value = value + sensor.direction * self._thumb_coupling(name, angles)
            else:
                value = d["offset"][name] + sensor.direction * self._abduction_response(sensor.pair, angles)
            out[name] = value * self.count_scale
        return pd.DataFrame(out)

    def _thumb_coupling(self, name, angles):
        """Counts (8-bit scale, before the direction) that a thumb sensor reads of the thumb's other joints."""
        p = self.physics
        terms = {"thumb_abduction": ((p.thumb_abduction_per_rotation, "thumb_rotation"),),
                 "thumb_rotation": ((p.thumb_rotation_per_abduction, "thumb_abduction"),
                                    (p.thumb_rotation_per_mpj, "thumb_mpj"))}.get(name, ())
        return sum((c * angles[joint] for c, joint in terms if c), 0.0)

    def _abduction_response(self, pair, angles):
        """Counts (8-bit scale, before the direction) that spread and stretch add to the flat reading."""
        p, d = self.physics, self.donning
        left, right = PAIR_FINGERS[pair]
        t_left, t_right = angles[f"{left}_mpj"], angles[f"{right}_mpj"]
        gain = d["abduction_gain"][pair] * (1.0 - p.abduction_gain_flex_drop * (t_left + t_right) / 180.0)
        spread = gain * angles[PAIR_SENSORS[pair]]
        pij = p.pij_coupling * (angles[f"{left}_pij"] + angles[f"{right}_pij"])
        return spread + self._stretch(pair, t_left, t_right) + pij

    def _stretch(self, pair, t_left, t_right):
        p, (a_left, a_right) = self.physics, self.donning["asymmetry"][pair]
        scale = p.stretch_scale[pair]
        return scale * (p.stretch_linear * (a_left * t_left + a_right * t_right)
                        + p.stretch_quadratic * (a_left * t_left ** 2 + a_right * t_right ** 2)
                        + p.stretch_interaction * t_left * t_right)

    def true_zero_abduction_reading(self, pair: str, s_left, s_right) -> np.ndarray:
        """The oracle S0: the abduction reading at zero abduction for the given MPJ readings.

        It inverts the two flex readings through their true gains and offsets
        (ignoring their small couplings) and leaves out the PIJ term, which
        no function of (s_left, s_right) can know.
        """
        sensor = self.layout[PAIR_SENSORS[pair]]
        thetas = []
        for name, s in zip(sensor.neighbours, (s_left, s_right), strict=True):
            flex = self.layout[name]
            raw = np.asarray(s, dtype=float) / self.count_scale
            thetas.append((raw - self.donning["offset"][name]) / (flex.direction * self.donning["gain"][name]))
        reading = self.donning["offset"][sensor.name] + sensor.direction * self._stretch(pair, *thetas)
        return reading * self.count_scale

    def true_abduction_gain(self, pair: str) -> float:
        """Degrees per count of the pair's abduction sensor at zero flexion (the gain of Eq. 2)."""
        sensor = self.layout[PAIR_SENSORS[pair]]
        return -sensor.direction / (self.donning["abduction_gain"][pair] * self.count_scale)

    def sense(self, angles: dict[str, np.ndarray], rng: np.random.Generator) -> pd.DataFrame:
        """Noisy, quantised, clipped counts for true angles."""
        clean = self.noise_free_counts(angles)
        noisy = clean + rng.normal(0.0, self.physics.noise_counts * self.count_scale, clean.shape)
        low, high = self.layout.count_range
        return noisy.round().clip(low, high).astype(float)

    # -- the protocol -----------------------------------------------------

    def record_session(self, n_repetitions=5, wedge_angles=(25.0,), timing=ProtocolTiming(), include=None, still=(),
                       wedge_deg=None):
        """Record the calibration protocol ``n_repetitions`` times.

        Each repetition performs every step of
        :data:`~glove_estimators.protocol.PROTOCOL` in its order: the
        postures (``flat``, ``fist``, ``spread``, the thumb and wrist steps),
        for every pair ``zero_left``/``zero_both``/``zero_right`` and the same
        three with a wedge, once per angle of ``wedge_angles`` (in that order,
        each labelled with its angle), then ``abduct_sweep``, ``hold_still``,
        ``contact`` and (from physics ``"v4"``) ``pinch`` for each finger and
        ``free`` movement; from physics ``"v3"`` the test motion ``zero_deep``
        of each pair closes it.

        Parameters
        ----------
        n_repetitions : int
            At least 5 by default, so that 5-fold cross-validation over
            repetitions works.
        wedge_angles : sequence of float, default=(25.0,)
            The wedges' angles in degrees, distinct and positive.
        timing : ProtocolTiming
        include : sequence of str, optional
            Record only these motions.
        still : sequence of str, default=()
            Joints that stay at their rest angle through the whole session,
            whatever a step asks (a user who never moves them, or a glove
            whose sensor does not follow them): their sensors read the rest
            position plus noise.
        wedge_deg : float, optional
            The single-angle spelling kept from before ``wedge_angles``:
            ``wedge_deg=w`` is ``wedge_angles=(w,)``.

        Returns
        -------
        X : pandas.DataFrame
            Raw counts, one column per sensor in layout order, indexed by time
            in seconds; metadata in ``X.attrs``.
        y : pandas.DataFrame
            Labels (:doc:`/recordings`), with ``true_<sensor>`` columns.
        """
        unknown = sorted(set(still) - set(ANGLES))
        if unknown:
            raise ValueError(f"still= names {', '.join(map(repr, unknown))}, which the hand has no joint of; "
                             f"its joints are {', '.join(ANGLES)}")
        angles = _wedge_angles(wedge_angles, wedge_deg)
        builder = _Recorder(self, timing, angles, tuple(still))
        steps = PROTOCOL + (TEST_STEPS if self.physics.past_range_flex > 0 else ())
        if not self.physics.pinch_steps:
            steps = tuple(step for step in steps if step.motion != "pinch")
        for rep in range(n_repetitions):
            rng = np.random.default_rng([self.seed, 1, rep])
            for step in steps:
                if include is None or step.motion in include:
                    for wedge in angles if step.motion in WEDGE_MOTIONS else angles[:1]:
                        builder.record(step, rep, rng, wedge)
        return builder.finish()


def simulate_session(layout="cyberglove_22", handedness="right", seed=0, n_repetitions=5, wedge_angles=(25.0,),
                     physics=DEFAULT_PHYSICS, sample_rate_hz=100.0, still=(), wedge_deg=None):
    """Simulate a whole calibration session: ``GloveSimulator(...).record_session(...)``.

    ``wedge_angles`` lists the wedges the user holds, each pair's three wedge
    trajectories recorded once per angle, labelled with that angle;
    ``wedge_deg=w`` (the older, single-angle spelling) means
    ``wedge_angles=(w,)`` and cannot be given with it.

    ``still`` names joints that never move (see
    :meth:`GloveSimulator.record_session`), e.g. ``("wrist_pitch",
    "wrist_yaw")`` for a user who keeps the wrist on the table.

    Examples
    --------
    >>> from glove_estimators import simulate_session
    >>> X, y = simulate_session("cyberglove_22", seed=3, n_repetitions=1)
    >>> list(X.columns[:3])
    ['thumb_rotation', 'thumb_mpj', 'thumb_ij']
    >>> X.attrs["layout"], X.attrs["handedness"]
    ('cyberglove_22', 'right')
    """
    sim = GloveSimulator(layout, handedness, seed, physics, sample_rate_hz)
    return sim.record_session(n_repetitions=n_repetitions, wedge_angles=wedge_angles, still=still,
                              wedge_deg=wedge_deg)


def _wedge_angles(wedge_angles, wedge_deg) -> tuple[float, ...]:
    """The wedge angles to record, from ``wedge_angles`` or the single-angle alias ``wedge_deg``."""
    if wedge_deg is not None:
        if tuple(wedge_angles) != (25.0,):
            raise ValueError(f"give the wedges either as wedge_angles={tuple(wedge_angles)!r} or as "
                             f"wedge_deg={wedge_deg!r} (its single-angle alias), not both")
        wedge_angles = (wedge_deg,)
    angles = tuple(float(a) for a in np.atleast_1d(wedge_angles))
    if not angles or not all(np.isfinite(a) and a > 0 for a in angles) or len(set(angles)) != len(angles):
        raise ValueError(f"wedge_angles must be distinct positive angles in degrees, got {wedge_angles!r}")
    return angles


# -- users and donnings ---------------------------------------------------

def _draw_user(rng, physics):
    """The user's own hand: how far they really flex in a fist, spread, and reach with thumb and wrist."""
    fist = {}
    for f in FINGERS:
        fist[f"{f}_mpj"] = rng.normal(86.0, 3.0)
        fist[f"{f}_pij"] = rng.normal(96.0, 3.0)
        fist[f"{f}_dij"] = rng.normal(68.0, 4.0)
    fist.update(thumb_mpj=rng.normal(44.0, 3.0), thumb_ij=rng.normal(70.0, 4.0), thumb_rotation=rng.normal(35.0, 4.0),
                thumb_abduction=rng.normal(15.0, 3.0), palm_arch=rng.normal(24.0, 3.0))
    spread = {"middle_index_abduction": rng.normal(28.0, 2.0), "ring_middle_abduction": rng.normal(19.0, 1.5),
              "pinky_ring_abduction": rng.normal(27.0, 2.0)}
    # How far this user's thumb and wrist go in the thumb and wrist steps (the static limits are 70, 60, 80, 20).
    reach = {"thumb_abduction": rng.normal(60.0, 4.0), "thumb_rotation": rng.normal(52.0, 4.0),
             "wrist_pitch": rng.normal(72.0, 5.0), "wrist_yaw": rng.normal(17.0, 2.0)}
    rest = {a: 0.0 for a in ANGLES}
    rest.update({a: rng.uniform(0.0, physics.rest_thumb_deg)
                 for a in ("thumb_rotation", "thumb_abduction", "thumb_mpj", "thumb_ij")})
    return {"fist": fist, "spread": spread, "reach": reach, "rest": rest}


def _draw_hand(rng, handedness, physics) -> HandModel:
    """The user's own hand geometry: the default hand scaled, each link and base a little different.

    A hand whose thumb cannot touch every fingertip within the static limits (with a few degrees to
    spare) could not record the protocol; such a draw is replaced by the next one of the same stream.
    """
    if not (physics.hand_scale_sd or physics.link_length_sd or physics.thumb_base_sd_mm or physics.finger_base_sd_mm):
        return HandModel(handedness=handedness)
    for _ in range(50):
        hand = _draw_one_hand(rng, handedness, physics)
        if _can_touch(hand):
            return hand
    raise RuntimeError("no hand drawn by this physics can touch every fingertip with its thumb; "
                       "lower its geometry spreads (hand_scale_sd, link_length_sd, thumb_base_sd_mm)")


def _can_touch(hand, spare_deg=3.0) -> bool:
    """Whether the thumb tip reaches every fingertip with each joint ``spare_deg`` short of its upper limit."""
    for finger in FINGERS:
        names = list(_TOUCH_JOINTS) + [f"{finger}_mpj", f"{finger}_pij"] + (["palm_arch"] if finger in ("ring", "pinky")
                                                                            else [])
        bounds = np.array([(DEFAULT_LIMITS[a].low, DEFAULT_LIMITS[a].high - spare_deg) for a in names])
        _, gap = solve_touch(hand, {}, finger, names, bounds.mean(axis=1)[None], np.ones(len(names)), bounds,
                             iterations=200)
        if gap[0] > _TOUCH_MM:
            return False
    return True


def _draw_one_hand(rng, handedness, physics) -> HandModel:
    scaled = HandModel(handedness=handedness).scaled(1.0 + physics.hand_scale_sd * rng.standard_normal())
    links, bases = {}, {}
    for finger in HAND_FINGERS:
        factors = 1.0 + physics.link_length_sd * rng.standard_normal(3)
        links[finger] = tuple(round(float(v), 2) for v in np.asarray(scaled.link_lengths[finger]) * factors)
        position, yaw = scaled.finger_bases[finger]
        sd = physics.thumb_base_sd_mm if finger == "thumb" else physics.finger_base_sd_mm
        moved = np.asarray(position) + sd * rng.standard_normal(3)
        bases[finger] = (tuple(round(float(v), 2) for v in moved), yaw)
    return replace(scaled, link_lengths=links, finger_bases=bases)


def _draw_donning(rng, layout, physics):
    """Gains, offsets and asymmetries of this donning of the glove, in 8-bit counts."""
    gain, offset = {}, {}
    for sensor in layout.sensors:
        name = sensor.name
        if sensor.neighbours is not None:
            # The flat reading sits high, leaving room for spread and stretch to pull it down.
            offset[name] = 254.0 - rng.uniform(10.0, 28.0) if sensor.direction < 0 else rng.uniform(10.0, 28.0)
            continue
        family = name.rsplit("_", 1)[-1] if sensor.kind == "flex" else sensor.kind
        g = physics.flex_gain[family] * (1.0 + physics.gain_variation * rng.standard_normal())
        low, high = DEFAULT_LIMITS[name].low, DEFAULT_LIMITS[name].high
        span = g * (high - low)
        lowest = rng.uniform(12.0, max(12.0, 242.0 - span))
        # Place the count of the lower joint limit so that the whole range stays in 1..254.
        offset[name] = (lowest - g * low) if sensor.direction > 0 else (lowest + span + g * low)
        gain[name] = g
    abduction_gain = {pair: physics.abduction_gain * (1.0 + physics.gain_variation * rng.standard_normal())
                      for pair in PAIRS}
    asymmetry = {pair: tuple(1.0 + physics.stretch_asymmetry * rng.standard_normal(2)) for pair in PAIRS}
    return {"gain": gain, "offset": offset, "abduction_gain": abduction_gain, "asymmetry": asymmetry}


def _finger_abduction(angles, finger):
    spread_im, spread_mr, spread_rp = (angles[s] for s in PAIR_SENSORS.values())
    return {"index": spread_im, "middle": (spread_im + spread_mr) / 2, "ring": spread_mr, "pinky": spread_rp}[finger]


def _neighbour_flexion(angles, finger):
    k = FINGERS.index(finger)
    neighbours = [FINGERS[j] for j in (k - 1, k + 1) if 0 <= j < len(FINGERS)]
    return np.mean([angles[f"{f}_mpj"] for f in neighbours], axis=0)


# -- motions ---------------------------------------------------------------

#: The thumb's joints a touching contact solves, with the finger's MPJ and PIJ (and the palm arch for ring and pinky).
_TOUCH_JOINTS = ("thumb_rotation", "thumb_abduction", "thumb_mpj", "thumb_ij")
#: The pose a user's contact starts from before it is made to touch (degrees; a small jitter per repetition).
_NATURAL_CONTACT = {"thumb_rotation": 45.0, "thumb_abduction": 10.0, "thumb_mpj": 35.0, "thumb_ij": 45.0,
                    **{f"{f}_mpj": 45.0 for f in FINGERS}, **{f"{f}_pij": 55.0 for f in FINGERS}, "palm_arch": 20.0}
#: A contact frame whose thumb tip is further than this (mm) from the fingertip is solved again with less motion.
_TOUCH_MM = 0.01
#: How firmly each joint keeps to the motion while the contact is made: the thumb's flexions give way most.
_TOUCH_WEIGHTS = {"thumb_mpj": 0.2, "thumb_ij": 0.2, **{f"{f}_pij": 0.5 for f in FINGERS}}


def _bumps(n, cycles):
    """0 → 1 → 0, ``cycles`` times, smoothly (a raised cosine)."""
    t = np.linspace(0.0, 1.0, n)
    return 0.5 * (1.0 - np.cos(2.0 * np.pi * cycles * t))


def _smooth_noise(rng, n, rate, amplitude, bandwidth_hz=0.5):
    """Band-limited wander: a few random sinusoids below ``bandwidth_hz``."""
    t = np.arange(n) / rate
    freqs = rng.uniform(0.05, bandwidth_hz, 3)
    phases = rng.uniform(0, 2 * np.pi, 3)
    return amplitude * np.sin(2 * np.pi * freqs[:, None] * t + phases[:, None]).sum(axis=0) / np.sqrt(1.5)


class _Recorder:
    """Accumulates labelled segments of true angles, then senses them all at once."""

    def __init__(self, sim: GloveSimulator, timing: ProtocolTiming, wedge_angles: tuple[float, ...],
                 still: tuple[str, ...] = ()):
        self.sim, self.timing, self.wedge_angles, self.still = sim, timing, wedge_angles, still
        self.wedge = wedge_angles[0]
        self.segments, self.labels, self.nominals = [], [], []
        self.sense_rng = np.random.default_rng([sim.seed, 2])

    def rest(self, n, rng):
        """The user's relaxed hand, with the small tremor a real hand has."""
        rate, tremor = self.sim.sample_rate_hz, self.sim.physics.tremor_deg
        return {a: self.sim.user["rest"][a] + _smooth_noise(rng, n, rate, tremor) for a in ANGLES}

    def record(self, step: ProtocolStep, rep, rng, wedge):
        self.wedge = float(wedge)
        n = n_frames(step.seconds(self.timing), self.sim.sample_rate_hz)
        rest = self.rest(n, rng)
        angles = dict(rest)
        _MOTIONS[step.motion](self, step, angles, n, rng)
        # Only what the step asks moves; a joint held still keeps its involuntary motion.
        for a in ANGLES:
            if a in self.still:
                angles[a] = np.full(n, self.sim.user["rest"][a])
            elif a not in step.moves and a not in step.still:
                angles[a] = rest[a]
        self._clip_to_limits(angles)
        spread = {s: float(np.round(v)) for s, v in self.sim.user["spread"].items()}  # measured to the degree
        self.segments.append(angles)
        self.labels.append((step.motion, step.pair, step.finger, rep, n))
        self.nominals.append(step.nominal_angles(self.wedge, spread))

    # -- the motions, each changing only the joints its step moves or holds still --

    def _posture(self, step, angles, n, rng):
        """Held postures: the user's own fist, spread, or reach of the thumb or wrist."""
        user = self.sim.user
        target = {"fist": user["fist"], "spread": user["spread"]}.get(step.motion, user["reach"])
        for a in step.moves:
            angles[a] = angles[a] + target[a]

    def _trajectory(self, step, angles, n, rng):
        """A zero or wedge trajectory of one pair (the paper's section 4.2)."""
        p, user, rate = self.sim.physics, self.sim.user, self.sim.sample_rate_hz
        kind, side = step.motion.split("_")
        abduction = 0.0 if kind == "zero" else self.wedge
        amplitude = 1.0 if kind == "zero" else 0.8  # a wedge between the fingers stops a full clench
        if side == "deep":  # the test motion: all four fingers, further than the fist
            side, amplitude = "both", p.past_range_flex
        profile = _bumps(n, self.timing.cycles) * amplitude * rng.uniform(0.92, 1.0)
        left, right = PAIR_FINGERS[step.pair]
        moving = {"left": [left], "right": [right], "both": list(FINGERS)}[side]
        for f in moving:
            mpj = user["fist"][f"{f}_mpj"] * profile
            angles[f"{f}_mpj"] = angles[f"{f}_mpj"] + mpj
            # Along a table edge the finger stays nearly straight; in a fist it curls.
            angles[f"{f}_pij"] = angles[f"{f}_pij"] + mpj * (1.1 if side == "both" else 0.3)
            angles[f"{f}_dij"] = angles[f"{f}_dij"] + DIJ_PER_PIJ * mpj * (1.1 if side == "both" else 0.3)
        if side != "both":
            still = right if side == "left" else left
            leak = p.still_finger_leak * angles[f"{moving[0]}_mpj"]
            drift = np.abs(_smooth_noise(rng, n, rate, p.still_finger_drift_deg))
            angles[f"{still}_mpj"] = angles[f"{still}_mpj"] + leak + drift
        sensor = PAIR_SENSORS[step.pair]
        angles[sensor] = angles[sensor] + abduction + rng.normal(0.0, p.abduction_wobble_deg) \
            + _smooth_noise(rng, n, rate, p.abduction_wobble_deg / 2)

    def _abduct_sweep(self, step, angles, n, rng):
        p, rate = self.sim.physics, self.sim.sample_rate_hz
        profile = _bumps(n, self.timing.cycles)
        for a, v in self.sim.user["spread"].items():
            angles[a] = angles[a] + v * profile
        for f in FINGERS:
            angles[f"{f}_mpj"] = angles[f"{f}_mpj"] + np.abs(_smooth_noise(rng, n, rate, p.sweep_flex_drift_deg))

    def _hold_still(self, step, angles, n, rng):
        p, finger = self.sim.physics, step.finger
        free = self._free_angles(n, rng)
        for a in step.moves:
            angles[a] = free[a]
        held = f"{finger}_mpj"
        angles[held] = np.abs(_smooth_noise(rng, n, self.sim.sample_rate_hz, p.still_finger_drift_deg))
        angles[held] = angles[held] + p.still_finger_leak * _neighbour_flexion(angles, finger)

    def _contact(self, step, angles, n, rng):
        if self.sim.physics.touching_contacts:
            self._touch(step.finger, angles, n, rng, pinch=False)
            return
        pose = self._contact_pose(step.finger, rng)
        pose[f"{step.finger}_dij"] = DIJ_PER_PIJ * pose[f"{step.finger}_pij"]  # as the contact solver assumed
        for a, v in pose.items():
            angles[a] = angles[a] + v

    def _free(self, step, angles, n, rng):
        free = self._free_angles(n, rng)
        for a in step.moves:
            angles[a] = free[a]

    def _free_angles(self, n, rng):
        angles = {}
        for a in ANGLES:
            low, high = DEFAULT_LIMITS[a].low, DEFAULT_LIMITS[a].high
            wander = np.tanh(_smooth_noise(rng, n, self.sim.sample_rate_hz, 1.2, bandwidth_hz=0.4))
            angles[a] = low + (high - low) * 0.5 * (1.0 + wander)
        # Flexed fingers cannot spread far: the collateral ligaments tighten.
        for pair, sensor in PAIR_SENSORS.items():
            left, right = PAIR_FINGERS[pair]
            angles[sensor] *= 1.0 - 0.7 * (angles[f"{left}_mpj"] + angles[f"{right}_mpj"]) / 180.0
        return angles

    def _contact_pose(self, finger, rng):
        """Thumb and finger angles that bring the thumb tip onto the fingertip."""
        names = ["thumb_rotation", "thumb_abduction", "thumb_mpj", "thumb_ij", f"{finger}_mpj", f"{finger}_pij",
                 "palm_arch"]
        bounds = np.array([(DEFAULT_LIMITS[a].low, DEFAULT_LIMITS[a].high) for a in names])
        start = bounds.mean(axis=1)

        def gap(x):
            angles = dict(zip(names, x[:, None], strict=True))
            tips = self.sim.hand.forward_kinematics(angles).fingertips[0]
            miss = tips[0] - tips[1 + FINGERS.index(finger)]
            return np.concatenate([miss, 0.05 * (x - start)])  # prefer a natural, mid-range pose

        fit = least_squares(gap, start, bounds=(bounds[:, 0], bounds[:, 1]))
        jitter = rng.normal(0.0, 1.0, len(names))
        return dict(zip(names, np.clip(fit.x + jitter, bounds[:, 0], bounds[:, 1]), strict=True))

    def _pinch(self, step, angles, n, rng):
        self._touch(step.finger, angles, n, rng, pinch=True)

    def _touch(self, finger, angles, n, rng, pinch):
        """Thumb tip on the fingertip in every frame, in the user's own hand, solved after the tremor.

        The user first finds a contact pose near a natural one of their own;
        a ``pinch`` then curls the finger in and out around it while the
        thumb rolls. Those motions and the tremor make the pose each frame
        would take; the solve moves it, mostly through the thumb, onto the
        nearest pose in the static limits that touches.
        """
        p, layout, still = self.sim.physics, self.sim.layout, self.still
        user_rest = self.sim.user["rest"]
        for a in still:
            angles[a] = np.full(n, user_rest[a])
        names = [a for a in _TOUCH_JOINTS + (f"{finger}_mpj", f"{finger}_pij") if a not in still]
        if finger in ("ring", "pinky") and "palm_arch" not in still:
            names.append("palm_arch")  # the arch rolls only the ring and pinky bases
        bounds = np.array([(DEFAULT_LIMITS[a].low, DEFAULT_LIMITS[a].high) for a in names])
        dij, pij = f"{finger}_dij", f"{finger}_pij"
        # On a glove without the DIJ sensor, the DIJ is what the hand model assumes when it is missing.
        dij_offset = angles[dij] - user_rest[dij] if dij in layout else np.zeros(n)
        low, high = DEFAULT_LIMITS[dij].low, DEFAULT_LIMITS[dij].high

        def dij_follows(offset):
            def follow(frame):
                if dij not in still:
                    copies = len(frame[pij]) // len(offset)
                    frame[dij] = np.clip(DIJ_PER_PIJ * frame[pij] + np.tile(offset, copies), low, high)
            return follow

        context = {a: v for a, v in angles.items() if a not in names}
        preferred = np.array([_NATURAL_CONTACT[a] for a in names]) + rng.normal(0.0, 4.0, len(names))
        pose, gap = solve_touch(self.sim.hand, {a: v[:1] for a, v in context.items()}, finger, names,
                                preferred[None], np.ones(len(names)), bounds, follow=dij_follows(dij_offset[:1]),
                                iterations=100)
        if gap[0] > _TOUCH_MM:  # no touching pose near the preferred one: start from a pose of the limits' middle
            pose, gap = solve_touch(self.sim.hand, {a: v[:1] for a, v in context.items()}, finger, names,
                                    bounds.mean(axis=1)[None], np.ones(len(names)), bounds,
                                    follow=dij_follows(dij_offset[:1]), iterations=200)
        tremor = np.stack([angles[a] - user_rest[a] for a in names], axis=1)
        desired = pose + tremor
        weights = np.array([_TOUCH_WEIGHTS.get(a, 1.0) for a in names])
        if pinch:
            t = np.linspace(0.0, 1.0, n)
            curl = p.pinch_curl_deg * (2.0 * _bumps(n, self.timing.cycles) - 1.0)
            phase = rng.uniform(0.0, 2.0 * np.pi)
            roll = {"thumb_abduction": np.sin(2.0 * np.pi * 1.5 * t + phase),
                    "thumb_rotation": np.cos(2.0 * np.pi * 1.5 * t + phase)}
            for j, a in enumerate(names):
                if a in (f"{finger}_mpj", pij):
                    desired[:, j] += curl
                elif a in roll:
                    desired[:, j] += p.pinch_roll_deg * roll[a]
        solved, gap = solve_touch(self.sim.hand, context, finger, names, desired, weights, bounds,
                                  start=np.repeat(pose, n, axis=0), follow=dij_follows(dij_offset), iterations=80)
        for _ in range(8):
            # A frame the solve could not bring to touch asks for half as much motion, until it touches.
            missed = gap > _TOUCH_MM
            if not missed.any():
                break
            desired[missed] = pose + 0.5 * (desired[missed] - pose)
            solved[missed], gap[missed] = solve_touch(
                self.sim.hand, {a: v[missed] for a, v in context.items()}, finger, names, desired[missed],
                weights, bounds, start=np.repeat(pose, missed.sum(), axis=0),
                follow=dij_follows(dij_offset[missed]), iterations=80)
        for j, a in enumerate(names):
            angles[a] = solved[:, j]
        dij_follows(dij_offset)(angles)

    @staticmethod
    def _clip_to_limits(angles):
        for a in ANGLES:
            lim = DEFAULT_LIMITS[a]
            if a in PAIR_SENSORS.values():
                # Abductions may cross zero a little (adduction); a wedge may force a pair wider than
                # its static limit, which is a protocol default, not anatomy.
                angles[a] = np.maximum(angles[a], lim.low - 3.0)
            else:
                angles[a] = np.clip(angles[a], lim.low, lim.high + 5.0)

    def finish(self):
        sim = self.sim
        truth = {a: np.concatenate([s[a] for s in self.segments]) for a in ANGLES}
        X = sim.sense(truth, self.sense_rng)
        n_total = len(X)
        time_s = np.arange(n_total) / sim.sample_rate_hz
        X.index = pd.Index(time_s, name="time_s")
        X = X[list(sim.layout.names)]
        rows = np.repeat(np.arange(len(self.labels)), [lab[4] for lab in self.labels])
        y = pd.DataFrame({
            "motion": [self.labels[i][0] for i in rows],
            "pair": [self.labels[i][1] for i in rows],
            "finger": [self.labels[i][2] for i in rows],
            "repetition": np.array([self.labels[i][3] for i in rows], dtype=np.int64),
        }, index=X.index)
        nominal_cols = {}
        for name in sim.layout.names:
            column = np.full(n_total, np.nan)
            start = 0
            for (_, _, _, _, n), nominal in zip(self.labels, self.nominals, strict=True):
                if name in nominal:
                    column[start:start + n] = nominal[name]
                start += n
            nominal_cols[name] = column
        y = pd.concat([y, pd.DataFrame(nominal_cols, index=X.index),
                       pd.DataFrame({TRUE_PREFIX + a: truth[a] for a in sim.true_columns}, index=X.index)], axis=1)
        metadata = {
            "layout": sim.layout.name, "glove_model": sim.layout.model, "handedness": sim.layout.handedness,
            "sample_rate_hz": sim.sample_rate_hz, "source": "simulator",
            "simulator": {"physics": sim.physics_name, "seed": sim.seed, "wedge_deg": self.wedge_angles[0],
                          **({"wedge_angles": list(self.wedge_angles)} if len(self.wedge_angles) > 1 else {})},
        }
        X.attrs.update(metadata)
        y.attrs.update(metadata)
        return X, y


#: How the simulated user performs each motion of the protocol.
_MOTIONS = {
    "flat": lambda *args: None, "fist": _Recorder._posture, "spread": _Recorder._posture,
    "thumb_out": _Recorder._posture, "thumb_across": _Recorder._posture, "wrist_down": _Recorder._posture,
    "wrist_sideways": _Recorder._posture,
    **{f"{kind}_{side}": _Recorder._trajectory for kind in ("zero", "wedge") for side in ("left", "both", "right")},
    "zero_deep": _Recorder._trajectory,
    "abduct_sweep": _Recorder._abduct_sweep, "hold_still": _Recorder._hold_still, "contact": _Recorder._contact,
    "pinch": _Recorder._pinch, "free": _Recorder._free,
}
