"""One ``step()`` per tick: stamped frames in, predicted skeletons and action out.

The live node and offline replay both drive this object: ``push`` validates
and buffers a frame (never raises on bad data, it returns a Verdict), ``step``
resamples the newest tau frames onto the model's period, normalises the pose,
runs the network and maps the prediction back into the input frame.

``step_many`` is ``prepare`` (the windows, taken from the buffers as they are now),
one inference, then ``finish``; offline replay prepares many ticks before one
batched inference (:func:`infer_plans`).

The node and offline replay do not call ``step`` / ``step_many``: they run
:class:`ngc_ros.pipeline.tick.PredictionPipeline`, whose tick adds the counters,
warnings and latency the diagnostics report around ``prepare`` and ``finish``. The
one-shot ``step`` / ``step_many`` are for scripts, ``bench`` and tests.

The published label (``Prediction.label``) is not the Viterbi path's newest class of
one window but each body's label filtered over its ticks (forward filter, dwell,
``unknown``: :mod:`ngc_ros.core.label_filter`); the published future is the network's
blended with zero velocity, and its bounds (``Prediction.bounds``) are the checkpoint's
calibrated radii kept at their coverage online, both learnt per body from its earlier
predictions (:mod:`ngc_ros.core.body_forecast`). ``finish`` updates that per-body state
in the order the steps were prepared, so batched and one-by-one ticks publish the same
labels, futures and bounds.
"""
from __future__ import annotations

import dataclasses
import itertools
import math
from collections import Counter
from dataclasses import dataclass, field

import numpy as np

from ngc_ros.core.body_forecast import BodyForecast, Forecast
from ngc_ros.core.body_labels import BodyLabels, FillingStates
from ngc_ros.core.frame_buffer import MAX_INPUT_RATE_HZ, FrameBuffer, window_times
from ngc_ros.core.frame_convention import to_z_up
from ngc_ros.core.interleaving import MIN_FRAMES_BEHIND, InterleaveWatch
from ngc_ros.core.label_filter import (
    FilteredLabel,
    LabelFilter,
    LabelFilterSettings,
    TransitionChain,
)
from ngc_ros.core.online_blend import BlendSettings
from ngc_ros.core.online_bounds import BoundSettings, offline_radii
from ngc_ros.core.pelvis_travel import floor_speed
from ngc_ros.core.untracked import is_untracked
from ngc_ros.data.body_frame import BodyFrame, input_body_frame
from ngc_ros.data.interpolation import interpolate_frames
from ngc_ros.data.layouts import JOINT_MAPS, JointMap, get_layout, joint_mapping, remap
from ngc_ros.data.taxonomy import UNKNOWN, label_of_classes
from ngc_ros.model.runner import Inference, ModelRunner

#: Why a frame is not buffered: its content or stamp is unusable, or (the last two) its
#: stamp is out of order by at most ``max_gap_s`` (see ngc_ros.core.frame_buffer).
REJECT_REASONS = ('empty', 'joint_count', 'non_finite', 'absurd', 'untracked', 'stamp_zero',
                  'stamp_invalid', 'stamp_late', 'stamp_repeat')
RESET_REASONS = ('stamp_backwards', 'gap', 'frame_id_changed')
#: A body's buffer holds at most this many observation windows' worth of frames at
#: ``CoreConfig.max_input_rate_hz``.
BUFFER_WINDOWS = 3


@dataclass(frozen=True)
class Frame:
    """One skeleton observation: joints (M, 3) in metres, capture stamp, sensor frame.

    ``stamp_valid`` is False when the message's stamp was no valid time (nanoseconds
    >= 1e9): ``stamp_ns`` then means nothing and the frame is rejected.
    """

    stamp_ns: int
    joints: np.ndarray
    frame_id: str
    stamp_valid: bool = True


