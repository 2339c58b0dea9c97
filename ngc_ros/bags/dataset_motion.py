"""Dataset recordings as a body tracker would report them: joints in metres, z up.

One loader per supported format turns a file into `DatasetMotion` through the readers of
`ngc_ros.data`: the CMU clips (BVH, ASF/AMC), Human3.6M and CMU (Li et al.) exp-map text
files through forward kinematics, and NTU RGB+D `.skeleton` files with up to two bodies.
Optionally the joints are mapped onto another layout by name (e.g. `ntu-25`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ngc_ros.bags.errors import BagNotFoundError, DatasetFormatError
from ngc_ros.data import cmu_li, h36m, ntu
from ngc_ros.data.cmu_clips import CLIP_LABELS, load_clip
from ngc_ros.data.expmap_skeletons import H36M_SKELETON, forward_kinematics
from ngc_ros.data.kinematics import y_up_to_z_up
from ngc_ros.data.layouts import get_layout, joint_mapping, remap

# The recordings' true frame rates (Li et al.'s CMU files: see ngc_ros.data.cmu_li).
H36M_FPS = 50.0
NTU_FPS = 30.0
NTU_MAX_BODIES = 2


@dataclass(frozen=True)
class DatasetMotion:
    """Joint positions `(T, bodies, J, 3)` in metres, z up; NaN where a body is absent."""

    positions: np.ndarray
    fps: float
    layout: str
    label: str | None
    source: Path

    @property
    def duration_s(self) -> float:
        """Time from the first to the last frame."""
        return (len(self.positions) - 1) / self.fps


def _clip(path: Path) -> DatasetMotion:
    """A CMU BVH clip, or an AMC clip with its subject's `.asf` beside it."""
    clip = load_clip(path, label=CLIP_LABELS.get(path.stem, ''))
    return DatasetMotion(clip.positions[:, None], clip.fps, clip.layout, clip.label or None,
                         path)


def _h36m(path: Path) -> DatasetMotion:
    """A Human3.6M exp-map recording; the label is the action in its file name."""
    millimetres = forward_kinematics(H36M_SKELETON, h36m.read_recording(path))
    action = path.stem.rsplit('_', 1)[0]
    return DatasetMotion(y_up_to_z_up(millimetres / 1000.0)[:, None], H36M_FPS, 'h36m-32',
                         action if action in h36m.ACTIONS else None, path)


def _cmu_li(path: Path) -> DatasetMotion:
    """A CMU recording of Li et al. through forward kinematics, in metres at 120 Hz."""
    positions = cmu_li.recording_positions(cmu_li.read_recording(path))
    action = path.stem.rsplit('_', 1)[0]
    return DatasetMotion(positions[:, None], cmu_li.RECORDED_RATE_HZ, 'cmu-38',
                         action if action in cmu_li.ACTIONS else None, path)


def _ntu(path: Path) -> DatasetMotion:
    """An NTU RGB+D sample with up to two bodies; all-zero (absent) bodies become NaN."""
    sample = ntu.read_skeleton(path, max_bodies=NTU_MAX_BODIES)
    joints = y_up_to_z_up(sample.joints)
    joints[np.all(sample.joints == 0.0, axis=(-2, -1))] = np.nan
    return DatasetMotion(joints, NTU_FPS, 'ntu-25', ntu.action_name(sample.action), path)


LOADERS: dict[str, tuple[tuple[str, ...], Callable[[Path], DatasetMotion]]] = {
    'h36m': (('.txt',), _h36m),
    'cmu-li': (('.txt',), _cmu_li),
    'bvh': (('.bvh',), _clip),
    'asf-amc': (('.amc',), _clip),
    'ntu': (('.skeleton',), _ntu),
}
"""Format name -> (accepted file suffixes, loader)."""


def load_motion(path: str | Path, fmt: str, layout: str | None = None) -> DatasetMotion:
    """Load `path` as format `fmt`, mapped onto `layout` (default: the dataset's own).

    Missing files raise `BagNotFoundError`; unreadable ones, unknown formats and joints
    that cannot be mapped raise `DatasetFormatError` with the reader's explanation.
    """
    path = Path(path)
    if fmt not in LOADERS:
        raise DatasetFormatError(f'unknown format {fmt!r}; known: {", ".join(LOADERS)}')
    suffixes, loader = LOADERS[fmt]
    if not path.is_file():
        raise BagNotFoundError(f'{path}: no such file')
    if path.suffix.lower() not in suffixes:
        raise DatasetFormatError(f'{path}: a {fmt} file must end in {" or ".join(suffixes)}')
    try:
        motion = loader(path)
        if layout is None or layout == motion.layout:
            return motion
        mapping = joint_mapping(get_layout(motion.layout), get_layout(layout))
        return DatasetMotion(remap(motion.positions, mapping), motion.fps, layout,
                             motion.label, path)
    except FileNotFoundError as err:  # e.g. the .asf beside an .amc
        raise BagNotFoundError(str(err)) from None
    except ValueError as err:  # every reader's format error, and LayoutError
        raise DatasetFormatError(f'{path}: {err}') from None
