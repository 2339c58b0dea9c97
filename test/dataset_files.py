"""Writers of small dataset files in the published layouts, shared by both test lanes."""
from __future__ import annotations

from pathlib import Path

import numpy as np


def write_frames(path: Path, frames: np.ndarray) -> None:
    """One frame per line, comma-separated: the text layout of Martinez et al.'s H3.6M
    release and of Li et al.'s CMU release."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(''.join(','.join(f'{v:.9g}' for v in frame) + '\n' for frame in frames))


def body_block(body_id: str, joints: np.ndarray, joint_count: int = 25) -> list[str]:
    """One NTU RGB+D body in the published .skeleton layout: info line, joint count,
    12-value joint lines."""
    lines = [f'{body_id} 0 1 1 1 1 0 0.02764709 0.05745083 2', str(joint_count)]
    for x, y, z in joints[:joint_count]:
        lines.append(f'{x:.7g} {y:.7g} {z:.7g} 277.419 191.8218 1036.233 519.1677 '
                     '-0.2059419 0.05349901 0.9692109 -0.1239193 2')
    return lines
