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
    weight would grow overconfident within a few ticks.

(b) **Dwell hysteresis.** The published class switches to another only once that class
    has been the filtered argmax at every tick for ``dwell_s`` (bag or capture time, from
    the first tick it led). A shorter lead, or the published class leading again, does
    not switch. The first tick publishes its argmax at once.

(c) **Unknown.** The label to publish is :data:`~ngc_ros.data.taxonomy.UNKNOWN` while the
    filtered probability of the held class is below ``unknown_below`` (0: never); the
    class itself stays held. Going to or from ``unknown`` takes the same dwell: the
    published label follows only once the held class has been below (or above) the
    floor at every tick for ``dwell_s``, so a class hovering at the floor does not make
    the label flicker between it and ``unknown``.

The state is a few numbers per body (belief, stamps, held class); the core keeps one
filter per filling of a body's buffer, so a reset starts a fresh one
(:mod:`ngc_ros.core.body_labels`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ngc_ros.data.taxonomy import UNKNOWN


@dataclass(frozen=True)
class LabelFilterSettings:
    """How the label is filtered (the node's ``label_*`` parameters)."""

    #: Seconds another class must lead the filtered probabilities before it is published.
    dwell_s: float = 1.0
    #: The power (0, 1] each tick's newest-frame marginal is raised to before it is used.
    evidence_power: float = 0.5
    #: ``unknown`` is published below this filtered probability of the held class (0: never).
    unknown_below: float = 0.0

    def __post_init__(self) -> None:
        """Refuse settings the filter cannot run with, naming them."""
        problems = []
        if not (math.isfinite(self.dwell_s) and self.dwell_s >= 0):
            problems.append(f'dwell_s must be finite and >= 0 (got {self.dwell_s})')
        if not (math.isfinite(self.evidence_power) and 0 < self.evidence_power <= 1):
            problems.append(f'evidence_power must be in (0, 1] (got {self.evidence_power})')
        if not (math.isfinite(self.unknown_below) and 0 <= self.unknown_below < 1):
            problems.append(f'unknown_below must be in [0, 1) (got {self.unknown_below})')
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

    label: str                 # a class name or UNKNOWN
    probabilities: np.ndarray  # (C,) the filtered class probabilities
    changed: bool              # the label differs from this filter's previous one
    unknown: bool              # the label is UNKNOWN


class LabelFilter:
    """The forward filter and dwell hysteresis of one body over its ticks (module doc)."""

    def __init__(self, chain: TransitionChain, settings: LabelFilterSettings,
                 class_names: tuple[str, ...], frame_period_s: float) -> None:
        self._chain = chain
        self._settings = settings
        self._class_names = class_names
        self._frame_ns = int(round(frame_period_s * 1e9))
        self._dwell_ns = int(round(settings.dwell_s * 1e9))
        self._belief: np.ndarray | None = None
        self._stamp_ns = 0
        #: Elapsed time not yet applied to the chain: under one frame period.
        self._carry_ns = 0
        self._held = 0
        #: The class leading the belief other than the held one, and since when.
        self._leader: int | None = None
        self._leader_since_ns = 0
        self._label: str | None = None
        #: The label (unknown or the held class) waiting out the dwell, and since when.
        self._waiting: str | None = None
        self._waiting_since_ns = 0

    def retune(self, settings: LabelFilterSettings) -> None:
        """Go on under ``settings`` (a runtime change of the node's ``label_*``): the belief
        and the class held are kept; a dwell under way is measured against the new one."""
        self._settings = settings
        self._dwell_ns = int(round(settings.dwell_s * 1e9))

    def update(self, stamp_ns: int, scores: np.ndarray) -> FilteredLabel:
        """Take the newest-frame marginal ``scores`` of a tick at ``stamp_ns``; the label.

        Stamps come in the order of the ticks; one not later than the previous advances
        the chain by no frame.
        """
        evidence = np.asarray(scores, dtype=np.float64) ** self._settings.evidence_power
        belief = self._prior(stamp_ns) * evidence
        belief /= belief.sum()
        self._belief, self._stamp_ns = belief, stamp_ns
        self._hold(int(np.argmax(belief)), stamp_ns)
        below = bool(belief[self._held] < self._settings.unknown_below)
        label = self._publish(UNKNOWN if below else self._class_names[self._held], stamp_ns)
        changed = self._label is not None and label != self._label
        self._label = label
        return FilteredLabel(label, belief, changed, label == UNKNOWN)

    def _publish(self, wanted: str, stamp_ns: int) -> str:
        """The label to publish: ``wanted`` at once between classes (their dwell is the held
        class's) and at the first tick; into or out of ``unknown`` after the dwell."""
        if self._label is None or wanted == self._label or UNKNOWN not in (wanted, self._label):
            self._waiting = None
            return wanted
        if wanted != self._waiting:
            self._waiting, self._waiting_since_ns = wanted, stamp_ns
        if stamp_ns - self._waiting_since_ns >= self._dwell_ns:
            self._waiting = None
            return wanted
        return self._label

    def _prior(self, stamp_ns: int) -> np.ndarray:
        """The belief carried forward to ``stamp_ns`` (uniform before the first tick)."""
        if self._belief is None:
            return np.full(len(self._class_names), 1.0 / len(self._class_names))
        self._carry_ns += max(stamp_ns - self._stamp_ns, 0)
        steps, self._carry_ns = divmod(self._carry_ns, self._frame_ns)
        return self._belief @ self._chain.power(steps)

    def _hold(self, leader: int, stamp_ns: int) -> None:
        """The dwell hysteresis: switch the held class once ``leader`` has led long enough."""
        if self._label is None or leader == self._held:
            self._held, self._leader = leader, None
            return
        if leader != self._leader:
            self._leader, self._leader_since_ns = leader, stamp_ns
        if stamp_ns - self._leader_since_ns >= self._dwell_ns:
            self._held, self._leader = leader, None
