"""Label filter variants judged on the same streams: each stream runs once through the
core, then every variant's filter replays the stored network scores.

A stream (held-out people through a drawn Kinect-like tracker, or a real recording at
its own stamps) goes once through a core of the node's defaults; each tick keeps the
network's newest-frame marginal and the body's floor travel
(``Prediction.travel_mps``), all a label filter reads. A variant (the
:class:`~ngc_ros.core.predictor_core.CoreConfig` fields it sets) then replays them through
a fresh filter of its settings, which gives exactly the labels a core of those settings
publishes on the stream (the shipped variant is checked against the published labels).
:func:`variant_table` prints per variant what the label studies decide on: the delays
after walks start and stop, the label changes (all, and those the truth does not found),
the agreement with the truth, the walking share of the walking ticks, and the real
recordings' changes (``docs/runs/label_sure_switch/``, ``docs/runs/label_travel/``).
"""
from __future__ import annotations

import dataclasses
from collections.abc import Iterable
from pathlib import Path

import numpy as np
from tqdm import tqdm

from ngc_ros.core.predictor_core import CoreConfig, PredictorCore
from ngc_ros.data import taxonomy
from ngc_ros.data.clip_windows import LabelledClip
from ngc_ros.data.motion_segments import equal_runs, locomotion_mask
from ngc_ros.data.real_sensors import SensorRecording, load_real_sensors, nominal_period_s
from ngc_ros.data.tracker_views import LAYOUT, kinect_like_view
from ngc_ros.evaluation.people_benchmark import change_delays
from ngc_ros.evaluation.stream_scoring import (
    START_NS,
    StreamScore,
    label_changes,
    stream_predictions,
)
from ngc_ros.model.runner import ModelRunner

#: A variant: its name and the CoreConfig fields it sets.
Variant = tuple[str, dict[str, float]]

#: A change to a label the truth has not had since this long before it is unfounded.
FOUNDED_WITHIN_S = 2.0


@dataclasses.dataclass(frozen=True)
class Stream:
    """What one stream's ticks give a label filter, with what they published."""

    name: str
    stamps_s: np.ndarray
    scores: list[np.ndarray]
    travel_mps: np.ndarray
    published: tuple[str, ...]
    truth: tuple[str, ...] | None       # the truth's label per tick (None: unlabelled)


def streamed(runner: ModelRunner, name: str, stamps_s: np.ndarray, frames: np.ndarray,
             layout: str = 'ntu-25', up_axis: str = 'z', clip: LabelledClip | None = None,
             offset_s: float = 0.0) -> Stream:
    """One stream through a core of the node's defaults; the truth read from ``clip``
    (whose frame 0 is ``offset_s`` before the stream's)."""
    core = PredictorCore(runner, CoreConfig(input_layout=layout, up_axis=up_axis))
    predictions = stream_predictions(core, stamps_s, frames)
    stamps = np.array([(p.stamp_ns - START_NS) * 1e-9 for p in predictions])
    truth = None
    if clip is not None:
        label_of = taxonomy.label_of_classes(runner.meta.class_names, CoreConfig.label_set)
        at = np.clip(np.rint((stamps + offset_s) * clip.fps).astype(np.int64), 0,
                     len(clip.labels) - 1)
        truth = tuple(label_of[c] for c in clip.labels[at])
    return Stream(name, stamps, [p.scores for p in predictions],
                  np.array([p.travel_mps for p in predictions]),
                  tuple(p.label for p in predictions), truth)


def tracked(runner: ModelRunner, clips: list[LabelledClip], seed: int, start_s: float = 0.0,
            seconds: float | None = None, desc: str = '', layout: str = LAYOUT,
            kept: float = 1.0) -> list[Stream]:
    """Each clip from ``start_s`` (for ``seconds``, None: to its end) through a tracker
    drawn with ``seed + i`` that reports the joints of ``layout`` (mapped onto NTU-25 by
    the node's tables) and a ``kept`` share of its frames
    (:func:`~ngc_ros.data.tracker_views.kinect_like_view`); clips with less than 2 s
    there are left out."""
    out = []
    for i, clip in enumerate(tqdm(clips, desc=desc)):
        first = int(round(start_s * clip.fps))
        last = len(clip.positions) if seconds is None else int(
            min(len(clip.positions), first + seconds * clip.fps + 1))
        if last - first < 2 * clip.fps:
            continue
        times, frames = kinect_like_view(clip.positions[first:last], clip.fps, seed + i,
                                         layout, kept)
        out.append(streamed(runner, clip.name, times, frames, layout, clip=clip,
                            offset_s=start_s))
    return out


