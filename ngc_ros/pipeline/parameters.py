"""The predictor's parameters: one schema for the node's ROS parameters and for params files.

:class:`PredictorParameters` names every parameter with its type, default, description
and validation (a documented range for every number, always finite; a check for every
other value that can be wrong). The node declares exactly these fields as ROS parameters
(``ngc_ros.node.parameters``); offline replay reads the same values from a ROS 2 params
file (:func:`read_params_file`, with rcl's section precedence). Both hand what they read
to :func:`parameters_from_values`, the one place that checks types, deprecated names and
values, so a file the node accepts is accepted by replay with the same values, and no
value the schema passes can fail later (a timer, a wait or a Duration overflowing, a
device index torch cannot parse). A set while the node runs is answered by
:func:`runtime_refusal` from the same validation.

Each field says whether it may change while the node runs (``read_only``: None for the
few a user tunes while watching, the outputs' look, the diagnostics rate, the label's
threshold and hysteresis, the per-message body cap; else the reason it may not), so
that the node's ``ParameterDescriptor`` and ``ros2 param describe`` say which.

``torch_threads`` is the deprecated name of ``inference_threads`` (the network runs in
ONNX Runtime, whose intra-op threads it sets): it still works and warns.
"""

from __future__ import annotations

import math
import os
import stat
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

import yaml

from msg_adapters.topics import QOS_NAMES, is_topic_name
from ngc_ros.core.frame_buffer import MAX_INPUT_RATE_HZ
from ngc_ros.core.frame_convention import HANDEDNESS, UP_AXES
from ngc_ros.core.predictor_core import CoreConfig
from ngc_ros.data.file_kinds import file_kind
from ngc_ros.data.taxonomy import LABEL_SETS
from ngc_ros.model.device_names import DEVICE_HELP, is_device_name
from ngc_ros.model.precision_names import PRECISIONS, REFUSED
from ngc_ros.pipeline.contract import (
    ACTION_SCORES_TOPIC,
    ACTION_TOPIC,
    BOUNDS_TOPIC,
    DIAGNOSTICS_TOPIC,
    MARKERS_TOPIC,
    NODE_NAME,
    PREDICTED_MOTION_TOPIC,
    SKELETON_TOPIC,
    TOPIC_PRESETS,
)
from ngc_ros.pipeline.inputs import INPUT_TYPES

TICK_MODES = ('every_frame', 'timer')
#: Deprecated parameter name -> the parameter it sets.
DEPRECATED_NAMES = {'torch_threads': 'inference_threads'}
#: Parameters every rclpy node has; a params file may set them, the prediction ignores them.
NODE_BUILTINS = frozenset({'use_sim_time', 'start_type_description_service'})
#: The longest a builtin_interfaces/Duration holds: int32 seconds (and nanoseconds).
MAX_DURATION_S = 2**31 - 1
#: Rates (Hz) the timers and the worker's waits accept: a period of at most 1000 s
#: (a slower one overflows the int64 nanoseconds of an rclpy timer or a thread's wait
#: long before 1e-12 Hz) and of at least 1 ms.
RATE_RANGE_HZ = (1e-3, 1e3)
#: Why a read-only parameter cannot change while the node runs, by what it fixes.
_LOADED = 'the checkpoint, its threads and devices are loaded once, at start-up'
_WIRED = 'the subscription, publishers, their topics and QoS are made at start-up'
_FRAMES = ('it shapes every frame the buffers hold: a change would mix frames of two '
           'meanings in one window')
_SCHEDULE = 'the tick mode and timer are set up at start-up'
_BLEND = "the online blend's per-body weights are learnt under it"
_BOUNDS = "every body's bounds are started from the checkpoint's radii and kept under it"
_LABEL_SET = "every body's label filter sums its classes into this set's labels from the start"


class StartupError(ValueError):
    """The predictor cannot start with this configuration; the message says why."""


