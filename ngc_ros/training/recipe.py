"""The training recipe: how a network is fitted, apart from what the network is.

The architecture is :class:`~ngc_ros.model.config.NGCConfig` (in the checkpoint, it
rebuilds the network); the recipe is this: the losses (eqs. 15-18,
:class:`~ngc_ros.model.losses.LossConfig`), Adam with step decay and the scheduled
sampling of section IV-A (paper defaults), and this package's two training choices
(gradient clipping, the zero-velocity start). ``train``'s YAML files and flags name its
fields flat (``loss_lambda: 0.4``, ``--learning-rate``), the trainer runs it, and every
checkpoint records it as provenance (``training['recipe']``, :meth:`to_dict`), which
``--resume`` compares.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass, field, fields
from typing import Any

from ngc_ros.model.losses import LossConfig

#: The flat names of the loss settings, as YAML files and flags give them.
LOSS_FIELDS = tuple(f.name for f in fields(LossConfig))
#: Settings older recipes had, and the value at which they changed nothing: a recorded
#: run that used another value is not this recipe (``--resume`` refuses it).
RETIRED_SETTINGS: dict[str, Any] = {'weight_decay': 0.0, 'loss_from_joint': 0}


@dataclass(frozen=True)
class TrainingConfig:
    """Optimiser, schedule and losses of one training run (section IV-A)."""

    learning_rate: float = 1e-3
    lr_decay: float = 0.1
    lr_step_epochs: int = 10
    batch_size: int = 16
    epochs: int = 100
    teacher_forcing_decay: float = 0.995   # p = p0 beta^epoch
    #: p0 of the schedule: 1 = the paper's (all teacher forcing at first); 0 =
    #: the decoder always feeds back its own predictions, as at inference.
    teacher_forcing_start: float = 1.0
    #: Max gradient norm; 0 = off (not in the paper).
    grad_clip: float = 1.0
    #: Start the motion decoder's output layer at zero, so that the untrained model
    #: predicts zero velocity (eq. 14: x_k = x_(k-1) + FC(h)) and training can only
    #: move it away from that baseline where the data pay for it (not in the paper).
    zero_velocity_start: bool = True
    loss: LossConfig = field(default_factory=LossConfig)

    def __post_init__(self) -> None:
        """Reject settings no run can use, naming every problem."""
        problems = [f'{name} must be >= 1 (got {getattr(self, name)})'
                    for name in ('lr_step_epochs', 'batch_size', 'epochs')
                    if getattr(self, name) < 1]
        if not self.learning_rate > 0:
            problems.append(f'learning_rate must be > 0 (got {self.learning_rate})')
        if not 0.0 < self.teacher_forcing_decay <= 1.0:
            problems.append(f'teacher_forcing_decay must lie in (0, 1] '
                            f'(got {self.teacher_forcing_decay})')
        if not 0.0 <= self.teacher_forcing_start <= 1.0:
            problems.append(f'teacher_forcing_start must lie in [0, 1] '
                            f'(got {self.teacher_forcing_start})')
        if not self.grad_clip >= 0:
            problems.append(f'grad_clip must be >= 0 (got {self.grad_clip})')
        if problems:
            raise ValueError('invalid TrainingConfig: ' + '; '.join(problems))

    def to_dict(self) -> dict[str, Any]:
        """The flat JSON-ready form (the loss settings beside the others)."""
        flat = {k: v for k, v in asdict(self).items() if k != 'loss'}
        return {**flat, **asdict(self.loss)}

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> TrainingConfig:
        """The recipe of a flat dict (:meth:`to_dict`, a YAML file's settings); names it
        does not know are an error, missing ones keep the defaults."""
        unknown = sorted(set(data) - set(RECIPE_FIELDS))
        if unknown:
            raise ValueError(f'unknown training settings: {unknown}')
        loss = LossConfig(**{k: v for k, v in data.items() if k in LOSS_FIELDS})
        return cls(**{k: v for k, v in data.items() if k not in LOSS_FIELDS}, loss=loss)

    def differences(self, recorded: dict[str, Any], allowed: tuple[str, ...] = ()
                    ) -> list[str]:
        """Settings of a recorded recipe (an older run's flat dict) that differ from this
        one, ``allowed`` aside; a name the record lacks counts at its default, and a
        retired setting (:data:`RETIRED_SETTINGS`) at its neutral value."""
        defaults, mine = TrainingConfig().to_dict(), self.to_dict()
        changed = [f'{name}: {recorded.get(name, defaults[name])!r} -> {mine[name]!r}'
                   for name in mine
                   if name not in allowed and recorded.get(name, defaults[name]) != mine[name]]
        return changed + [f'{name}: {recorded[name]!r} (no longer a setting)'
                          for name, neutral in RETIRED_SETTINGS.items()
                          if recorded.get(name, neutral) != neutral]


#: Every flat recipe name, in the order of :meth:`TrainingConfig.to_dict`.
RECIPE_FIELDS: tuple[str, ...] = tuple(
    f.name for f in fields(TrainingConfig) if f.name != 'loss') + LOSS_FIELDS
