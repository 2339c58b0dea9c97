"""Acclaim ASF skeletons and AMC motions (the CMU Mocap format), with forward kinematics.

ASF sections read: ``:version``, ``:name``, ``:units`` (mass, length, angle),
``:documentation`` (skipped), ``:root`` (order, axis, position, orientation),
``:bonedata`` (``begin``/``end`` blocks with id, name, direction, length,
axis + order, dof, limits) and ``:hierarchy``. AMC: ``:FULLY-SPECIFIED``,
``:DEGREES``/``:RADIANS`` (degrees unless ``:RADIANS``), then per frame its
number and one ``bone value...`` line per bone. ``#`` starts a comment line.

Kinematics (the Acclaim convention, as in the CMU reference parsers): a bone's
``axis`` angles give its local frame ``C`` and its AMC dof values a rotation
``M``, both applied in the listed order (``XYZ`` / ``rx ry rz`` mean
``Rz @ Ry @ Rx``). The bone's global rotation is
``G = G_parent @ C @ M @ C^-1`` and its end point is
``end_parent + G @ (length * direction)``, with ``direction`` given in the
global rest frame. The root's rotation uses the RX/RY/RZ of ``order`` and its
``orientation`` (with ``axis``) as ``C``.

Positions come out in metres in the file's Y-up frame (see
:func:`ngc_ros.data.kinematics.y_up_to_z_up`): CMU's length unit is
``1/length`` inches (``length 0.45``), i.e. metres = value / 0.45 * 2.54 / 100.
CMU records at 120 Hz (:data:`CMU_FPS`); AMC files do not state their rate.
"""
from __future__ import annotations

import re
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ngc_ros.data.kinematics import rotation_sequence
from ngc_ros.data.layouts import LayoutError, topological_order

#: Frame rate of the CMU Mocap database's AMC files.
CMU_FPS = 120.0

_ROTATION_DOFS = ('rx', 'ry', 'rz')
_LIMIT = re.compile(r'^\(\s*(\S+)\s+(\S+)\s*\)$')


class AsfFormatError(ValueError):
    """An ASF file does not follow the format; the message names the file and line."""


class AmcFormatError(ValueError):
    """An AMC file does not follow the format (or its ASF); the message names file and line."""


@dataclass(frozen=True)
class AsfBone:
    """One ``:bonedata`` block. Angles in radians; ``direction`` is a unit vector."""

    id: int
    name: str
    parent: str
    direction: np.ndarray
    length: float
    axis_rad: np.ndarray
    axis_order: str
    dof: tuple[str, ...]
    limits_rad: tuple[tuple[float, float], ...]


@dataclass(frozen=True)
class AsfSkeleton:
    """An ASF file: units, root definition and bones in ``:bonedata`` order."""

    name: str
    length_unit: float
    angle_unit: str
    root_order: tuple[str, ...]
    root_axis: str
    root_position: np.ndarray
    root_orientation_rad: np.ndarray
    bones: tuple[AsfBone, ...]

    @property
    def joint_names(self) -> tuple[str, ...]:
        """``root`` then the bone names: the points :func:`amc_positions` returns."""
        return ('root',) + tuple(bone.name for bone in self.bones)

    @property
    def parents(self) -> tuple[int, ...]:
        """Parent index of each point in :attr:`joint_names` (-1 for the root)."""
        names = self.joint_names
        return (-1,) + tuple(names.index(bone.parent) for bone in self.bones)

    @property
    def metres_per_unit(self) -> float:
        """Metres per file length unit: the unit is ``1 / length_unit`` inches."""
        return 0.0254 / self.length_unit


@dataclass(frozen=True)
class AmcMotion:
    """An AMC file: frame numbers ``(T,)`` and each bone's dof values ``(T, k)`` as written.

    Angles are in degrees when ``degrees`` (``:DEGREES``), else radians;
    root translations are in the ASF length unit.
    """

    frame_numbers: np.ndarray
    values: Mapping[str, np.ndarray]
    degrees: bool
    source: Path

    @property
    def frame_count(self) -> int:
        """Number of frames T."""
        return len(self.frame_numbers)


def _content_lines(path: Path) -> Iterator[tuple[int, str]]:
    """(line number, stripped text) of the non-blank, non-comment lines of a file."""
    text = path.read_text(encoding='ascii', errors='replace')
    for number, line in enumerate(text.splitlines(), start=1):
        line = line.strip()
        if line and not line.startswith('#'):
            yield number, line


def _floats(path: Path, number: int, words: list[str], count: int, what: str) -> np.ndarray:
    """``count`` floats from ``words`` or an :class:`AsfFormatError` at ``number``."""
    if len(words) == count:
        try:
            return np.array([float(w) for w in words])
        except ValueError:
            pass
    raise AsfFormatError(f'{path}:{number}: {what} needs {count} numbers, found '
                         f'{" ".join(words)!r}')


