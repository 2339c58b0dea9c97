"""Every CLI failure a user can cause ends in one line naming the file, never a traceback.

One test per class of failure (unreadable, empty, wrong kind, no space, no permission)
and per tool that meets it: the real CLIs run as subprocesses on real files.
"""

from __future__ import annotations

import os
import resource
import struct
import subprocess
from pathlib import Path

import pytest
import torch
from bag_helpers import REPO, cli_command, cli_env, run_cli

DEMO = REPO / 'bags' / 'demo_walk'


def assert_one_line_error(result: subprocess.CompletedProcess, code: int, *needles: str) -> None:
    """Exit ``code``, no traceback, and an error line holding every needle."""
    assert result.returncode == code, result.stderr + result.stdout
    assert 'Traceback' not in result.stderr + result.stdout, result.stderr
    error = [line for line in result.stderr.splitlines() if 'error' in line]
    assert len(error) == 1 and all(n in error[0] for n in needles), result.stderr


def refusing_file(tmp_path: Path, name: str) -> Path:
    """A path whose opening for reading the system refuses (Permission denied)."""
    if os.geteuid() != 0:
        path = tmp_path / name
        path.write_bytes(b'secret')
        path.chmod(0)
        return path
    # root reads any file; a write-only sysfs attribute it still may not read
    found = next((p for p in Path('/sys/class').glob('*/*')
                  if p.is_file() and p.stat().st_mode & 0o777 == 0o200), None)
    if found is None:
        pytest.skip('no file here that root may not read')
    link = tmp_path / name
    link.symlink_to(found)
    return link


def refusing_dir(tmp_path: Path) -> Path:
    """A directory in which the system refuses to create anything (Permission denied)."""
    if os.geteuid() == 0:
        return Path('/sys')       # root may write anywhere but where sysfs says no
    locked = tmp_path / 'read_only'
    locked.mkdir()
    locked.chmod(0o500)
    return locked


# --- replay --model and the node's model_path: not a checkpoint, hostile, unreadable ---

@pytest.mark.parametrize('content,needle', [
    (b'hello, I am no checkpoint', 'not a readable torch checkpoint'),   # KeyError 101
    (b'', 'an empty file'),
    (b'PK\x03\x04 a broken zip', 'not a readable torch checkpoint'),
])
def test_replay_model_that_is_no_checkpoint(tmp_path, content, needle):
    model = tmp_path / 'model.pt'
    model.write_bytes(content)
    result = run_cli('replay', DEMO, '--output', tmp_path / 'out', '--model', model)
    assert_one_line_error(result, 6, str(model), needle)


def test_bench_model_that_is_no_checkpoint(tmp_path):
    model = tmp_path / 'hello.pt'
    model.write_bytes(b'hello')
    result = run_cli('bench', '--quick', '--model', model)
    assert result.returncode == 2 and 'Traceback' not in result.stderr, result.stderr
    assert f'{model}: not a readable torch checkpoint' in result.stderr


def test_replay_model_that_is_a_directory_or_unreadable(tmp_path):
    result = run_cli('replay', DEMO, '--output', tmp_path / 'out', '--model', tmp_path)
    assert_one_line_error(result, 6, str(tmp_path), 'a directory')
    unreadable = refusing_file(tmp_path, 'locked.pt')
    result = run_cli('replay', DEMO, '--output', tmp_path / 'out2', '--model', unreadable)
    assert_one_line_error(result, 6, str(unreadable), 'Permission denied')


class _Exploit:
    def __reduce__(self):
        return (os.system, ('echo pwned',))


def test_hostile_checkpoint_is_refused_as_unsafe_without_advice_to_load_it(tmp_path):
    model = tmp_path / 'evil.pt'
    torch.save({'format': 'ngc_ros.checkpoint/1', 'payload': _Exploit()}, model)
    result = run_cli('replay', DEMO, '--output', tmp_path / 'out', '--model', model)
    assert_one_line_error(result, 6, str(model), 'refused as unsafe', 'system')
    text = result.stderr + result.stdout
    for advice in ('weights_only', 'add_safe_globals', 'safe_globals', 'trust', 'pwned'):
        assert advice not in text, text


def test_predictor_node_with_a_model_that_is_no_checkpoint(tmp_path):
    model = tmp_path / 'hello.pt'
    model.write_bytes(b'hello')
    result = subprocess.run(
        [str(Path(cli_command('replay')[0]).with_name('predictor')), '--ros-args',
         '-p', f'model_path:={model}'], env=cli_env(), capture_output=True, text=True,
        timeout=120)
    assert result.returncode == 1, result.stderr
    assert 'Traceback' not in result.stderr + result.stdout
    assert f'{model}: not a readable torch checkpoint' in result.stderr + result.stdout


@pytest.mark.parametrize('setting', [  # each broke the node once (issue 28)
    'tick_rate_hz:=1e-12', 'qos_depth:=1000000000000', 'device:=cuda:99999999999999999999',
    'model_path:=/dev/zero', 'diagnostics_rate_hz:=1e-12', 'max_gap_s:=.inf',
])
def test_predictor_node_refuses_an_unusable_value_in_one_fatal_line(setting):
    result = subprocess.run(
        [str(Path(cli_command('replay')[0]).with_name('predictor')), '--ros-args',
         '-p', setting], env=cli_env(), capture_output=True, text=True, timeout=120)
    output = result.stderr + result.stdout
    assert result.returncode == 1 and 'Traceback' not in output, output
    fatal = [line for line in output.splitlines() if 'FATAL' in line]
    name = setting.split(':=')[0]
    assert len(fatal) == 1 and f'invalid parameters: {name} must be ' in fatal[0], output


