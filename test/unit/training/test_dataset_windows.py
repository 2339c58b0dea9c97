"""Every dataset of the registry has its window builder in the training layer, and the
settings an entry names are the builder's own."""

from __future__ import annotations

import inspect

import pytest

from ngc_ros.data.datasets import DATASETS
from ngc_ros.data.errors import UnknownDatasetError
from ngc_ros.training.dataset_windows import WINDOWS, DatasetWindows, windows_of

#: The settings ``train`` hands a builder, by the name of the builder's parameter.
SETTINGS = {'actions', 'stride', 'phases', 'refit', 'mirror', 'locomotion_labels',
            'protocol', 'seed', 'synthetic_count'}


def test_every_dataset_has_windows_in_the_registry_order():
    assert tuple(WINDOWS) == tuple(DATASETS)


@pytest.mark.parametrize('name', list(WINDOWS))
def test_the_options_are_parameters_of_the_builder(name):
    entry = WINDOWS[name]
    parameters = inspect.signature(entry.builder).parameters
    assert entry.options and set(entry.options) <= SETTINGS
    assert set(entry.options) <= set(parameters), set(entry.options) - set(parameters)


def test_build_passes_only_the_given_options_the_builder_takes(tmp_path):
    seen = {}
    entry = DatasetWindows(lambda *args, **options: seen.update(options) or args,
                           ('actions', 'stride'))
    assert entry.build(tmp_path, 4, 2, {'actions': ('walking',), 'stride': None,
                                        'seed': 3}) == (tmp_path, 4, 2)
    assert seen == {'actions': ('walking',)}


def test_an_alias_names_its_dataset_and_an_unknown_name_is_refused():
    assert windows_of('cmu') is WINDOWS['cmu-li'] and windows_of('bvh') is WINDOWS['cmu-clips']
    assert windows_of('ntu').validation_is_test
    assert not any(e.validation_is_test for n, e in WINDOWS.items() if n != 'ntu')
    with pytest.raises(UnknownDatasetError, match='known: h36m'):
        windows_of('kinetics')
