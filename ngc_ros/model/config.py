"""One dataclass holding every hyper-parameter of the NGC network and its training.

Defaults are the paper's values (section IV-A); the joint count N, the observed
length tau, the horizon and the class count are the data-dependent fields.
The config is plain data (JSON-serialisable) so a checkpoint can carry it.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass, fields
from typing import Any

ADJACENCY_MODES = ('skeleton', 'full', 'learnable')


@dataclass(frozen=True)
class NGCConfig:
    """Architecture, loss and optimisation hyper-parameters of one NGC model."""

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
    #: Divide Q K^T by sqrt(N*3) before the softmax (the 1/Z of eq. 4).
    scaled_attention: bool = True
    # Motion decoder (eqs. 12-14): LSTM hidden size N x decoder_hidden_per_joint.
    decoder_hidden_per_joint: int = 8
    #: Typical per-frame displacement in normalised units: the decoder reads
    #: displacements divided by it and scales its output by it, so that
    #: velocities of a few millimetres per frame are O(1) inside the LSTM.
    displacement_scale: float = 1.0
    #: False (default) = eq. 14: the decoded displacement is the FC output, added
    #: to the previous pose. True = the displacement is the previous one plus the
    #: FC output (a silent decoder continues at constant velocity); it diverges
    #: when the decoder feeds back its own predictions on real angle data.
    velocity_residual: bool = False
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

    # Losses (eqs. 15-18).
    loss_lambda: float = 0.4        # L = lambda L_pred + (1 - lambda) L_rec
    huber_delta: float = 1.0        # beta of eq. 15
    #: gamma_p (x^2+y^2+z^2-1)^2 of eq. 15. Off by default: it assumes unit-norm
    #: coordinates, which neither z-scored exp-maps nor positions in metres are;
    #: on such data it pulls even a perfect prediction away from the truth.
    unit_penalty: bool = False
    unit_penalty_weight: float = 0.1
    crf_l2: float = 1e-4            # alpha of eq. 16
    #: The prediction loss counts joints (coordinate triples) from this index on. 0 =
    #: every joint (the paper says nothing); 2 for exp-map data leaves out the root
    #: position and the global rotation, which the literature's angle benchmarks zero
    #: before scoring (README "choices").
    loss_from_joint: int = 0

    # Optimisation (section IV-A).
    learning_rate: float = 1e-3
    lr_decay: float = 0.1
    lr_step_epochs: int = 10
    #: Adam's L2 weight decay; not in the paper (0: its plain Adam). For runs that
    #: overfit a small training set (README "choices").
    weight_decay: float = 0.0
    batch_size: int = 16
    epochs: int = 100
    teacher_forcing_decay: float = 0.995   # p = p0 beta^epoch
    #: p0 of the schedule: 1 = the paper's (all teacher forcing at first); 0 =
    #: the decoder always feeds back its own predictions, as at inference.
    teacher_forcing_start: float = 1.0

    def __post_init__(self) -> None:
        """Reject configurations that cannot build a network."""
        problems = []
        for name in ('num_joints', 'tau', 'horizon', 'num_classes', 'lstm_layers',
                     'hidden_per_joint', 'tc_channels', 'decoder_hidden_per_joint',
                     'semantic_channels', 'batch_size', 'lr_step_epochs'):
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
        if not 0.0 < self.teacher_forcing_decay <= 1.0:
            problems.append(f'teacher_forcing_decay must lie in (0, 1] '
                            f'(got {self.teacher_forcing_decay})')
        if not 0.0 <= self.teacher_forcing_start <= 1.0:
            problems.append(f'teacher_forcing_start must lie in [0, 1] '
                            f'(got {self.teacher_forcing_start})')
        if not self.weight_decay >= 0:
            problems.append(f'weight_decay must be >= 0 (got {self.weight_decay})')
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
        if not 0 <= self.loss_from_joint < self.num_joints:
            problems.append(f'loss_from_joint must lie in 0..{self.num_joints - 1} '
                            f'(got {self.loss_from_joint})')
        if self.adjacency not in ADJACENCY_MODES:
            problems.append(f'adjacency must be one of {ADJACENCY_MODES} (got {self.adjacency!r})')
        if not 0.0 <= self.loss_lambda <= 1.0:
            problems.append(f'loss_lambda must lie in [0, 1] (got {self.loss_lambda})')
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
        """Inverse of :meth:`to_dict`; unknown keys are an error, not ignored."""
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

