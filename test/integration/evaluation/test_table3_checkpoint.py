"""The Table III checkpoints re-score to the numbers docs/paper_tables.md reports.

The checkpoints are in git (``models/``, int8 matrices, 10.5 MB each): the paper's
recipe (``cmu_table3_ngc``) and the same recipe with the package's gated mixture
(``cmu_table3_gate_only``), each the final fit on every training file (``train
--refit``); the recipes in docs/paper_tables.md write new ones there, which this test
then holds to the rows.
"""
import json

import pytest
from bag_helpers import CMU_LI, REPO

from ngc_ros.evaluation.checkpoint import CheckpointPredictor, load_runner
from ngc_ros.evaluation.motion import evaluate_cmu

#: (checkpoint, the JSON record of evaluate whose first run reports it).
REPORTED = [(REPO / 'models' / 'cmu_table3_ngc.pt', REPO / 'docs' / 'runs' / 'table3.json'),
            (REPO / 'models' / 'cmu_table3_gate_only.pt',
             REPO / 'docs' / 'runs' / 'table3_gate_only.json')]


@pytest.mark.skipif(not CMU_LI.is_dir(), reason='needs ../shared/data/cmu_li')
@pytest.mark.parametrize(('checkpoint', 'record'), REPORTED, ids=[c.stem for c, _ in REPORTED])
def test_the_reported_rows_come_from_the_table_iii_checkpoint(checkpoint, record):
    if not checkpoint.is_file():
        pytest.skip(f'{checkpoint.name} not regenerated (docs/paper_tables.md)')
    reported = json.loads(record.read_text())['runs'][0]
    assert reported['model'] == checkpoint.stem
    predictor = CheckpointPredictor(load_runner(checkpoint), checkpoint.stem)
    results = evaluate_cmu(predictor, CMU_LI, ('basketball', 'jumping'), 25)
    for action in ('basketball', 'jumping'):
        measured = results.table('euler')[action]
        for ms, value in reported['results'][action].items():
            assert measured[int(ms)] == pytest.approx(value, rel=1e-4), (action, ms)
