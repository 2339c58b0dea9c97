"""Does a label the filter is sure of need the whole dwell? (issue 24, session 25)

Streams held-out people (through drawn Kinect-like trackers) and the real recordings once
through the core of the node's defaults, then replays each tick's network scores through
label filters with and without the sure switch (``label_sure_above`` /
``label_sure_dwell_s``) and prints per variant the label delays after walks start and
stop, the label changes (all, and those the truth does not found), and the agreement
with the truth. The adoption rules are ``RULE.md`` beside this file.

    .venv/bin/python docs/runs/label_sure_switch/study.py ../shared/data first30 > s11_first_30s.txt
    .venv/bin/python docs/runs/label_sure_switch/study.py ../shared/data fresh > fresh.txt

``first30``: the first 30 s of the 29 held-out S11 takes (seed 300 + i), every candidate,
then the stretches of each stream where :data:`CHOSEN` changes label more often.
``fresh``: the CMU validation files and S11 from 30 s on (seed 700 + i), the shipped
filter and rule 2's candidate.
"""
from __future__ import annotations

import dataclasses
import sys
from collections.abc import Iterable
from pathlib import Path

import numpy as np
from tqdm import tqdm

from ngc_ros.core.predictor_core import CoreConfig, PredictorCore
from ngc_ros.data import taxonomy
from ngc_ros.data.clip_windows import LabelledClip
from ngc_ros.data.motion_segments import equal_runs, locomotion_mask
from ngc_ros.data.real_sensors import SensorRecording, load_real_sensors, nominal_period_s
from ngc_ros.data.sensor_noise import kinect_like_stream
from ngc_ros.evaluation.people_benchmark import change_delays, subject_clips
from ngc_ros.evaluation.stream_scoring import (
    START_NS,
    StreamScore,
    label_changes,
    stream_predictions,
)
from ngc_ros.model.runner import ModelRunner
from ngc_ros.training.people_positions import cmu_clips

#: A variant: its name and the CoreConfig fields it sets.
Variant = tuple[str, dict[str, float]]

SPLIT_S = 30.0
#: The candidate of rule 2.
CHOSEN = {'label_sure_above': 0.95, 'label_sure_dwell_s': 0.2}
#: A change to a label the truth has not had since this long before it is unfounded.
FOUNDED_WITHIN_S = 2.0
#: The default model's training seed: its CMU validation performers.
CMU_SEED = 4


@dataclasses.dataclass(frozen=True)
class Stream:
    name: str
    stamps_s: np.ndarray
    scores: list[np.ndarray]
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
                  tuple(p.label for p in predictions), truth)


def tracked(runner: ModelRunner, clips: list[LabelledClip], seed: int, start_s: float = 0.0,
            seconds: float | None = None, desc: str = '') -> list[Stream]:
    """Each clip from ``start_s`` (for ``seconds``, None: to its end) through a tracker
    drawn with ``seed + i``."""
    out = []
    for i, clip in enumerate(tqdm(clips, desc=desc)):
        first = int(round(start_s * clip.fps))
        last = len(clip.positions) if seconds is None else int(
            min(len(clip.positions), first + seconds * clip.fps + 1))
        if last - first < 2 * clip.fps:
            continue
        times, frames = kinect_like_stream(clip.positions[first:last], clip.fps, seed + i)
        out.append(streamed(runner, clip.name, times, frames, clip=clip, offset_s=start_s))
    return out


def real_streams(runner: ModelRunner, recordings: Iterable[SensorRecording]) -> list[Stream]:
    """The real recordings at their own stamps, unlabelled."""
    return [streamed(runner, r.name, r.stamps_s, r.positions, r.layout, r.up_axis)
            for r in tqdm(recordings, desc='real')]


def replayed(core: PredictorCore, stream: Stream) -> tuple[str, ...]:
    """The labels a fresh filter of ``core``'s settings publishes on the stored scores."""
    run = core.new_label_filter()
    return tuple(run.update(START_NS + int(round(t * 1e9)), s).label
                 for t, s in zip(stream.stamps_s, stream.scores, strict=True))


def label_runs(labels: tuple[str, ...]) -> list[tuple[int, int]]:
    """(start, end) tick indices of each stretch of one label."""
    edges = [k for k in range(1, len(labels)) if labels[k] != labels[k - 1]]
    return list(zip([0, *edges], [*edges, len(labels)], strict=True))


def unfounded(labels: tuple[str, ...], stream: Stream) -> int:
    """Changes to a label the truth has at no tick from FOUNDED_WITHIN_S before the change
    to the end of the new label's stretch."""
    count = 0
    for start, end in label_runs(labels)[1:]:
        first = np.searchsorted(stream.stamps_s, stream.stamps_s[start] - FOUNDED_WITHIN_S)
        count += labels[start] not in stream.truth[first:end]
    return count


def stretches(labels: tuple[str, ...], stamps_s: np.ndarray) -> str:
    """``label@start-end`` per published stretch (seconds from the first tick)."""
    t = stamps_s - stamps_s[0]
    return ' '.join(f'{labels[a]}@{t[a]:.2f}-{t[b - 1]:.2f}' for a, b in label_runs(labels))


def delays(values: list[float]) -> str:
    """Median and 90th percentile of the delays, a change not followed within its stretch
    counting as infinitely late, and how many were not followed."""
    late = int(np.isinf(values).sum())
    return (f'{np.median(values):.2f} / {np.percentile(values, 90, method="higher"):.2f} '
            f'({late} of {len(values)} not)')


