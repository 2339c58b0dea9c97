"""`demo` end to end: node process, live playback and recording, replay, figure."""

from __future__ import annotations

import pytest
from bag_helpers import write_ntu_checkpoint, write_short_walk

from ngc_ros.bags.output_comparison import predicted_motions
from ngc_ros.bags.reader import BagReader
from ngc_ros.cli.demo import main as demo
from ngc_ros.data.cmu_clips import default_cmu_dir


@pytest.mark.slow
@pytest.mark.skipif(not default_cmu_dir().exists(), reason='CMU clips not present')
def test_demo_runs_the_whole_loop(tmp_path, capsys):
    checkpoint = write_ntu_checkpoint(tmp_path / 'ntu.pt')
    bag = write_short_walk(tmp_path / 'walk')
    out = tmp_path / 'demo'
    assert demo(['--bag', str(bag), '--model', str(checkpoint), '--out', str(out),
                 '--rate', '2']) == 0
    printed = capsys.readouterr().out
    assert 'live: played' in printed and 'live vs offline:' in printed
    assert 'prediction error against' in printed
    png = out / 'demo.png'
    assert png.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n' and png.stat().st_size > 20_000
    assert predicted_motions(BagReader(out / 'live'))
    assert (out / 'predictor.log').read_text().count('ntu-25 model') == 1


def test_missing_model_is_reported_without_playing(tmp_path, capsys):
    code = demo(['--model', str(tmp_path / 'absent.pt'), '--out', str(tmp_path / 'demo')])
    assert code == 6
    assert 'absent.pt' in capsys.readouterr().err
