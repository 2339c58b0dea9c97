"""The default model on people it never saw: Human3.6M's test subject and real trackers.

* **S5, motion** (``h36m/S5``: never trained or chosen on): every take through forward
  kinematics onto NTU-25 with the release's skeleton, scored as the CMU tables are
  (:func:`~ngc_ros.evaluation.tracker_benchmark.evaluate_conditions`: body-frame
  windows, model beside zero and constant velocity) clean, through a tracker drawn
  around the measured Kinect v2 (``kinect``) and held still with its noise
  (``kinect-still``).
* **S5, recognition** over the taxonomy: per frame (the newest Viterbi label of every
  window) and per sequence (a take's constant-label stretches by their summed log
  marginals), with the confusion matrix.
* **S5 walking takes, streamed**: each take of the ``walking`` class through a Kinect-like
  30 Hz tracker into the core, tick by tick, as the node runs (label filter included):
  the share of ticks published ``walking`` and the label changes per minute.
* **Other walkers and trackers**: the same takes streamed as people who walk otherwise
  (knees bent, trunk leant, hands held in front, at half the speed: :data:`WALKER_VIEWS`)
  as trackers with other joint sets report them (Kinect v1, NiTE), mapped onto
  NTU-25 by the node's tables, and as a Kinect v1 that keeps half its frames: none of
  these was trained on.
* **Real sensors** (``real_sensors/``, where present): every recording streamed through
  the core at its real stamps and scored against its own later frames
  (:mod:`ngc_ros.evaluation.stream_scoring`): what a user replaying the converted bag
  measures.
* **Bounds** (where asked for, and the checkpoint is calibrated for them): their coverage
  on S5, the CMU test files and the real recordings, with their noise doubled too
  (:mod:`ngc_ros.evaluation.bound_benchmark`).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ngc_ros.data import h36m, taxonomy
from ngc_ros.data.clip_windows import LabelledClip
from ngc_ros.data.layouts import get_layout
from ngc_ros.data.motion_segments import equal_runs, locomotion_mask
from ngc_ros.data.tracker_views import LAYOUT, kinect_like_view, windows_of
from ngc_ros.data.walking_styles import WalkingStyle, restyle
from ngc_ros.evaluation.bound_benchmark import BoundSet, evaluate_bounds
from ngc_ros.evaluation.cmu_recognition import RecognitionResults, score_recognition
from ngc_ros.evaluation.stream_scoring import StreamScore, pooled_errors, score_stream
from ngc_ros.evaluation.tracker_benchmark import ConditionResult, evaluate_conditions
from ngc_ros.training.people_positions import h36m_clips

#: The S5 conditions: clean mocap, a Kinect-like tracker, a person held still under it.
S5_CONDITIONS = ('clean', 'kinect', 'kinect-still')
#: Seed of the drawn trackers (fixed: every run scores the same streams).
SEED = 2025
#: A walk or a stop shorter than this is not a change of activity (the ground-truth rule
#: flickers where a walk slows down).
MIN_STRETCH_S = 1.0
@dataclass(frozen=True)
class WalkerView:
    """How another person or tracker would give a walking take: the person's walking style
    (:mod:`ngc_ros.data.walking_styles`; None: as recorded), their speed (a factor on the
    take's), the tracker's joint layout, mapped onto NTU-25 by the node's own tables, and
    the share of its frames that arrive (:func:`~ngc_ros.data.sensor_noise.frames_that_arrive`)."""

    style: WalkingStyle | None = None
    speed: float = 1.0
    layout: str = LAYOUT
    kept: float = 1.0


#: S5's walking takes as other people and other trackers would give them (none of them
#: trained on). A slower take is labelled by the ground truth's rule at its own speed: its
#: walking frames stay ``walking`` where the pelvis still travels over 0.3 m/s.
WALKER_VIEWS: dict[str, WalkerView] = {
    'knees bent (pelvis 12 % lower)': WalkerView(WalkingStyle(0.12, 0.0)),
    'trunk leant 20 deg forward': WalkerView(WalkingStyle(0.0, np.radians(20.0))),
    'hands held in front (carrying)': WalkerView(WalkingStyle(
        0.0, 0.0, np.radians(20.0), np.radians(90.0), np.radians(30.0))),
    'all three': WalkerView(WalkingStyle(
        0.12, np.radians(20.0), np.radians(20.0), np.radians(90.0), np.radians(30.0))),
    'at half the speed': WalkerView(speed=0.5),
    'Kinect v1 joints (kinect-v1-20)': WalkerView(layout='kinect-v1-20'),
    'NiTE joints (openni-15)': WalkerView(layout='openni-15'),
    'Kinect v1 keeping half its frames': WalkerView(layout='kinect-v1-20', kept=0.5),
}


@dataclass(frozen=True)
class ChangeDelay:
    """How long the published label took to follow one change between walking and not."""

    take: str
    kind: str                   # 'start' (a walk begins) or 'stop' (it ends)
    delay_s: float | None       # from the change to the first tick that agrees with it;
                                # None: no tick of the new stretch did


def change_delays(score: StreamScore, walks: np.ndarray,
                  min_stretch_s: float = MIN_STRETCH_S) -> list[ChangeDelay]:
    """Per change of ``walks`` (per tick of a streamed take: whether the person walks)
    between two stretches of at least ``min_stretch_s`` each: the time from the change to
    the first tick published ``walking`` after a start, or anything else after a stop."""
    stamps = np.asarray(score.stamps_s, dtype=np.float64)
    said_walking = np.asarray(score.labels) == 'walking'
    stretches = equal_runs(walks)

    def long(a: int, b: int) -> bool:
        return stamps[b - 1] - stamps[a] >= min_stretch_s

    delays = []
    for (a0, b0), (a, b) in zip(stretches[:-1], stretches[1:], strict=True):
        if long(a0, b0) and long(a, b):
            agree = np.flatnonzero(said_walking[a:b] == walks[a])
            delays.append(ChangeDelay(score.name, 'start' if walks[a] else 'stop',
                                      float(stamps[a + agree[0]] - stamps[a])
                                      if agree.size else None))
    return delays



def delay_summary(delays: list[ChangeDelay]) -> str:
    """One line: how long the label took to follow the walks starting and stopping."""
    parts = []
    for kind, what in (('start', 'a walk starts'), ('stop', 'it stops')):
        of_kind = [d.delay_s for d in delays if d.kind == kind]
        followed = [d for d in of_kind if d is not None]
        median, p90 = (np.percentile(followed, (50, 90)) if followed
                       else (float('nan'), float('nan')))
        parts.append(f'after {what} ({len(of_kind)} changes) median {median:.2f} s, 90th '
                     f'percentile {p90:.2f} s, not followed within the stretch '
                     f'{len(of_kind) - len(followed)}')
    return 'label delay on those takes: ' + '; '.join(parts)

@dataclass(frozen=True)
class PeopleResults:
    """Everything :func:`evaluate_people` measured."""

    motion: list[ConditionResult]
    recognition: RecognitionResults
    walking: list[StreamScore]
    sensors: list[StreamScore]
    #: Per streamed walking take and tick: whether the person walks at that instant (the
    #: ground-truth rule, :func:`~ngc_ros.training.people_positions.h36m_labels`).
    walks: list[np.ndarray]
    #: The bounds' coverage per data set (empty: not asked for, or no bounds).
    bounds: list[BoundSet] = field(default_factory=list)

    #: Per :data:`WALKER_VIEWS` name: the same takes streamed as that view gives them, and
    #: per take and tick whether the person walks.
    walker_views: dict[str, tuple[list[StreamScore], list[np.ndarray]]] = field(
        default_factory=dict)

    def walking_share(self, view: str | None = None) -> float:
        """Share of the ticks of S5's walking takes at which the person walks (the pelvis
        travels) that are published ``walking``: a walking take's stops (``walkingdog``
        stands for about half of its frames) are ``standing`` by the same rule. ``view``:
        as one of :data:`WALKER_VIEWS` streams them (None: as recorded)."""
        scores, walks = ((self.walking, self.walks) if view is None
                         else self.walker_views[view])
        ticks = sum(int(w.sum()) for w in walks)
        hits = sum(int(sum(label == 'walking' for label, walking in
                           zip(s.labels, w, strict=True) if walking))
                   for s, w in zip(scores, walks, strict=True))
        return hits / max(ticks, 1)

    def view_errors(self, view: str) -> dict[str, np.ndarray]:
        """Per predictor, the mean joint error per horizon (m) over every scored tick of
        the takes as :data:`WALKER_VIEWS` ``view`` streams them."""
        return pooled_errors(self.walker_views[view][0])

    def change_delays(self) -> list[ChangeDelay]:
        """How fast the label followed each walk's start and stop on S5's streamed takes."""
        return [delay for score, walks in zip(self.walking, self.walks, strict=True)
                for delay in change_delays(score, walks)]

    def take_share(self) -> float:
        """Share of all ticks of S5's walking takes, stops included, published ``walking``."""
        ticks = sum(len(s.labels) for s in self.walking)
        return sum(s.labels.count('walking') for s in self.walking) / max(ticks, 1)


