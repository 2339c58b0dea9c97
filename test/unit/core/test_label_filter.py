"""The published action label: the forward filter over ticks, its chain, the dwell, unknown.

Every expectation is computed from the filter's equations (ngc_ros.core.label_filter)
on scores and stamps built here, never from a trained model.
"""
from __future__ import annotations

from itertools import pairwise

import numpy as np
import pytest

from ngc_ros.core.body_labels import BodyLabels
from ngc_ros.core.label_filter import LabelFilter, LabelFilterSettings, TransitionChain
from ngc_ros.data.taxonomy import UNKNOWN, WALKING

MS = 1_000_000
DT_S = 0.04
FRAME_NS = 40 * MS
TWO = ('stand', 'walk')
#: A sticky two-class chain per model frame, rows = from.
CHAIN_2 = np.array([[0.9, 0.1], [0.2, 0.8]])


def label_filter(transitions: np.ndarray, classes: tuple[str, ...] = TWO, max_steps: int = 10,
                 **settings) -> LabelFilter:
    return LabelFilter(TransitionChain(transitions, max_steps), LabelFilterSettings(**settings),
                       classes, DT_S)


def memoryless(classes: tuple[str, ...] = TWO, **settings) -> LabelFilter:
    """Equal transition potentials: every prior is uniform, the belief is the evidence."""
    n = len(classes)
    return label_filter(np.zeros((n, n)), classes, evidence_power=1.0, **settings)


def test_two_class_forward_step_by_hand():
    """Uniform prior, the first evidence at full weight; then one frame of the chain,
    tempered evidence."""
    f = label_filter(np.log(CHAIN_2), evidence_power=0.5, dwell_s=0.0)
    first = f.update(1_000 * MS, np.array([0.6, 0.4]))
    np.testing.assert_allclose(first.probabilities, [0.6, 0.4], atol=1e-12)
    assert first.label == 'stand' and not first.changed
    second = f.update(1_040 * MS, np.array([0.3, 0.7]))
    # prior = [.6 * .9 + .4 * .2, .6 * .1 + .4 * .8] = [.62, .38]
    # times [sqrt(.3), sqrt(.7)] = [.547723, .836660]: [.339588, .317931] / .657519
    np.testing.assert_allclose(second.probabilities, [0.516469, 0.483531], atol=1e-6)
    assert second.label == 'stand' and not second.changed
    third = f.update(1_080 * MS, np.array([0.3, 0.7]))
    # prior = [.516469 * .9 + .483531 * .2, .516469 * .1 + .483531 * .8] = [.561528, .438472]
    # times [.547723, .836660]: [.307562, .366852] / .674414
    np.testing.assert_allclose(third.probabilities, [0.456043, 0.543957], atol=1e-6)
    assert third.label == 'walk' and third.changed


@pytest.mark.parametrize('seed', range(5))
def test_the_chain_is_the_row_normalised_exp_of_the_potentials(seed):
    """Adding a constant to a row of potentials changes no transition probability."""
    rng = np.random.default_rng(seed)
    potentials = rng.normal(size=(4, 4))
    chain = TransitionChain(potentials, max_steps=3)
    step = np.exp(potentials) / np.exp(potentials).sum(axis=1, keepdims=True)
    np.testing.assert_allclose(chain.power(1), step, rtol=1e-12)
    shifted = TransitionChain(potentials + rng.normal(size=(4, 1)) * 50, max_steps=3)
    np.testing.assert_allclose(shifted.power(3), np.linalg.matrix_power(step, 3), rtol=1e-9)
    np.testing.assert_array_equal(chain.power(0), np.eye(4))