@dataclass(frozen=True)
class Interval:
    """The finite numbers a numeric parameter may take: low .. high, each end open or not.

    An infinite end leaves that side unbounded, but NaN and infinities are never inside.
    """

    low: float
    high: float
    unit: str = ''
    low_open: bool = False
    high_open: bool = False

    def __contains__(self, value: float) -> bool:
        # (an int is compared exactly: one beyond a float's range is simply outside)
        if isinstance(value, float) and not math.isfinite(value):
            return False
        above = self.low < value if self.low_open else self.low <= value
        below = value < self.high if self.high_open else value <= self.high
        return above and below

    def __str__(self) -> str:
        unit = f' {self.unit}' if self.unit else ''
        if math.isinf(self.high):
            return f"finite and {'>' if self.low_open else '>='} {_number(self.low)}{unit}"
        if math.isinf(self.low):
            return f"finite and {'<' if self.high_open else '<='} {_number(self.high)}{unit}"
        return (f"in {'(' if self.low_open else '['}{_number(self.low)}, "
                f"{_number(self.high)}{')' if self.high_open else ']'}{unit}")


def _number(value: float) -> str:
    """``value`` as a range is written: whole numbers without a fraction (3600, not 3600.0)."""
    return str(int(value)) if float(value).is_integer() else repr(float(value))


def usable_cores() -> int:
    """The CPU cores this process may run on (its affinity mask where the OS has one)."""
    if hasattr(os, 'sched_getaffinity'):
        return len(os.sched_getaffinity(0))
    return os.cpu_count() or 1


#: A check of one parameter's value: None when usable, else what it must be.
Check = Callable[[Any], str | None]


def _param(default: object, doc: str, *, read_only: str | None,
           within: Interval | None = None, check: Check | None = None) -> Any:
    """A dataclass field carrying the parameter's description and its one validation.

    ``within`` is a numeric parameter's range, which the description ('doc', what ``ros2
    param describe`` and ``predictor --help`` show) then states; ``check`` validates any
    other kind of value. The schema's ``problems`` reads nothing else. ``read_only`` is
    why the value cannot change while the node runs, None where it can (the description
    says which).
    """
    if within is not None:
        doc = f'{doc} ({within})'
    doc += ('; settable at runtime' if read_only is None
            else f'; read-only: {read_only}, restart the node to change it')
    return field(default=default, metadata={'doc': doc, 'within': within, 'check': check,
                                            'read_only': read_only})


def _one_of(choices: tuple[str, ...]) -> Check:
    """A check that the value is one of ``choices``."""
    return lambda value: None if value in choices else f'must be one of {choices}'


def _topic(value: str) -> str | None:
    return None if is_topic_name(value) else 'must be a valid ROS topic name'


def _precision(value: str) -> str | None:
    if value in REFUSED:
        return f'must be one of {PRECISIONS}: {value} is not offered ({REFUSED[value]})'
    return _one_of(PRECISIONS)(value)


def _device(value: str) -> str | None:
    return None if is_device_name(value) else f'must be {DEVICE_HELP}'


def _aliases(value: tuple[str, ...]) -> str | None:
    if all(alias.count(':') == 1 for alias in value):
        return None
    return "entries must look like 'input_joint:model_joint'"


def _checkpoint_file(value: str) -> str | None:
    """'' or a regular file this process can open: a directory, a device (/dev/zero, which
    would be read forever), a FIFO (which blocks) or a missing file is named as such."""
    if value == '':
        return None
    requirement = "must be '' (the embedded default model) or a regular readable file"
    try:
        mode = os.stat(value).st_mode
    except FileNotFoundError:
        return f'{requirement}: no such file'
    except (OSError, ValueError) as error:  # ValueError: a NUL byte in the path
        return f'{requirement}: cannot stat it ({getattr(error, "strerror", None) or error})'
    if not stat.S_ISREG(mode):
        return f'{requirement}: {file_kind(mode)}, not a regular file'
    try:
        with open(value, 'rb'):
            pass
    except OSError as error:
        return f'{requirement}: cannot be read ({error.strerror or error})'
    return None