def subject_clips(data_dir: Path, subject: int = h36m.TEST_SUBJECT,
                  actions: tuple[str, ...] = h36m.ACTIONS) -> list[LabelledClip]:
    """``subject``'s takes (of ``actions``) present in this copy, on NTU-25 at 50 Hz."""
    clips, _ = h36m_clips(Path(data_dir), (subject,), SEED, own_bodies=False,
                          actions=actions)
    if not clips:
        raise ValueError(f'{data_dir}: no H3.6M S{subject} takes of {", ".join(actions)}')
    return clips


def label_stretches(clip: LabelledClip, minimum: int) -> list[tuple[int, int, int]]:
    """(start, end, class) of each run of one label at least ``minimum`` frames long."""
    return [(a, b, int(clip.labels[a])) for a, b in equal_runs(clip.labels)
            if b - a >= minimum]


def s5_recognition(runner: Any, clips: list[LabelledClip], stride: int = 2
                   ) -> RecognitionResults:
    """Per-frame (every ``stride``-th window) and per-stretch recognition of S5's clean
    takes over the taxonomy."""
    meta = runner.meta
    files = {}
    for clip in clips:
        resampled = windows_of([clip], meta.tau, 0, meta.frame_period_s, 1)
        frames_per_window = clip.fps * meta.frame_period_s
        for start, end, label in label_stretches(clip, int(np.ceil(meta.tau
                                                                 * frames_per_window))):
            first = int(np.ceil(start / frames_per_window))
            last = int(end / frames_per_window) - meta.tau + 1
            if last > first:
                name = f'{clip.name} {taxonomy.CLASSES[label]} {start}-{end}'
                files[name] = (resampled.observed[first:last:stride],
                               meta.class_names.index(taxonomy.CLASSES[label]))
    return score_recognition(runner, files, tuple(meta.class_names))