@pytest.mark.parametrize('frames', [0, 1, 2, 3, 5, 6, 9])
def test_elapsed_frames_apply_that_power_of_the_chain_up_to_the_cap(frames):
    """With uninformative evidence one update is the prior alone: belief @ A^min(n, cap)."""
    f = label_filter(np.log(CHAIN_2), max_steps=5, evidence_power=1.0)
    start = f.update(1_000 * MS, np.array([0.8, 0.2])).probabilities
    after = f.update(1_000 * MS + frames * FRAME_NS, np.array([0.5, 0.5])).probabilities
    np.testing.assert_allclose(after, start @ np.linalg.matrix_power(CHAIN_2, min(frames, 5)),
                               rtol=1e-12)


@pytest.mark.parametrize('seed', range(10))
def test_fractions_of_a_frame_add_up_over_ticks(seed):
    """Ticks at any spacing below the cap apply floor(total elapsed / period) frames in all."""
    rng = np.random.default_rng(seed)
    f = label_filter(np.log(CHAIN_2), max_steps=100, evidence_power=1.0)
    stamp = 1_000 * MS
    start = f.update(stamp, np.array([0.1, 0.9])).probabilities
    gaps = rng.integers(1, 3 * FRAME_NS, size=rng.integers(1, 30))
    for gap in gaps:
        stamp += int(gap)
        belief = f.update(stamp, np.array([0.5, 0.5])).probabilities
    frames = int(gaps.sum()) // FRAME_NS
    np.testing.assert_allclose(belief, start @ np.linalg.matrix_power(CHAIN_2, frames),
                               rtol=1e-9)


def test_a_switch_needs_the_dwell_of_continuous_lead_and_a_blip_does_not_switch():
    f = memoryless(dwell_s=0.2)
    stand, walk = np.array([0.7, 0.3]), np.array([0.3, 0.7])
    ticks = [(0, stand), (40, walk), (80, walk), (120, walk), (160, stand),  # a 120 ms blip
             (200, walk), (240, walk), (280, walk), (320, walk), (360, walk), (400, walk)]
    labels = [f.update((1_000 + t) * MS, scores).label for t, scores in ticks]
    # walk leads continuously from 200 ms: published at 400 ms (200 ms later), not before.
    assert labels == ['stand'] * 10 + ['walk']


def test_a_zero_dwell_publishes_the_filtered_argmax_at_once():
    f = memoryless(dwell_s=0.0)
    out = [f.update(k * FRAME_NS + MS, np.array(s)).label
           for k, s in enumerate([[0.6, 0.4], [0.4, 0.6], [0.6, 0.4]])]
    assert out == ['stand', 'walk', 'stand']


def test_a_new_leader_restarts_the_dwell():
    classes = ('a', 'b', 'c')
    f = memoryless(classes, dwell_s=0.1)
    scores = {'a': [0.6, 0.2, 0.2], 'b': [0.2, 0.6, 0.2], 'c': [0.2, 0.2, 0.6]}
    sequence = ['a', 'b', 'b', 'c', 'c', 'c', 'c']  # b leads 80 ms, then c from 120 ms
    labels = [f.update(k * FRAME_NS + MS, np.array(scores[s])).label
              for k, s in enumerate(sequence)]
    # c is published 100 ms after it took the lead (at 240 ms), not 100 ms after b did.
    assert labels == ['a'] * 6 + ['c']