@dataclass(frozen=True)
class PredictorParameters:
    """All parameters of the predictor (see params/predictor.yaml).

    Each field's ``_param`` holds its validation: a range for a number (always finite),
    a check for anything else; :meth:`problems` applies them all, at start-up (node and
    replay) and for a set while the node runs.
    """

    model_path: str = _param('', "checkpoint, a regular readable file; '' = the embedded "
                                 'default model', check=_checkpoint_file, read_only=_LOADED)
    input_topic: str = _param(SKELETON_TOPIC, 'skeleton input topic', check=_topic,
                              read_only=_WIRED)
    input_type: str = _param('pose_array', f'input message kind, one of {INPUT_TYPES}',
                             check=_one_of(INPUT_TYPES), read_only=_WIRED)
    input_layout: str = _param('', "joint layout of the input (tracker); '' = the "
                                   "checkpoint's layout", read_only=_FRAMES)
    joint_aliases: tuple[str, ...] = _param(
        (), "'input:model' pairs mapping input joint names onto the model's names",
        check=_aliases, read_only=_FRAMES)
    up_axis: str = _param('z', "the input frame's up axis, signed: one of "
                               f"{', '.join(UP_AXES)} ('-y': a camera optical frame)",
                          check=_one_of(UP_AXES), read_only=_FRAMES)
    handedness: str = _param('right', "the input frame's handedness: 'right' (ROS, "
                                      "cameras) or 'left' (Unity, Unreal)",
                             check=_one_of(HANDEDNESS), read_only=_FRAMES)
    max_abs_coord_m: float = _param(
        20.0, 'frames with a coordinate beyond this many metres are rejected; 10 km covers '
              'any site a body tracker sees', within=Interval(0.0, 1e4, 'm', low_open=True),
        read_only=_FRAMES)
    tau: int = _param(0, "observed frames per inference; 0 = the checkpoint's, any other "
                         'value must be it', within=Interval(0, 10_000), read_only=_LOADED)
    horizon: int = _param(0, "predicted frames; 0 = the checkpoint's, any other value must "
                             'be it', within=Interval(0, 10_000), read_only=_LOADED)
    tick_mode: str = _param('every_frame', f'when to infer, one of {TICK_MODES}',
                            check=_one_of(TICK_MODES), read_only=_SCHEDULE)
    tick_rate_hz: float = _param(25.0, "inference rate for tick_mode 'timer'",
                                 within=Interval(*RATE_RANGE_HZ, 'Hz'), read_only=_SCHEDULE)
    max_gap_s: float = _param(
        0.5, 'a larger gap between input stamps resets the buffer, and so does a stamp '
             'this much older than the newest (a less late or repeated stamp is dropped); '
             f'at least one frame period at {MAX_INPUT_RATE_HZ:g} Hz, at most an hour',
        within=Interval(1.0 / MAX_INPUT_RATE_HZ, 3600.0, 's'), read_only=_FRAMES)
    topic_preset: str = _param(
        'default', f'output topic names, one of {TOPIC_PRESETS}: default = the four '
                   "output topic parameters (body k's suffixed /body_<k>); rep155 = each "
                   "body's outputs under /humans/bodies/b<k>/ and its id on "
                   '/humans/bodies/tracked (the four output topic parameters then stay at '
                   'their defaults)', check=_one_of(TOPIC_PRESETS), read_only=_WIRED)
    predicted_motion_topic: str = _param(PREDICTED_MOTION_TOPIC, 'trajectory output',
                                         check=_topic, read_only=_WIRED)
    bounds_topic: str = _param(BOUNDS_TOPIC, "the trajectory's per-step, per-joint bounds "
                                             '(silent for a checkpoint without them)',
                               check=_topic, read_only=_WIRED)
    action_topic: str = _param(ACTION_TOPIC, 'action label output', check=_topic, read_only=_WIRED)
    action_scores_topic: str = _param(ACTION_SCORES_TOPIC, 'class scores output', check=_topic,
                                      read_only=_WIRED)
    markers_topic: str = _param(MARKERS_TOPIC, 'RViz markers output', check=_topic,
                                read_only=_WIRED)
    diagnostics_topic: str = _param(DIAGNOSTICS_TOPIC, 'diagnostics output', check=_topic,
                                    read_only=_WIRED)
    diagnostics_rate_hz: float = _param(1.0, 'diagnostics publication rate (steady clock)',
                                        within=Interval(*RATE_RANGE_HZ, 'Hz'), read_only=None)
    publish_markers: bool = _param(True, 'publish the RViz marker array', read_only=None)
    bound_markers: bool = _param(True, "draw each joint's bound at the farthest step as a "
                                       'translucent sphere in the marker array',
                                 read_only=None)
    marker_lifetime_s: float = _param(
        0.5, "markers vanish this long after the last update; 0 = they stay (RViz's "
             "'forever'); at most what a builtin_interfaces/Duration holds",
        within=Interval(0.0, MAX_DURATION_S, 's'), read_only=None)
    max_bodies_per_message: int = _param(
        16, 'a body-tracking MarkerArray is read up to its first marker of a body beyond this '
            'many; the rest of the message is dropped and counted undecoded, so a huge '
            'message cannot stall the input; at most the bodies the core tracks',
        within=Interval(1, CoreConfig.max_bodies), read_only=None)
    input_qos: str = _param('sensor_data', f'input reliability, one of {QOS_NAMES}',
                            check=_one_of(QOS_NAMES), read_only=_WIRED)
    output_qos: str = _param('reliable', f'output reliability, one of {QOS_NAMES}',
                             check=_one_of(QOS_NAMES), read_only=_WIRED)
    qos_depth: int = _param(10, 'history depth of the input and output topics',
                            within=Interval(1, 10_000), read_only=_WIRED)
    label_dwell_s: float = _param(
        1.0, 'the published action label switches to another (unknown included) only after '
             'that one has been the leading label (or unknown) at every tick for this long '
             '(s); 0 = at once; at most an hour', within=Interval(0.0, 3600.0, 's'),
        read_only=None)
    label_evidence_power: float = _param(
        0.5, "each tick's newest-frame class probabilities enter the label filter raised to "
             'this power: overlapping windows are no independent evidence',
        within=Interval(0.0, 1.0, low_open=True), read_only=None)
    label_sure_above: float = _param(
        1.0, 'a label whose filtered probability stays above this for label_sure_dwell_s is '
             'published without waiting out label_dwell_s (faster, about twice the changes '
             'on held-out people: docs/runs/label_sure_switch); 1 = never',
        within=Interval(0.0, 1.0, low_open=True), read_only=None)
    label_sure_dwell_s: float = _param(
        0.2, 'seconds a label must stay above label_sure_above to be published early; at '
             'most an hour', within=Interval(0.0, 3600.0, 's'), read_only=None)
    label_travel_speed: float = _param(
        0.0, 'a walking label is published without waiting out label_dwell_s at a tick '
             "whose body's root travels at least this fast over the floor across the "
             'window (m/s; docs/runs/label_travel); 0 = never; at most 10',
        within=Interval(0.0, 10.0, 'm/s'), read_only=None)
    label_unknown_below: float = _param(
        -1.0, "publish 'unknown' while the filtered probability of the label is below this; "
              "negative = the checkpoint's calibrated floors (its own for a body's first "
              "ticks, whose belief has seen less evidence), 0 = never",
        within=Interval(-math.inf, 1.0, high_open=True), read_only=None)
    label_set: str = _param(
        'controller', f'the labels published, one of {LABEL_SETS}: controller publishes a '
                      'person upright in place (the classes standing, still, gesturing) as '
                      'one label, standing, with their summed probability; classes every '
                      'class of the model; the scores topic keeps every class in both',
        check=_one_of(LABEL_SETS), read_only=_LABEL_SET)
    online_blend: bool = _param(
        True, "publish per body, horizon step and joint the newest pose plus the factor of "
              "the network's predicted motion that fitted that body's scored predictions "
              'best (least squares, fading): standing still for a person who barely moves, '
              'the network for one who moves, part of it between', read_only=_BLEND)
    blend_half_life_s: float = _param(
        1.0, 'how fast online_blend follows a change of person, motion or sensor: the '
             'half-life of a scored prediction (s)',
        within=Interval(0.0, math.inf, 's', low_open=True),
        read_only=_BLEND)
    bound_coverage: float = _param(
        0.9, 'the probability that a joint lies within its published bound; the '
             "checkpoint's calibrated radii at it start every body's bounds (it must lie "
             'within the levels the checkpoint is calibrated at, 0.5-0.99 for the default '
             'model)', within=Interval(0.0, 1.0, low_open=True, high_open=True),
        read_only=_BOUNDS)
    bound_adaptation_rate: float = _param(
        0.1, "how fast each joint's bound adapts to keep bound_coverage on it: the quantile "
             "tracker's step on the joint's log factor per scored prediction at the first "
             'horizon step (step k takes it / sqrt(k)); 0 = not adapted',
        within=Interval(0.0, 10.0), read_only=_BOUNDS)
    bound_pooled_rate: float = _param(
        0.3, "how fast each horizon step's shared factor of all joints' bounds adapts: its "
             'step on the log factor per scored prediction, times the share of joints that '
             'missed minus 1 - bound_coverage (step k: it / sqrt(k); the factor stays within '
             "x0.5-x2); 0 = none; both rates 0 = the checkpoint's radii, fixed",
        within=Interval(0.0, 10.0), read_only=_BOUNDS)
    inference_threads: int = _param(
        1, "ONNX Runtime's intra-op threads for the network (inter-op 1, sequential); 0 = "
           "its default, one per core (offline replay: 1), at most the cores this process "
           'may use. Formerly torch_threads', within=Interval(0, usable_cores()),
        read_only=_LOADED)

    # --- inference precision (ngc_ros.model.precision) ---
    precision: str = _param('float32', f'inference precision, one of {PRECISIONS}; int8 is '
                            "ONNX Runtime's dynamic quantisation of the Bi-LSTM (CPU only)",
                            check=_precision, read_only=_LOADED)
    device: str = _param('cpu', f'where the network runs: {DEVICE_HELP}; a GPU runs it in '
                         'float32, on ONNX Runtime with onnxruntime-gpu, else in torch (a '
                         'missing one is refused at start-up)', check=_device,
                         read_only=_LOADED)

    def problems(self) -> list[str]:
        """What is wrong with these values, one line per parameter in declaration order
        (naming it, the value and what it must be); empty when they are all usable."""
        lines = (_problem_line(spec.name, getattr(self, spec.name)) for spec in fields(self))
        return [line for line in (*lines, self._preset_conflict()) if line is not None]

    def _preset_conflict(self) -> str | None:
        """The line naming the output topics set beside ``topic_preset: rep155``, which
        names the outputs itself (a set name would be silently ignored); else None."""
        if self.topic_preset != 'rep155':
            return None
        set_names = [name for name in _PRESET_TOPICS
                     if getattr(self, name) != _SCHEMA[name].default]
        if not set_names:
            return None
        return (f'topic_preset rep155 names the outputs itself: leave {", ".join(set_names)} '
                'at the default (or use topic_preset default)')

    def alias_map(self) -> dict[str, str]:
        """Return joint_aliases as {input joint name: model joint name}."""
        return dict(alias.split(':') for alias in self.joint_aliases)


