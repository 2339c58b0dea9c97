"""Offline replay with its network calls in forked worker processes: the same bytes.

Each bundled bag is replayed with the embedded default model in this process and with
two and three workers; every message of the output bags (topic, bag time, bytes) must
be the same, diagnostics reports included, and so must the summary's scores.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from bag_helpers import BUNDLED_BAGS as BAGS
from bag_helpers import REPO

from ngc_ros.bags.errors import ConfigurationError
from ngc_ros.bags.offline_replay import load_parameters, run_offline_replay
from ngc_ros.bags.reader import BagReader
from ngc_ros.cli.replay import main as replay


def _replayed(tmp_path, bag, workers, batch_size):
    params = dataclasses.replace(load_parameters(), **BAGS[bag])
    output = tmp_path / f'{bag}_{workers}_{batch_size}'
    summary = run_offline_replay(REPO / 'bags' / bag, output, params, progress=False,
                                 batch_size=batch_size, workers=workers)
    messages = [(m.topic, m.log_time_ns, bytes(m.data)) for m in BagReader(output).messages()]
    return messages, summary


@pytest.mark.parametrize('bag', sorted(BAGS))
@pytest.mark.parametrize(('workers', 'batch_size'), [(2, 32), (3, 5)])
def test_workers_write_the_bytes_of_one_process(tmp_path, bag, workers, batch_size):
    one, one_summary = _replayed(tmp_path, bag, 1, batch_size)
    many, summary = _replayed(tmp_path, bag, workers, batch_size)
    assert one_summary.ticks > 50
    assert many == one
    assert summary.ticks == one_summary.ticks
    np.testing.assert_array_equal(summary.error_m, one_summary.error_m)


def test_workers_flag(tmp_path, capsys):
    bag = REPO / 'bags' / 'demo_walk'
    assert replay([str(bag), '--output', str(tmp_path / 'two'), '--workers', '2',
                   '--no-progress']) == 0
    assert 'wrote' in capsys.readouterr().out
    with pytest.raises(ConfigurationError, match='workers must be >= 1'):
        run_offline_replay(bag, tmp_path / 'none', load_parameters(), progress=False,
                           workers=0)
