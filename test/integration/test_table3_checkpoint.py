"""A Table III checkpoint re-scores to the numbers docs/paper_tables.md reports.

The checkpoint is in git (``models/``, int8 matrices, 10.5 MB); the recipe in
docs/paper_tables.md writes a new one there, which this test then holds to the rows.
"""
import json

import pytest
from bag_helpers import CMU_LI, REPO

from ngc_ros.evaluation.checkpoint import CheckpointPredictor, load_runner
from ngc_ros.evaluation.motion import evaluate_cmu

CHECKPOINT = REPO / 'models' / 'cmu_table3_ngc.pt'


@pytest.mark.skipif(not CMU_LI.is_dir(), reason='needs ../shared/data/cmu_li')
@pytest.mark.skipif(not CHECKPOINT.is_file(),
                    reason='models/cmu_table3_ngc.pt not regenerated (docs/paper_tables.md)')
def test_the_reported_rows_come_from_the_table_iii_checkpoint():
    reported = json.loads((REPO / 'docs' / 'runs' / 'table3.json').read_text())['runs'][0]
    assert reported['model'] == CHECKPOINT.stem
    predictor = CheckpointPredictor(load_runner(CHECKPOINT), CHECKPOINT.stem)
    results = evaluate_cmu(predictor, CMU_LI, ('basketball', 'jumping'), 25)
    for action in ('basketball', 'jumping'):
        measured = results.table('euler')[action]
        for ms, value in reported['results'][action].items():
            assert measured[int(ms)] == pytest.approx(value, rel=1e-4), (action, ms)