def real_streams(runner: ModelRunner, recordings: Iterable[SensorRecording]) -> list[Stream]:
    """The real recordings at their own stamps, unlabelled."""
    return [streamed(runner, r.name, r.stamps_s, r.positions, r.layout, r.up_axis)
            for r in tqdm(recordings, desc='real')]


def replayed(core: PredictorCore, stream: Stream) -> tuple[str, ...]:
    """The labels a fresh filter of ``core``'s settings publishes on the stored ticks."""
    run = core.new_label_filter()
    return tuple(run.update(START_NS + int(round(t * 1e9)), s, v).label
                 for t, s, v in zip(stream.stamps_s, stream.scores, stream.travel_mps,
                                    strict=True))


def unfounded(labels: tuple[str, ...], stream: Stream) -> int:
    """Changes to a label the truth has at no tick from FOUNDED_WITHIN_S before the change
    to the end of the new label's stretch."""
    count = 0
    for start, end in equal_runs(labels)[1:]:
        first = np.searchsorted(stream.stamps_s, stream.stamps_s[start] - FOUNDED_WITHIN_S)
        count += labels[start] not in stream.truth[first:end]
    return count


def stretches(labels: tuple[str, ...], stamps_s: np.ndarray) -> str:
    """``label@start-end`` per published stretch (seconds from the first tick)."""
    t = stamps_s - stamps_s[0]
    return ' '.join(f'{labels[a]}@{t[a]:.2f}-{t[b - 1]:.2f}' for a, b in equal_runs(labels))


def delays(values: list[float]) -> str:
    """Median and 90th percentile of the delays, a change not followed within its stretch
    counting as infinitely late, and how many were not followed."""
    late = int(np.isinf(values).sum())
    return (f'{np.median(values):.2f} / {np.percentile(values, 90, method="higher"):.2f} '
            f'({late} of {len(values)} not)')


def variant_core(runner: ModelRunner, settings: dict[str, float]) -> PredictorCore:
    """A core of the node's defaults with ``settings`` (CoreConfig fields) changed."""
    return PredictorCore(runner, dataclasses.replace(CoreConfig(), **settings))


@dataclasses.dataclass(frozen=True)
class VariantRow:
    """What one variant published on the labelled streams and the real recordings."""

    name: str
    start_delays_s: list[float]     # per walk start (inf: not followed within the stretch)
    stop_delays_s: list[float]
    changes: int
    streams_over_6: int             # labelled streams changing more than 6 times a minute
    unfounded: int
    agreement: float                # share of ticks published as the truth's label
    walking_share: float            # share of the truth's walking ticks published walking
    real_changes: list[int]         # per real recording
    #: Share of the truth's other ticks published walking.
    false_walking: float = 0.0

    def line(self) -> str:
        """The row as :func:`variant_table` prints it."""
        return (f'{self.name:22s} | {delays(self.start_delays_s)} | '
                f'{delays(self.stop_delays_s)} | {self.changes} ({self.streams_over_6}) | '
                f'{self.unfounded} | {self.agreement:.4f} | {self.walking_share:.4f} | '
                f'{self.real_changes}')


def variant_row(runner: ModelRunner, labelled: list[Stream], real: list[Stream],
                variant: Variant) -> VariantRow:
    """One variant replayed on every stream (:func:`tally`). A variant setting nothing
    must replay the published labels exactly."""
    name, settings = variant
    core = variant_core(runner, settings)
    labels = [replayed(core, stream) for stream in labelled]
    real_labels = [replayed(core, stream) for stream in real]
    if not settings:
        for stream, published in zip(labelled + real, labels + real_labels, strict=True):
            assert published == stream.published, stream.name
    return tally(name, labelled, labels, real_labels)


