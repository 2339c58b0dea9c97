"""Does a label the filter is sure of need the whole dwell? (issue 24, session 25)

Streams held-out people (through drawn Kinect-like trackers) and the real recordings once
through the core of the node's defaults, then replays each tick's network scores through
label filters with and without the sure switch (``label_sure_above`` /
``label_sure_dwell_s``) and prints per variant the label delays after walks start and
stop, the label changes (all, and those the truth does not found), and the agreement
with the truth. The adoption rules are ``RULE.md`` beside this file.

    .venv/bin/python docs/runs/label_sure_switch/study.py ../shared/data first30 > s11_first_30s.txt
    .venv/bin/python docs/runs/label_sure_switch/study.py ../shared/data fresh > fresh.txt

``first30``: the first 30 s of the 29 held-out S11 takes (seed 300 + i), every candidate,
then the stretches of each stream where :data:`CHOSEN` changes label more often.
``fresh``: the CMU validation files and S11 from 30 s on (seed 700 + i), the shipped
filter and rule 2's candidate.
"""
from __future__ import annotations

import sys
from pathlib import Path

from ngc_ros.data.real_sensors import load_real_sensors
from ngc_ros.evaluation.label_replay import (
    real_streams,
    real_walks,
    tracked,
    variant_details,
    variant_table,
)
from ngc_ros.evaluation.people_benchmark import subject_clips
from ngc_ros.model.runner import ModelRunner
from ngc_ros.training.people_positions import cmu_clips

SPLIT_S = 30.0
#: The candidate of rule 2.
CHOSEN = {'label_sure_above': 0.95, 'label_sure_dwell_s': 0.2}
#: The default model's training seed: its CMU validation performers.
CMU_SEED = 4


def main(data_dir: Path, which: str) -> None:
    runner = ModelRunner.from_checkpoint()
    s11 = subject_clips(data_dir / 'h36m', 11)
    real = real_streams(runner, load_real_sensors(data_dir / 'real_sensors'))
    if which == 'first30':
        labelled = tracked(runner, s11, 300, 0.0, SPLIT_S, 'S11 first 30 s')
        variants = [('shipped (off)', {})] + [
            (f'sure > {a} for {d} s', {'label_sure_above': a, 'label_sure_dwell_s': d})
            for a in (0.95, 0.99, 0.999) for d in (0.1, 0.2, 0.4)]
        variant_table(runner, labelled, real, variants)
        variant_details(runner, labelled, real, CHOSEN, str(CHOSEN), 'sure')
        real_walks(data_dir)
    elif which == 'fresh':
        _, validation = cmu_clips(data_dir / 'cmu_li', CMU_SEED, locomotion=True)
        labelled = (tracked(runner, validation, 700, desc='CMU validation')
                    + tracked(runner, s11, 700 + len(validation), SPLIT_S, None,
                              'S11 from 30 s'))
        variant_table(runner, labelled, real, [('shipped (off)', {}),
                                               (f'sure > {CHOSEN["label_sure_above"]} for '
                                                f'{CHOSEN["label_sure_dwell_s"]} s', CHOSEN)])
        variant_details(runner, labelled, real, CHOSEN, str(CHOSEN), 'sure')
    else:
        raise SystemExit(f'which: first30 or fresh, not {which!r}')


if __name__ == '__main__':
    main(Path(sys.argv[1]), sys.argv[2])