@dataclass(frozen=True)
class Verdict:
    """What ``push`` did with a frame. A reset frame is accepted as the first of a new buffer.

    ``overflow``: the body's buffer was full, so its oldest frame was dropped (stamps
    denser than ``max_input_rate_hz``). ``evicted``: the id of the body forgotten to make
    room for this frame's new body (``max_bodies`` reached), else None. ``interleaved``:
    this frame made the body's frames look like two sources interleaved on one topic
    (:mod:`ngc_ros.core.interleaving`).
    """

    accepted: bool
    reason: str | None = None
    reset: bool = False
    overflow: bool = False
    evicted: int | None = None
    interleaved: bool = False


@dataclass(frozen=True)
class Prediction:
    """Output of one tick for one body, in the input's frame and units."""

    body_id: int
    stamp_ns: int                  # newest input frame used
    frame_id: str
    dt_s: float
    joint_names: tuple[str, ...]
    observed: np.ndarray           # (tau, N, 3) the resampled window
    future: np.ndarray             # (H, N, 3)
    future_stamps_ns: np.ndarray   # (H,) stamp_ns + (k + 1) dt
    label_path: np.ndarray         # (tau,) Viterbi path
    label: str                     # the body's filtered label: a class name or 'unknown'
    class_names: tuple[str, ...]
    scores: np.ndarray             # (C,) newest-frame probabilities (CRF marginal)
    filtered_scores: np.ndarray    # (C,) the label filter's class probabilities
    #: (H, N, 3) the network's own future, before the online blend (= future without it).
    network_future: np.ndarray | None = None
    #: (H, N) the network's weight per horizon step and joint in ``future`` (None: no
    #: blend).
    blend_weights: np.ndarray | None = None
    #: The filtered probability of ``label`` (of the leading label when it is unknown).
    label_probability: float = float('nan')
    #: (H, N) per step and joint the radius (m) around ``future`` that holds the joint
    #: with probability ``CoreConfig.bound_coverage`` (None: the checkpoint has no bounds).
    bounds: np.ndarray | None = None
    #: How fast the body's root travelled over the floor across ``observed`` (m/s; the
    #: label filter's witness of a walk, :mod:`ngc_ros.core.pelvis_travel`).
    travel_mps: float = float('nan')


@dataclass
class CoreConfig:
    """Core parameters (the node exposes each as a ROS parameter)."""

    #: A longer gap between stamps, or a stamp this much older than the newest, resets a
    #: body's buffer; a frame less late (or the newest stamp again) is dropped.
    max_gap_s: float = 0.5
    #: Layout of incoming joints (None = the model's own layout), mapped onto the model's
    #: by the built-in table of ngc_ros.data.layouts.JOINT_MAPS for the two layouts.
    input_layout: str | None = None
    #: Extra tracker-name -> model-name joint pairs, overriding that table's entries.
    joint_aliases: dict[str, str] | None = None
    #: The input frame's up axis, signed ('-y': a camera's optical frame) ...
    up_axis: str = 'z'
    #: ... and handedness ('left': Unity, Unreal); see ngc_ros.core.frame_convention.
    handedness: str = 'right'
    max_abs_coord_m: float = 20.0
    #: A body whose newest frame is this much older than the newest frame of
    #: any body is forgotten (buffer, cached prediction), so trackers that hand
    #: out a new id per person do not grow the node's memory without bound.
    forget_after_s: float = 10.0
    #: A frame with at least this fraction of its joints at the origin is untracked.
    untracked_origin_fraction: float = 0.5
    #: A frame whose joints all fit in a box with a shorter diagonal is untracked.
    min_extent_m: float = 0.05
    #: The latest stamp the outputs can carry (None: no limit); a frame is rejected when
    #: its stamp, or that of its prediction's last step, would be later.
    max_stamp_ns: int | None = None
    #: The highest plausible input rate: it sizes each body's buffer (BUFFER_WINDOWS
    #: windows of frames at this rate), so memory stays bounded whatever the stamps do.
    max_input_rate_hz: float = MAX_INPUT_RATE_HZ
    #: At most this many bodies are tracked; a new one makes the node forget the body
    #: seen longest ago, so a tracker handing out many ids at once bounds memory too.
    max_bodies: int = 32
    #: Another class must lead the filtered label probabilities this long to be published.
    label_dwell_s: float = 1.0
    #: Each tick's newest-frame marginal enters the label filter raised to this power.
    label_evidence_power: float = 0.5
    #: A candidate whose filtered probability stays above this (1: never) for
    #: ``label_sure_dwell_s`` is published without waiting out ``label_dwell_s``.
    label_sure_above: float = 1.0
    #: Seconds a candidate must stay above ``label_sure_above`` to be published early.
    label_sure_dwell_s: float = 0.2
    #: A ``walking`` candidate is published without the dwell while the body travels at
    #: least this fast (m/s, floor plane, across the window; 0: never).
    label_travel_speed: float = 0.0
    #: ``unknown`` below this filtered probability (0: never; None: the checkpoint's).
    label_unknown_below: float | None = None
    #: Which labels are published (ngc_ros.data.taxonomy.LABEL_SETS): 'controller' puts
    #: the classes of a person upright in place under one label, 'classes' keeps them.
    label_set: str = 'controller'
    #: Weigh the network's future against zero velocity per body and horizon by how each
    #: did on this body's recent frames (:mod:`ngc_ros.core.online_blend`).
    online_blend: bool = True
    #: How fast that weighing follows a change (the half-life of a scored loss).
    blend_half_life_s: float = BlendSettings.half_life_s
    #: The probability that a joint lies within its published bound
    #: (:mod:`ngc_ros.core.online_bounds`); within the checkpoint's calibrated levels.
    bound_coverage: float = BoundSettings.coverage
    #: The quantile tracker's step on each joint's log factor per scored prediction at
    #: the first horizon step, ``/ sqrt(k)`` at step k (0: not adapted).
    bound_adaptation_rate: float = BoundSettings.rate
    #: Its step on each horizon step's shared log factor, times the share of joints that
    #: missed (0: none; both 0: the checkpoint's radii, fixed).
    bound_pooled_rate: float = BoundSettings.pooled_rate


