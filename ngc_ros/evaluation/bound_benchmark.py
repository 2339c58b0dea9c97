"""The bounds' coverage on data the model never trained on, offline radii against online.

Every recording is streamed through a fresh core as a tracker delivers it and scored
against its own later frames (:func:`~ngc_ros.evaluation.stream_scoring.score_stream`,
:mod:`ngc_ros.evaluation.bound_coverage`):

* **H3.6M S5** (the test subject), every take, ``clean`` (exact 30 Hz frames, no noise)
  and ``kinect`` (a 30 Hz tracker drawn around the measured Kinect v2 per take,
  :func:`~ngc_ros.data.sensor_noise.kinect_like_stream`);
* **the CMU test files** (Li et al.'s test split) through the same drawn trackers;
* **every real recording** of ``real_sensors/`` at its own stamps (scored by
  :func:`~ngc_ros.evaluation.people_benchmark.evaluate_people`), and each again with its
  **noise doubled** (:func:`with_doubled_noise`).
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view

from ngc_ros.data.clip_windows import LabelledClip
from ngc_ros.data.real_sensors import SensorRecording
from ngc_ros.data.sensor_noise import KINECT_V2_RATE_HZ, kinect_like_stream
from ngc_ros.data.tracker_stream import TrackerImperfections, capture_times, sample_motion
from ngc_ros.data.tracker_views import LAYOUT
from ngc_ros.evaluation.bound_coverage import BoundCoverage
from ngc_ros.evaluation.stream_scoring import StreamScore, score_stream
from ngc_ros.evaluation.tracker_benchmark import unseen_sources
from ngc_ros.evaluation.tracker_measures import WINDOW_FRAMES, detrending

#: Seed of the drawn trackers (fixed: every run scores the same streams).
SEED = 2929


@dataclass(frozen=True)
class BoundSet:
    """One data set's recordings and how the bounds held on each."""

    name: str
    recordings: tuple[str, ...]
    coverage: tuple[BoundCoverage, ...]

    def record(self) -> dict[str, Any]:
        """JSON-ready form: the pooled coverage and each recording's."""
        return {'name': self.name,
                'pooled': BoundCoverage.pooled(self.coverage).record(),
                'recordings': {name: c.record()
                               for name, c in zip(self.recordings, self.coverage, strict=True)}}


def with_doubled_noise(recording: SensorRecording) -> SensorRecording:
    """``recording`` with its tracker noise doubled: each joint's estimated noise added once
    more. The estimate is the residual of the least-squares quadratic through the
    :data:`~ngc_ros.evaluation.tracker_measures.WINDOW_FRAMES` frames (0.5 s at 30 Hz)
    around each frame (the first and last windows for the frames near the ends), the
    jitter measure of :mod:`~ngc_ros.evaluation.tracker_measures`: on a still joint the
    tracker's noise faster than about 0.5 s, with its size and correlation per joint, so
    adding it doubles that noise (white noise becomes 1.9 times as large: the fit keeps
    a tenth of it); on a joint moving faster than a quadratic follows, the motion the fit
    leaves is doubled as well."""
    positions = recording.positions
    if len(positions) < WINDOW_FRAMES:
        raise ValueError(f'{recording.name}: {len(positions)} frames, fewer than the '
                         f'{WINDOW_FRAMES} the noise estimate fits over')
    left = detrending()          # (frames, frames): a window minus its quadratic
    windows = sliding_window_view(positions, WINDOW_FRAMES, axis=0)   # (W, J, 3, frames)
    half = WINDOW_FRAMES // 2
    residual = np.concatenate([np.einsum('jcg,fg->fjc', windows[0], left[:half]),
                               np.einsum('wjcg,g->wjc', windows, left[half]),
                               np.einsum('jcg,fg->fjc', windows[-1], left[half + 1:])])
    return dataclasses.replace(recording, name=f'{recording.name} (noise doubled)',
                               positions=positions + residual)


def tracker_streams(clips: list[LabelledClip], condition: str, seed: int
                    ) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """(name, capture times, frames) of each clip as ``condition`` delivers it: 'clean'
    (exact 30 Hz frames) or 'kinect' (a tracker drawn around the Kinect v2, seed + i)."""
    streams = []
    for i, clip in enumerate(clips):
        if condition == 'clean':
            times = capture_times((len(clip.positions) - 1) / clip.fps, KINECT_V2_RATE_HZ,
                                  TrackerImperfections())
            frames = sample_motion(clip.positions, clip.fps, times)
        else:
            times, frames = kinect_like_stream(clip.positions, clip.fps, seed + i)
        streams.append((clip.name, times, frames))
    return streams


def streamed_set(name: str, runner: Any, clips: list[LabelledClip], condition: str,
                 seed: int) -> BoundSet:
    """The coverage on every clip of ``clips`` streamed under ``condition``."""
    scores = [score_stream(clip_name, runner, times, frames, LAYOUT)
              for clip_name, times, frames in tracker_streams(clips, condition, seed)]
    return scored_set(name, scores)


def scored_set(name: str, scores: list[StreamScore]) -> BoundSet:
    """A data set of recordings already streamed and scored (the model has bounds)."""
    return BoundSet(name, tuple(s.name for s in scores), tuple(s.bounds for s in scores))


def evaluate_bounds(runner: Any, data_dir: Path | str, s5: list[LabelledClip],
                    sensors: list[SensorRecording], sensor_scores: list[StreamScore]
                    ) -> list[BoundSet]:
    """Every data set of the module text (S5's takes ``s5``, ``data_dir/cmu_li``'s test
    files where present, the real ``sensors`` already scored as ``sensor_scores``)."""
    sets = [streamed_set('H3.6M S5, clean', runner, s5, 'clean', SEED),
            streamed_set('H3.6M S5, Kinect-like', runner, s5, 'kinect', SEED)]
    cmu_dir = Path(data_dir) / 'cmu_li'
    if (cmu_dir / 'test').is_dir():
        cmu = unseen_sources(cmu_dir, None, tuple(runner.meta.class_names))['CMU test files']
        sets.append(streamed_set('CMU test files, Kinect-like', runner, cmu, 'kinect',
                                 SEED + 1000))
    if sensors:
        doubled = [with_doubled_noise(r) for r in sensors]
        sets += [scored_set('real sensors', sensor_scores),
                 scored_set('real sensors, noise doubled', [
                     score_stream(r.name, runner, r.stamps_s, r.positions, r.layout,
                                  r.up_axis) for r in doubled])]
    return sets