@pytest.mark.parametrize('seed', range(20))
def test_flickering_scores_change_the_label_at_most_once_per_dwell(seed):
    """Whatever the flicker, a published change follows the dwell of continuous lead, and
    two changes are more than a dwell apart."""
    rng = np.random.default_rng(seed)
    dwell_s = float(rng.choice([0.1, 0.25, 0.5]))
    classes = ('a', 'b', 'c', 'd')
    potentials = rng.normal(size=(4, 4)) + 2 * np.eye(4)
    f = label_filter(potentials, classes, dwell_s=dwell_s,
                     evidence_power=float(rng.uniform(0.2, 1.0)))
    stamp, stamps, outs = 1_000 * MS, [], []
    # Segments of 0.2-1.5 s of one class, a third of their ticks a blip of any class.
    segments = np.repeat(rng.integers(4, size=20), rng.integers(5, 40, size=20))
    for segment in segments:
        stamp += int(rng.integers(10, 70)) * MS
        favourite = rng.integers(4) if rng.random() < 0.3 else segment
        scores = rng.dirichlet(np.ones(4) * 0.5)
        scores = 0.5 * scores + 0.5 * np.eye(4)[favourite]
        stamps.append(stamp)
        outs.append(f.update(stamp, scores))
    dwell_ns = int(round(dwell_s * 1e9))
    leaders = [int(np.argmax(o.probabilities)) for o in outs]
    changes = [k for k in range(1, len(outs)) if outs[k].changed]
    assert changes, 'the constructed flicker should switch the label sometimes'
    assert all(outs[k].label != outs[k - 1].label for k in changes)
    for earlier, later in pairwise(changes):
        assert stamps[later] - stamps[earlier] > dwell_ns
    for k in changes:
        new = classes.index(outs[k].label)
        first = k
        while first > 0 and leaders[first - 1] == new:
            first -= 1
        assert stamps[k] - stamps[first] >= dwell_ns > stamps[k - 1] - stamps[first]
    raw_changes = sum(a != b for a, b in pairwise(leaders))
    assert len(changes) < raw_changes


def test_a_sure_candidate_is_published_after_the_sure_dwell_not_the_dwell():
    stand, sure_walk, walk = np.array([0.95, 0.05]), np.array([0.04, 0.96]), np.array([0.2, 0.8])
    fast = memoryless(dwell_s=1.0, sure_above=0.95, sure_dwell_s=0.2)
    slow = memoryless(dwell_s=1.0)                   # sure_above 1: never sure
    assert LabelFilterSettings().sure_above == 1.0
    ticks = [(0, stand)] + [(40 * k, sure_walk) for k in range(1, 30)]
    fast_labels = [fast.update((1_000 + t) * MS, s).label for t, s in ticks]
    slow_labels = [slow.update((1_000 + t) * MS, s).label for t, s in ticks]
    # sure from 40 ms: published 200 ms later (240 ms), without the sure switch at 1040 ms.
    assert fast_labels == ['stand'] * 6 + ['walk'] * 24
    assert slow_labels == ['stand'] * 26 + ['walk'] * 4
    # A leader at 0.8 is not sure: it waits the whole dwell.
    unsure = memoryless(dwell_s=1.0, sure_above=0.95, sure_dwell_s=0.2)
    labels = [unsure.update((1_000 + t) * MS, s).label
              for t, s in [(0, stand)] + [(40 * k, walk) for k in range(1, 30)]]
    assert labels == ['stand'] * 26 + ['walk'] * 4


def test_the_sure_dwell_restarts_when_the_candidate_is_not_sure_at_one_tick():
    stand, sure_walk, walk = np.array([0.95, 0.05]), np.array([0.04, 0.96]), np.array([0.2, 0.8])
    f = memoryless(dwell_s=1.0, sure_above=0.95, sure_dwell_s=0.2)
    sequence = [stand, sure_walk, sure_walk, sure_walk, walk] + [sure_walk] * 10
    labels = [f.update((1_000 + 40 * k) * MS, s).label for k, s in enumerate(sequence)]
    # sure at 40-120 ms, not at 160 ms, sure again from 200 ms: published at 400 ms.
    assert labels == ['stand'] * 10 + ['walk'] * 5


def test_a_retuned_sure_dwell_applies_to_the_sure_run_under_way():
    stand, sure_walk = np.array([0.95, 0.05]), np.array([0.04, 0.96])
    f = memoryless(dwell_s=1.0, sure_above=0.9, sure_dwell_s=1.0)
    labels = [f.update((1_000 + 40 * k) * MS, s).label
              for k, s in enumerate([stand, sure_walk, sure_walk, sure_walk])]
    f.retune(LabelFilterSettings(dwell_s=1.0, evidence_power=1.0, sure_above=0.9,
                                 sure_dwell_s=0.2))
    labels += [f.update((1_000 + 40 * k) * MS, sure_walk).label for k in range(4, 8)]
    # sure since 40 ms: with the retuned 0.2 s published at 240 ms (tick 6).
    assert labels == ['stand'] * 6 + ['walk'] * 2