class _AsfReader:
    """Line-by-line ASF parser; one method per section."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.lines = list(_content_lines(path))
        self.position = 0
        self.fields: dict[str, object] = {'name': '', 'length': 1.0, 'angle': 'deg'}
        self.bones: list[dict[str, object]] = []
        self.hierarchy: dict[str, str] = {}

    def error(self, number: int, message: str) -> AsfFormatError:
        """An error located at line ``number``."""
        return AsfFormatError(f'{self.path}:{number}: {message}')

    def section_lines(self) -> Iterator[tuple[int, list[str]]]:
        """The lines of the current section (up to the next ``:keyword``), split in words."""
        while self.position < len(self.lines) and not self.lines[self.position][1].startswith(
                ':'):
            number, line = self.lines[self.position]
            self.position += 1
            yield number, line.split()

    def angle(self, values: np.ndarray) -> np.ndarray:
        """File angles -> radians."""
        return np.deg2rad(values) if self.fields['angle'] == 'deg' else values

    def read(self) -> AsfSkeleton:
        """Dispatch each ``:section`` line to its handler, then assemble the skeleton."""
        handlers = {':version': self.skip_section, ':name': self.name_section,
                    ':documentation': self.skip_section, ':units': self.units_section,
                    ':root': self.root_section, ':bonedata': self.bonedata_section,
                    ':hierarchy': self.hierarchy_section}
        while self.position < len(self.lines):
            number, line = self.lines[self.position]
            self.position += 1
            keyword, _, argument = line.partition(' ')
            if keyword not in handlers:
                raise self.error(number, f'expected one of {", ".join(handlers)}, found '
                                 f'{keyword!r}')
            handlers[keyword](argument.strip())
        return self.build()

    def skip_section(self, _argument: str) -> None:
        """Ignore a section's lines (``:version``, ``:documentation``)."""
        list(self.section_lines())

    def name_section(self, argument: str) -> None:
        """``:name NAME``."""
        self.fields['name'] = argument
        self.skip_section(argument)

    def units_section(self, _argument: str) -> None:
        """``mass``, ``length`` and ``angle`` lines."""
        for number, words in self.section_lines():
            if len(words) != 2 or words[0] not in ('mass', 'length', 'angle'):
                raise self.error(number, f'expected "mass|length|angle VALUE", found {words}')
            if words[0] == 'angle':
                if words[1] not in ('deg', 'rad'):
                    raise self.error(number, f"angle unit must be 'deg' or 'rad', not {words[1]!r}")
                self.fields['angle'] = words[1]
            else:
                self.fields[words[0]] = float(_floats(self.path, number, words[1:], 1, words[0])[0])
        if not self.fields['length'] > 0:
            raise AsfFormatError(f'{self.path}: length unit must be positive')

    def root_section(self, _argument: str) -> None:
        """``order``, ``axis``, ``position`` and ``orientation`` lines."""
        for number, words in self.section_lines():
            key, values = words[0], words[1:]
            if key == 'order':
                self.fields['order'] = tuple(v.upper() for v in values)
            elif key == 'axis':
                self.fields['axis'] = values[0].upper() if values else ''
            elif key in ('position', 'orientation'):
                self.fields[key] = _floats(self.path, number, values, 3, key)
            else:
                raise self.error(number, f'unknown :root field {key!r}')
        order = self.fields.get('order', ())
        if sorted(order) != ['RX', 'RY', 'RZ', 'TX', 'TY', 'TZ']:
            raise AsfFormatError(f'{self.path}: :root order must list TX TY TZ RX RY RZ once '
                                 f'each, found {order}')

    def bonedata_section(self, _argument: str) -> None:
        """``begin`` ... ``end`` blocks, one per bone."""
        bone: dict[str, object] | None = None
        for number, words in self.section_lines():
            key = words[0]
            if key == 'begin':
                bone = {'line': number, 'dof': (), 'limits': [], 'axis_order': 'XYZ'}
            elif bone is None:
                raise self.error(number, f"expected 'begin', found {key!r}")
            elif key == 'end':
                self.bones.append(self.check_bone(bone))
                bone = None
            else:
                self.bone_field(bone, number, key, words[1:])
        if bone is not None:
            raise self.error(bone['line'], "bone block without 'end'")

    def bone_field(self, bone: dict[str, object], number: int, key: str,
                   values: list[str]) -> None:
        """Store one ``key values...`` line of a bone block."""
        if key == 'id':
            bone['id'] = int(_floats(self.path, number, values, 1, 'id')[0])
        elif key == 'name':
            bone['name'] = ' '.join(values)
        elif key == 'direction':
            bone['direction'] = _floats(self.path, number, values, 3, 'direction')
        elif key == 'length':
            bone['length'] = float(_floats(self.path, number, values, 1, 'length')[0])
        elif key == 'axis':
            bone['axis'] = self.angle(_floats(self.path, number, values[:3], 3, 'axis'))
            bone['axis_order'] = values[3].upper() if len(values) > 3 else 'XYZ'
        elif key == 'dof':
            unsupported = [v for v in values if v not in _ROTATION_DOFS]
            if unsupported:
                raise self.error(number, f'dof {unsupported} not supported (only rx ry rz)')
            bone['dof'] = tuple(values)
        elif key == 'limits' or key.startswith('('):
            text = ' '.join(values if key == 'limits' else [key] + values)
            match = _LIMIT.match(text)
            if match is None:
                raise self.error(number, f'limits must read "(min max)", found {text!r}')
            limit = _floats(self.path, number, [match[1], match[2]], 2, 'limits')
            bone['limits'].append(tuple(self.angle(limit)))
        else:
            raise self.error(number, f'unknown bone field {key!r}')

    def check_bone(self, bone: dict[str, object]) -> dict[str, object]:
        """Check a finished bone block has its required fields and consistent limits."""
        missing = [k for k in ('id', 'name', 'direction', 'length', 'axis') if k not in bone]
        if missing:
            raise self.error(bone['line'], f'bone block lacks {", ".join(missing)}')
        if any(other['name'] == bone['name'] for other in self.bones):
            raise self.error(bone['line'], f'bone name {bone["name"]!r} used twice')
        if bone['limits'] and len(bone['limits']) != len(bone['dof']):
            raise self.error(bone['line'], f'bone {bone["name"]!r}: {len(bone["limits"])} '
                             f'limits for {len(bone["dof"])} dofs')
        norm = np.linalg.norm(bone['direction'])
        if norm == 0:
            raise self.error(bone['line'], f'bone {bone["name"]!r} has a zero direction')
        bone['direction'] = bone['direction'] / norm
        return bone

    def hierarchy_section(self, _argument: str) -> None:
        """``begin``, lines ``parent child...``, ``end``."""
        lines = list(self.section_lines())
        if not lines or lines[0][1] != ['begin'] or lines[-1][1] != ['end']:
            raise AsfFormatError(f'{self.path}: :hierarchy must be a begin ... end block')
        known = {'root'} | {str(b['name']) for b in self.bones}
        for number, (parent, *children) in lines[1:-1]:
            for name in [parent, *children]:
                if name not in known:
                    raise self.error(number, f'hierarchy names unknown bone {name!r}')
            for child in children:
                self.hierarchy[child] = parent

    def build(self) -> AsfSkeleton:
        """The skeleton, after checking every bone has a parent and the tree has no cycle."""
        orphans = [b['name'] for b in self.bones if b['name'] not in self.hierarchy]
        if not self.bones or orphans:
            raise AsfFormatError(f'{self.path}: bones without a parent in :hierarchy: {orphans}'
                                 if self.bones else f'{self.path}: no :bonedata bones')
        if 'order' not in self.fields:
            raise AsfFormatError(f'{self.path}: no :root section')
        bones = tuple(AsfBone(int(b['id']), str(b['name']), self.hierarchy[str(b['name'])],
                              b['direction'], float(b['length']), b['axis'],
                              str(b['axis_order']), b['dof'], tuple(b['limits']))
                      for b in self.bones)
        skeleton = AsfSkeleton(
            str(self.fields['name']), float(self.fields['length']), str(self.fields['angle']),
            self.fields['order'], str(self.fields.get('axis', 'XYZ')),
            self.fields.get('position', np.zeros(3)),
            self.angle(self.fields.get('orientation', np.zeros(3))), bones)
        try:
            topological_order(skeleton.parents)
        except LayoutError as error:
            raise AsfFormatError(f'{self.path}: :hierarchy is not a tree: {error}') from None
        return skeleton


