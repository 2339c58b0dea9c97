"""PNG of the training curves (matplotlib, no display needed)."""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402

CURVES = (('train_total', 'train total'), ('val_total', 'val total'),
          ('train_pred', 'train L_pred'), ('val_pred', 'val L_pred'),
          ('train_rec', 'train L_rec'), ('val_rec', 'val L_rec'))


def plot_losses(rows: list[dict[str, float]], path: Path) -> None:
    """Loss curves per epoch (left) and validation error / accuracy (right)."""
    epochs = [r['epoch'] for r in rows]
    fig, (losses, quality) = plt.subplots(1, 2, figsize=(10, 4))
    for key, label in CURVES:
        values = [r.get(key) for r in rows]
        if any(v is not None and v == v for v in values):
            losses.plot(epochs, values, label=label, linestyle='--' if 'val' in key else '-')
    losses.set_xlabel('epoch')
    losses.set_ylabel('loss')
    losses.set_yscale('log')
    losses.legend(fontsize=8)
    quality.plot(epochs, [r['val_error'] for r in rows], color='C0', label='val error')
    quality.set_xlabel('epoch')
    quality.set_ylabel('mean joint error (m for positions)')
    accuracy = quality.twinx()
    accuracy.plot(epochs, [r['val_accuracy'] for r in rows], color='C3', label='val accuracy')
    accuracy.set_ylabel('newest-frame accuracy')
    accuracy.set_ylim(0, 1)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
