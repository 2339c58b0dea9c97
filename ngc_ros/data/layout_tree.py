"""A skeleton layout as immutable data: joint names in storage order and a parent tree.

Pure data and its checks; the registry of named layouts is :mod:`ngc_ros.data.layouts`,
and mappings between layouts are :mod:`ngc_ros.data.joint_map`.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np


class LayoutError(ValueError):
    """A layout definition, layout name or joint mapping is invalid."""


def topological_order(parents: Sequence[int]) -> tuple[int, ...]:
    """Joint indices ordered so that every parent comes before its children.

    Raises :class:`LayoutError` for a parent index out of range or a cycle
    (a joint that is, through its parents, its own ancestor).
    """
    count = len(parents)
    children: list[list[int]] = [[] for _ in range(count)]
    roots = []
    for joint, parent in enumerate(parents):
        if parent == -1:
            roots.append(joint)
        elif 0 <= parent < count and parent != joint:
            children[parent].append(joint)
        else:
            raise LayoutError(f'joint {joint} has invalid parent index {parent}')
    order: list[int] = []
    stack = list(reversed(roots))
    while stack:
        joint = stack.pop()
        order.append(joint)
        stack.extend(reversed(children[joint]))
    if len(order) != count:
        unreachable = sorted(set(range(count)) - set(order))
        raise LayoutError(f'joints {unreachable} are not connected to a root (cycle)')
    return tuple(order)


@dataclass(frozen=True)
class Layout:
    """A named joint tree: ``parents[i]`` is the index of joint *i*'s parent, -1 for a root.

    ``lateral_pairs`` are (left, right) joint names across the hips and the
    shoulders, used to find which way the body faces.
    """

    name: str
    joint_names: tuple[str, ...]
    parents: tuple[int, ...]
    lateral_pairs: tuple[tuple[str, str], ...]

    def __post_init__(self) -> None:
        if len(self.joint_names) != len(self.parents):
            raise LayoutError(f'layout {self.name!r}: {len(self.joint_names)} names but '
                              f'{len(self.parents)} parents')
        duplicates = sorted({n for n in self.joint_names if self.joint_names.count(n) > 1})
        if duplicates:
            raise LayoutError(f'layout {self.name!r}: duplicate joint names {duplicates}')
        try:
            topological_order(self.parents)
        except LayoutError as error:
            raise LayoutError(f'layout {self.name!r}: {error}') from None
        unknown = [n for pair in self.lateral_pairs for n in pair if n not in self.joint_names]
        if unknown:
            raise LayoutError(f'layout {self.name!r}: lateral pair joints {unknown} unknown')

    @property
    def num_joints(self) -> int:
        """Number of joints N."""
        return len(self.joint_names)

    @property
    def root(self) -> int:
        """Index of the (first) root joint."""
        return self.parents.index(-1)

    def index(self, joint_name: str) -> int:
        """Index of a joint by name; :class:`LayoutError` naming the layout if absent."""
        try:
            return self.joint_names.index(joint_name)
        except ValueError:
            raise LayoutError(f'layout {self.name!r} has no joint {joint_name!r}') from None

    def edges(self) -> tuple[tuple[int, int], ...]:
        """The bones as (child, parent) index pairs, in joint order."""
        return tuple((child, parent) for child, parent in enumerate(self.parents) if parent >= 0)

    def adjacency(self) -> np.ndarray:
        """Symmetric N x N 0/1 matrix (float64) of the bones, zero diagonal."""
        matrix = np.zeros((self.num_joints, self.num_joints))
        for child, parent in self.edges():
            matrix[child, parent] = matrix[parent, child] = 1.0
        return matrix


def layout_from_parents(name: str, joints: Sequence[tuple[str, str | None]],
                        lateral_pairs: tuple[tuple[str, str], ...]) -> Layout:
    """Build a layout from (joint, parent name or None) pairs, in storage order."""
    names = tuple(joint for joint, _ in joints)
    parents = tuple(-1 if parent is None else names.index(parent) for _, parent in joints)
    return Layout(name, names, parents, lateral_pairs)