def test_sure_above_one_is_never_sure_even_where_a_label_sums_to_above_one():
    """A label summing several classes can round to 1 + 2e-16: 1 still means never."""
    rng = np.random.default_rng(0)
    chain = TransitionChain(np.zeros((3, 3)), 10)
    for _ in range(2000):
        f = LabelFilter(chain, LabelFilterSettings(dwell_s=1.0, evidence_power=1.0,
                                                   sure_above=1.0, sure_dwell_s=0.0),
                        ('s1', 's2', 'w'), DT_S, ('standing', 'standing', 'walking'))
        assert f.update(MS, np.array([0.0, 0.0, 1.0])).label == 'walking'
        x = rng.random()
        out = f.update(MS + FRAME_NS, np.array([x, 1.0 - x, 0.0]))
        assert out.label == 'walking', out.label_probability


def test_unknown_is_never_sure():
    """Below the floor the candidate is unknown, however low sure_above is set."""
    f = memoryless(dwell_s=1.0, unknown_below=0.9, sure_above=0.5, sure_dwell_s=0.0)
    assert f.update(MS, np.array([0.95, 0.05])).label == 'stand'
    labels = [f.update(MS + k * FRAME_NS, np.array([0.8, 0.2])).label for k in range(1, 30)]
    assert labels.index(UNKNOWN) == 25                   # the whole dwell (25 frames)


def _reference_labels(stamps: list[int], wanted: list[str], sure: list[bool], dwell_ns: int,
                      sure_dwell_ns: int, travelling: list[bool] | None = None) -> list[str]:
    """The publication rule written from its definition over whole runs of ticks: the
    first label and any label out of unknown at once, and a walk at a travelling tick;
    another once the run of ticks it has been the candidate in spans the dwell, or its
    run of sure ticks the sure dwell."""
    travelling = travelling or [False] * len(wanted)
    published: list[str] = []
    for k, label in enumerate(wanted):
        held = published[-1] if published else None
        if held in (None, UNKNOWN) or label == held:
            published.append(label)
            continue
        run = k
        while run > 0 and wanted[run - 1] == label and published[run - 1] != label:
            run -= 1
        sure_run = k
        while sure_run > run and sure[sure_run - 1]:
            sure_run -= 1
        switch = (stamps[k] - stamps[run] >= dwell_ns
                  or (sure[k] and stamps[k] - stamps[sure_run] >= sure_dwell_ns)
                  or (label == WALKING and travelling[k]))
        published.append(label if switch else held)
    return published


def _random_stream(seed: int) -> tuple[list[str], list[str], list[str], list[bool], dict]:
    """A memoryless filter (the belief is the evidence) on random scores, stamps and
    travel: (its labels, the reference's, the reference's without the sure switch and the
    travel, the ticks' sureness, the settings)."""
    rng = np.random.default_rng(seed)
    classes = ('a', WALKING, 'c')
    settings = dict(dwell_s=float(rng.choice([0.1, 0.3, 1.0])),
                    sure_above=float(rng.choice([0.6, 0.8, 1.0])),
                    sure_dwell_s=float(rng.choice([0.0, 0.05, 0.2])),
                    unknown_below=float(rng.choice([0.0, 0.4])),
                    travel_speed=float(rng.choice([0.0, 0.5])))
    f = memoryless(classes, **settings)
    # At least a model frame (40 ms) apart, so every prior is the chain's uniform one.
    stamps = list(np.cumsum(rng.integers(40, 120, size=300)) * MS)
    favourites = np.repeat(rng.integers(3, size=30), 10)
    scores = [0.5 * rng.dirichlet(np.ones(3)) + 0.5 * np.eye(3)[c] * rng.uniform(0.2, 1.0)
              for c in favourites]
    scores = [s / s.sum() for s in scores]
    travel = rng.choice([0.0, 0.4, 0.5, 1.2, np.nan], size=len(stamps))
    labels = [f.update(t, s, v).label for t, s, v in zip(stamps, scores, travel, strict=True)]
    wanted = [UNKNOWN if s.max() < settings['unknown_below'] else classes[int(np.argmax(s))]
              for s in scores]
    sure = [w != UNKNOWN and s.max() > settings['sure_above'] for w, s in zip(wanted, scores,
                                                                               strict=True)]
    travelling = [bool(settings['travel_speed'] > 0 and v >= settings['travel_speed'])
                  for v in travel]
    dwell_ns, sure_dwell_ns = int(settings['dwell_s'] * 1e9), int(settings['sure_dwell_s'] * 1e9)
    return (labels, _reference_labels(stamps, wanted, sure, dwell_ns, sure_dwell_ns, travelling),
            _reference_labels(stamps, wanted, [False] * len(sure), dwell_ns, sure_dwell_ns),
            sure, settings)


