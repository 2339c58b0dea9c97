"""The dataset registry: every entry reads its published layout, and the CLIs use its names.

Each reader gets a tiny file at the very path the published release puts it (a cut of a
real CMU clip for the clips), so a reader or a layout that drifts from the release fails
here; the tools' choices must be the registry's names, and the old names must still work.
"""

from __future__ import annotations

import lzma
import shutil

import numpy as np
import pytest

from ngc_ros.cli.convert import build_parser as convert_parser
from ngc_ros.cli.convert import main as convert
from ngc_ros.cli.evaluate import build_parser as evaluate_parser
from ngc_ros.cli.train import build_parser as train_parser
from ngc_ros.data.cmu_clips import default_cmu_dir
from ngc_ros.data.datasets import (
    ALIASES,
    DATASETS,
    RECORDING_FORMATS,
    dataset,
    load_motion,
    names,
)
from ngc_ros.data.errors import DatasetFormatError, DatasetNotFoundError, UnknownDatasetError
from ngc_ros.data.expmap_skeletons import CMU_LI_SKELETON, H36M_SKELETON
from ngc_ros.evaluation.dataset_benchmarks import BENCHMARKS, EVALUATED

CMU = default_cmu_dir()
needs_cmu = pytest.mark.skipif(not (CMU / '131_01.bvh').exists(), reason='CMU clips absent')
FRAMES = 4


def _motion_text(path, values_per_frame):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text('\n'.join(','.join(['0.1'] * values_per_frame) for _ in range(FRAMES)))
    return path


def _xz(path, write):
    """``write`` a text file, then compress it to ``path`` (``.txt.xz``) with xz."""
    text = write(path.with_suffix(''))
    path.write_bytes(lzma.compress(text.read_bytes()))
    text.unlink()
    return path


def _ntu(path):
    joint = '0.1 0.2 3.0 277 191 1036 519 -0.2 0.05 0.96 -0.12 2'
    body = ['72057594037931101 0 1 1 1 1 0 0.02 0.05 2', '25'] + [joint] * 25
    path.write_text('\n'.join([str(FRAMES)] + (['1'] + body) * FRAMES) + '\n')
    return path


def _bvh(path):
    """The first frames of CMU 131_01, its header untouched but for the frame count."""
    lines = (CMU / '131_01.bvh').read_text().splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith('Frames:'))
    path.write_text('\n'.join(lines[:start] + [f'Frames: {FRAMES}']
                              + lines[start + 1:start + 2 + FRAMES]) + '\n')
    return path


def _amc(path):
    """The first frames of CMU 01_01, with its subject's .asf beside it."""
    shutil.copy(CMU / '01.asf', path.parent / '01.asf')
    lines = (CMU / '01_01.amc').read_text().splitlines()
    end = lines.index(str(FRAMES + 1))
    path.write_text('\n'.join(lines[:end]) + '\n')
    return path


#: Dataset -> (path under DIR as the release lays it out, writer, joints, label).
PUBLISHED = {
    'h36m': ('S5/walking_1.txt', lambda p: _motion_text(p, H36M_SKELETON.values_per_frame),
             32, 'walking'),
    'cmu-li': ('test/basketball/basketball_1.txt',
               lambda p: _motion_text(p, CMU_LI_SKELETON.values_per_frame), 38, 'basketball'),
    'cmu-li-positions': ('train/jumping/jumping_2.txt',
                         lambda p: _motion_text(p, CMU_LI_SKELETON.values_per_frame), 38,
                         'jumping'),
    'ntu': ('S001C002P003R002A058.skeleton', _ntu, 25, 'handshaking'),
    # The folder holding both releases; an H3.6M file compressed as the shipped copy is.
    'h36m-cmu-positions': ('h36m/S1/eating_2.txt.xz', lambda p: _xz(
        p, lambda q: _motion_text(q, H36M_SKELETON.values_per_frame)), 32, 'eating'),
}


def test_every_dataset_is_covered_here():
    assert set(PUBLISHED) | {'cmu-clips'} == set(DATASETS)


@pytest.mark.parametrize('name', sorted(PUBLISHED))
def test_reader_on_the_published_layout(tmp_path, name):
    relative, write, joints, label = PUBLISHED[name]
    path = tmp_path / relative
    path.parent.mkdir(parents=True, exist_ok=True)
    write(path)
    motion = load_motion(path, name)
    assert motion.positions.shape[0] >= 1 and motion.positions.shape[2:] == (joints, 3)
    assert np.isfinite(motion.positions[:, 0]).all() and motion.label == label  # body 0
    assert path.name.endswith(DATASETS[name].suffixes)


@needs_cmu
@pytest.mark.parametrize(('file', 'write', 'layout'), [
    ('131_01.bvh', _bvh, 'cmu-bvh-31'), ('01_01.amc', _amc, 'asf-cmu-31')])
def test_clip_reader_on_cuts_of_real_clips(tmp_path, file, write, layout):
    motion = load_motion(write(tmp_path / file), 'cmu-clips')
    assert motion.layout == layout and len(motion.positions) == FRAMES
    assert np.isfinite(motion.positions).all()


def test_reader_errors(tmp_path):
    with pytest.raises(DatasetNotFoundError, match='no such file'):
        load_motion(tmp_path / 'S5' / 'walking_1.txt', 'h36m')
    (tmp_path / 'clip.txt').write_text('1,2,3\n')
    with pytest.raises(DatasetFormatError, match='must end in .bvh or .amc'):
        load_motion(tmp_path / 'clip.txt', 'cmu-clips')
    with pytest.raises(DatasetFormatError, match='expected 99'):
        load_motion(tmp_path / 'clip.txt', 'h36m')
    with pytest.raises(UnknownDatasetError, match='known: h36m, cmu-li'):
        dataset('kinetics')


def _choices(parser, option):
    return tuple(next(a for a in parser._actions if option in a.option_strings).choices)


def test_cli_choices_are_the_registry_names():
    assert _choices(train_parser(), '--data') == names() == tuple(DATASETS)
    assert _choices(convert_parser(), '--format') == names() + tuple(RECORDING_FORMATS)
    evaluated = _choices(evaluate_parser(), '--dataset')
    assert evaluated == names(BENCHMARKS) == EVALUATED
    assert set(evaluated) == set(BENCHMARKS) and len(evaluated) < len(DATASETS)


@pytest.mark.parametrize(('parser', 'option', 'old', 'new'), [
    (evaluate_parser, '--dataset', 'cmu', 'cmu-li'),
    (evaluate_parser, '--dataset', 'cmu-tracker', 'cmu-li-positions'),
    (convert_parser, '--format', 'bvh', 'cmu-clips'),
    (convert_parser, '--format', 'asf-amc', 'cmu-clips'),
])
def test_old_names_are_aliases_with_a_note(capsys, parser, option, old, new):
    assert ALIASES[old] == new and dataset(old) is DATASETS[new]
    action = next(a for a in parser()._actions if option in a.option_strings)
    assert action.type(old) == new
    assert f'{option} {old} is now called {new}' in capsys.readouterr().err
    assert action.type(new) == new and capsys.readouterr().err == ''


@needs_cmu
def test_convert_accepts_an_old_name(tmp_path, capsys):
    assert convert([str(_bvh(tmp_path / '131_01.bvh')), '--format', 'bvh', '--output',
                    str(tmp_path / 'bag')]) == 0
    assert '--format bvh is now called cmu-clips' in capsys.readouterr().err
