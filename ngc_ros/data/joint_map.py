"""Joint maps: every joint of one layout as a source joint or a fixed blend of source joints.

Trackers do not all place the same points on the body. A map from a tracker's layout onto a
model's layout gives each model joint either

* a tracker joint (``'LEFT_WRIST'``): the same anatomical point, copied; or
* a :class:`Blend`, a synthesised point ``sum_i w_i * p_i`` over tracker joints whose
  weights sum to 1: a midpoint (the pelvis centre between the two hips), a point along a
  bone, or one extrapolated beyond a bone's end (a finger tip along wrist -> knuckles).

Weights that sum to 1 make the combination affine: the synthesised point moves rigidly
with the body and does not depend on the sensor's origin or on how its axes point, so
mapping and then changing frames is the same as changing frames and then mapping.

A map is built once (:func:`build_joint_map`, from a table of ``model joint -> entry``) and
applied to whole arrays of frames by :func:`remap`, vectorised over frames and joints:
copied joints by one index lookup (exact copies), synthesised ones by one weighted sum
over each blend's own sources. A joint the map does not read (a tracker's NaN for a lost
finger) cannot spoil any joint, and one it reads spoils only the joints made from it.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ngc_ros.data.layout_tree import Layout, LayoutError

#: How far from 1 a blend's weights may sum (float rounding of hand-written fractions).
WEIGHT_SUM_TOLERANCE = 1e-9


@dataclass(frozen=True)
class Blend:
    """A synthesised joint: ``sum(weight * source joint)``, weights summing to 1.

    ``why`` says which point of the body it stands for and why these weights, so that
    every synthesised joint carries its own justification into docs and logs.
    """

    weights: tuple[tuple[str, float], ...]
    why: str

    def __post_init__(self) -> None:
        names = [name for name, _ in self.weights]
        if not names:
            raise LayoutError('a blend needs at least one source joint')
        if len(set(names)) != len(names):
            raise LayoutError(f'a blend names a source joint twice: {names}')
        total = sum(weight for _, weight in self.weights)
        if abs(total - 1.0) > WEIGHT_SUM_TOLERANCE:
            raise LayoutError(f'blend weights must sum to 1, got {total:g} ({names})')
        if not self.why.strip():
            raise LayoutError(f'a blend of {names} must say why')

    @property
    def sources(self) -> tuple[str, ...]:
        """The source joints it combines."""
        return tuple(name for name, _ in self.weights)


def mean_of(*joints: str, why: str) -> Blend:
    """The centroid of ``joints`` (a midpoint for two)."""
    return Blend(tuple((joint, 1.0 / len(joints)) for joint in joints), why)


def beyond(base: str, end: str, fraction: float, why: str) -> Blend:
    """The point ``fraction`` of the bone ``base -> end`` past ``end``: end + f (end - base)."""
    return Blend(((end, 1.0 + fraction), (base, -fraction)), why)


def blend_of(parts: Mapping[str | Blend, float], why: str) -> Blend:
    """A weighted sum of joints and of other blends (expanded into joints), e.g. a point
    halfway between a joint and a synthesised one."""
    weights: dict[str, float] = {}
    for part, weight in parts.items():
        for name, inner in (part.weights if isinstance(part, Blend) else ((part, 1.0),)):
            weights[name] = weights.get(name, 0.0) + weight * inner
    return Blend(tuple(weights.items()), why)


#: A table entry: the source joint copied, or the blend that makes the joint.
Entry = str | Blend
#: Destination joint name -> entry; a destination joint not listed is copied from the source
#: joint of the same name.
JointTable = Mapping[str, Entry]


@dataclass(frozen=True, eq=False)
class JointMap:
    """A built map from layout ``source`` onto layout ``target``; apply it with :func:`remap`.

    Target joints ``copied_rows`` are source joints ``copied_from``, unchanged. Target joint
    ``blended_rows[b]`` is ``sum_p blend_weights[b, p] * source[blend_sources[b, p]]``: each
    blend reads only its own source joints (rows are padded with a zero weight on one of
    them), so a NaN in one source spoils only the joints made from it. ``synthesised``
    names the target joints that are blends, in target order.
    """

    source: str
    target: str
    source_count: int
    target_count: int
    copied_rows: np.ndarray     # (C,) int64 target indices
    copied_from: np.ndarray     # (C,) int64 source indices
    blended_rows: np.ndarray    # (B,) int64 target indices
    blend_sources: np.ndarray   # (B, P) int64 source indices
    blend_weights: np.ndarray   # (B, P) float64
    synthesised: tuple[str, ...]

    @property
    def matrix(self) -> np.ndarray:
        """The whole map as one (target joints x source joints) weight matrix."""
        matrix = np.zeros((self.target_count, self.source_count))
        matrix[self.copied_rows, self.copied_from] = 1.0
        rows = np.broadcast_to(self.blended_rows[:, None], self.blend_sources.shape)
        np.add.at(matrix, (rows, self.blend_sources), self.blend_weights)
        return matrix

    @property
    def used_sources(self) -> np.ndarray:
        """Sorted indices of the source joints the map reads."""
        return np.union1d(self.copied_from, self.blend_sources).astype(np.int64)


def _absent_sources(entry: Entry, src: Layout) -> list[str]:
    """The source joints ``entry`` needs that ``src`` lacks."""
    wanted = entry.sources if isinstance(entry, Blend) else (entry,)
    return [source for source in wanted if source not in src.joint_names]


def build_joint_map(src: Layout, dst: Layout, table: JointTable) -> JointMap:
    """The map that makes each joint of ``dst`` from ``src`` as ``table`` says.

    A joint of ``dst`` missing from ``table`` is copied from the ``src`` joint of the same
    name. Raises :class:`LayoutError` naming every ``dst`` joint that ``src`` cannot supply
    (with the source names it looked for), so a tracker that lacks a joint the model needs
    is refused with the whole list at once.
    """
    unknown = sorted(set(table) - set(dst.joint_names))
    if unknown:
        raise LayoutError(f'joint table for {src.name!r} -> {dst.name!r} names joints '
                          f'{unknown} that {dst.name!r} does not have')
    entries = [table.get(name, name) for name in dst.joint_names]
    missing = []
    for name, entry in zip(dst.joint_names, entries, strict=True):
        absent = _absent_sources(entry, src)
        if absent and isinstance(entry, Blend):
            missing.append(f'{name} (made from {", ".join(map(repr, absent))})')
        elif absent:
            missing.append(name if entry == name else f'{name} (as {entry!r})')
    if missing:
        raise LayoutError(f'cannot map layout {src.name!r} onto {dst.name!r}: no source for '
                          f'{", ".join(missing)}')
    copied = [(row, src.index(entry)) for row, entry in enumerate(entries)
              if not isinstance(entry, Blend)]
    blends = [(row, entry) for row, entry in enumerate(entries) if isinstance(entry, Blend)]
    width = max((len(entry.weights) for _, entry in blends), default=0)
    sources = np.zeros((len(blends), width), dtype=np.int64)
    weights = np.zeros((len(blends), width))
    for b, (_, entry) in enumerate(blends):
        indices = [src.index(name) for name in entry.sources]
        sources[b] = indices + [indices[0]] * (width - len(indices))
        weights[b, :len(indices)] = [weight for _, weight in entry.weights]
    for array in (sources, weights):
        array.flags.writeable = False
    return JointMap(
        source=src.name, target=dst.name, source_count=src.num_joints,
        target_count=dst.num_joints,
        copied_rows=np.array([row for row, _ in copied], dtype=np.int64),
        copied_from=np.array([source for _, source in copied], dtype=np.int64),
        blended_rows=np.array([row for row, _ in blends], dtype=np.int64),
        blend_sources=sources, blend_weights=weights,
        synthesised=tuple(dst.joint_names[row] for row, _ in blends))


def remap(frames: np.ndarray, mapping: JointMap) -> np.ndarray:
    """Frames ``(..., M, 3)`` in the map's source layout -> ``(..., N, 3)`` in its target.

    Copied joints are exact copies; synthesised ones are computed in the frames' float type
    (float64 for integer input). The result is a new array.
    """
    frames = np.asarray(frames)
    if frames.ndim < 2 or frames.shape[-1] != 3:
        raise LayoutError(f'frames must have shape (..., joints, 3), got {frames.shape}')
    if frames.shape[-2] != mapping.source_count:
        raise LayoutError(f'mapping {mapping.source!r} -> {mapping.target!r} needs '
                          f'{mapping.source_count} source joints, frames have '
                          f'{frames.shape[-2]}')
    dtype = frames.dtype if np.issubdtype(frames.dtype, np.floating) else np.float64
    out = np.empty(frames.shape[:-2] + (mapping.target_count, 3), dtype=dtype)
    out[..., mapping.copied_rows, :] = frames[..., mapping.copied_from, :]
    if len(mapping.blended_rows):
        sources = frames[..., mapping.blend_sources, :].astype(dtype, copy=False)
        out[..., mapping.blended_rows, :] = np.einsum(
            'bp,...bpc->...bc', mapping.blend_weights.astype(dtype, copy=False), sources)
    return out