_SCHEMA = {spec.name: spec for spec in fields(PredictorParameters)}
#: The output topic parameters that ``topic_preset: rep155`` replaces.
_PRESET_TOPICS = ('predicted_motion_topic', 'bounds_topic', 'action_topic',
                  'action_scores_topic', 'markers_topic')


def _problem_line(name: str, value: Any) -> str | None:
    """The line naming parameter ``name``, ``value`` and what the value must be (the
    field's range or check); None when the value is usable."""
    metadata = _SCHEMA[name].metadata
    within, check = metadata['within'], metadata['check']
    if within is not None and value not in within:
        problem = f'must be {within}'
    else:
        problem = None if check is None else check(value)
    return None if problem is None else f'{name} {problem} (got {value!r})'


#: What a read-only parameter of a running node needs to change (after its reason).
RESTART = 'restart the node with the new value to change it'


def runtime_refusal(changes: Mapping[str, Any], locked: str | None = RESTART) -> str | None:
    """Why the node refuses to set ``changes`` ({name: value}); None when it may.

    A read-only parameter is refused with the reason it is read once and ``locked``, what
    it needs to change (the plain node's descriptors make rclpy refuse those first);
    ``locked`` None: nothing is read yet (a managed node unconfigured), any value the
    schema accepts is taken. A value the schema would not accept is refused with the
    schema's own line, as at start-up. rclpy's own parameters (``use_sim_time``) are not
    the schema's and pass.
    """
    reasons = []
    for name, value in changes.items():
        target = DEPRECATED_NAMES.get(name, name)
        if target not in _SCHEMA:
            continue
        read_only = _SCHEMA[target].metadata['read_only']
        if read_only is not None and locked is not None:
            reasons.append(f'{name} is read-only ({read_only}): {locked}')
            continue
        try:
            line = _problem_line(target, _typed(target, value, _SCHEMA[target].default))
        except StartupError as error:
            line = str(error)
        if line is not None:
            reasons.append(line)
    return '; '.join(reasons) or None