#: Seeds of the random streams.
SEEDS = range(40)


@pytest.mark.parametrize('seed', SEEDS)
def test_the_published_labels_follow_the_rule_on_random_streams(seed):
    labels, reference, _, _, _ = _random_stream(seed)
    assert labels == reference


def test_the_random_streams_exercise_the_sure_switch_and_the_travel():
    """The streams above would miss a filter that ignored sureness or travel only if none
    of them published differently without it."""
    streams = [_random_stream(seed) for seed in SEEDS]
    sure = [k for k, s in enumerate(streams) if s[4]['travel_speed'] == 0 and s[0] != s[2]]
    travel = [k for k, s in enumerate(streams) if s[4]['sure_above'] == 1 and s[0] != s[2]]
    assert len(sure) >= 5 and len(travel) >= 3, (sure, travel)


def test_a_walk_the_body_travels_is_published_at_once_and_nothing_else_is():
    stand, walk = np.array([0.9, 0.1]), np.array([0.2, 0.8])
    classes = ('standing', WALKING)
    f = memoryless(classes, dwell_s=1.0, travel_speed=0.5)
    assert f.update(MS, stand, 2.0).label == 'standing'        # the first label, at once
    # walking leads, the body not (yet) travelling fast enough, or not known: the dwell
    labels = [f.update(MS + k * FRAME_NS, walk, v).label
              for k, v in enumerate((0.0, 0.49, np.nan, 0.5), start=1)]
    assert labels == ['standing', 'standing', 'standing', WALKING]
    # standing leads again while the body travels: travel never hastens another label
    back = [f.update(MS + k * FRAME_NS, stand, 3.0).label for k in range(5, 40)]
    assert back.index('standing') == 25                        # the whole dwell
    never = memoryless(classes, dwell_s=1.0)                    # travel_speed 0: never
    assert LabelFilterSettings().travel_speed == 0.0
    never.update(MS, stand, 0.0)
    assert never.update(MS + FRAME_NS, walk, 100.0).label == 'standing'


def test_travel_hastens_no_label_but_walking():
    """A label set without ``walking`` is never hastened, however fast the body travels."""
    stand, other = np.array([0.9, 0.1]), np.array([0.2, 0.8])
    f = memoryless(('standing', 'running'), dwell_s=1.0, travel_speed=0.1)
    f.update(MS, stand, 0.0)
    assert f.update(MS + FRAME_NS, other, 5.0).label == 'standing'


@pytest.mark.parametrize('speed', [-0.1, float('nan'), float('inf')])
def test_an_unusable_travel_speed_is_refused(speed):
    with pytest.raises(ValueError, match='travel_speed must be finite and >= 0'):
        LabelFilterSettings(travel_speed=speed)