def read_asf(path: Path | str) -> AsfSkeleton:
    """Parse an ASF skeleton; :class:`AsfFormatError` (file and line) on any deviation."""
    return _AsfReader(Path(path)).read()


def read_amc(path: Path | str) -> AmcMotion:
    """Parse an AMC motion; :class:`AmcFormatError` (file and line) on any deviation.

    Every frame must list the same bones with the same number of values as
    the first frame.
    """
    path = Path(path)
    degrees = True
    frame_numbers: list[int] = []
    rows: dict[str, list[list[float]]] = {}
    frame_bones: list[str] = []
    frame_line = 0

    def close_frame() -> None:
        if len(frame_numbers) > 1 and len(frame_bones) != len(rows):
            missing = [b for b in rows if b not in frame_bones]
            raise AmcFormatError(f'{path}:{frame_line}: frame {frame_numbers[-1]} lacks '
                                 f'bones {missing}')

    for number, line in _content_lines(path):
        if line.startswith(':'):
            if frame_numbers:
                raise AmcFormatError(f'{path}:{number}: keyword {line!r} after the first frame')
            degrees = degrees and line.upper() != ':RADIANS'
            continue
        words = line.split()
        if len(words) == 1 and words[0].isdigit():
            close_frame()
            frame_numbers.append(int(words[0]))
            frame_bones, frame_line = [], number
            continue
        if not frame_numbers:
            raise AmcFormatError(f'{path}:{number}: bone values before the first frame number')
        bone = words[0]
        try:
            values = [float(w) for w in words[1:]]
        except ValueError:
            raise AmcFormatError(f'{path}:{number}: non-numeric value for bone {bone!r}') from None
        if bone in frame_bones:
            raise AmcFormatError(f'{path}:{number}: bone {bone!r} given twice in one frame')
        if len(frame_numbers) == 1:
            rows[bone] = []
        elif bone not in rows or len(values) != len(rows[bone][0]):
            expected = len(rows[bone][0]) if bone in rows else 'no'
            raise AmcFormatError(f'{path}:{number}: bone {bone!r} has {len(values)} values, the '
                                 f'first frame has {expected}')
        rows[bone].append(values)
        frame_bones.append(bone)
    close_frame()
    if not frame_numbers:
        raise AmcFormatError(f'{path}: no frames')
    return AmcMotion(np.array(frame_numbers),
                     {bone: np.array(v, dtype=np.float64).reshape(len(v), -1)
                      for bone, v in rows.items()}, degrees, path)


