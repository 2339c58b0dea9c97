"""The NGC network's architecture: every setting that decides its tensors and forward pass.

Defaults are the paper's values (section IV-A); the joint count N, the observed
length tau, the horizon and the class count are the data-dependent fields.
The config is plain data (JSON-serialisable) so a checkpoint can carry it. How the
network is trained (losses, optimiser, schedule) is not part of it: that is the
training recipe (:class:`~ngc_ros.model.losses.LossConfig`,
``ngc_ros.training.recipe.TrainingConfig``), recorded in a checkpoint's provenance.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass, fields
from typing import Any

ADJACENCY_MODES = ('skeleton', 'full', 'learnable')
#: Training settings that checkpoints written before the split carried in their config
#: (the recipe's fields, and two settings since retired from it: ``weight_decay`` and
#: ``loss_from_joint`` changed how a network was trained, not the network):
#: :func:`split_legacy_config` hands them to the checkpoint's provenance.
LEGACY_RECIPE_FIELDS = (
    'loss_lambda', 'huber_delta', 'unit_penalty', 'unit_penalty_weight', 'crf_l2',
    'learning_rate', 'lr_decay', 'lr_step_epochs', 'batch_size', 'epochs',
    'teacher_forcing_decay', 'teacher_forcing_start', 'weight_decay', 'loss_from_joint')
#: Network flags no recipe, paper ablation or shipped checkpoint used, removed with the
#: split, and the one value the network keeps: a checkpoint written with another value
#: is refused (the network it describes no longer exists here).
REMOVED_FLAGS: dict[str, Any] = {
    'velocity_residual': False,     # the decoder's displacement is eq. 14's FC output
    'scaled_attention': True,       # Q K^T is always divided by sqrt(N*3), eq. 4's 1/Z
}


@dataclass(frozen=True)
class NGCConfig:
    """Architecture hyper-parameters of one NGC model (what its tensors and forward are)."""

    # Data shape.
    num_joints: int = 25
    tau: int = 10
    horizon: int = 10
    num_classes: int = 5
    #: Skeleton edges as (child, parent) joint index pairs; empty = no bones.
    edges: tuple[tuple[int, int], ...] = ()
    #: 'skeleton' (fixed normalised bone graph), 'full' (the paper's fully connected
    #: graph of the NGC as a dense trainable N x N matrix, as in Res-GCN; a fixed
    #: normalised full graph would be the mean over joints) or 'learnable' (the
    #: bone graph as a trainable init).
    adjacency: str = 'skeleton'

    # GCN-LSTM encoder (eqs. 1-3): Bi-LSTM hidden size is N x hidden_per_joint.
    lstm_layers: int = 4
    hidden_per_joint: int = 8
    #: False = a unidirectional LSTM (the "Without Bi-LSTM" ablation of Table V).
    bidirectional: bool = True
    #: False = P is f_RG(O) without the frame attention ("Without NGC", Table V).
    nonlocal_attention: bool = True
    # Non-local GCN (eqs. 4-10): per-joint feature sizes of the two Res-GCN layers.
    qk_gcn_dims: tuple[int, int] = (4, 3)      # N*8 -> N*4 -> N*3
    value_gcn_dims: tuple[int, int] = (8, 3)   # N*16 -> N*8 -> N*3
    tc_channels: int = 64                      # TC: tau -> 64 -> tau, kernel 1x1
    # Motion decoder (eqs. 12-14): LSTM hidden size N x decoder_hidden_per_joint.
    decoder_hidden_per_joint: int = 8
    #: Typical per-frame displacement in normalised units: the decoder reads
    #: displacements divided by it and scales its output by it, so that
    #: velocities of a few millimetres per frame are O(1) inside the LSTM.
    displacement_scale: float = 1.0
    #: True = a learned linear filter of the observed window, sum_t W[k, t] (x_t - x_tau),
    #: W (horizon x tau) shared by all joints and coordinates, starting at zero (not in
    #: the paper): added to every decoded frame, or with ``baseline_gate`` a fourth
    #: prediction of the mixture, x_tau + the filter (constant velocity, constant
    #: acceleration and the window mean are all settings of W).
    linear_skip: bool = False
    #: True = every predicted frame k is a softmax mixture of predictions: the
    #: decoder's, the window mean (a held pose) and constant velocity (and the linear
    #: filter with ``linear_skip``, constant acceleration with ``acceleration_expert``),
    #: with weights from the window's log mean squared first and second frame
    #: differences (its motion and its noise), one gate (predictions x 2) and bias per
    #: step k (not in the paper; the default model's choice: a tracker's still, noisy
    #: and clean streams each need a different one of them, and the statistics tell
    #: them apart).
    baseline_gate: bool = False
    #: True (with ``baseline_gate``) = constant acceleration, x_tau + k v + k(k+1)/2 a
    #: with a = x_tau - 2 x_(tau-1) + x_(tau-2), joins the mixture as its last
    #: prediction: on clean motion a damped extrapolation of the acceleration beats
    #: constant velocity at the first steps, on a tracker's noise it is far worse, and
    #: the gate's weights on it and on constant velocity set the damping per window
    #: and step (not in the paper).
    acceleration_expert: bool = False
    # Action decoder: Res-CNN tau -> 64 -> tau; temporal convs N*8 -> N*16.
    semantic_channels: int = 64
    action_dims_per_joint: tuple[int, int] = (8, 16)
    action_kernel: int = 3

    def __post_init__(self) -> None:
        """Reject configurations that cannot build a network."""
        problems = []
        for name in ('num_joints', 'tau', 'horizon', 'num_classes', 'lstm_layers',
                     'hidden_per_joint', 'tc_channels', 'decoder_hidden_per_joint',
                     'semantic_channels'):
            if getattr(self, name) < 1:
                problems.append(f'{name} must be >= 1 (got {getattr(self, name)})')
        for name in ('qk_gcn_dims', 'value_gcn_dims', 'action_dims_per_joint'):
            dims = getattr(self, name)
            if not dims or min(dims) < 1:
                problems.append(f'{name} values must all be >= 1 (got {getattr(self, name)})')
        if self.action_kernel < 1 or self.action_kernel % 2 == 0:
            # An even kernel cannot be padded symmetrically: the output would lose a frame.
            problems.append(f'action_kernel must be a positive odd number '
                            f'(got {self.action_kernel})')
        if not self.displacement_scale > 0:
            problems.append(f'displacement_scale must be > 0 (got {self.displacement_scale})')
        if self.tau < 2:
            problems.append(f'tau must be >= 2 to form a displacement (got {self.tau})')
        if self.baseline_gate and self.tau < 3:
            problems.append(f'baseline_gate needs tau >= 3 for second differences '
                            f'(got {self.tau})')
        if self.acceleration_expert and not self.baseline_gate:
            problems.append('acceleration_expert is a prediction of the baseline_gate '
                            'mixture: set baseline_gate too')
        if self.adjacency not in ADJACENCY_MODES:
            problems.append(f'adjacency must be one of {ADJACENCY_MODES} (got {self.adjacency!r})')
        for child, parent in self.edges:
            if not (0 <= child < self.num_joints and 0 <= parent < self.num_joints):
                problems.append(f'edge ({child}, {parent}) is outside 0..{self.num_joints - 1}')
                break
        if problems:
            raise ValueError('invalid NGCConfig: ' + '; '.join(problems))

    @property
    def learnable_adjacency(self) -> bool:
        """Whether the GCN layers train their adjacency ('full' and 'learnable')."""
        return self.adjacency in ('full', 'learnable')

    @property
    def encoder_hidden(self) -> int:
        """Bi-LSTM hidden size per direction, N x D_h."""
        return self.num_joints * self.hidden_per_joint

    @property
    def directions(self) -> int:
        """2 for the Bi-LSTM, 1 for the unidirectional ablation."""
        return 2 if self.bidirectional else 1

    @property
    def pose_size(self) -> int:
        """Flattened size of one frame, N x 3."""
        return self.num_joints * 3

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (tuples become lists)."""
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> NGCConfig:
        """Inverse of :meth:`to_dict`; unknown keys are an error, not ignored (a config
        written before the split: :func:`split_legacy_config` first)."""
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(data) - known)
        if unknown:
            raise ValueError(f'unknown NGCConfig fields: {unknown}')
        values = dict(data)
        if 'edges' in values:
            values['edges'] = tuple(tuple(int(v) for v in e) for e in values['edges'])
        for name in ('qk_gcn_dims', 'value_gcn_dims', 'action_dims_per_joint'):
            if name in values:
                values[name] = tuple(int(v) for v in values[name])
        return cls(**values)

    def replace(self, **changes: Any) -> NGCConfig:
        """A copy with some fields changed (validated again)."""
        return NGCConfig.from_dict({**self.to_dict(), **changes})


def split_legacy_config(data: dict[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    """``(architecture, recipe)`` of a checkpoint's config dict: for one written before the
    architecture was split from the recipe, its training settings
    (:data:`LEGACY_RECIPE_FIELDS`) go to the recipe, kept as provenance, and a removed
    flag (:data:`REMOVED_FLAGS`) is dropped at the value the network keeps and refused
    (ValueError) at any other; a newer config is returned as it is, with no recipe."""
    removed = [f'{name}={data[name]!r} (now always {value!r})'
               for name, value in REMOVED_FLAGS.items() if name in data and data[name] != value]
    if removed:
        raise ValueError(f'this network uses settings that were removed: {", ".join(removed)}')
    recipe = {name: data[name] for name in LEGACY_RECIPE_FIELDS if name in data}
    architecture = {name: value for name, value in data.items()
                    if name not in recipe and name not in REMOVED_FLAGS}
    return architecture, recipe
