"""Self-describing, safe checkpoints.

A checkpoint is a ``torch.save`` file holding only tensors and strings:
``{'format': FORMAT, 'meta': <JSON text>, 'state_dict': {name: tensor}}``.
Weights are stored as float32, float16 or int8 (:data:`STORAGES`). An int8 file
(format :data:`FORMAT_INT8`) also holds ``'scales': {name: per-row scale}`` for
its int8 matrices, w = q * scale[row] with q in [-127, 127]; the reader turns them
back into float32, so no user of a checkpoint sees the storage.
It is read with ``torch.load(weights_only=True)``, so no pickled code can
run, and everything needed to use the weights (hyper-parameters, joint layout
and names, frame period, tau, horizon, class names, normalisation statistics,
the training command and data) travels in the JSON metadata.
"""
from __future__ import annotations

import json
import math
import pickle
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any

import torch

from ngc_ros.model.config import NGCConfig, split_legacy_config
from ngc_ros.model.load_refusal import unpickling_failure
from ngc_ros.model.ngc import NGCNet

FORMAT = 'ngc_ros.checkpoint/1'
#: int8 files get their own format name, so a reader that predates them refuses
#: them instead of loading raw integers as weights.
FORMAT_INT8 = 'ngc_ros.checkpoint/2'
STORAGES = ('float32', 'float16', 'int8')
#: int8 applies to matrices at least this large; biases and small tensors stay float16.
INT8_MIN_ELEMENTS = 1024
#: Config fields that size tensors: a float there would fail deep inside torch.
_INT_FIELDS = frozenset(f.name for f in fields(NGCConfig) if f.type == 'int')
REPRESENTATIONS = ('positions', 'expmap')


class CheckpointError(ValueError):
    """A file that is not a usable ngc_ros checkpoint (corrupt, hostile, inconsistent)."""


class CheckpointMismatch(CheckpointError):
    """A valid checkpoint that does not fit the requested configuration."""