def read_only_reason(name: str) -> str | None:
    """Why parameter ``name`` (a schema or deprecated name) cannot change while the node
    runs; None when it is settable at runtime."""
    return _SCHEMA[DEPRECATED_NAMES.get(name, name)].metadata['read_only']


def parameters_from_values(values: Mapping[str, Any],
                           warn: Callable[[str], None]) -> PredictorParameters:
    """The validated parameters from ``{name: value}``; absent names keep their defaults.

    Values must have the parameter's type as strictly as rclpy checks it (an int is no
    float; a string array is a list of strings). A deprecated name sets its successor
    and ``warn`` is told; given beside a successor that is set to another value than
    its default, it is refused. Raises StartupError naming every problem.
    """
    given = dict(values)
    for old, new in DEPRECATED_NAMES.items():
        if old not in given:
            continue
        value = given.pop(old)
        if given.get(new, _SCHEMA[new].default) not in (_SCHEMA[new].default, value):
            raise StartupError(f'parameters {old} (deprecated) and {new} disagree '
                               f'({value!r} and {given[new]!r}): set only {new}')
        warn(f'parameter {old} is deprecated: it sets {new}, write {new}: {value!r}')
        given[new] = value
    unknown = sorted(set(given) - set(_SCHEMA) - NODE_BUILTINS)
    if unknown:
        raise StartupError(f'unknown parameters {unknown}')
    typed = {name: _typed(name, value, _SCHEMA[name].default)
             for name, value in given.items() if name in _SCHEMA}
    parameters = PredictorParameters(**typed)
    problems = parameters.problems()
    if problems:
        raise StartupError('invalid parameters: ' + '; '.join(problems))
    return parameters


