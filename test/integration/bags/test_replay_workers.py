"""Offline replay with its network calls in forked worker processes: the same bytes.

Each bundled bag is replayed with the embedded default model in this process and with
one and three worker processes; every message of the output bags (topic, bag time, bytes) must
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
from ngc_ros.bags.replay_workers import WorkerFailed, WorkerNetwork, network_closed
from ngc_ros.cli.replay import main as replay
from ngc_ros.model.runner import ModelRunner


def _replayed(tmp_path, bag, workers, batch_size):
    params = dataclasses.replace(load_parameters(), **BAGS[bag])
    output = tmp_path / f'{bag}_{workers}_{batch_size}'
    summary = run_offline_replay(REPO / 'bags' / bag, output, params, progress=False,
                                 batch_size=batch_size, workers=workers)
    messages = [(m.topic, m.log_time_ns, bytes(m.data)) for m in BagReader(output).messages()]
    return messages, summary


@pytest.mark.parametrize('bag', sorted(BAGS))
@pytest.mark.parametrize(('workers', 'batch_size'), [(1, 32), (3, 5)])
def test_workers_write_the_bytes_of_one_process(tmp_path, bag, workers, batch_size):
    one, one_summary = _replayed(tmp_path, bag, 0, batch_size)
    many, summary = _replayed(tmp_path, bag, workers, batch_size)
    assert one_summary.ticks > 50
    assert many == one
    assert summary.ticks == one_summary.ticks
    np.testing.assert_array_equal(summary.error_m, one_summary.error_m)


def test_workers_flag(tmp_path, capsys):
    bag = REPO / 'bags' / 'demo_walk'
    assert replay([str(bag), '--output', str(tmp_path / 'two'), '--workers', '1',
                   '--no-progress']) == 0
    assert 'wrote' in capsys.readouterr().out
    with pytest.raises(ConfigurationError, match='workers must be >= 0'):
        run_offline_replay(bag, tmp_path / 'none', load_parameters(), progress=False,
                           workers=-1)


def test_a_failing_worker_raises_in_replay_with_its_traceback():
    runner = ModelRunner.from_checkpoint(None)
    network = WorkerNetwork(runner, 1, 1)
    with network_closed(network):
        good = network.submit([[np.zeros((10, 25, 3), np.float32)]], 32)
        bad = network.submit([[np.zeros((3, 3), np.float32)]], 32)
        assert good.get()[0].future.shape == (1, 10, 25, 3)
        with pytest.raises(WorkerFailed, match='a replay worker failed:(.|\n)*Traceback'):
            bad.get()
        # The worker goes on serving after a failure.
        again = network.submit([[np.zeros((10, 25, 3), np.float32)]], 32)
        np.testing.assert_array_equal(again.get()[0].future, good.get()[0].future)