@dataclass(frozen=True)
class PendingWindow:
    """One body's window of a prepared step, with what its prediction is stamped with."""

    index: int              # position in the step's results
    body_id: int
    stamp_ns: int           # the buffer's newest frame when the step was prepared
    generation: int         # which filling of the body's buffer it came from
    frame_id: str
    window: np.ndarray      # (tau, N, 3) in the input frame
    pose_frame: BodyFrame   # the window's normalising frame
    #: The buffered frames the window was resampled from: stamps (M,) and (M, N, 3).
    frames_ns: np.ndarray
    frames: np.ndarray


@dataclass
class StepPlan:
    """A prepared step: cached answers, and the windows still to run through the network."""

    results: list[Prediction | None]
    todo: list[PendingWindow]
    #: The network's inputs, one normalised window per ``todo`` entry.
    windows: list[np.ndarray]
    #: Steps are numbered as they are prepared; they must finish in that order.
    sequence: int


@dataclass
class CoreStats:
    """Counters for diagnostics."""

    accepted: int = 0
    rejected: Counter = field(default_factory=Counter)
    resets: Counter = field(default_factory=Counter)
    inferences: int = 0
    #: Frames dropped from a full buffer (stamps denser than max_input_rate_hz).
    overflow_frames: int = 0
    #: Bodies forgotten to make room for a new one (max_bodies reached).
    evicted_bodies: int = 0
    #: Ticks whose published label differs from the body's previous one (same filling).
    label_changes: int = 0
    #: Ticks that published ``unknown``.
    unknown_labels: int = 0
    #: Times a body's frames began to look like two sources interleaved on one topic.
    interleaved_sources: int = 0
    #: Horizon step (0-based) -> the joints whose bound was scored against their future ...
    bound_scored: Counter = field(default_factory=Counter)
    #: ... and those that lay outside it (the running coverage is 1 - missed / scored).
    bound_missed: Counter = field(default_factory=Counter)


