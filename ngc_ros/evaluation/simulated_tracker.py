"""The package's simulated body trackers, recorded as if they were real ones.

Training sees motion capture through a simulated tracker (:mod:`ngc_ros.data.tracker_stream`
with the profile of :mod:`ngc_ros.data.sensor_noise`). To check that simulation against
real trackers, a real mocap pose is held still for :data:`HOLD_S` seconds and "recorded":
capture instants from the tracker's clock (:func:`capture_times`: rate, stamp jitter, lost
frames), the pose sampled there (:func:`sample_motion`; a held pose is the pose at every
instant) and the joint noise added (:func:`add_joint_noise`). These are the raw tracker
frames, before the core resamples them onto the model's period, so they compare with a
real tracker's recording frame for frame. The result is a
:class:`~ngc_ros.data.real_sensors.SensorRecording` in the ``ntu-25`` layout (z up), with
the joints the simulation moved off as 'inferred' marked 1 and the rest 2, so the measures
of :mod:`ngc_ros.evaluation.tracker_measures` read it as they read a Kinect v2 file.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ngc_ros.data.datasets import load_motion
from ngc_ros.data.real_sensors import SensorRecording
from ngc_ros.data.sensor_noise import (
    KINECT_V2_NOISE,
    KINECT_V2_RATE_HZ,
    KINECT_V2_TIMING,
    sampled_tracker_noise,
)
from ngc_ros.data.tracker_stream import (
    JointNoise,
    TrackerImperfections,
    add_joint_noise,
    capture_times,
    sample_motion,
)
from ngc_ros.data.tracker_views import TrackerConditions

HOLD_S = 10.0
#: The mocap recordings whose poses are held (under the shared data folder), and the reader.
POSE_SOURCES = (('cmu/131_01.bvh', 'cmu-clips'), ('h36m/S1/walking_1.txt.xz', 'h36m'))
POSES_PER_SOURCE = 5
SPREAD_DRAWS = 20
SIMULATED_LAYOUT = 'ntu-25'


@dataclass(frozen=True)
class SimulatedTracker:
    """One simulated tracker: frame rate, clock and joint noise."""

    rate_hz: float
    timing: TrackerImperfections
    noise: JointNoise


def held_poses(data_dir: Path | str) -> list[np.ndarray]:
    """``(25, 3)`` ntu-25 poses (metres, z up), evenly spaced through each pose source
    under ``data_dir`` that is present; an error if none is."""
    data_dir = Path(data_dir)
    poses = []
    for relative, dataset in POSE_SOURCES:
        if (data_dir / relative).is_file():
            frames = load_motion(data_dir / relative, dataset, SIMULATED_LAYOUT).positions[:, 0]
            picks = np.linspace(0, len(frames) - 1, POSES_PER_SOURCE).round().astype(int)
            poses.extend(frames[picks])
    if not poses:
        raise FileNotFoundError(f'{data_dir}: none of the mocap recordings '
                                f'{", ".join(r for r, _ in POSE_SOURCES)} to hold poses of')
    return poses


def simulated_view(pose: np.ndarray, tracker: SimulatedTracker, name: str) -> SensorRecording:
    """``pose`` held still for :data:`HOLD_S` s, as ``tracker`` would have recorded it."""
    times = capture_times(HOLD_S, tracker.rate_hz, tracker.timing)
    held = np.stack([pose, pose])  # two frames HOLD_S apart: the same pose throughout
    frames = sample_motion(held, 1.0 / HOLD_S, times)
    noisy = add_joint_noise(frames, tracker.noise)
    # The inferred offsets are drawn last: without them the same seed gives the same
    # jitter, so the joints that differ are the ones the simulation inferred.
    plain = add_joint_noise(frames, replace(tracker.noise, inferred_prob=0.0))
    inferred = np.any(noisy != plain, axis=-1)
    return SensorRecording(name, times - times[0], noisy, np.where(inferred, 1, 2),
                           SIMULATED_LAYOUT, 'z', (2,))


def kinect_v2_profile(seed: int) -> SimulatedTracker:
    """The measured Kinect v2 profile of :mod:`ngc_ros.data.sensor_noise`, seeded."""
    return SimulatedTracker(KINECT_V2_RATE_HZ, replace(KINECT_V2_TIMING, seed=seed),
                            replace(KINECT_V2_NOISE, seed=seed))


def training_draw(seed: int) -> SimulatedTracker:
    """One tracker of the spread training draws from (:func:`sampled_tracker_noise`)."""
    return SimulatedTracker(*sampled_tracker_noise(seed))


def old_training_noise(seed: int) -> SimulatedTracker:
    """The earlier training tracker: ``JointNoise()`` (1 cm white noise on every joint,
    frozen joints) behind the tracker conditions of the cmu-li-positions data."""
    conditions = TrackerConditions()
    return SimulatedTracker(conditions.rate_hz, replace(conditions.imperfections, seed=seed),
                            replace(conditions.noise, seed=seed))


@dataclass(frozen=True)
class Simulation:
    """A simulated tracker to measure: its tracker for each view, and how many views."""

    tracker: Callable[[int], SimulatedTracker]
    """View number (the seed) -> the tracker that records it."""
    draws: int = 0
    """0: one view per held pose, all by the same tracker (differently seeded); else this
    many different trackers, each recording one pose in turn."""


SIMULATIONS: dict[str, Simulation] = {
    'KINECT_V2 profile': Simulation(kinect_v2_profile),
    'training spread': Simulation(training_draw, SPREAD_DRAWS),
    'old JointNoise()': Simulation(old_training_noise),
}


def simulated_views(name: str, poses: list[np.ndarray]) -> list[SensorRecording]:
    """The views of simulation ``name`` on the held ``poses``."""
    simulation = SIMULATIONS[name]
    return [simulated_view(poses[k % len(poses)], simulation.tracker(k), f'{name} #{k}')
            for k in range(simulation.draws or len(poses))]