def table(runner: ModelRunner, labelled: list[Stream], real: list[Stream],
          variants: list[Variant]) -> None:
    """One row per variant: delays, changes, agreement, walking share, real changes."""
    print('# variant | start delay median / p90 s (not followed within the stretch) | '
          'stop median / p90 s (not followed) | changes '
          '(streams > 6/min) | unfounded | agreement | walking share of walking ticks | '
          'real recordings\' changes')
    for name, settings in variants:
        core = PredictorCore(runner, dataclasses.replace(CoreConfig(), **settings))
        starts, stops = [], []
        total = over6 = bad = agree = n = walk_said = walk_n = 0
        for stream in labelled:
            labels = replayed(core, stream)
            if not settings:
                assert labels == stream.published, stream.name
            duration = stream.stamps_s[-1] - stream.stamps_s[0]
            total += label_changes(labels)
            over6 += 60 * label_changes(labels) / duration > 6
            bad += unfounded(labels, stream)
            agree += sum(a == b for a, b in zip(labels, stream.truth, strict=True))
            n += len(labels)
            walks = np.array([t == 'walking' for t in stream.truth])
            walk_said += int(np.sum(walks & (np.array(labels) == 'walking')))
            walk_n += int(walks.sum())
            score = StreamScore(stream.name, {}, np.zeros(0), labels, duration,
                                tuple(stream.stamps_s))
            for d in change_delays(score, walks):
                (starts if d.kind == 'start' else stops).append(
                    np.inf if d.delay_s is None else d.delay_s)
        real_changes = []
        for stream in real:
            labels = replayed(core, stream)
            if not settings:
                assert labels == stream.published, stream.name
            real_changes.append(label_changes(labels))
        print(f'{name:22s} | {delays(starts)} | {delays(stops)} | {total} ({over6}) | '
              f'{bad} | {agree / n:.4f} | {walk_said / max(walk_n, 1):.4f} | {real_changes}',
              flush=True)
    truth_changes = sum(label_changes(s.truth) for s in labelled)
    seconds = sum(s.stamps_s[-1] - s.stamps_s[0] for s in labelled)
    print(f'# {len(labelled)} labelled streams ({seconds:.0f} s), '
          f'the truth changing label {truth_changes} times; walk starts {len(starts)}, '
          f'stops {len(stops)} (not followed: within the stretch); real recordings: '
          f'{[s.name for s in real]}')


def details(runner: ModelRunner, labelled: list[Stream], real: list[Stream]) -> None:
    """The stretches of every stream where :data:`CHOSEN` changes label more often, and
    the real recordings' walks by the locomotion rule."""
    chosen = PredictorCore(runner, dataclasses.replace(CoreConfig(), **CHOSEN))
    print(f'\n# streams where {CHOSEN} changes label more often: truth / shipped / it')
    for stream in labelled + real:
        labels = replayed(chosen, stream)
        if label_changes(labels) > label_changes(stream.published):
            print(stream.name)
            if stream.truth is not None:
                print('  truth  ', stretches(stream.truth, stream.stamps_s))
            print('  shipped', stretches(stream.published, stream.stamps_s))
            print('  sure   ', stretches(labels, stream.stamps_s))


def real_walks(data_dir: Path) -> None:
    """Where the real recordings' people walk by the locomotion rule (pelvis, floor plane)."""
    print('\n# the real recordings\' walks (locomotion rule on the pelvis, floor plane x-z)')
    for r in load_real_sensors(data_dir / 'real_sensors'):
        moving = locomotion_mask(r.positions[:, :, [0, 2, 1]], 1 / nominal_period_s(r.stamps_s))
        stamps = r.stamps_s - r.stamps_s[0]
        print(r.name, [f'{stamps[a]:.2f}-{stamps[b - 1]:.2f}' for a, b in equal_runs(moving)
                       if moving[a]])


def main(data_dir: Path, which: str) -> None:
    runner = ModelRunner.from_checkpoint()
    s11 = subject_clips(data_dir / 'h36m', 11)
    real = real_streams(runner, load_real_sensors(data_dir / 'real_sensors'))
    if which == 'first30':
        labelled = tracked(runner, s11, 300, 0.0, SPLIT_S, 'S11 first 30 s')
        variants = [('shipped (off)', {})] + [
            (f'sure > {a} for {d} s', {'label_sure_above': a, 'label_sure_dwell_s': d})
            for a in (0.95, 0.99, 0.999) for d in (0.1, 0.2, 0.4)]
        table(runner, labelled, real, variants)
        details(runner, labelled, real)
        real_walks(data_dir)
    elif which == 'fresh':
        _, validation = cmu_clips(data_dir / 'cmu_li', CMU_SEED, locomotion=True)
        labelled = (tracked(runner, validation, 700, desc='CMU validation')
                    + tracked(runner, s11, 700 + len(validation), SPLIT_S, None,
                              'S11 from 30 s'))
        table(runner, labelled, real, [('shipped (off)', {}),
                                       (f'sure > {CHOSEN["label_sure_above"]} for '
                                        f'{CHOSEN["label_sure_dwell_s"]} s', CHOSEN)])
        details(runner, labelled, real)
    else:
        raise SystemExit(f'which: first30 or fresh, not {which!r}')


if __name__ == '__main__':
    main(Path(sys.argv[1]), sys.argv[2])