class PredictorCore:
    """Per-body buffers around one ModelRunner."""

    def __init__(self, runner: ModelRunner, config: CoreConfig | None = None) -> None:
        self.runner = runner
        self.config = config or CoreConfig()
        meta = runner.meta
        if meta.representation != 'positions':
            raise ValueError(f'the core feeds joint positions; this checkpoint was trained on '
                             f'{meta.representation!r} data ({meta.layout})')
        self._to_z_up = to_z_up(self.config.up_axis, self.config.handedness)
        if not self.config.max_gap_s > 0:
            raise ValueError(f'max_gap_s must be > 0 (got {self.config.max_gap_s})')
        self.tau, self.horizon, self.dt_s = meta.tau, meta.horizon, meta.frame_period_s
        self._window_span_ns = int(round((self.tau - 1) * self.dt_s * 1e9))
        self._horizon_span_ns = int(round(self.horizon * self.dt_s * 1e9))
        span_s = max(self.tau - 1, 1) * self.dt_s
        # (rounded first: 3 * 0.2 s * 500 Hz is 300.00000000000006 in floats)
        self.buffer_capacity = math.ceil(
            round(BUFFER_WINDOWS * span_s * self.config.max_input_rate_hz, 6)) + 2
        if self.config.max_bodies < 1:
            raise ValueError(f'max_bodies must be >= 1 (got {self.config.max_bodies})')
        self._mapping = self._input_mapping()
        self.input_joints = (meta.config.num_joints if self._mapping is None
                             else self._mapping.source_count)
        #: The input joints a frame must have usable (the others are never read).
        self._checked_joints = (slice(None) if self._mapping is None
                                else self._mapping.used_sources)
        self._buffers: dict[int, FrameBuffer] = {}
        #: Bumped whenever a body's buffer starts afresh (created, reset): a prepared step
        #: of an older filling must not be cached, whatever its stamp.
        self._generations: dict[int, int] = {}
        self._next_generation = itertools.count()
        #: Per body, the arrival order of its recent frames; kept across resets (a
        #: second source far behind resets the buffer at every frame).
        self._watches: dict[int, InterleaveWatch] = {}
        self._cache: dict[int, Prediction] = {}
        self._steps_prepared = 0
        self._label_filter_settings = self._label_settings(self.config)
        self._labels = self._body_labels()
        #: (H, N) the checkpoint's multipliers at the configured coverage (None: no
        #: bounds); radii in metres for a checkpoint without ``bound_spread``.
        self.offline_bounds = offline_radii(meta.bound_levels, meta.bound_radii,
                                            self.config.bound_coverage)
        blend = (BlendSettings(half_life_s=self.config.blend_half_life_s)
                 if self.config.online_blend else None)
        bounds = (None if self.offline_bounds is None else
                  (self.offline_bounds, BoundSettings(self.config.bound_coverage,
                                                      self.config.bound_adaptation_rate,
                                                      self.config.bound_pooled_rate,
                                                      meta.bound_spread)))
        #: Whether any per-body forecast state is kept (blend or bounds).
        self._forecasting = blend is not None or bounds is not None
        self._forecasts: FillingStates[BodyForecast] = FillingStates(
            lambda: BodyForecast(self.horizon, self.dt_s, blend, bounds))
        self.stats = CoreStats()

    def _body_labels(self) -> BodyLabels:
        """The label filters: the CRF's chain advanced at most a window's tau frames per
        tick (older evidence has then left the window too), the configured settings."""
        self._chain = TransitionChain(self.runner.crf_transitions, max_steps=max(self.tau, 1))
        self._label_of_class = label_of_classes(self.runner.meta.class_names,
                                                self.config.label_set)
        return BodyLabels(self.new_label_filter)

    def new_label_filter(self) -> LabelFilter:
        """A fresh label filter, as a body's first tick gets one (calibrations replay a
        stream's stored scores through it)."""
        return LabelFilter(self._chain, self._label_filter_settings,
                           self.runner.meta.class_names, self.dt_s, self._label_of_class)

    def _label_settings(self, config: CoreConfig) -> LabelFilterSettings:
        """The label filter's settings in ``config`` (``label_unknown_below`` None: the
        checkpoint's calibrated floors, those of a young filter included; a number: that
        floor at every tick); raises ValueError for unusable ones."""
        meta = self.runner.meta
        if config.label_unknown_below is None:
            floor, young = meta.unknown_below, meta.unknown_below_first
        else:
            floor, young = config.label_unknown_below, ()
        return LabelFilterSettings(config.label_dwell_s, config.label_evidence_power,
                                   floor, young, config.label_sure_above,
                                   config.label_sure_dwell_s, config.label_travel_speed)

    def retune_labels(self, dwell_s: float, evidence_power: float,
                      unknown_below: float | None, sure_above: float | None = None,
                      sure_dwell_s: float | None = None,
                      travel_speed: float | None = None) -> None:
        """Change the label filter's settings while running (the node's runtime sets of
        ``label_*``): every body's filter goes on under them, keeping its belief and
        held class, and later filters start with them (``sure_above``, ``sure_dwell_s``,
        ``travel_speed`` None: as they are). Raises ValueError (naming them) for settings
        the filter cannot run with, changing nothing."""
        kept = {name: getattr(self.config, name) if value is None else value
                for name, value in (('label_sure_above', sure_above),
                                    ('label_sure_dwell_s', sure_dwell_s),
                                    ('label_travel_speed', travel_speed))}
        config = dataclasses.replace(self.config, label_dwell_s=dwell_s,
                                     label_evidence_power=evidence_power,
                                     label_unknown_below=unknown_below, **kept)
        settings = self._label_settings(config)
        self.config, self._label_filter_settings = config, settings
        self._labels.retune(settings)

    def _input_mapping(self) -> JointMap | None:
        """The map of the tracker's layout onto the model's (None = the same layout).

        Raises LayoutError naming the model joints the tracker cannot supply.
        """
        meta, layout = self.runner.meta, self.config.input_layout
        if layout in (None, '', meta.layout):
            return None
        source, target = get_layout(layout), get_layout(meta.layout)
        # The table is model (destination) joint -> tracker (source) joint or blend.
        table = dict(JOINT_MAPS.get((source.name, target.name), {}))
        table.update({model: tracker for tracker, model in
                      (self.config.joint_aliases or {}).items()})
        return joint_mapping(source, target, table)

    def model_joints(self, joints: np.ndarray) -> np.ndarray:
        """Tracker frames ``(..., M, 3)`` on the model's joints, by the map ``push`` uses."""
        joints = np.asarray(joints, dtype=np.float64)
        return joints if self._mapping is None else remap(joints, self._mapping)

    @property
    def synthesised_joints(self) -> tuple[str, ...]:
        """The model joints the input map makes rather than copies (none without a map)."""
        return () if self._mapping is None else self._mapping.synthesised

    def _buffer(self, body_id: int) -> tuple[FrameBuffer, int | None]:
        """The body's buffer, created if new; and the body evicted to make room, if one was."""
        evicted = None
        if body_id not in self._buffers:
            if len(self._buffers) >= self.config.max_bodies:
                evicted = min(self._buffers, key=lambda b: self._buffers[b].newest_ns)
                self.forget(evicted)
                self.stats.evicted_bodies += 1
            self._buffers[body_id] = FrameBuffer((self.tau - 1) * self.dt_s,
                                                 self.config.max_gap_s, self.buffer_capacity)
            self._generations[body_id] = next(self._next_generation)
        return self._buffers[body_id], evicted

    def _reject_reason(self, frame: Frame) -> str | None:
        """Why a frame cannot be used, or None. Coordinates are checked only for the joints
        the layout map reads: a tracker's NaN for a joint the model never sees (a lost
        finger, an ear) does not cost the frame."""
        joints, config = frame.joints, self.config
        if joints.size == 0:
            return 'empty'
        if joints.shape != (self.input_joints, 3):
            return 'joint_count'
        joints = joints[self._checked_joints]
        if not np.isfinite(joints).all():
            return 'non_finite'
        if np.abs(joints).max() > config.max_abs_coord_m:
            return 'absurd'
        if is_untracked(joints, config.untracked_origin_fraction, config.min_extent_m):
            return 'untracked'
        if not frame.stamp_valid:
            return 'stamp_invalid'
        if frame.stamp_ns <= 0:
            return 'stamp_zero'
        if (config.max_stamp_ns is not None
                and frame.stamp_ns + self._horizon_span_ns > config.max_stamp_ns):
            return 'stamp_invalid'
        return None

    def push(self, body_id: int, frame: Frame) -> Verdict:
        """Validate and buffer a frame; bad frames are counted, never raised.

        A frame out of order by at most ``max_gap_s`` (late, or the newest stamp again)
        is dropped and counted in ``stats.rejected``; a bigger jump back, a gap or a new
        frame id resets the body's buffer (``stats.resets``); see
        :mod:`ngc_ros.core.frame_buffer`. Every frame that reaches the buffer also feeds
        the body's :class:`~ngc_ros.core.interleaving.InterleaveWatch`.
        """
        joints = np.asarray(frame.joints, dtype=np.float64)
        frame = Frame(int(frame.stamp_ns), joints, frame.frame_id, frame.stamp_valid)
        reason = self._reject_reason(frame)
        if reason is not None:
            self.stats.rejected[reason] += 1
            return Verdict(False, reason)
        if self._mapping is not None:
            joints = remap(joints, self._mapping)
        buffer, evicted = self._buffer(body_id)
        dropped = buffer.drop_reason(frame.stamp_ns)
        if dropped is not None:
            self.stats.rejected[dropped] += 1
            behind = buffer.frames_newer_than(frame.stamp_ns) >= MIN_FRAMES_BEHIND
            return Verdict(False, dropped, interleaved=self._observe(body_id, behind))
        reset = buffer.reset_reason(frame.stamp_ns, frame.frame_id)
        interleaved = self._observe(body_id, reset in ('stamp_backwards', 'frame_id_changed'))
        if reset is not None:
            self.stats.resets[reset] += 1
            self._drop(body_id)
            buffer, _ = self._buffer(body_id)
        overflow = buffer.append(frame.stamp_ns, joints, frame.frame_id)
        self.stats.overflow_frames += overflow
        self.stats.accepted += 1
        self._forget_bodies_older_than(frame.stamp_ns - int(self.config.forget_after_s * 1e9))
        return Verdict(True, reset, reset is not None, overflow > 0, evicted, interleaved)

    def _observe(self, body_id: int, out_of_place: bool) -> bool:
        """Note the arrival order of a body's frame; True (and counted) when it makes the
        body look like two interleaved sources."""
        started = self._watches.setdefault(body_id, InterleaveWatch()).observe(out_of_place)
        self.stats.interleaved_sources += started
        return started

    def interleaved_bodies(self) -> list[int]:
        """Bodies whose recent frames look like two sources interleaved on one topic."""
        return sorted(b for b, watch in self._watches.items() if watch.interleaved)

    def forget(self, body_id: int) -> None:
        """Drop everything kept about a body: buffer, filling generation, cached prediction,
        label filter (once the steps already prepared have finished with it).

        Its next frame starts afresh. Used for stale and evicted bodies, and by the node
        for the bodies of a tick that failed; a reset keeps the arrival-order watch.
        """
        self._drop(body_id)
        self._watches.pop(body_id, None)

    def _drop(self, body_id: int) -> None:
        """``forget`` but for the body's arrival-order watch."""
        self._buffers.pop(body_id, None)
        generation = self._generations.pop(body_id, None)
        if generation is not None:
            self._labels.retire((body_id, generation), self._steps_prepared)
            self._forecasts.retire((body_id, generation), self._steps_prepared)
        self._cache.pop(body_id, None)

    def _forget_bodies_older_than(self, cutoff_ns: int) -> None:
        for body_id in [b for b, buffer in self._buffers.items() if buffer.newest_ns < cutoff_ns]:
            self.forget(body_id)

    def fill(self, body_id: int) -> float:
        """How much of the observation window is buffered, 0..1."""
        buffer = self._buffers.get(body_id)
        if buffer is None or self._window_span_ns == 0:
            return 0.0
        return min(1.0, buffer.covered_ns / self._window_span_ns)

    def bodies(self) -> list[int]:
        """Body ids seen so far."""
        return sorted(self._buffers)

    def buffered_frames(self, body_id: int) -> int:
        """Frames held for a body (0 for an unknown one); at most ``buffer_capacity``."""
        buffer = self._buffers.get(body_id)
        return 0 if buffer is None else len(buffer)

    def window(self, body_id: int) -> np.ndarray | None:
        """The resampled observed window (tau, N, 3), or None while filling."""
        buffered = self._buffered(body_id)
        return None if buffered is None else buffered[2]

    def _buffered(self, body_id: int) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """The body's buffered stamps (M,) and frames (M, N, 3) and the window resampled
        from them (tau, N, 3), or None while filling."""
        buffer = self._buffers.get(body_id)
        if buffer is None or self.fill(body_id) < 1.0:
            return None
        stamps, frames = buffer.arrays()
        return stamps, frames, interpolate_frames(
            stamps, frames, window_times(stamps[-1], self.tau, self.dt_s))

    def step(self, body_id: int) -> Prediction | None:
        """Predict for one body, or None while its buffer fills.

        Without a new frame since the last step the previous prediction is
        returned (no second inference for the same input).
        """
        predictions = self.step_many([body_id])
        return predictions[0]

    def step_many(self, body_ids: list[int]) -> list[Prediction | None]:
        """``step`` for several bodies with one batched inference."""
        plan = self.prepare(body_ids)
        return self.finish(plan, infer_plans(self.runner, [plan])[0])

    def prepare(self, body_ids: list[int]) -> StepPlan:
        """The windows ``step_many`` would infer now, and its answers that need no network."""
        plan = StepPlan([None] * len(body_ids), [], [], self._steps_prepared)
        self._steps_prepared += 1
        meta = self.runner.meta
        for i, body_id in enumerate(body_ids):
            buffer = self._buffers.get(body_id)
            cached = self._cache.get(body_id)
            if buffer is not None and cached is not None and cached.stamp_ns == buffer.newest_ns:
                plan.results[i] = cached
                continue
            buffered = self._buffered(body_id)
            if buffered is None:
                continue
            stamps, frames, window = buffered
            pose_frame = input_body_frame(window, meta.heading_joints, self._to_z_up,
                                          meta.canonical_heading)
            plan.todo.append(PendingWindow(i, body_id, int(buffer.newest_ns),
                                           self._generations[body_id], buffer.frame_id,
                                           window, pose_frame, stamps, frames))
            plan.windows.append(pose_frame.to_body(window) if meta.root_relative else window)
        return plan

    def finish(self, plan: StepPlan, out: Inference | None) -> list[Prediction | None]:
        """The predictions of a prepared step from the network's output for its windows.

        Frames pushed after ``prepare`` do not change them; a prediction is cached for
        the next step only while its frame is still its body's newest in the same filling
        of the buffer (not after a reset or a forgotten body, even at an equal stamp).
        Each window's scores advance its body's label filter, so steps must finish in
        the order they were prepared. ``stats.inferences`` counts the steps that needed
        the network, ``stats.label_changes`` / ``unknown_labels`` the labels published.
        """
        if plan.todo:
            self.stats.inferences += 1
        meta = self.runner.meta
        for row, pending in enumerate(plan.todo):
            future = out.future[row]
            if meta.root_relative:
                future = pending.pose_frame.to_world(future)
            current = self._generations.get(pending.body_id) == pending.generation
            key = (pending.body_id, pending.generation)
            travel = floor_speed(pending.window, meta.heading_joints[0], self._to_z_up,
                                 self.dt_s)
            filtered = self._labels.update(key, current, pending.stamp_ns, out.scores[row],
                                           travel)
            if filtered is not None:
                self.stats.label_changes += filtered.changed
                self.stats.unknown_labels += filtered.unknown
            forecast = self._forecast(key, current, pending, future)
            prediction = self._prediction(pending, out.label_path[row], out.scores[row],
                                          filtered, future, forecast, travel)
            plan.results[pending.index] = prediction
            buffer = self._buffers.get(pending.body_id)
            if current and buffer.newest_ns == pending.stamp_ns:
                self._cache[pending.body_id] = prediction
        self._labels.release(plan.sequence)
        self._forecasts.release(plan.sequence)
        return plan.results

    def _forecast(self, key: tuple[int, int], current: bool, pending: PendingWindow,
                  future: np.ndarray) -> Forecast | None:
        """The body's blended future, blend weights and bounds for the network's
        ``future``, its bounds' scoring counted in ``stats``; None (publish the network's
        own future, no bounds) with neither blend nor bounds, or for a non-finite future,
        which the pipeline withholds and which must not reach the body's state."""
        if not self._forecasting or not np.isfinite(future).all():
            return None
        forecast = self._forecasts.state(key, current).update(
            pending.frames_ns, pending.frames, future, pending.window)
        for step in np.flatnonzero(forecast.bound_scored):
            self.stats.bound_scored[int(step)] += int(forecast.bound_scored[step])
            self.stats.bound_missed[int(step)] += int(forecast.bound_missed[step])
        return forecast

    def _prediction(self, pending: PendingWindow, path: np.ndarray, scores: np.ndarray,
                    filtered: FilteredLabel | None, network_future: np.ndarray,
                    forecast: Forecast | None, travel_mps: float) -> Prediction:
        """The prediction of one window; ``filtered`` None (non-finite scores): ``unknown``;
        ``forecast`` None: the network's future, unblended and unbounded."""
        meta = self.runner.meta
        stamp = pending.stamp_ns
        steps = np.arange(1, self.horizon + 1, dtype=np.float64)
        if filtered is None:
            label, filtered_scores = UNKNOWN, np.full(len(meta.class_names), np.nan)
            probability = float('nan')
        else:
            label, filtered_scores = filtered.label, filtered.probabilities
            probability = filtered.label_probability
        future, weights, bounds = ((network_future, None, None) if forecast is None
                                   else forecast[:3])
        return Prediction(
            body_id=pending.body_id, stamp_ns=stamp, frame_id=pending.frame_id, dt_s=self.dt_s,
            joint_names=meta.joint_names, observed=pending.window, future=future,
            future_stamps_ns=stamp + np.rint(steps * self.dt_s * 1e9).astype(np.int64),
            label_path=path, label=label, class_names=meta.class_names, scores=scores,
            filtered_scores=filtered_scores, network_future=network_future,
            blend_weights=weights, label_probability=probability, bounds=bounds,
            travel_mps=travel_mps)