@dataclass(frozen=True)
class CheckpointMeta:
    """Everything besides the weights that a user of the model needs."""

    config: NGCConfig
    layout: str
    joint_names: tuple[str, ...]
    frame_period_s: float
    class_names: tuple[str, ...]
    #: Mean and std (per coordinate, length 3) used to normalise model inputs.
    norm_mean: tuple[float, ...] = (0.0, 0.0, 0.0)
    norm_std: tuple[float, ...] = (1.0, 1.0, 1.0)
    representation: str = 'positions'
    #: Windows are made root-relative / turned to a canonical heading first.
    root_relative: bool = True
    canonical_heading: bool = True
    up_axis: str = 'z'
    #: (root, left hip, right hip) joint indices: the origin and the heading line.
    heading_joints: tuple[int, int, int] = (0, 0, 0)
    #: Provenance: command line, data, seed, epochs, held-out metrics.
    training: dict[str, Any] = field(default_factory=dict)
    #: The label taxonomy: class name -> the dataset labels it groups (empty: the class
    #: names are the dataset's own labels). Replay maps ground truth through it.
    taxonomy: dict[str, tuple[str, ...]] = field(default_factory=dict)
    #: The calibrated confidence floor: the node publishes ``unknown`` when the newest
    #: frame's filtered class probability is below it (0: never), chosen on held-out data.
    unknown_below: float = 0.0
    #: The floors of a label filter's first ticks (its ``n``-th tick: the ``n``-th value),
    #: calibrated the same way on those ticks alone (empty: ``unknown_below`` throughout).
    unknown_below_first: tuple[float, ...] = ()
    #: The coverage levels the prediction bounds are calibrated at, increasing in (0, 1)
    #: (empty: no bounds; the node then publishes none) ...
    bound_levels: tuple[float, ...] = ()
    #: ... and per level, horizon step and joint the split-conformal quantile of the
    #: held-out scores of the published prediction: ``bound_radii[l][k][j]``
    #: (:mod:`ngc_ros.evaluation.bound_calibration`), multipliers of each tick's motion
    #: scale (:func:`ngc_ros.core.online_bounds.motion_scale`) ...
    bound_radii: tuple[tuple[tuple[float, ...], ...], ...] = ()
    #: ... whose per-step line ``(a_k, b_k)`` (m, s) this is: scale ``a_k + b_k * speed``;
    #: empty (checkpoints calibrated before the scale): the scores were the errors and
    #: ``bound_radii`` are radii in metres.
    bound_spread: tuple[tuple[float, float], ...] = ()

    def __post_init__(self) -> None:
        """Check the metadata against itself; an inconsistent file is refused."""
        c = self.config
        problems = []
        if len(self.joint_names) != c.num_joints:
            problems.append(f'{len(self.joint_names)} joint names for {c.num_joints} joints')
        if len(self.class_names) != c.num_classes:
            problems.append(f'{len(self.class_names)} class names for {c.num_classes} classes')
        if not (math.isfinite(self.frame_period_s) and self.frame_period_s > 0):
            problems.append(f'frame_period_s must be > 0 (got {self.frame_period_s})')
        if self.representation not in REPRESENTATIONS:
            problems.append(f'representation must be one of {REPRESENTATIONS}')
        if len(self.norm_mean) not in (3, c.pose_size) or len(self.norm_std) != len(
                self.norm_mean):
            problems.append(f'norm_mean and norm_std must both have 3 or {c.pose_size} values')
        if not all(math.isfinite(m) for m in self.norm_mean) or not all(
                math.isfinite(s) and s > 0 for s in self.norm_std):
            problems.append('norm_mean must be finite and norm_std finite and positive')
        if self.up_axis not in ('x', 'y', 'z'):
            problems.append(f"up_axis must be 'x', 'y' or 'z' (got {self.up_axis!r})")
        if len(self.heading_joints) != 3 or not all(
                0 <= j < c.num_joints for j in self.heading_joints):
            problems.append(f'heading_joints must be 3 joint indices (got {self.heading_joints})')
        elif self.canonical_heading and self.heading_joints[1] == self.heading_joints[2]:
            problems.append('canonical_heading needs two distinct hip joints in heading_joints')
        if not (math.isfinite(self.unknown_below) and 0.0 <= self.unknown_below < 1.0):
            problems.append(f'unknown_below must be in [0, 1) (got {self.unknown_below})')
        if not all(math.isfinite(v) and 0.0 <= v < 1.0 for v in self.unknown_below_first):
            problems.append(f'unknown_below_first must lie in [0, 1) '
                            f'(got {self.unknown_below_first})')
        problems.extend(self._bound_problems())
        strays = [name for name in self.taxonomy if name not in self.class_names]
        if strays:
            problems.append(f'taxonomy names classes the model does not have: {strays}')
        if problems:
            raise CheckpointError('inconsistent checkpoint metadata: ' + '; '.join(problems))

    def _bound_problems(self) -> list[str]:
        """What is wrong with the calibrated bounds (none: no problem)."""
        levels = self.bound_levels
        shape = (len(levels), self.config.horizon, self.config.num_joints)
        if not all(math.isfinite(v) and 0.0 < v < 1.0 for v in levels) or any(
                a >= b for a, b in zip(levels, levels[1:], strict=False)):
            return [f'bound_levels must increase within (0, 1) (got {levels})']
        if (len(self.bound_radii) != shape[0]
                or any(len(level) != shape[1] for level in self.bound_radii)
                or any(len(step) != shape[2] for level in self.bound_radii for step in level)):
            return [f'bound_radii must be levels x horizon x joints = {shape}']
        radii = [v for level in self.bound_radii for step in level for v in step]
        if not all(math.isfinite(v) and v >= 0.0 for v in radii):
            return ['bound_radii must be finite and >= 0']
        spread = self.bound_spread
        if spread and (len(spread) != shape[1] or not all(
                len(pair) == 2 and all(math.isfinite(v) for v in pair)
                and pair[0] > 0.0 and pair[1] >= 0.0 for pair in spread)):
            return [f'bound_spread must be horizon = {shape[1]} pairs (a > 0, b >= 0)']
        return []

    @property
    def tau(self) -> int:
        """Observed frames per inference."""
        return self.config.tau

    @property
    def horizon(self) -> int:
        """Predicted frames per inference."""
        return self.config.horizon

    @property
    def edges(self) -> tuple[tuple[int, int], ...]:
        """Skeleton bones as (child, parent) joint indices."""
        return self.config.edges

    def to_json(self) -> str:
        """Deterministic JSON text (sorted keys)."""
        data = asdict(self)
        data['config'] = self.config.to_dict()
        return json.dumps(data, sort_keys=True)

    @classmethod
    def from_json(cls, text: str) -> CheckpointMeta:
        """Parse and validate metadata written by :meth:`to_json`."""
        try:
            data = json.loads(text)
            config = data['config']
            ints = [k for k, v in config.items() if k in _INT_FIELDS and type(v) is not int]
            if ints:
                raise CheckpointError(f'checkpoint config fields {ints} must be integers')
            architecture, recipe = split_legacy_config(config)
            data['config'] = NGCConfig.from_dict(architecture)
            if recipe and 'recipe' not in data.get('training', {}):
                # Written before the split: its training settings were in the config.
                data['training'] = {**data.get('training', {}), 'recipe': recipe}
            for key in ('joint_names', 'class_names', 'norm_mean', 'norm_std', 'heading_joints'):
                data[key] = tuple(data[key])
            data['taxonomy'] = {str(name): tuple(map(str, sources))
                                for name, sources in data.get('taxonomy', {}).items()}
            data['bound_levels'] = tuple(data.get('bound_levels', ()))
            data['unknown_below_first'] = tuple(data.get('unknown_below_first', ()))
            data['bound_radii'] = tuple(tuple(tuple(step) for step in level)
                                        for level in data.get('bound_radii', ()))
            data['bound_spread'] = tuple(tuple(pair) for pair in data.get('bound_spread', ()))
            return cls(**data)
        except CheckpointError:
            raise
        except (KeyError, TypeError, ValueError, AttributeError) as exc:
            raise CheckpointError(f'unreadable checkpoint metadata: {exc}') from exc

    def check_matches(self, **expected: Any) -> None:
        """Raise CheckpointMismatch naming every field that differs.

        Only truthy expectations are checked, so ``tau=0`` means "take the
        checkpoint's value".
        """
        differences = []
        for name, wanted in expected.items():
            if wanted in (None, 0, '', ()):
                continue
            have = getattr(self, name)
            if isinstance(have, tuple):
                wanted = tuple(wanted)
            if have != wanted:
                differences.append(
                    f'{name}: checkpoint has {have!r}, configuration asks {wanted!r}')
        if differences:
            raise CheckpointMismatch('checkpoint does not fit: ' + '; '.join(differences))


