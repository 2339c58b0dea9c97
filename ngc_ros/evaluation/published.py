"""Published rows of the paper's motion tables (mean angle error in Euler space, rad).

Copied from ``shared/paper/ngc-paper.tex``:

* Table III, "Comparisons of MAEs between NGC-Seq2Seq and state-of-the-art methods for
  long-term motion prediction on three representative actions of CMU-Mocap", which in
  turn quotes Res-sup (Martinez et al. 2017), Skel-TNet, Traj-GCN (Mao et al. 2019) and
  Sym-GNN. The table has no 560 ms column.
* Table II, the same "for short-term motion prediction on four representative actions
  of H3.6M" (S5, Martinez et al.'s protocol), quoting ZeroV and Res-sup (Martinez et al.
  2017), CSM, TP-RNN, AGED, Skel-TNet, Imit-L, Traj-GCN and Sym-GNN. It has no row of
  NGC-Seq2Seq itself: the paper's only H3.6M numbers of its model are Table IV's average
  MAEs per lambda, of which lambda = 0.4 is the recipe's. Res-sup's eating at 80 ms reads
  2.23 in the paper (Martinez et al. report 0.23); it is copied as printed.
"""
from __future__ import annotations

SOURCE = 'Zhang et al., NGC paper, Tables II-IV (shared/paper/ngc-paper.tex)'
HORIZONS_MS = (80, 160, 320, 400, 1000)
#: Table II's horizons (and Table IV's).
SHORT_HORIZONS_MS = (80, 160, 320, 400)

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


def _walking_eating_smoking_discussion(*rows: tuple[float, ...]
                                       ) -> dict[str, tuple[float, ...]]:
    """One Table II row: its four actions' values at :data:`SHORT_HORIZONS_MS`."""
    return dict(zip(('walking', 'eating', 'smoking', 'discussion'), rows, strict=True))


#: Row name -> action -> the four published values at SHORT_HORIZONS_MS.
TABLE_II: dict[str, dict[str, tuple[float, ...]]] = {
    'ZeroV (paper)': _walking_eating_smoking_discussion(
        (0.39, 0.68, 0.99, 1.15), (0.27, 0.48, 0.73, 0.86), (0.26, 0.48, 0.97, 0.95),
        (0.31, 0.67, 0.94, 1.04)),
    'Res-sup (paper)': _walking_eating_smoking_discussion(
        (0.27, 0.46, 0.67, 0.75), (2.23, 0.37, 0.59, 0.73), (0.32, 0.59, 1.01, 1.10),
        (0.30, 0.67, 0.98, 1.06)),
    'CSM (paper)': _walking_eating_smoking_discussion(
        (0.33, 0.54, 0.68, 0.73), (0.22, 0.36, 0.58, 0.71), (0.26, 0.49, 0.96, 0.92),
        (0.32, 0.67, 0.94, 1.01)),
    'TP-RNN (paper)': _walking_eating_smoking_discussion(
        (0.25, 0.41, 0.58, 0.65), (0.20, 0.33, 0.53, 0.67), (0.26, 0.47, 0.88, 0.90),
        (0.30, 0.66, 0.96, 1.04)),
    'AGED (paper)': _walking_eating_smoking_discussion(
        (0.21, 0.35, 0.55, 0.64), (0.18, 0.28, 0.50, 0.63), (0.27, 0.43, 0.81, 0.83),
        (0.26, 0.56, 0.77, 0.84)),
    'Skel-TNet (paper)': _walking_eating_smoking_discussion(
        (0.31, 0.50, 0.69, 0.76), (0.20, 0.31, 0.53, 0.69), (0.25, 0.50, 0.93, 0.89),
        (0.30, 0.64, 0.89, 0.98)),
    'Imit-L (paper)': _walking_eating_smoking_discussion(
        (0.21, 0.34, 0.53, 0.59), (0.17, 0.30, 0.52, 0.65), (0.23, 0.44, 0.87, 0.85),
        (0.23, 0.56, 0.82, 0.91)),
    'Traj-GCN (paper)': _walking_eating_smoking_discussion(
        (0.18, 0.32, 0.49, 0.56), (0.17, 0.31, 0.52, 0.62), (0.22, 0.41, 0.84, 0.79),
        (0.20, 0.51, 0.79, 0.86)),
    'Sym-GNN (paper)': _walking_eating_smoking_discussion(
        (0.17, 0.31, 0.50, 0.60), (0.16, 0.29, 0.48, 0.60), (0.21, 0.40, 0.76, 0.80),
        (0.21, 0.55, 0.77, 0.85)),
    'Without NGC (paper)': _walking_eating_smoking_discussion(
        (0.33, 0.54, 0.78, 0.91), (0.28, 0.45, 0.65, 0.83), (0.35, 0.62, 1.03, 1.14),
        (0.35, 0.71, 1.01, 1.09)),
}

#: Table IV, H3.6M column: lambda -> the average MAE at SHORT_HORIZONS_MS (the paper does
#: not say over which actions). Its NTU columns (CS, CV accuracy) are not copied here.
TABLE_IV_H36M: dict[float, tuple[float, ...]] = {
    0.0: (0.22, 0.36, 0.47, 0.63), 0.2: (0.21, 0.33, 0.48, 0.65),
    0.3: (0.24, 0.41, 0.52, 0.62), 0.4: (0.20, 0.31, 0.45, 0.61),
    0.7: (0.31, 0.44, 0.52, 0.72), 0.9: (0.29, 0.42, 0.52, 0.74),
    1.0: (0.21, 0.32, 0.47, 0.63),
}
#: The recipe's lambda: its Table IV row is the paper's only H3.6M figure of NGC-Seq2Seq.
RECIPE_LAMBDA = 0.4
#: The key of :func:`table_ii_rows` (and of ``evaluate``'s markdown) for the average.
AVERAGE = 'average'


def _rows(table: dict[str, dict[str, tuple[float, ...]]], horizons: tuple[int, ...],
          action: str) -> dict[str, dict[int, float]]:
    """The rows of ``table`` that report ``action``, as ``{row: {ms: error}}``."""
    return {row: dict(zip(horizons, values[action], strict=True))
            for row, values in table.items() if action in values}


def published_rows(action: str) -> dict[str, dict[int, float]]:
    """Table III's rows that report ``action`` (CMU), as ``{row: {ms: error}}``."""
    return _rows(TABLE_III, HORIZONS_MS, action)


def table_ii_rows(action: str) -> dict[str, dict[int, float]]:
    """Table II's rows that report ``action`` (H3.6M S5), as ``{row: {ms: error}}``; for
    :data:`AVERAGE`, Table IV's lambda = 0.4 row (the paper's NGC-Seq2Seq on H3.6M)."""
    if action == AVERAGE:
        return {f'NGC-Seq2Seq, Table IV lambda = {RECIPE_LAMBDA} (paper)': dict(
            zip(SHORT_HORIZONS_MS, TABLE_IV_H36M[RECIPE_LAMBDA], strict=True))}
    return _rows(TABLE_II, SHORT_HORIZONS_MS, action)