def slowed(clip: LabelledClip, speed: float) -> LabelledClip:
    """``clip`` played at ``speed`` times its pace, its ``walking`` frames ``standing``
    where the pelvis no longer travels fast enough to count as walking
    (:func:`~ngc_ros.data.motion_segments.locomotion_mask`)."""
    fps = clip.fps * speed
    moving = locomotion_mask(clip.positions, fps, get_layout(LAYOUT).index('SpineBase'))
    walking = clip.labels == taxonomy.class_index('walking')
    labels = np.where(walking & ~moving, taxonomy.class_index('standing'), clip.labels)
    return LabelledClip(clip.positions, labels, fps, clip.name)


def streamed_take(runner: Any, clip: LabelledClip, seed: int,
                  view: WalkerView = WalkerView()) -> tuple[StreamScore, np.ndarray]:
    """One take as a drawn Kinect-like tracker delivers it (30 Hz), through the core; and
    per tick whether the take's label at that instant is ``walking``. Another ``view``
    restyles the person (the labels stay the take's), slows them down (:func:`slowed`),
    has the tracker report its layout's joints
    (:func:`~ngc_ros.data.tracker_views.tracker_joints`) and lose frames."""
    if view.style is not None:
        clip = LabelledClip(restyle(clip.positions, view.style), clip.labels, clip.fps,
                            clip.name)
    if view.speed != 1.0:
        clip = slowed(clip, view.speed)
    times, frames = kinect_like_view(clip.positions, clip.fps, seed, view.layout, view.kept)
    score = score_stream(clip.name, runner, times, frames, view.layout)
    frame = np.clip(np.rint(np.asarray(score.stamps_s) * clip.fps).astype(np.int64), 0,
                    len(clip.labels) - 1)
    return score, clip.labels[frame] == taxonomy.class_index('walking')


def walker_views(runner: Any, walks: list[LabelledClip]
                 ) -> dict[str, tuple[list[StreamScore], list[np.ndarray]]]:
    """Per :data:`WALKER_VIEWS` name: each walking take streamed in that view
    (:func:`streamed_take`), its scores and per tick whether the person walks. S5's takes
    make the benchmark; S11's (the validation subject) are the ones to choose on."""
    views = {}
    for name, view in WALKER_VIEWS.items():
        taken = [streamed_take(runner, clip, SEED + i, view) for i, clip in enumerate(walks)]
        views[name] = ([score for score, _ in taken], [truth for _, truth in taken])
    return views


def evaluate_people(runner: Any, data_dir: Path | str, sensors: list | None = None,
                    stride: int = 4, bounds: bool = False,
                    subject: int = h36m.TEST_SUBJECT) -> PeopleResults:
    """Score a position checkpoint on S5 (``data_dir/h36m``) and on ``sensors``
    (:class:`~ngc_ros.data.real_sensors.SensorRecording`, e.g. ``load_real_sensors``);
    with ``bounds``, its bounds' coverage too (minutes more: every S5 take streamed).
    ``subject`` 11, the validation subject, scores the same on S11 instead: the numbers
    to choose a training on."""
    meta = runner.meta
    if meta.layout != LAYOUT or meta.representation != 'positions':
        raise ValueError(f'this benchmark scores {LAYOUT} position models; the checkpoint '
                         f'is {meta.layout} ({meta.representation})')
    clips = subject_clips(Path(data_dir) / 'h36m', subject)
    motion = evaluate_conditions(runner, {f'H3.6M S{subject}': clips}, stride=stride,
                                 names=S5_CONDITIONS)
    recognition = s5_recognition(runner, clips, max(1, stride // 2))
    walks = [c for c in clips if taxonomy.taxonomy_class(c.name.split('/')[1].rsplit('_', 1)[0])
             == 'walking']
    streamed = [streamed_take(runner, clip, SEED + i) for i, clip in enumerate(walks)]
    views = walker_views(runner, walks)
    scored = [score_stream(r.name, runner, r.stamps_s, r.positions, r.layout, r.up_axis)
              for r in sensors or []]
    coverage = (evaluate_bounds(runner, data_dir, clips, sensors or [], scored)
                if bounds and meta.bound_levels else [])
    return PeopleResults(motion, recognition, [score for score, _ in streamed], scored,
                         [truth for _, truth in streamed], coverage, views)
