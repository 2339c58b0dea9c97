"""Published rows of the paper's Table III (CMU Mocap, mean angle error in Euler space).

Copied from ``shared/paper/ngc-paper.tex`` (Table III, "Comparisons of MAEs
between NGC-Seq2Seq and state-of-the-art methods for long-term motion
prediction on three representative actions of CMU-Mocap"), which in turn
quotes Res-sup (Martinez et al. 2017), Skel-TNet, Traj-GCN (Mao et al. 2019)
and Sym-GNN. The table has no 560 ms column.
"""
from __future__ import annotations

SOURCE = 'Zhang et al., NGC paper, Table III (shared/paper/ngc-paper.tex)'
HORIZONS_MS = (80, 160, 320, 400, 1000)

#: Row name -> action -> the five published values at HORIZONS_MS.
TABLE_III: dict[str, dict[str, tuple[float, ...]]] = {
    'NGC-Seq2Seq (paper)': {'basketball': (0.27, 0.45, 0.67, 0.82, 1.41),
                            'jumping': (0.16, 0.45, 0.61, 0.82, 1.46),
                            'directing_traffic': (0.15, 0.27, 0.49, 0.57, 1.53)},
    'Without NGC (paper)': {'basketball': (0.32, 0.54, 0.77, 0.89, 1.77),
                            'jumping': (0.61, 0.92, 1.45, 1.79, 1.98),
                            'directing_traffic': (0.52, 1.01, 1.56, 1.74, 2.03)},
    'Res-sup (paper)': {'basketball': (0.49, 0.77, 1.26, 1.45, 1.77),
                        'jumping': (0.32, 0.67, 0.98, 1.06, 2.40),
                        'directing_traffic': (0.31, 0.58, 0.94, 1.10, 2.06)},
    'Skel-TNet (paper)': {'basketball': (0.35, 0.63, 1.04, 1.14, 1.78),
                          'jumping': (0.30, 0.64, 0.89, 0.98, 1.99),
                          'directing_traffic': (0.22, 0.44, 0.78, 0.90, 1.88)},
    'Traj-GCN (paper)': {'basketball': (0.33, 0.52, 0.89, 1.06, 1.71),
                         'jumping': (0.20, 0.51, 0.79, 0.86, 1.80),
                         'directing_traffic': (0.15, 0.32, 0.52, 0.60, 2.00)},
    'Sym-GNN (paper)': {'basketball': (0.32, 0.48, 0.91, 1.06, 1.47),
                        'jumping': (0.32, 0.55, 1.40, 1.60, 1.82),
                        'directing_traffic': (0.20, 0.41, 0.75, 0.87, 1.84)},
}


def published_rows(action: str) -> dict[str, dict[int, float]]:
    """The published rows that report ``action``, as ``{row: {ms: error}}``."""
    return {row: dict(zip(HORIZONS_MS, values[action], strict=True))
            for row, values in TABLE_III.items() if action in values}
