"""One body's published action label: a forward filter over ticks, then a dwell hysteresis.

Each tick the network gives the newest frame's CRF marginal ``p`` (``Prediction.scores``)
and its Viterbi path. Taken alone per tick, the newest label flickers: two windows a
frame apart see almost the same frames yet their newest frames can fall either side of
a near tie. A robot controller needs a label that changes when the person does, so:

(a) **Forward (HMM) filter over ticks.** The hidden state is the body's class; its
    per-model-frame Markov chain is the CRF's learnt transition matrix made stochastic,
    ``A[i, j] = exp(T[i, j]) / sum_k exp(T[i, k])`` (row ``i`` = from, column ``j`` =
    to). The CRF's potentials are not probabilities (they are learnt jointly with the
    emissions), but their row-normalised exponentials keep what the CRF learnt about
    which classes follow which and how sticky each is; no second model is fitted.
    Between two ticks ``n`` model frames pass (the elapsed stamp time over the frame
    period; the fractional rest is carried to the next tick so that over many ticks
    exactly the elapsed frames are applied), capped at :attr:`TransitionChain.max_steps`.
    One step is

        prior = belief @ A^n,        belief' = normalise(prior * p ** gamma)

    with a uniform prior at a body's first tick. ``gamma`` (``evidence_power``, in
    (0, 1]) tempers the evidence: successive windows share most of their frames, so
    their marginals are not independent observations and multiplying them at full
    weight would grow overconfident within a few ticks. The first tick's marginal has
    nothing before it to overlap, so it enters at full weight (``gamma`` 1): the
    belief is then the network's own marginal.

(b) **Labels.** The filtered class probabilities are summed into the probabilities of the
    labels the node publishes (``label_of_class``: the label set's grouping of the
    model's classes, :func:`~ngc_ros.data.taxonomy.label_of_classes`; the controller set
    publishes a person upright in place as one ``standing`` whether they stand still,
    wait or gesture). The tick's *candidate* is the leading label, or
    :data:`~ngc_ros.data.taxonomy.UNKNOWN` while the leading label's probability is
    below the floor (0: never). The floor depends on how many ticks the filter has
    seen: the belief sharpens as evidence accumulates (a first window's ``standing`` at
    0.6 is as often right as the tenth tick's at 0.85), so the ``n``-th tick is judged by
    ``unknown_below_first[n - 1]`` while there is one, then by ``unknown_below``; both
    are calibrated on held-out people to reject the same share of right labels at every
    tick count (:mod:`ngc_ros.evaluation.label_calibration`).

(c) **Dwell hysteresis.** The published label switches to another (``unknown`` included)
    only once that one has been the candidate at every tick for ``dwell_s`` (bag or
    capture time, from the first tick it was). A shorter spell, or the published label
    being the candidate again, does not switch. The first tick publishes its candidate
    at once, and so does a tick after ``unknown``: a label that leads above the floor is
    as sure as the floor asks, and waiting would only hold back the first label after
    a buffer reset. So a label hovering at the floor changes at most twice per dwell
    (into ``unknown`` after a dwell below it, straight out again), a label taking over
    from another waits one dwell, not two.

(d) **A sure candidate may wait less** (opt-in). A candidate whose filtered
    probability has stayed above ``sure_above`` at every tick for ``sure_dwell_s`` is
    published then, without waiting out the whole dwell (``sure_above`` 1, the default:
    never). The dwell is there for near-ties, whose leader alternates tick by tick; on
    held-out S11 people who start to walk, the filtered ``walking`` passes 0.5 within
    0.33-0.43 s and the label follows 1.40-1.50 s after the walk starts. Sure switching
    halves the delays but, on held-out people, doubles the label changes (seated people
    held ``sitting`` and ``standing`` in turn, each sure for a while), so it is off
    (``docs/runs/label_sure_switch/``). ``unknown`` is never sure.

(e) **A walk the pelvis confirms is published at once** (``travel_speed``; 0: never). A
    ``walking`` candidate whose tick sees the body's root travel at least
    ``travel_speed`` m/s in the floor plane across the observed window
    (:func:`~ngc_ros.core.pelvis_travel.floor_speed`) is published without the dwell.
    The taxonomy defines walking by that travel (the ground truth's rule), so the
    witness is physical rather than the network's confidence again; only ``walking``
    is hastened, never a seated or standing label (``docs/runs/label_travel/``). The
    travel is measured in the sensor's frame: a camera that moves (on a mobile robot)
    adds its own motion to the person's.

The state is a few numbers per body (belief, stamps, the label and its candidate); the
core keeps one filter per filling of a body's buffer, so a reset starts a fresh one
(:mod:`ngc_ros.core.body_labels`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ngc_ros.data.taxonomy import UNKNOWN, WALKING


@dataclass(frozen=True)
class LabelFilterSettings:
    """How the label is filtered (the node's ``label_*`` parameters)."""

    #: Seconds another label must be the candidate at every tick before it is published.
    dwell_s: float = 1.0
    #: The power (0, 1] each tick's newest-frame marginal is raised to before it is used.
    evidence_power: float = 0.5
    #: The candidate is ``unknown`` below this filtered probability of the leading label
    #: (0: never) ...
    unknown_below: float = 0.0
    #: ... but at a filter's ``n``-th tick below ``unknown_below_first[n - 1]``, while
    #: there is one (the floors of a young filter, whose belief has seen fewer ticks).
    unknown_below_first: tuple[float, ...] = ()
    #: A candidate whose filtered probability stays above this (1: never) for
    #: ``sure_dwell_s`` is published without waiting out ``dwell_s``.
    sure_above: float = 1.0
    #: Seconds a candidate must stay above ``sure_above`` to be published early.
    sure_dwell_s: float = 0.2
    #: A ``walking`` candidate is published without the dwell at a tick whose body
    #: travels at least this fast (m/s, floor plane, across the window; 0: never).
    travel_speed: float = 0.0

    def __post_init__(self) -> None:
        """Refuse settings the filter cannot run with, naming them."""
        problems = []
        if not (math.isfinite(self.dwell_s) and self.dwell_s >= 0):
            problems.append(f'dwell_s must be finite and >= 0 (got {self.dwell_s})')
        if not (math.isfinite(self.evidence_power) and 0 < self.evidence_power <= 1):
            problems.append(f'evidence_power must be in (0, 1] (got {self.evidence_power})')
        if not (math.isfinite(self.unknown_below) and 0 <= self.unknown_below < 1):
            problems.append(f'unknown_below must be in [0, 1) (got {self.unknown_below})')
        if not all(math.isfinite(v) and 0 <= v < 1 for v in self.unknown_below_first):
            problems.append(f'unknown_below_first must lie in [0, 1) '
                            f'(got {self.unknown_below_first})')
        if not (math.isfinite(self.sure_above) and 0 < self.sure_above <= 1):
            problems.append(f'sure_above must be in (0, 1] (got {self.sure_above})')
        if not (math.isfinite(self.sure_dwell_s) and self.sure_dwell_s >= 0):
            problems.append(f'sure_dwell_s must be finite and >= 0 (got {self.sure_dwell_s})')
        if not (math.isfinite(self.travel_speed) and self.travel_speed >= 0):
            problems.append(f'travel_speed must be finite and >= 0 (got {self.travel_speed})')
        if problems:
            raise ValueError('label filter: ' + '; '.join(problems))


class TransitionChain:
    """The CRF's transitions as a Markov chain per model frame, with its powers up to a cap."""

    def __init__(self, transitions: np.ndarray, max_steps: int) -> None:
        """``transitions``: the CRF's (from, to) potentials; ``max_steps`` >= 1 frames at most
        are applied between two ticks (beyond that the chain is near its stationary mix,
        and the cap bounds the work and the powers kept)."""
        potentials = np.asarray(transitions, dtype=np.float64)
        if potentials.ndim != 2 or potentials.shape[0] != potentials.shape[1]:
            raise ValueError(f'transitions must be a square matrix (got {potentials.shape})')
        if not np.isfinite(potentials).all():
            raise ValueError('transitions must be finite')
        if max_steps < 1:
            raise ValueError(f'max_steps must be >= 1 (got {max_steps})')
        weights = np.exp(potentials - potentials.max(axis=1, keepdims=True))
        step = weights / weights.sum(axis=1, keepdims=True)
        powers = [np.eye(len(step))]
        for _ in range(max_steps):
            powers.append(powers[-1] @ step)
        self._powers = tuple(powers)

    @property
    def max_steps(self) -> int:
        """The most frames one tick advances the chain."""
        return len(self._powers) - 1

    def power(self, steps: int) -> np.ndarray:
        """``A^min(steps, max_steps)``: the chain over that many model frames."""
        return self._powers[min(max(steps, 0), self.max_steps)]


@dataclass(frozen=True)
class FilteredLabel:
    """What one tick publishes for a body's action."""

    label: str                 # a label of the label set, or UNKNOWN
    probabilities: np.ndarray  # (C,) the filtered class probabilities
    changed: bool              # the label differs from this filter's previous one
    unknown: bool              # the label is UNKNOWN
    #: The filtered probability of the published label (of the leading one for UNKNOWN).
    label_probability: float = math.nan


class LabelFilter:
    """The forward filter and dwell hysteresis of one body over its ticks (module doc)."""

    def __init__(self, chain: TransitionChain, settings: LabelFilterSettings,
                 class_names: tuple[str, ...], frame_period_s: float,
                 label_of_class: tuple[str, ...] | None = None) -> None:
        """``label_of_class[c]``: the label class ``c`` is published as (None: its name)."""
        label_of_class = class_names if label_of_class is None else tuple(label_of_class)
        if len(label_of_class) != len(class_names):
            raise ValueError(f'{len(label_of_class)} labels for {len(class_names)} classes')
        self._chain = chain
        self._settings = settings
        self._class_count = len(class_names)
        self._labels = tuple(dict.fromkeys(label_of_class))
        self._group = np.array([self._labels.index(label) for label in label_of_class])
        self._frame_ns = int(round(frame_period_s * 1e9))
        self._dwell_ns = int(round(settings.dwell_s * 1e9))
        self._sure_dwell_ns = int(round(settings.sure_dwell_s * 1e9))
        self._belief: np.ndarray | None = None
        self._stamp_ns = 0
        #: Elapsed time not yet applied to the chain: under one frame period.
        self._carry_ns = 0
        self._label: str | None = None
        #: Ticks this filter has taken.
        self._ticks = 0
        #: The candidate other than the published label, and since when it has been.
        self._candidate: str | None = None
        self._candidate_since_ns = 0
        #: Since when the candidate has stayed above ``sure_above`` (None: it is not).
        self._sure_since_ns: int | None = None

    @property
    def settings(self) -> LabelFilterSettings:
        """The settings the filter runs under now."""
        return self._settings

    def retune(self, settings: LabelFilterSettings) -> None:
        """Go on under ``settings`` (a runtime change of the node's ``label_*``): the belief
        and the published label are kept; a dwell under way is measured against the new one."""
        self._settings = settings
        self._dwell_ns = int(round(settings.dwell_s * 1e9))
        self._sure_dwell_ns = int(round(settings.sure_dwell_s * 1e9))

    def update(self, stamp_ns: int, scores: np.ndarray,
               travel_mps: float = math.nan) -> FilteredLabel:
        """Take the newest-frame marginal ``scores`` of a tick at ``stamp_ns``, whose body
        travels ``travel_mps`` (floor plane, m/s; NaN: not known); the label.

        Stamps come in the order of the ticks; one not later than the previous advances
        the chain by no frame.
        """
        power = 1.0 if self._belief is None else self._settings.evidence_power
        evidence = np.asarray(scores, dtype=np.float64) ** power
        belief = self._prior(stamp_ns) * evidence
        belief /= belief.sum()
        self._belief, self._stamp_ns = belief, stamp_ns
        grouped = np.bincount(self._group, weights=belief, minlength=len(self._labels))
        leader = int(np.argmax(grouped))
        self._ticks += 1
        wanted = (UNKNOWN if grouped[leader] < self._floor() else self._labels[leader])
        # sure_above 1 is never: a label summed over classes can round to 1 + 2e-16.
        sure = (wanted != UNKNOWN and self._settings.sure_above < 1.0
                and grouped[leader] > self._settings.sure_above)
        travelling = (wanted == WALKING and self._settings.travel_speed > 0
                      and travel_mps >= self._settings.travel_speed)
        label = self._publish(wanted, sure, stamp_ns, travelling)
        changed = self._label is not None and label != self._label
        self._label = label
        probability = (grouped[leader] if label == UNKNOWN
                       else grouped[self._labels.index(label)])
        return FilteredLabel(label, belief, changed, label == UNKNOWN, float(probability))

    def _floor(self) -> float:
        """The floor that judges this tick (the filter's tick count is ``_ticks``)."""
        young = self._settings.unknown_below_first
        return young[self._ticks - 1] if self._ticks <= len(young) else (
            self._settings.unknown_below)

    def _publish(self, wanted: str, sure: bool, stamp_ns: int, travelling: bool) -> str:
        """The label to publish: the first tick's candidate at once, as a label out of
        ``unknown``, and a ``travelling`` walk; another label (``unknown`` included) once
        it has been the candidate for the dwell, or ``sure`` (above ``sure_above``) at
        every tick for the sure dwell."""
        if self._label in (None, UNKNOWN, wanted):
            self._candidate, self._sure_since_ns = None, None
            return wanted
        if wanted != self._candidate:
            self._candidate, self._candidate_since_ns = wanted, stamp_ns
            self._sure_since_ns = None
        if not sure:
            self._sure_since_ns = None
        elif self._sure_since_ns is None:
            self._sure_since_ns = stamp_ns
        if (travelling or stamp_ns - self._candidate_since_ns >= self._dwell_ns
                or (self._sure_since_ns is not None
                    and stamp_ns - self._sure_since_ns >= self._sure_dwell_ns)):
            self._candidate = None
            return wanted
        return self._label

    def _prior(self, stamp_ns: int) -> np.ndarray:
        """The belief carried forward to ``stamp_ns`` (uniform before the first tick)."""
        if self._belief is None:
            return np.full(self._class_count, 1.0 / self._class_count)
        self._carry_ns += max(stamp_ns - self._stamp_ns, 0)
        steps, self._carry_ns = divmod(self._carry_ns, self._frame_ns)
        return self._belief @ self._chain.power(steps)
