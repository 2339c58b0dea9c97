"""Does a walk the pelvis confirms need the whole dwell? (issue 24, session 26)

Streams held-out people (through drawn Kinect-like trackers), CMU's real clip 131_02 and
the real recordings once through the core of the node's defaults, then replays each
tick's network scores and floor travel through label filters with and without
``label_travel_speed`` (:mod:`ngc_ros.evaluation.label_replay`) and prints per variant
the label delays after walks start and stop, the label changes (all, and those the truth
does not found) and the agreement with the truth. ``RULE.md`` beside is the adoption
rule, written before the deciding run.

    .venv/bin/python docs/runs/label_travel/study.py ../shared/data first30 > first30.txt
    .venv/bin/python docs/runs/label_travel/study.py ../shared/data fresh > fresh.txt
    .venv/bin/python docs/runs/label_travel/study.py ../shared/data kinect-v1 > kinect_v1.txt

``first30``: the exploration (the first 30 s of the 29 held-out S11 takes, seed 300 + i;
speeds 0.3 / 0.4 / 0.5 m/s). ``fresh``: the deciding run (the CMU validation files and
S11 from 30 s on, seed 700 + i; 131_02, seed 900; the shipped filter and the candidate),
then each criterion of the rule. ``kinect-v1``: rule 2's run (every S11 take whole and the
CMU validation files as a Kinect v1 reports them with half the frames lost, seeds
1100 + i and 1200 + i), then each of its criteria.
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from ngc_ros.data import taxonomy
from ngc_ros.data.clip_windows import LabelledClip
from ngc_ros.data.datasets import load_motion
from ngc_ros.data.motion_segments import equal_runs, locomotion_mask
from ngc_ros.data.real_sensors import load_real_sensors
from ngc_ros.evaluation.label_replay import (
    Stream,
    VariantRow,
    real_streams,
    recording_walks,
    replayed,
    stretches,
    tally,
    tracked,
    variant_core,
    variant_details,
    variant_table,
)
from ngc_ros.evaluation.people_benchmark import subject_clips
from ngc_ros.evaluation.stream_scoring import label_changes
from ngc_ros.model.runner import ModelRunner
from ngc_ros.training.people_positions import cmu_clips

SPLIT_S = 30.0
#: The candidate of the rule.
CHOSEN = {'label_travel_speed': 0.5}
#: The default model's training seed: its CMU validation performers.
CMU_SEED = 4
#: An added walk on a real recording must start this close to a walk of the rule.
NEAR_WALK_S = 0.5
#: Rule 2's tracker: Kinect v1 joints, half of the frames arriving.
KINECT_V1 = {'layout': 'kinect-v1-20', 'kept': 0.5}


def walk_clip(path: Path) -> LabelledClip:
    """A CMU clip on NTU-25, ``walking`` where the pelvis travels (the ground truth's
    rule, as the demo bag's), ``standing`` elsewhere."""
    motion = load_motion(path, 'cmu-clips', 'ntu-25')
    positions = motion.positions[:, 0]
    labels = np.where(locomotion_mask(positions, motion.fps),
                      taxonomy.class_index('walking'), taxonomy.class_index('standing'))
    return LabelledClip(positions, labels, motion.fps, f'cmu/{path.stem}')


def walking_share(labels: tuple[str, ...], stream: Stream) -> float:
    """Share of the truth's walking ticks published ``walking``."""
    return tally(stream.name, [stream], [labels], []).walking_share


def added_walks_near_rule_walks(runner: ModelRunner, real: list[Stream],
                                walks: dict[str, list[tuple[float, float]]]) -> bool:
    """Criterion 6: on each real recording every change the candidate adds belongs to a
    ``walking`` stretch the shipped filter does not have, starting within NEAR_WALK_S of
    a walk of the locomotion rule. Prints each added stretch."""
    core = variant_core(runner, CHOSEN)
    ok = True
    for stream in real:
        labels = replayed(core, stream)
        shipped_walking = {k for k, label in enumerate(stream.published)
                           if label == taxonomy.WALKING}
        added = [(a, b) for a, b in equal_runs(labels) if labels[a] == taxonomy.WALKING
                 and not shipped_walking.intersection(range(a, b))]
        allowed = sum((a > 0) + (b < len(labels)) for a, b in added)
        extra = label_changes(labels) - label_changes(stream.published)
        t = stream.stamps_s - stream.stamps_s[0]
        near = all(any(start - NEAR_WALK_S <= t[a] <= end + NEAR_WALK_S
                       for start, end in walks[stream.name]) for a, _ in added)
        if extra > 0 or added:
            print(f'#   {stream.name}: {extra} more changes; added walking '
                  f'{[f"{t[a]:.2f}-{t[b - 1]:.2f}" for a, b in added]}; rule walks '
                  f'{[f"{a:.2f}-{b:.2f}" for a, b in walks[stream.name]]}')
        ok &= extra <= allowed and near
    return ok


def unfollowed(row: VariantRow) -> int:
    """Walk starts the row's labels did not follow within the walk's stretch."""
    return int(np.isinf(row.start_delays_s).sum())


def shared_checks(shipped: VariantRow, chosen: VariantRow, unfounded_allowed: float,
                  allowance: str) -> dict[str, bool]:
    """Criteria 1-4, which both rules share (2 with its own ``allowance``, in words)."""
    return {
        '1. start delay median >= 0.3 s shorter, no more starts unfollowed':
            np.median(chosen.start_delays_s) <= np.median(shipped.start_delays_s) - 0.3
            and unfollowed(chosen) <= unfollowed(shipped),
        f'2. unfounded changes at most {allowance} more': chosen.unfounded <= unfounded_allowed,
        '3. changes at most 25 % more': chosen.changes <= 1.25 * shipped.changes,
        '4. agreement and walking share not lower':
            chosen.agreement >= shipped.agreement
            and chosen.walking_share >= shipped.walking_share,
    }


def print_verdict(title: str, checks: dict[str, bool]) -> None:
    """Each criterion, met or not, and whether the candidate is adopted."""
    print(f'\n# {title}')
    for name, held in checks.items():
        print(f'{name}: {"met" if held else "NOT met"}')
    print(f'adopt {CHOSEN}: {"yes" if all(checks.values()) else "no"}')


def verdict(shipped: VariantRow, chosen: VariantRow, clip_shares: tuple[float, float],
            real_ok: bool) -> None:
    """Each criterion of rule 1 (RULE.md), and whether all hold."""
    checks = shared_checks(shipped, chosen, shipped.unfounded + 3, '3')
    checks.update({
        '5. stop delay median at most 0.1 s longer':
            np.median(chosen.stop_delays_s) <= np.median(shipped.stop_delays_s) + 0.1,
        '6. real recordings: added changes only walks near the rule\'s walks': real_ok,
        '7. 131_02: walking share not lower': clip_shares[1] >= clip_shares[0],
    })
    print_verdict('the rule (RULE.md)', checks)


def verdict_2(shipped: VariantRow, chosen: VariantRow) -> None:
    """Each criterion of rule 2 (RULE.md), and whether all hold."""
    both = [(a, b) for a, b in zip(shipped.stop_delays_s, chosen.stop_delays_s, strict=True)
            if a > 0 and b > 0]
    stops = (np.median([a for a, _ in both]), np.median([b for _, b in both])) if both else (
        0.0, 0.0)
    print(f'\n# stops where both were walking when the truth stopped: {len(both)} of '
          f'{len(shipped.stop_delays_s)}, median delay shipped {stops[0]:.2f} s, '
          f'travel {stops[1]:.2f} s; other ticks published walking: shipped '
          f'{shipped.false_walking:.4f}, travel {chosen.false_walking:.4f}')
    checks = shared_checks(shipped, chosen,
                           max(shipped.unfounded + 3, 1.1 * shipped.unfounded), '3 or 10 %')
    checks['5. other ticks walking at most 1 point more; stops both followed <= 0.1 s longer'] = (
        chosen.false_walking <= shipped.false_walking + 0.01 and stops[1] <= stops[0] + 0.1)
    print_verdict('rule 2 (RULE.md; 6 and 7 as met in rule 1)', checks)


def main(data_dir: Path, which: str) -> None:
    runner = ModelRunner.from_checkpoint()
    s11 = subject_clips(data_dir / 'h36m', 11)
    recordings = load_real_sensors(data_dir / 'real_sensors')
    real = real_streams(runner, recordings)
    if which == 'first30':
        labelled = tracked(runner, s11, 300, 0.0, SPLIT_S, 'S11 first 30 s')
        variant_table(runner, labelled, real, [('shipped (off)', {})] + [
            (f'travel >= {v} m/s', {'label_travel_speed': v}) for v in (0.3, 0.4, 0.5)])
        variant_details(runner, labelled, real, CHOSEN, str(CHOSEN), 'travel')
    elif which == 'fresh':
        _, validation = cmu_clips(data_dir / 'cmu_li', CMU_SEED, locomotion=True)
        labelled = (tracked(runner, validation, 700, desc='CMU validation')
                    + tracked(runner, s11, 700 + len(validation), SPLIT_S, None,
                              'S11 from 30 s'))
        shipped, chosen = variant_table(runner, labelled, real, [
            ('shipped (off)', {}), (f'travel >= {CHOSEN["label_travel_speed"]} m/s', CHOSEN)])
        variant_details(runner, labelled, real, CHOSEN, str(CHOSEN), 'travel')
        clip = tracked(runner, [walk_clip(data_dir / 'cmu' / '131_02.bvh')], 900)[0]
        travel = replayed(variant_core(runner, CHOSEN), clip)
        shares = walking_share(clip.published, clip), walking_share(travel, clip)
        print(f'\n# {clip.name} (seed 900): walking share of its walking ticks shipped '
              f'{shares[0]:.4f}, travel {shares[1]:.4f}')
        print('  truth  ', stretches(clip.truth, clip.stamps_s))
        print('  shipped', stretches(clip.published, clip.stamps_s))
        print('  travel ', stretches(travel, clip.stamps_s))
        print('\n# the real recordings: added walking stretches')
        walks = {r.name: recording_walks(r) for r in recordings}
        verdict(shipped, chosen, shares, added_walks_near_rule_walks(runner, real, walks))
    elif which == 'kinect-v1':
        _, validation = cmu_clips(data_dir / 'cmu_li', CMU_SEED, locomotion=True)
        labelled = (tracked(runner, s11, 1100, desc='S11 as Kinect v1', **KINECT_V1)
                    + tracked(runner, validation, 1200, desc='CMU validation as Kinect v1',
                              **KINECT_V1))
        shipped, chosen = variant_table(runner, labelled, [], [
            ('shipped (off)', {}), (f'travel >= {CHOSEN["label_travel_speed"]} m/s', CHOSEN)])
        variant_details(runner, labelled, [], CHOSEN, str(CHOSEN), 'travel')
        verdict_2(shipped, chosen)
    else:
        raise SystemExit(f'which: first30, fresh or kinect-v1, not {which!r}')


if __name__ == '__main__':
    main(Path(sys.argv[1]), sys.argv[2])
