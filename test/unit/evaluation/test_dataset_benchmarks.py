"""The benchmarks of the registry's datasets live in the evaluation layer: each entry is a
dataset of the registry, and its functions are there where its kind needs them."""

from __future__ import annotations

import pytest

from ngc_ros.data.datasets import DATASETS
from ngc_ros.data.errors import UnknownDatasetError
from ngc_ros.evaluation.dataset_benchmarks import BENCHMARKS, EVALUATED, benchmark

KINDS = ('motion', 'recognition', 'tracker', 'people')


def test_every_benchmark_is_a_dataset_in_the_registry_order():
    assert EVALUATED == tuple(BENCHMARKS) == tuple(n for n in DATASETS if n in BENCHMARKS)
    assert 'cmu-clips' not in BENCHMARKS     # trains only


@pytest.mark.parametrize('name', list(BENCHMARKS))
def test_each_kind_has_the_functions_it_runs(name):
    entry = BENCHMARKS[name]
    assert entry.kind in KINDS and entry.files.startswith('DIR/')
    if entry.kind in ('motion', 'recognition'):
        assert callable(entry.function())
    else:       # run by their own modules, which the CLI imports when asked
        with pytest.raises(ValueError, match=f'this {entry.kind} evaluation has no protocol'):
            entry.function()
    if entry.kind == 'motion':
        assert entry.horizon in ('short', 'long') and 'test' in entry.splits
    for part in ('published', 'recognition'):
        if getattr(entry, part) is not None:
            assert callable(entry.function(part))


def test_an_alias_names_its_benchmark_and_other_names_are_refused():
    assert benchmark('cmu') is BENCHMARKS['cmu-li']
    assert benchmark('cmu-tracker') is BENCHMARKS['cmu-li-positions']
    with pytest.raises(ValueError, match='cmu-clips has no benchmark'):
        benchmark('cmu-clips')
    with pytest.raises(UnknownDatasetError, match='known: h36m'):
        benchmark('kinetics')