# --- input bags: unreadable, empty, wrong kind, damaged summary ---

def _summary_swapped(tmp_path: Path) -> Path:
    """The demo bag's file with two bytes of its summary section swapped."""
    data = bytearray((DEMO / 'demo_walk_0.mcap').read_bytes())
    summary_start = struct.unpack_from('<Q', data, len(data) - 8 - 29 + 9)[0]
    at = data.index(b'reliability', summary_start)
    data[at], data[at + 1] = data[at + 1], data[at]
    path = tmp_path / 'swapped.mcap'
    path.write_bytes(bytes(data))
    return path


@pytest.mark.parametrize('make,code,needle', [
    (lambda tmp: refusing_file(tmp, 'locked.mcap'), 7, 'Permission denied'),
    (lambda tmp: (tmp / 'empty.mcap').write_bytes(b'') or tmp / 'empty.mcap', 4, 'corrupt'),
    (lambda tmp: (tmp / 'notes.txt').write_text('hi') and tmp / 'notes.txt', 4, 'not a bag'),
    (_summary_swapped, 4, 'corrupt summary'),
])
def test_replay_of_an_input_bag_that_cannot_be_read(tmp_path, make, code, needle):
    bag = make(tmp_path)
    result = run_cli('replay', bag, '--output', tmp_path / 'out')
    assert_one_line_error(result, code, str(bag), needle)


def _fifo(tmp_path: Path) -> Path:
    os.mkfifo(tmp_path / 'fifo')
    return tmp_path / 'fifo'


def _magic_then_zeros(tmp_path: Path) -> Path:
    path = tmp_path / 'zeros.mcap'
    with path.open('wb') as file:
        file.write(b'\x89MCAP0\r\n')
        file.truncate(8 + 50 * 2**20)
    return path


@pytest.mark.parametrize('make,needle', [
    (_fifo, 'a FIFO, not a bag'),
    (lambda tmp: Path('/dev/zero'), 'a character device, not a bag'),
    (_magic_then_zeros, 'damaged (it ends early or is corrupt)'),
])
def test_replay_of_junk_is_refused_at_once(tmp_path, make, needle):
    """A FIFO would block replay, /dev/zero be read forever, 50 MB of zeros after the
    magic took 29.5 s (issue 28): each is one line, well within the time limit."""
    bag = make(tmp_path)
    result = run_cli('replay', bag, '--output', tmp_path / 'out', timeout=60)
    assert_one_line_error(result, 4, str(bag), needle)


# --- outputs: under a regular file, no permission, no space ---

def test_replay_output_under_a_regular_file_or_where_writing_is_refused(tmp_path):
    blocker = tmp_path / 'a_file'
    blocker.write_text('not a directory')
    result = run_cli('replay', DEMO, '--output', blocker / 'out')
    assert_one_line_error(result, 7, str(blocker / 'out'), 'cannot create')
    refused = refusing_dir(tmp_path) / 'ngc_ros_out'
    result = run_cli('replay', DEMO, '--output', refused)
    assert_one_line_error(result, 7, str(refused), 'cannot create')


def _small_file_limit() -> None:
    """In the child: no file may grow past 20 kB (what a full disk does to a writer)."""
    resource.setrlimit(resource.RLIMIT_FSIZE, (20_000, 20_000))


def test_replay_output_when_the_disk_is_full(tmp_path):
    out = tmp_path / 'out'
    result = subprocess.run(cli_command('replay', DEMO, '--output', out, '--no-progress'),
                            env=cli_env(), cwd=REPO, capture_output=True, text=True,
                            timeout=300, preexec_fn=_small_file_limit)
    assert_one_line_error(result, 7, str(out / 'out_0.mcap'), 'cannot write', 'File too large')


def test_record_and_convert_outputs_that_cannot_be_created(tmp_path):
    blocker = tmp_path / 'a_file'
    blocker.write_text('x')
    result = run_cli('record', blocker / 'session', '--topics', '/human/skeleton',
                     timeout=120)
    assert_one_line_error(result, 7, str(blocker / 'session'))
    bvh = next((REPO.parent / 'shared' / 'data' / 'cmu').glob('*.bvh'), None)
    if bvh is None:
        pytest.skip('no CMU clip here to convert')
    result = run_cli('convert', bvh, '--format', 'bvh', '--output', refusing_dir(tmp_path) / 'hop',
                     '--layout', 'ntu-25')
    assert_one_line_error(result, 7, 'cannot create')


def test_convert_of_an_empty_or_unreadable_input(tmp_path):
    empty = tmp_path / 'empty.bvh'
    empty.write_text('')
    result = run_cli('convert', empty, '--format', 'bvh', '--output', tmp_path / 'o1',
                     '--layout', 'ntu-25')
    assert result.returncode != 0 and 'Traceback' not in result.stderr, result.stderr
    assert str(empty) in result.stderr
    locked = refusing_file(tmp_path, 'locked.bvh')
    result = run_cli('convert', locked, '--format', 'bvh', '--output', tmp_path / 'o2',
                     '--layout', 'ntu-25')
    assert_one_line_error(result, 7, 'Permission denied')


def test_params_file_that_is_empty_or_unreadable(tmp_path):
    empty = tmp_path / 'empty.yaml'
    empty.write_text('')
    result = run_cli('replay', DEMO, '--output', tmp_path / 'o1', '--params-file', empty)
    assert_one_line_error(result, 6, str(empty))
    locked = refusing_file(tmp_path, 'locked.yaml')
    result = run_cli('replay', DEMO, '--output', tmp_path / 'o2', '--params-file', locked)
    assert_one_line_error(result, 7, 'Permission denied')
