"""A small trainer on synthetic windows, shared by the training tests (one process, DDP)."""
import numpy as np
from model_helpers import make_meta, small_config

from ngc_ros.data.windows import WindowSet
from ngc_ros.training.recipe import RECIPE_FIELDS, TrainingConfig
from ngc_ros.training.trainer import Trainer, TrainSettings


def sine_windows(samples: int, seed: int) -> WindowSet:
    """Joints oscillating with a per-sample phase; the class is the frequency band."""
    rng = np.random.default_rng(seed)
    tau, horizon, joints = 6, 4, 5
    t = np.arange(tau + horizon)[None, :, None, None] * 0.2
    freq_class = rng.integers(0, 3, samples)
    freq = (1.0 + freq_class)[:, None, None, None]
    phase = rng.uniform(0, 2 * np.pi, (samples, 1, joints, 3))
    motion = np.sin(freq * t + phase)
    labels = np.repeat(freq_class[:, None], tau, axis=1)
    return WindowSet(motion[:, :tau], motion[:, tau:], labels)


def make_trainer(out_dir, epochs=4, resume=False, seed=3, lr_step=3, select_by='val_error',
                 keep_epochs=False, device='cpu', data='sine windows', initial_state=None,
                 train_only=None, **changes):
    """A trainer of :func:`small_config` on sine windows; ``changes`` set network and
    recipe fields alike (the recipe's by their flat names); ``initial_state`` and
    ``train_only`` as :class:`TrainSettings`'."""
    recipe = {name: changes.pop(name) for name in list(changes) if name in RECIPE_FIELDS}
    recipe = TrainingConfig.from_dict({'batch_size': 8, 'epochs': epochs, 'learning_rate': 5e-3,
                                       'lr_step_epochs': lr_step, **recipe})
    settings = TrainSettings(out_dir=out_dir, seed=seed, device=device, resume=resume,
                             progress=False, select_by=select_by, keep_epochs=keep_epochs,
                             initial_state=initial_state, train_only=train_only)
    return Trainer(make_meta(small_config(**changes), norm_mean=(0.0, 0.0, 0.0),
                             norm_std=(1.0, 1.0, 1.0), training={'data': data}),
                   recipe, sine_windows(192, 0), sine_windows(32, 1), settings)