def tally(name: str, labelled: list[Stream], labels: list[tuple[str, ...]],
          real_labels: list[tuple[str, ...]]) -> VariantRow:
    """What ``labels`` (per labelled stream) and ``real_labels`` (per real recording)
    give against the labelled streams' truth."""
    starts, stops = [], []
    total = over6 = bad = agree = n = walk_said = walk_n = false_said = 0
    for stream, published in zip(labelled, labels, strict=True):
        duration = stream.stamps_s[-1] - stream.stamps_s[0]
        total += label_changes(published)
        over6 += 60 * label_changes(published) / duration > 6
        bad += unfounded(published, stream)
        agree += sum(a == b for a, b in zip(published, stream.truth, strict=True))
        n += len(published)
        walks = np.array([t == taxonomy.WALKING for t in stream.truth])
        said = np.array(published) == taxonomy.WALKING
        walk_said += int(np.sum(walks & said))
        false_said += int(np.sum(~walks & said))
        walk_n += int(walks.sum())
        score = StreamScore(stream.name, {}, np.zeros(0), published, duration,
                            tuple(stream.stamps_s))
        for d in change_delays(score, walks):
            (starts if d.kind == 'start' else stops).append(
                np.inf if d.delay_s is None else d.delay_s)
    return VariantRow(name, starts, stops, total, over6, bad, agree / max(n, 1),
                      walk_said / max(walk_n, 1), [label_changes(r) for r in real_labels],
                      false_said / max(n - walk_n, 1))


def variant_table(runner: ModelRunner, labelled: list[Stream], real: list[Stream],
                  variants: list[Variant]) -> list[VariantRow]:
    """Print one row per variant (:func:`variant_row`) and a footer; the rows."""
    print('# variant | start delay median / p90 s (not followed within the stretch) | '
          'stop median / p90 s (not followed) | changes '
          '(streams > 6/min) | unfounded | agreement | walking share of walking ticks | '
          'real recordings\' changes')
    rows = []
    for variant in variants:
        rows.append(variant_row(runner, labelled, real, variant))
        print(rows[-1].line(), flush=True)
    truth_changes = sum(label_changes(s.truth) for s in labelled)
    seconds = sum(s.stamps_s[-1] - s.stamps_s[0] for s in labelled)
    print(f'# {len(labelled)} labelled streams ({seconds:.0f} s), '
          f'the truth changing label {truth_changes} times; walk starts '
          f'{len(rows[-1].start_delays_s)}, stops {len(rows[-1].stop_delays_s)} (not '
          f'followed: within the stretch); real recordings: {[s.name for s in real]}')
    return rows


def variant_details(runner: ModelRunner, labelled: list[Stream], real: list[Stream],
                    settings: dict[str, float], heading: str, tag: str) -> None:
    """The stretches of every stream where the variant of ``settings`` changes label more
    often than the shipped filter (truth / shipped / it, the last row tagged ``tag``)."""
    chosen = variant_core(runner, settings)
    print(f'\n# streams where {heading} changes label more often: truth / shipped / it')
    for stream in labelled + real:
        labels = replayed(chosen, stream)
        if label_changes(labels) > label_changes(stream.published):
            print(stream.name)
            if stream.truth is not None:
                print('  truth  ', stretches(stream.truth, stream.stamps_s))
            print('  shipped', stretches(stream.published, stream.stamps_s))
            print(f'  {tag:7s}', stretches(labels, stream.stamps_s))


def recording_walks(recording: SensorRecording) -> list[tuple[float, float]]:
    """(start, end) seconds from its first frame of each walk of a y-up real recording
    (``y`` or ``-y``, floor plane x-z) by the locomotion rule on the pelvis."""
    moving = locomotion_mask(recording.positions[:, :, [0, 2, 1]],
                             1 / nominal_period_s(recording.stamps_s))
    stamps = recording.stamps_s - recording.stamps_s[0]
    return [(float(stamps[a]), float(stamps[b - 1])) for a, b in equal_runs(moving)
            if moving[a]]


def real_walks(data_dir: Path) -> None:
    """Where the real recordings' people walk by the locomotion rule (pelvis, floor plane)."""
    print('\n# the real recordings\' walks (locomotion rule on the pelvis, floor plane x-z)')
    for r in load_real_sensors(data_dir / 'real_sensors'):
        print(r.name, [f'{a:.2f}-{b:.2f}' for a, b in recording_walks(r)])