def test_unknown_below_the_threshold_and_not_above():
    f = memoryless(dwell_s=0.0, unknown_below=0.6)
    assert f.update(MS, np.array([0.55, 0.45])).label == UNKNOWN
    assert f.update(MS + FRAME_NS, np.array([0.65, 0.35])).label == 'stand'
    assert f.update(MS + 2 * FRAME_NS, np.array([0.6, 0.4])).label == 'stand'  # not below
    low = f.update(MS + 3 * FRAME_NS, np.array([0.45, 0.55]))
    assert low.label == UNKNOWN and low.unknown and low.changed


def test_a_young_filter_is_judged_by_the_floor_of_its_tick_count_then_by_the_floor():
    f = memoryless(dwell_s=0.0, unknown_below=0.8, unknown_below_first=(0.5, 0.6))
    labels = [f.update(MS + k * FRAME_NS, np.array([p, 1 - p])).label
              for k, p in enumerate((0.55, 0.55, 0.75, 0.85, 0.55))]
    #          tick 1 >= 0.5, tick 2 < 0.6, tick 3 < 0.8, tick 4 >= 0.8, tick 5 < 0.8
    assert labels == ['stand', UNKNOWN, UNKNOWN, 'stand', UNKNOWN]
    fresh = memoryless(dwell_s=0.0, unknown_below=0.8)        # no young floors: one floor
    assert fresh.update(MS, np.array([0.55, 0.45])).label == UNKNOWN


def test_unknown_waits_out_the_dwell_and_is_left_at_once():
    f = memoryless(dwell_s=1.0, unknown_below=0.6)
    assert f.update(MS, np.array([0.8, 0.2])).label == 'stand'
    blip = f.update(MS + FRAME_NS, np.array([0.3, 0.7]))   # walk leads, above the floor
    assert blip.label == 'stand' and not blip.unknown      # but not for 1 s
    assert blip.probabilities[0] == pytest.approx(0.3)
    assert blip.label_probability == pytest.approx(0.3)    # of the label published
    # Neither class reaches 0.6 from tick 2: unknown is the candidate, published once it
    # has been for the dwell (25 frames of 40 ms after tick 2), not counting the walk blip.
    labels = [f.update(MS + k * FRAME_NS, np.array([0.45, 0.55])).label for k in range(2, 40)]
    first_unknown = labels.index(UNKNOWN) + 2
    assert first_unknown == 27 and set(labels[first_unknown - 2:]) == {UNKNOWN}
    assert f.update(MS + 40 * FRAME_NS, np.array([0.5, 0.5])).label_probability == 0.5
    # Back above the floor: out of unknown at once, with the label's probability.
    back = f.update(MS + 41 * FRAME_NS, np.array([0.1, 0.9]))
    assert (back.label, back.changed, back.label_probability) == ('walk', True,
                                                                  pytest.approx(0.9))
    # Into unknown again only after a dwell below the floor.
    again = [f.update(MS + k * FRAME_NS, np.array([0.5, 0.5])).label for k in range(42, 70)]
    assert again[:24] == ['walk'] * 24 and again[25] == UNKNOWN


def test_a_label_set_sums_its_classes_and_judges_the_sums():
    """Classes published as one label lead (and clear the floor) with their summed
    probability; the belief itself stays per class."""
    classes = ('still', 'gesturing', 'walking')
    grouped = LabelFilter(TransitionChain(np.zeros((3, 3)), 10),
                          LabelFilterSettings(0.0, 1.0, 0.5), classes, DT_S,
                          ('standing', 'standing', 'walking'))
    each = memoryless(classes, dwell_s=0.0, unknown_below=0.5)
    scores = np.array([0.3, 0.3, 0.4])    # walking leads per class, standing as a label
    out = grouped.update(MS, scores)
    assert (out.label, out.label_probability) == ('standing', pytest.approx(0.6))
    np.testing.assert_allclose(out.probabilities, scores)
    alone = each.update(MS, scores)
    assert alone.label == UNKNOWN and alone.label_probability == pytest.approx(0.4)
    with pytest.raises(ValueError, match='2 labels for 3 classes'):
        LabelFilter(TransitionChain(np.zeros((3, 3)), 10), LabelFilterSettings(), classes,
                    DT_S, ('a', 'b'))


