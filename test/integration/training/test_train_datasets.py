"""`train` end to end on tiny H3.6M and NTU RGB+D folders written in the published layouts."""
import json

import numpy as np
import pytest
import torch
from bag_helpers import REPO
from dataset_files import body_block, write_frames

from ngc_ros.cli.train import main
from ngc_ros.data.ntu import NTU60_ACTIONS
from ngc_ros.model.checkpoint import read_checkpoint
from ngc_ros.model.runner import default_model_path
from ngc_ros.training.data_sources import ntu_data
from ngc_ros.training.dataset_windows import windows_of

#: Real trainings: run again on a second float path by scripts/test.sh (pytest.ini).
pytestmark = pytest.mark.trains

TINY_MODEL = ['--epochs', '1', '--lstm-layers', '1', '--hidden-per-joint', '2',
              '--decoder-hidden-per-joint', '2', '--semantic-channels', '4',
              '--tc-channels', '4', '--batch-size', '8', '--tau', '4', '--horizon', '2',
              '--torch-threads', '1', '--device', 'cpu']


def h36m_recording(frames: int, seed: int) -> np.ndarray:
    """99 values a frame: a root walking ~1 m (mm) and 32 small oscillating exp-maps (rad)."""
    rng = np.random.default_rng(seed)
    t = np.arange(frames)[:, None] / 50.0
    values = 0.1 * np.sin(2 * np.pi * rng.uniform(0.5, 2.0, 99) * t + rng.uniform(0, 6, 99))
    values[:, :3] = 1000.0 * t * rng.uniform(0.5, 1.0, 3) + rng.uniform(-500, 500, 3)
    return values


def write_h36m(root) -> None:
    """The training subjects, validation S11 and test S5: walking and eating, subactions 1/2."""
    for seed, subject in enumerate((1, 5, 6, 7, 8, 9, 11)):
        for action in ('walking', 'eating'):
            for subaction in (1, 2):
                write_frames(root / f'S{subject}' / f'{action}_{subaction}.txt',
                             h36m_recording(40, 10 * seed + subaction))


def test_h36m_trains_on_exp_maps_with_per_joint_statistics(tmp_path):
    write_h36m(tmp_path / 'h36m')
    out, export = tmp_path / 'run', tmp_path / 'final.pt'
    code = main(['--data', 'h36m', '--data-dir', str(tmp_path / 'h36m'), '--out', str(out),
                 '--actions', 'walking,eating', '--export', str(export), *TINY_MODEL])
    assert code == 0
    assert (out / 'model.pt').is_file()
    assert json.loads((out / 'summary.json').read_text())['epochs'] == 1
    _, meta = read_checkpoint(out / 'model.pt')
    assert meta.representation == 'expmap' and meta.class_names == ('walking', 'eating')
    std = np.reshape(meta.norm_std, (-1, 3))
    assert len(meta.norm_mean) == len(meta.norm_std) == 99
    assert std[0].min() > 100 * std[1:].max()      # mm root vs radian angles, scaled apart
    _, final = read_checkpoint(export)
    assert final.training['heldout_error_unit'] == 'exp-map units'
    assert len(final.training['heldout_mean_joint_error']['NGC']) == 2


def test_an_h36m_refit_trains_on_s11_too_and_exports_its_last_epoch(tmp_path, capsys):
    """The final fit: S11 joins the five training subjects (Martinez et al.'s six), and
    the exported model is the last epoch, not one chosen on data it has seen."""
    from ngc_ros.training.data_sources import h36m_data
    root = tmp_path / 'h36m'
    write_h36m(root)
    held = h36m_data(root, tau=4, horizon=2, actions=('walking', 'eating'))
    refit = h36m_data(root, tau=4, horizon=2, actions=('walking', 'eating'), refit=True)
    assert 'subjects (1, 6, 7, 8, 9, 11)' in refit.description
    assert 'subjects (1, 6, 7, 8, 9),' in held.description
    assert len(refit.train) == len(held.train) + len(held.val)
    np.testing.assert_array_equal(refit.val.observed, held.val.observed)
    out, export = tmp_path / 'run', tmp_path / 'final.pt'
    args = ['--data', 'h36m', '--data-dir', str(root), '--actions', 'walking,eating',
            *TINY_MODEL, '--epochs', '2']
    assert main([*args, '--out', str(out), '--export', str(export), '--refit']) == 0
    assert 'also trained on' in capsys.readouterr().out
    assert not (out / 'best.pt').exists()   # nothing was held out to choose an epoch on
    _, final = read_checkpoint(export)
    record = final.training
    assert record['train_windows'] == len(refit.train) and record['refit'] is True
    assert (record['exported'], record['selected_epoch']) == ('model.pt', 2)
    assert record['selected_by'] == 'last epoch (refit)'
    last, _ = read_checkpoint(out / 'model.pt')
    exported, _ = read_checkpoint(export)
    assert all(torch.equal(last[k], exported[k]) for k in last)


