"""The checkpoints behind the paper's tables re-score to the numbers docs/paper_tables.md
reports.

The checkpoints are in git (``models/``, int8 matrices, ≤ 16 MB each), each the final fit
on every training file (``train --refit``):
- Table III (CMU): the paper's recipe (``cmu_table3_ngc``) and the same recipe with the
  package's gated mixture (``cmu_table3_gate_only``), scored on basketball and jumping;
- Table II (Human3.6M): the paper's recipe on S1, S6, S7, S8, S9, S11 (``h36m_table2_ngc``),
  scored on S5's walking, eating and smoking.
The recipes in docs/paper_tables.md write new ones there, which this test then holds to
the rows of the JSON record that evaluate wrote when it scored them.
"""
import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import pytest
from bag_helpers import CMU_LI, H36M, REPO

from ngc_ros.evaluation.checkpoint import CheckpointPredictor, load_runner
from ngc_ros.evaluation.motion import evaluate_cmu, evaluate_h36m


@dataclass(frozen=True)
class Reported:
    """A committed checkpoint, the evaluate record whose first run reports it, and how
    the rows are re-scored."""

    checkpoint: Path
    record: Path
    data_dir: Path
    protocol: Callable
    actions: tuple[str, ...]
    target_length: int


MODELS, RUNS = REPO / 'models', REPO / 'docs' / 'runs'
REPORTED = [
    Reported(MODELS / 'cmu_table3_ngc.pt', RUNS / 'table3.json', CMU_LI, evaluate_cmu,
             ('basketball', 'jumping'), 25),
    Reported(MODELS / 'cmu_table3_gate_only.pt', RUNS / 'table3_gate_only.json', CMU_LI,
             evaluate_cmu, ('basketball', 'jumping'), 25),
    Reported(MODELS / 'h36m_table2_ngc.pt', RUNS / 'table2.json', H36M, evaluate_h36m,
             ('walking', 'eating', 'smoking'), 10),
]


@pytest.mark.parametrize('reported', REPORTED, ids=[r.checkpoint.stem for r in REPORTED])
def test_the_reported_rows_come_from_the_committed_checkpoint(reported):
    if not reported.data_dir.is_dir():
        pytest.skip(f'needs {reported.data_dir} (the real benchmark data)')
    if not reported.checkpoint.is_file():
        pytest.skip(f'{reported.checkpoint.name} not regenerated (docs/paper_tables.md)')
    run = json.loads(reported.record.read_text())['runs'][0]
    assert run['model'] == reported.checkpoint.stem
    predictor = CheckpointPredictor(load_runner(reported.checkpoint), reported.checkpoint.stem)
    results = reported.protocol(predictor, reported.data_dir, reported.actions,
                                reported.target_length)
    for action in reported.actions:
        measured = results.table('euler')[action]
        for ms, value in run['results'][action].items():
            assert measured[int(ms)] == pytest.approx(value, rel=1e-4), (action, ms)