def infer_plans(runner: ModelRunner, plans: list[StepPlan],
                batch_size: int | None = None) -> list[Inference | None]:
    """The network's output for the windows of several plans, whole plans per call.

    Consecutive plans share a call while their windows add up to at most ``batch_size``
    (None: all in one call); a plan is never split, so with ``batch_size`` 1 every plan
    is one call, exactly what the live node computes per tick (all bodies of a tick
    together). Batching more changes the outputs at float32 rounding only (matrix
    products group their sums differently).
    """
    return infer_window_lists(runner, [plan.windows for plan in plans], batch_size)


def infer_window_lists(runner: ModelRunner, window_lists: list[list[np.ndarray]],
                       batch_size: int | None = None) -> list[Inference | None]:
    """`infer_plans` on the plans' windows alone (what a worker process is sent).

    One output per list, None for an empty one; the same calls, so the same bits.
    """
    outputs: list[Inference | None] = [None] * len(window_lists)
    group: list[int] = []
    count = 0  # windows in the group so far
    for index, windows in enumerate(window_lists):
        if not windows:
            continue
        if group and batch_size is not None and count + len(windows) > batch_size:
            _infer_group(runner, window_lists, group, outputs)
            group, count = [], 0
        group.append(index)
        count += len(windows)
    if group:
        _infer_group(runner, window_lists, group, outputs)
    return outputs


def _infer_group(runner: ModelRunner, window_lists: list[list[np.ndarray]], group: list[int],
                 outputs: list[Inference | None]) -> None:
    """One network call for the windows of ``window_lists[i]``, i in ``group``; split it."""
    out = runner.infer(np.stack([w for i in group for w in window_lists[i]]))
    start = 0
    for i in group:
        end = start + len(window_lists[i])
        outputs[i] = Inference(out.future[start:end], out.label_path[start:end],
                               out.scores[start:end])
        start = end