def read_params_file(path: str | Path) -> dict[str, Any]:
    """The ``ros__parameters`` a ROS 2 params file gives the predictor node, merged.

    Sections ``/**``, ``/predictor`` and ``predictor`` apply, later ones winning, as in
    rcl. Raises FileNotFoundError for a missing file, StartupError for one that is not
    YAML or has no section for the node.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f'{path}: no such params file')
    try:
        document = yaml.safe_load(path.read_text())
    except yaml.YAMLError as err:
        raise StartupError(f'{path}: not valid YAML ({err})') from None
    if not isinstance(document, dict):
        raise StartupError(f'{path}: not a ROS 2 params file (no node mapping)')
    merged: dict[str, Any] = {}
    for key in ('/**', f'/{NODE_NAME}', NODE_NAME):
        section = document.get(key) or {}
        merged.update(section.get('ros__parameters') or {})
    if not merged:
        raise StartupError(f'{path}: no ros__parameters for node {NODE_NAME!r} '
                           f'(expected a {NODE_NAME}: or /**: section)')
    return merged


def _typed(name: str, value: Any, default: Any) -> Any:
    """``value`` if it has the parameter's type (a list of strings becomes a tuple)."""
    if isinstance(default, tuple):
        if isinstance(value, list | tuple) and all(isinstance(v, str) for v in value):
            return tuple(value)
    elif type(value) is type(default):
        return value
    wanted = 'string array' if isinstance(default, tuple) else type(default).__name__
    raise StartupError(f'parameter {name} must be of type {wanted}, got {value!r}')