def test_a_retrained_recognition_branch_keeps_the_start_files_trunk_and_records_it(
        tmp_path):
    """``--recognition-from``: the exported file's weights outside the action decoder,
    its config and normalisation are the start file's; the decoder's are not; the start
    file's training record is kept in the new one's provenance."""
    write_h36m(tmp_path / 'h36m')
    data = ['--data', 'h36m', '--data-dir', str(tmp_path / 'h36m'), '--actions',
            'walking,eating', *TINY_MODEL]
    first, second = tmp_path / 'first.pt', tmp_path / 'second.pt'
    assert main([*data, '--out', str(tmp_path / 'a'), '--export', str(first)]) == 0
    assert main([*data, '--out', str(tmp_path / 'b'), '--export', str(second),
                 '--recognition-from', str(first), '--loss-lambda', '0',
                 '--select-by', 'val_total', '--learning-rate', '0.01']) == 0
    (before, start), (after, meta) = read_checkpoint(first), read_checkpoint(second)
    head = [k for k in before if k.startswith('action_decoder.')]
    assert head and all(torch.equal(before[k], after[k]) for k in before if k not in head)
    assert any(not torch.equal(before[k], after[k]) for k in head)
    assert (meta.config, meta.norm_mean, meta.norm_std) == (start.config, start.norm_mean,
                                                            start.norm_std)
    assert meta.training['recognition_from'] == {'file': str(first),
                                                 'training': start.training}


def test_refit_is_refused_where_nothing_is_held_out_or_an_epoch_would_be_chosen(tmp_path,
                                                                                capsys):
    write_ntu(tmp_path / 'ntu')
    args = ['--data-dir', str(tmp_path / 'ntu'), '--out', str(tmp_path / 'run'), '--refit',
            *TINY_MODEL]
    assert main(['--data', 'ntu', *args]) == 2
    assert ('--refit applies to h36m, cmu-li, h36m-cmu-positions only, not to ntu'
            in capsys.readouterr().err)
    plain = [a for a in args if a != '--refit']
    for flag in ('--mirror', '--locomotion-labels'):
        assert main(['--data', 'ntu', *plain, flag]) == 2
        assert (f'{flag} applies to h36m-cmu-positions only, not to ntu'
                in capsys.readouterr().err)
    # the default model's nine classes are not NTU's 60: its recognition branch cannot
    # be retrained on these windows
    start = ['--recognition-from', str(default_model_path())]
    assert main(['--data', 'ntu', *plain, *start, '--loss-lambda', '0']) == 2
    err = capsys.readouterr().err
    assert 'reads windows otherwise than this run' in err and 'class_names' in err, err
    assert main(['--data', 'ntu', *plain, *start]) == 2      # the prediction loss: refused
    assert 'give --loss-lambda 0 (got 0.4)' in capsys.readouterr().err
    assert main(['--data', 'h36m', *args, '--select-by', 'val_total']) == 2
    assert "select_by 'val_total' does not apply" in capsys.readouterr().err
    assert main(['--data', 'h36m', *args[:-len(TINY_MODEL) - 1], '--phases', '0',
                 *TINY_MODEL]) == 2   # --phases 0 is given, not absent: refused off cmu-li
    assert '--phases applies to cmu-li only, not to h36m' in capsys.readouterr().err


NTU_FRAMES = 12


def ntu_frame(frame: int) -> np.ndarray:
    """A body 3 m from the camera walking towards it, hips 0.2 m apart (Kinect, y up)."""
    joints = np.zeros((25, 3))
    joints[:, 0] = np.linspace(-0.3, 0.3, 25)
    joints[:, 1] = np.linspace(-0.8, 0.8, 25)
    joints[:, 2] = 3.0 - 0.02 * frame + 0.01 * np.sin(np.arange(25) + frame)
    return joints


def write_ntu_sample(path, present: list[bool]) -> None:
    """One .skeleton file: the body in frames where ``present``, no body (count 0) elsewhere."""
    lines = [str(len(present))]
    for frame, here in enumerate(present):
        lines.append('1' if here else '0')
        if here:
            lines.extend(body_block('72057594037931101', ntu_frame(frame)))
    path.write_text('\n'.join(lines) + '\n')


