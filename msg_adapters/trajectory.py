"""trajectory_msgs/MultiDOFJointTrajectory <-> predicted future motion.

Topic contract: ``header`` = stamp and frame of the newest input frame used,
``joint_names`` = the layout's joint names, ``points[k].time_from_start`` =
(k+1)·dt and ``points[k].transforms[i].translation`` = predicted joint *i* at
step k (rotation identity: joints are points, not frames).

:func:`motion_from_trajectory_cdr` reads the arrays straight from the serialised
bytes: rclpy builds ~750 objects to deserialise one 10-step, 25-joint trajectory,
an order of magnitude slower than reading the bytes (docs/benchmark.md).
"""

import functools
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
from builtin_interfaces.msg import Time
from rclpy.serialization import deserialize_message
from trajectory_msgs.msg import MultiDOFJointTrajectory

from msg_adapters.cdr import CdrReader, CdrTemplate, CdrWriter
from msg_adapters.stamps import header_fields, seconds_from_duration, stamp_from_ns
from msg_adapters.xyz import as_xyz_array, xyz_from_points

# Largest accepted deviation of time_from_start from (k+1)·dt when reading:
# Durations are rounded to whole nanoseconds, so allow a little more than that.
TIME_FROM_START_TOLERANCE_S = 1e-6


class PredictedMotion(NamedTuple):
    """The arrays carried by a MultiDOFJointTrajectory."""

    future: np.ndarray  # (H, N, 3) float64, metres
    stamp_ns: int
    frame_id: str
    joint_names: tuple[str, ...]
    dt_s: float


def trajectory_cdr(
    future: np.ndarray,
    stamp_ns: int,
    frame_id: str,
    joint_names: Sequence[str],
    dt_s: float,
) -> bytes:
    """Return the serialised trajectory message of an (H, N, 3) prediction, H >= 1.

    The wire form, written straight from the array (see :mod:`msg_adapters.cdr`):
    what the node publishes and a bag stores. Raises ValueError if the shape is
    wrong, ``len(joint_names) != N`` or ``dt_s`` is not a positive finite number.

    Everything but the stamp and the translations comes from a template kept per frame
    id, joint names, horizon and ``dt_s`` (:func:`_trajectory_template`), so a message
    costs one copy of the template and one array assignment.
    """
    xyz = as_xyz_array(future, ('H', 'N'), 'future')
    horizon, joint_count = xyz.shape[:2]
    if horizon == 0:
        raise ValueError('future must hold at least one horizon step, got H = 0')
    if len(joint_names) != joint_count:
        raise ValueError(
            f'{len(joint_names)} joint names given for {joint_count} joints in future')
    if not (np.isfinite(dt_s) and dt_s > 0):
        raise ValueError(f'dt_s must be a positive finite number of seconds, got {dt_s}')
    template = _trajectory_template(frame_id, tuple(joint_names), horizon, float(dt_s))
    return template.fill(stamp_from_ns(stamp_ns), xyz)


@functools.lru_cache(maxsize=64)
def _trajectory_template(frame_id: str, joint_names: tuple[str, ...], horizon: int,
                         dt_s: float) -> CdrTemplate:
    """The trajectory message at stamp 0 with zero translations, and where those go.

    Each point's transforms are (translation xyz, rotation xyzw) float64 runs; the
    slots are the translations', point by point, joint by joint, x y z.
    """
    joint_count = len(joint_names)
    transforms = np.zeros((joint_count, 7))  # translation xyz, rotation xyzw
    transforms[:, 6] = 1.0
    translation = np.arange(joint_count)[:, None] * 7 + np.arange(3)  # slots within a point
    writer = CdrWriter()
    stamp = writer.header(Time(), frame_id)
    writer.strings(joint_names)
    writer.uint32(horizon)
    slots = []
    for k in range(horizon):
        writer.uint32(joint_count)
        slots.append(writer.float64s(transforms) // 8 + translation)
        writer.uint32(0)  # no velocities
        writer.uint32(0)  # no accelerations
        writer.duration((k + 1) * dt_s)
    return CdrTemplate(writer, [stamp], np.stack(slots))


def trajectory_from_motion(
    future: np.ndarray,
    stamp_ns: int,
    frame_id: str,
    joint_names: Sequence[str],
    dt_s: float,
) -> MultiDOFJointTrajectory:
    """Return the trajectory message of an (H, N, 3) prediction: :func:`trajectory_cdr`, decoded.

    Raises ValueError as :func:`trajectory_cdr` does.
    """
    return deserialize_message(trajectory_cdr(future, stamp_ns, frame_id, joint_names, dt_s),
                               MultiDOFJointTrajectory)


def motion_from_trajectory(msg: MultiDOFJointTrajectory) -> PredictedMotion:
    """Return the arrays of a trajectory message written by :func:`trajectory_from_motion`.

    Raises ValueError if the message has no points, a point's transform count
    differs from the joint-name count, or the points are not evenly spaced at
    (k+1)·dt.
    """
    steps = [(xyz_from_points(t.translation for t in p.transforms),
              seconds_from_duration(p.time_from_start)) for p in msg.points]
    stamp_ns, frame_id = header_fields(msg.header)
    return _checked_motion(steps, stamp_ns, frame_id, tuple(msg.joint_names))


def motion_from_trajectory_cdr(data: bytes) -> PredictedMotion:
    """:func:`motion_from_trajectory` of a serialised trajectory, without building the message.

    Raises ValueError as :func:`motion_from_trajectory` does, and
    ``msg_adapters.cdr.CdrFormatError`` (a ValueError) on bytes that are no trajectory.
    """
    reader = CdrReader(data)
    stamp_ns = reader.stamp_ns()
    frame_id = reader.string()
    joint_names = reader.strings()
    steps = []
    for _ in range(reader.uint32()):
        count = reader.uint32()
        transforms = reader.float64s(7 * count).reshape(count, 7)  # translation, rotation
        reader.float64s(6 * reader.uint32())  # velocities (Twist), not part of the contract
        reader.float64s(6 * reader.uint32())  # accelerations
        sec = reader.int32()
        steps.append((np.ascontiguousarray(transforms[:, :3]), sec + reader.uint32() / 1e9))
    return _checked_motion(steps, stamp_ns, frame_id, joint_names)


def _checked_motion(steps: list[tuple[np.ndarray, float]], stamp_ns: int, frame_id: str,
                    joint_names: tuple[str, ...]) -> PredictedMotion:
    """The motion of (translations (N, 3), time_from_start s) per point, checked."""
    if not steps:
        raise ValueError('trajectory has no points')
    joint_count = len(joint_names)
    for k, (translations, _) in enumerate(steps):
        if len(translations) != joint_count:
            raise ValueError(f'point {k} has {len(translations)} transforms '
                             f'for {joint_count} joint names')
    times_s = np.array([time_s for _, time_s in steps])
    dt_s = float(times_s[-1] / len(times_s))
    index = np.arange(1, len(times_s) + 1)
    if dt_s <= 0 or np.max(np.abs(times_s - index * dt_s)) > TIME_FROM_START_TOLERANCE_S:
        raise ValueError(f'time_from_start {times_s.tolist()} s is not (k+1)*dt for one dt > 0')
    future = np.stack([translations for translations, _ in steps])
    return PredictedMotion(future, stamp_ns, frame_id, joint_names, dt_s)
