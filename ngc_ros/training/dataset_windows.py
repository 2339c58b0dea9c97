"""How ``train --data`` turns each dataset of the registry into windows: its builder and
the settings the builder takes.

The registry (:mod:`ngc_ros.data.datasets`) says what a dataset is (files, reader,
actions, old names); this table, in the layer that owns the builders, says how training
reads it. Every dataset of the registry has an entry here, under the same name.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ngc_ros.data.datasets import dataset
from ngc_ros.training.cmu_positions import cmu_li_positions_data
from ngc_ros.training.data_sources import (
    TrainingData,
    cmu_clips_data,
    cmu_li_data,
    h36m_data,
    ntu_data,
)
from ngc_ros.training.people_positions import people_positions_data


@dataclass(frozen=True)
class DatasetWindows:
    """How ``train`` builds windows: ``builder(data_dir, tau, horizon, **options)``.

    ``options`` names the settings the builder takes, of ``actions``, ``stride``,
    ``phases``, ``refit``, ``mirror``, ``locomotion_labels``, ``protocol``, ``seed`` and
    ``synthetic_count``; the others do not apply to it.
    """

    builder: Callable[..., TrainingData]
    options: tuple[str, ...]
    #: The builder's validation windows are the benchmark's test data (NTU has no
    #: validation split): ``train`` logs them but chooses no epoch on them.
    validation_is_test: bool = False

    def build(self, data_dir: Path, tau: int, horizon: int,
              settings: dict[str, Any]) -> TrainingData:
        """The builder's ``TrainingData``; a setting that is None keeps the builder's default."""
        options = {name: settings[name] for name in self.options
                   if settings.get(name) is not None}
        return self.builder(data_dir, tau, horizon, **options)


#: Dataset name (of :data:`ngc_ros.data.datasets.DATASETS`, in its order) -> its windows.
WINDOWS: dict[str, DatasetWindows] = {
    'h36m': DatasetWindows(h36m_data, ('actions', 'stride', 'refit')),
    'cmu-li': DatasetWindows(cmu_li_data, ('actions', 'stride', 'phases', 'refit')),
    'cmu-li-positions': DatasetWindows(cmu_li_positions_data, ('stride', 'seed')),
    'h36m-cmu-positions': DatasetWindows(people_positions_data,
                                         ('stride', 'seed', 'refit', 'mirror',
                                          'locomotion_labels')),
    'cmu-clips': DatasetWindows(cmu_clips_data, ('synthetic_count', 'seed')),
    'ntu': DatasetWindows(ntu_data, ('protocol', 'seed', 'stride'), validation_is_test=True),
}


def windows_of(name: str) -> DatasetWindows:
    """The windows of dataset ``name`` or of its alias; an unknown name is the registry's
    ``UnknownDatasetError``."""
    return WINDOWS[dataset(name).name]