def write_ntu(root) -> None:
    """CS train performers 1 and 2, test performer 3; one body lost, one never seen."""
    root.mkdir()
    full = [True] * NTU_FRAMES
    write_ntu_sample(root / 'S001C001P001R001A001.skeleton', full)
    # Seen for 8 frames, then lost for 8: without the filter, 2 windows, one all zeros.
    write_ntu_sample(root / 'S001C002P001R001A002.skeleton', [True] * 8 + [False] * 8)
    write_ntu_sample(root / 'S001C001P002R001A003.skeleton', [False] * NTU_FRAMES)
    write_ntu_sample(root / 'S001C001P003R001A001.skeleton', full)
    write_ntu_sample(root / 'S001C003P003R001A002.skeleton', full)


def test_ntu_trains_on_present_bodies_only(tmp_path):
    write_ntu(tmp_path / 'ntu')
    data = ntu_data(tmp_path / 'ntu', tau=4, horizon=2)
    for windows in (data.train, data.val):
        frames = np.concatenate((windows.observed, windows.future), axis=1)
        assert not np.any(np.all(frames == 0, axis=(2, 3)))
    assert (len(data.train), len(data.val)) == (2, 2)   # one window a sample, one skipped
    assert '1 of 5 samples skipped' in data.description
    out = tmp_path / 'run'
    assert main(['--data', 'ntu', '--data-dir', str(tmp_path / 'ntu'), '--out', str(out),
                 *TINY_MODEL]) == 0
    assert (out / 'model.pt').is_file() and (out / 'summary.json').is_file()
    state, meta = read_checkpoint(out / 'model.pt')
    assert meta.representation == 'positions' and meta.class_names == NTU60_ACTIONS
    assert len(meta.norm_mean) == 3 and meta.training['train_windows'] == 2
    assert all(torch.isfinite(t).all() for t in state.values() if t.is_floating_point())


def test_ntu_two_person_samples_train_on_both_bodies(tmp_path):
    root = tmp_path / 'ntu'
    root.mkdir()
    lines = [str(NTU_FRAMES)]
    for frame in range(NTU_FRAMES):
        lines.append('2')
        lines.extend(body_block('72057594037931101', ntu_frame(frame)))
        lines.extend(body_block('72057594037931102', ntu_frame(frame) + [1.0, 0.0, 0.0]))
    (root / 'S001C001P001R001A050.skeleton').write_text('\n'.join(lines) + '\n')
    (root / 'S001C001P003R001A050.skeleton').write_text('\n'.join(lines) + '\n')
    data = ntu_data(root, tau=4, horizon=2)
    # One window per body (12 frames, stride 10): both persons of the two-person action.
    assert len(data.train) == 2 and len(data.val) == 2
    assert set(data.train.labels.ravel()) == {49}


PARAMS = REPO / 'params'


@pytest.mark.parametrize('recipe, writer, extra', [
    ('train_h36m_table2.yaml', write_h36m, ['--actions', 'walking,eating']),
    ('train_ntu_table1.yaml', write_ntu, [])])
def test_the_readme_recipes_train_on_the_published_layouts(tmp_path, recipe, writer, extra):
    """The Table I / II commands of the README, shrunk by flags (flags win over the YAML)."""
    data = tmp_path / 'data'
    writer(data)
    out = tmp_path / 'run'
    assert main(['--config', str(PARAMS / recipe), '--data-dir', str(data), '--out', str(out),
                 '--window-stride', '1', *extra, *TINY_MODEL]) == 0
    _, meta = read_checkpoint(out / 'model.pt')
    recipe = meta.training['recipe']
    assert recipe['teacher_forcing_start'] == 0.0 and not recipe['unit_penalty']
    assert recipe['huber_delta'] == 0.01 and recipe['loss_lambda'] == 0.4


def write_ntu_archive(root) -> None:
    """``write_ntu`` as the archive unpacks it, plus three files the benchmark leaves out.

    A listed missing-skeleton sample that both protocols would test (P007, camera 1),
    an NTU-120 file and an empty (unreadable) file of a CS training performer.
    """
    root.mkdir()
    write_ntu(root / 'nturgb+d_skeletons')
    write_ntu_sample(root / 'nturgb+d_skeletons' / 'S010C001P007R002A020.skeleton',
                     [True] * NTU_FRAMES)
    write_ntu_sample(root / 'nturgb+d_skeletons' / 'S018C001P003R001A061.skeleton',
                     [True] * NTU_FRAMES)
    (root / 'nturgb+d_skeletons' / 'S001C001P004R001A001.skeleton').write_text('')