def _listed_order_rotation(angles: np.ndarray, axes: str) -> np.ndarray:
    """Rotations applied in the listed order: 'XYZ' -> ``Rz @ Ry @ Rx`` (extrinsic)."""
    return rotation_sequence(angles[..., ::-1], axes[::-1])


def _checked_values(motion: AmcMotion, name: str, count: int) -> np.ndarray:
    """The ``(T, count)`` values of ``name`` or an error naming the mismatch."""
    values = motion.values.get(name)
    if values is None and count == 0:
        return np.zeros((motion.frame_count, 0))
    if values is None or values.shape[1] != count:
        found = 'none' if values is None else values.shape[1]
        raise AmcFormatError(f'{motion.source}: gives {found} values for {name!r}, its ASF '
                             f'has {count} dofs')
    return values


def amc_positions(skeleton: AsfSkeleton, motion: AmcMotion) -> np.ndarray:
    """Points ``(T, 1 + bones, 3)`` in metres (Y-up): the root, then each bone's end point.

    Order is :attr:`AsfSkeleton.joint_names`. Raises :class:`AmcFormatError`
    when the motion's values do not fit the skeleton's dofs.
    """
    unknown = sorted(set(motion.values) - set(skeleton.joint_names))
    if unknown:
        raise AmcFormatError(f'{motion.source}: has bones {unknown} that the ASF lacks')
    order = skeleton.root_order
    root_values = _checked_values(motion, 'root', len(order))
    rotation_columns = [i for i, channel in enumerate(order) if channel.startswith('R')]
    root_axes = ''.join(order[i][1] for i in rotation_columns)
    translation = root_values[:, [order.index(axis) for axis in ('TX', 'TY', 'TZ')]]
    to_radians = np.deg2rad if motion.degrees else np.asarray
    rotations = {'root': _in_frame(skeleton.root_orientation_rad, skeleton.root_axis,
                                   _listed_order_rotation(
                                       to_radians(root_values[:, rotation_columns]), root_axes))}
    points = {'root': skeleton.root_position + translation}
    for bone in _parents_first(skeleton):
        values = to_radians(_checked_values(motion, bone.name, len(bone.dof)))
        local = _listed_order_rotation(values, ''.join(d[1].upper() for d in bone.dof))
        rotation = rotations[bone.parent] @ _in_frame(bone.axis_rad, bone.axis_order, local)
        rotations[bone.name] = rotation
        points[bone.name] = points[bone.parent] + rotation @ (bone.length * bone.direction)
    return np.stack([points[name] for name in skeleton.joint_names], axis=1) * (
        skeleton.metres_per_unit)


def _in_frame(axis_rad: np.ndarray, axis_order: str, rotation: np.ndarray) -> np.ndarray:
    """``C @ rotation @ C^-1``: a rotation given in the frame ``C`` of ASF ``axis`` angles."""
    frame = _listed_order_rotation(axis_rad, axis_order)
    return frame @ rotation @ frame.T


def _parents_first(skeleton: AsfSkeleton) -> list[AsfBone]:
    """The bones ordered so that each comes after its parent bone."""
    return [skeleton.bones[i - 1] for i in topological_order(skeleton.parents) if i > 0]
