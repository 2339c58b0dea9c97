"""Error measures of the motion-prediction literature, per predicted frame.

Both take predictions and ground truth as ``(B, H, D)`` exp-map frames (root
position, then one exp-map per joint) and return each sequence's error at each of
the ``H`` frames, ``(B, H)``; the benchmarks report the mean over the ``B`` sequences.
"""
from __future__ import annotations

import numpy as np

from ngc_ros.data.expmap_skeletons import ExpmapSkeleton, forward_kinematics
from ngc_ros.data.rotations import expmap_to_euler

#: Euler dimensions whose ground truth varies less than this (std over the
#: scored frames of a sequence) are left out, as in Martinez et al.
CONSTANT_DIM_STD = 1e-4
#: Root position and root rotation: zeroed before scoring (no global motion).
GLOBAL_VALUES = 6


class PredictionShapeError(ValueError):
    """Predicted frames do not match the ground truth they are scored against."""


def _check_pair(predicted: np.ndarray, target: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Both arrays as float64 ``(B, H, D)`` of equal shape with ``D`` a multiple of 3."""
    predicted = np.asarray(predicted, dtype=np.float64)
    target = np.asarray(target, dtype=np.float64)
    if predicted.shape != target.shape or target.ndim != 3 or target.shape[-1] % 3:
        raise PredictionShapeError(
            f'prediction of shape {predicted.shape} cannot be scored against ground truth of '
            f'shape {target.shape} (both must be (sequences, frames, 3 * k))')
    if not np.isfinite(predicted).all():
        raise PredictionShapeError('prediction contains NaN or infinite values')
    return predicted, target


def euler_channels(frames: np.ndarray) -> np.ndarray:
    """Frames with every exp-map triple (values 3 onward) replaced by its Euler angles."""
    out = np.array(frames, dtype=np.float64)
    triples = out[..., 3:].reshape(out.shape[:-1] + (-1, 3))
    out[..., 3:] = expmap_to_euler(triples).reshape(out.shape[:-1] + (-1,))
    return out


def used_euler_dims(target_euler: np.ndarray) -> np.ndarray:
    """Boolean ``(B, D)``: dimensions of each sequence the Euler error includes.

    The global values are zeroed first (so never used), then a dimension is
    used when its ground-truth std over the sequence's scored frames exceeds
    :data:`CONSTANT_DIM_STD`.
    """
    gt = np.array(target_euler, dtype=np.float64)
    gt[..., :GLOBAL_VALUES] = 0.0
    return gt.std(axis=1) > CONSTANT_DIM_STD


def euler_angle_error(predicted: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Martinez et al.'s angle error in Euler space, ``(B, H)`` radians.

    Per sequence and frame: the Euclidean norm, over :func:`used_euler_dims`,
    of the difference of Euler channels (the benchmarks average it over sequences).
    """
    predicted, target = _check_pair(predicted, target)
    pred_euler, gt_euler = euler_channels(predicted), euler_channels(target)
    used = used_euler_dims(gt_euler)[:, None, :]
    squared = np.where(used, (pred_euler - gt_euler) ** 2, 0.0)
    return np.sqrt(squared.sum(axis=-1))


def mean_joint_position_error(predicted: np.ndarray, target: np.ndarray,
                              skeleton: ExpmapSkeleton) -> np.ndarray:
    """Mean per-joint position error ``(B, H)`` in the skeleton's units (mm for H3.6M).

    Both sequences go through forward kinematics with the global values
    zeroed (as Mao et al. do); the Euclidean joint distances are averaged over
    all joints (the benchmarks average over sequences too).
    """
    predicted, target = _check_pair(predicted, target)
    pred, gt = predicted.copy(), target.copy()
    pred[..., :GLOBAL_VALUES] = 0.0
    gt[..., :GLOBAL_VALUES] = 0.0
    distances = np.linalg.norm(
        forward_kinematics(skeleton, pred) - forward_kinematics(skeleton, gt), axis=-1)
    return distances.mean(axis=2)