@pytest.mark.parametrize('seed', range(10))
def test_grouping_equals_a_filter_on_the_summed_scores_of_a_memoryless_chain(seed):
    """With equal potentials the belief is the tempered evidence, so the grouped filter's
    labels are those of an ungrouped filter fed the sums of the (power 1) scores."""
    rng = np.random.default_rng(seed)
    classes = ('a', 'b', 'c', 'd')
    labels = ('x', 'x', 'y', 'z')
    grouped = LabelFilter(TransitionChain(np.zeros((4, 4)), 10),
                          LabelFilterSettings(0.12, 1.0, 0.45), classes, DT_S, labels)
    summed = LabelFilter(TransitionChain(np.zeros((3, 3)), 10),
                         LabelFilterSettings(0.12, 1.0, 0.45), ('x', 'y', 'z'), DT_S)
    for k in range(60):
        scores = rng.dirichlet(np.ones(4))
        stamp = MS + k * FRAME_NS
        sums = np.array([scores[0] + scores[1], scores[2], scores[3]])
        assert grouped.update(stamp, scores).label == summed.update(stamp, sums).label


def test_zero_threshold_is_never_unknown():
    f = memoryless(dwell_s=0.0, unknown_below=0.0)
    assert f.update(MS, np.array([0.5, 0.5])).label == 'stand'
    assert not f.update(MS + FRAME_NS, np.array([1.0, 0.0])).unknown


@pytest.mark.parametrize('settings', [dict(dwell_s=-0.1), dict(dwell_s=float('inf')),
                                      dict(evidence_power=0.0), dict(evidence_power=1.5),
                                      dict(evidence_power=float('nan')),
                                      dict(unknown_below=1.0), dict(unknown_below=-0.5),
                                      dict(unknown_below_first=(0.5, 1.0)),
                                      dict(unknown_below_first=(float('nan'),))])
def test_unusable_settings_are_refused(settings):
    name = next(iter(settings))
    with pytest.raises(ValueError, match=name):
        LabelFilterSettings(**settings)


def test_a_chain_must_be_square_finite_and_advance():
    for potentials, steps in ((np.zeros((2, 3)), 1), (np.full((2, 2), np.nan), 1),
                              (np.zeros((2, 2)), 0)):
        with pytest.raises(ValueError):
            TransitionChain(potentials, steps)


def test_a_retired_filling_keeps_its_filter_until_the_steps_before_the_reset_finished():
    labels = BodyLabels(lambda: label_filter(np.log(CHAIN_2), evidence_power=1.0))
    old, new = (0, 1), (0, 2)
    scores = np.array([0.9, 0.1])
    labels.update(old, True, MS, scores)
    labels.retire(old, next_sequence=3)      # steps 0..2 were prepared before the reset
    labels.release(1)                        # step 2 may still finish on the old filling
    second = labels.update(old, False, MS + FRAME_NS, np.array([0.5, 0.5]))
    np.testing.assert_allclose(second.probabilities, scores @ CHAIN_2)  # carried on
    labels.update(new, True, MS + 2 * FRAME_NS, scores)
    labels.release(2)
    assert len(labels) == 1                  # the old filling's filter is gone
    fresh = labels.update(new, True, MS + 3 * FRAME_NS, np.array([0.5, 0.5]))
    np.testing.assert_allclose(fresh.probabilities, scores @ CHAIN_2)


def test_non_finite_scores_drop_the_filter_and_give_no_label():
    labels = BodyLabels(lambda: memoryless(dwell_s=10.0))
    labels.update((0, 0), True, MS, np.array([0.9, 0.1]))
    assert labels.update((0, 0), True, MS + FRAME_NS, np.array([np.nan, 0.5])) is None
    # Afresh: the first tick publishes its argmax without a dwell.
    assert labels.update((0, 0), True, MS + 2 * FRAME_NS, np.array([0.1, 0.9])).label == 'walk'