def test_ntu_trains_on_the_benchmark_and_chooses_no_epoch_on_its_test_half(tmp_path, capsys):
    write_ntu_archive(tmp_path / 'archive')
    data = ntu_data(tmp_path / 'archive', tau=4, horizon=2)
    assert (len(data.train), len(data.val)) == (2, 2)     # as write_ntu alone
    assert ('skipped: 1 on the missing-skeleton list, 1 NTU-120 (action > 60), 1 unreadable '
            '(S001C001P004R001A001.skeleton)') in data.description
    assert windows_of('ntu').validation_is_test
    out = tmp_path / 'run'
    assert main(['--data', 'ntu', '--data-dir', str(tmp_path / 'archive'), '--out', str(out),
                 *TINY_MODEL, '--epochs', '2']) == 0
    assert not (out / 'best.pt').exists()
    summary = json.loads((out / 'summary.json').read_text())
    assert summary['checkpoint'] == 'model.pt' and summary['best_epoch'] == 2
    assert summary['select_by'] == 'last epoch (validation is the test half)'
    assert 'test windows, logged only' in capsys.readouterr().out
    assert main(['--data', 'ntu', '--data-dir', str(tmp_path / 'archive'), '--out',
                 str(tmp_path / 'other'), '--select-by', 'val_total', *TINY_MODEL]) == 2
    assert "select_by 'val_total' does not apply" in capsys.readouterr().err


def test_an_ntu_half_left_empty_by_an_unreadable_file_is_named(tmp_path):
    root = tmp_path / 'ntu'
    root.mkdir()
    write_ntu_sample(root / 'S001C001P001R001A001.skeleton', [True] * NTU_FRAMES)  # CS train
    (root / 'S001C001P003R001A001.skeleton').write_text('')                       # CS test
    with pytest.raises(ValueError, match=r'the CS test half has no sample with 6 frames of a '
                                         r'body \(1 files; skipped: .*1 unreadable '
                                         r'\(S001C001P003R001A001.skeleton\)\)'):
        ntu_data(root, tau=4, horizon=2)


def test_the_table_i_evaluation_runs_on_the_trained_checkpoint(tmp_path, capsys):
    from ngc_ros.cli.evaluate import main as evaluate
    write_ntu_archive(tmp_path / 'archive')
    out = tmp_path / 'run'
    assert main(['--config', str(PARAMS / 'train_ntu_table1.yaml'), '--data-dir',
                 str(tmp_path / 'archive'), '--out', str(out), *TINY_MODEL]) == 0
    record = tmp_path / 'ntu.json'
    assert evaluate(['--dataset', 'ntu', '--data-dir', str(tmp_path / 'archive'), '--model',
                     str(out / 'model.pt'), '--json', str(record)]) == 0
    captured = capsys.readouterr()
    assert 'CS' in captured.out and 'CV' in captured.out
    # CS tests P003 (two samples), CV camera 1 (P001, P003, P002's, which never shows a
    # body: reported, not scored, and P004's empty file); the listed P007 sample would be
    # a third scored in both.
    run = json.loads(record.read_text())
    assert run['samples'] == {'CS': {'scored': 2, 'without_body': 0},
                              'CV': {'scored': 2, 'without_body': 1}}
    assert run['excluded']['listed_missing'] == run['excluded']['beyond_ntu60'] == 1
    assert list(run['excluded']['unreadable']) == ['S001C001P004R001A001.skeleton']
    assert 'CV: 2 test samples scored, 1 without a body' in captured.err
    assert ('1 samples on the missing-skeleton list, 1 NTU-120 files, 1 unreadable test '
            'files') in captured.err
    assert ('unreadable, not scored: S001C001P004R001A001.skeleton:1: file ended while '
            'reading the frame count') in captured.err


def test_an_output_folder_under_a_regular_file_is_one_line_not_a_traceback(tmp_path, capsys):
    write_ntu(tmp_path / 'ntu')
    (tmp_path / 'file').write_text('not a folder')
    code = main(['--data', 'ntu', '--data-dir', str(tmp_path / 'ntu'),
                 '--out', str(tmp_path / 'file' / 'run'), *TINY_MODEL])
    err = capsys.readouterr().err
    assert code == 7 and 'train: error:' in err and 'Traceback' not in err
    assert str(tmp_path / 'file') in err