def save_checkpoint(path: str | Path, model: NGCNet, meta: CheckpointMeta,
                    storage: str = 'float32') -> Path:
    """Write weights + metadata, float tensors stored as ``storage`` (:data:`STORAGES`)."""
    if storage not in STORAGES:
        raise ValueError(f'storage must be one of {STORAGES} (got {storage!r})')
    if model.config != meta.config:
        raise CheckpointError('model config and metadata config differ')
    state, scales = {}, {}
    for name, tensor in model.state_dict().items():
        tensor = tensor.detach().cpu()
        if tensor.is_floating_point() and storage != 'float32':
            if storage == 'int8' and tensor.dim() >= 2 and tensor.numel() >= INT8_MIN_ELEMENTS:
                tensor, scales[name] = quantize_rows(tensor)
            else:
                tensor = tensor.half()
        state[name] = tensor.clone()
    blob = {'format': FORMAT_INT8 if storage == 'int8' else FORMAT, 'meta': meta.to_json(),
            'state_dict': state}
    if storage == 'int8':
        blob['scales'] = scales
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + '.tmp')
    torch.save(blob, tmp)
    tmp.replace(path)
    return path


def quantize_rows(weight: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """Symmetric int8 per row (dim 0): (q, scale) with weight ~ q * scale[:, None, ...].

    The error of a weight is at most half its row's step, max|row| / 254.
    """
    rows = weight.float().reshape(len(weight), -1)
    scale = rows.abs().amax(dim=1) / 127.0
    scale = torch.where(scale > 0, scale, torch.ones_like(scale))
    q = torch.round(rows / scale[:, None]).clamp(-127, 127).to(torch.int8)
    return q.reshape(weight.shape), scale


def _dequantized(path: Path, state: dict, scales: object) -> dict[str, torch.Tensor]:
    """The float32 weights of an int8 file; any int8 tensor without a fitting scale is refused."""
    if not isinstance(scales, dict) or not all(isinstance(v, torch.Tensor)
                                               for v in scales.values()):
        raise CheckpointError(f'{path}: an int8 checkpoint without its scales')
    quantized = {k for k, v in state.items() if v.dtype == torch.int8}
    if quantized != set(scales):
        raise CheckpointError(f'{path}: int8 weights and scales do not pair up '
                              f'(no scale: {sorted(quantized - set(scales))[:5]}, '
                              f'no weight: {sorted(set(scales) - quantized)[:5]})')
    weights = dict(state)
    for name in quantized:
        q, scale = state[name], scales[name]
        if scale.dim() != 1 or len(scale) != len(q) or not scale.is_floating_point():
            raise CheckpointError(f'{path}: scale of {name} has shape {tuple(scale.shape)}, '
                                  f'expected ({len(q)},)')
        weights[name] = (q.float().reshape(len(q), -1) * scale.float()[:, None]).reshape(q.shape)
    return weights


def read_checkpoint(path: str | Path) -> tuple[dict[str, torch.Tensor], CheckpointMeta]:
    """Read a checkpoint safely: (state dict, metadata). Never runs pickled code."""
    path = Path(path)
    if path.is_dir():
        raise CheckpointError(f'{path}: a directory, not a checkpoint file')
    if not path.is_file():
        raise CheckpointError(f'checkpoint not found: {path}')
    if path.stat().st_size == 0:
        raise CheckpointError(f'{path}: an empty file, not a checkpoint')
    try:
        blob = torch.load(path, map_location='cpu', weights_only=True)
    except pickle.UnpicklingError as exc:
        raise CheckpointError(f'{path}: {unpickling_failure(exc)}') from None
    except OSError as exc:
        raise CheckpointError(f'{path}: cannot read it ({exc.strerror or exc})') from None
    except Exception as exc:  # noqa: BLE001 - torch's parser raises anything on foreign bytes
        raise CheckpointError(f'{path}: not a readable torch checkpoint (it does not parse: '
                              f'{type(exc).__name__} {exc})') from None
    if not isinstance(blob, dict) or blob.get('format') not in (FORMAT, FORMAT_INT8):
        raise CheckpointError(f'{path}: not an ngc_ros checkpoint (expected format {FORMAT!r} '
                              f'or {FORMAT_INT8!r})')
    state = blob.get('state_dict')
    if not isinstance(state, dict) or not all(isinstance(v, torch.Tensor) for v in state.values()):
        raise CheckpointError(f'{path}: state_dict missing or not all tensors')
    if blob['format'] == FORMAT_INT8:
        state = _dequantized(path, state, blob.get('scales'))
    return state, CheckpointMeta.from_json(blob.get('meta', ''))


def load_model(path: str | Path) -> tuple[NGCNet, CheckpointMeta]:
    """Build the network described by a checkpoint and load its weights (float32, eval)."""
    state, meta = read_checkpoint(path)
    model = NGCNet(meta.config)
    expected = model.state_dict()
    missing = sorted(set(expected) - set(state))
    unexpected = sorted(set(state) - set(expected))
    wrong_shape = sorted(k for k in set(expected) & set(state)
                         if expected[k].shape != state[k].shape)
    if missing or unexpected or wrong_shape:
        raise CheckpointError(
            f'{path}: weights do not match the architecture in its metadata '
            f'(missing {missing[:5]}, unexpected {unexpected[:5]}, wrong shape {wrong_shape[:5]})')
    model.load_state_dict({k: v.to(expected[k].dtype) for k, v in state.items()})
    bad = [k for k, v in model.state_dict().items()
           if v.is_floating_point() and not torch.isfinite(v).all()]
    if bad:
        raise CheckpointError(f'{path}: non-finite weights in {bad[:5]}')
    return model.eval(), meta
