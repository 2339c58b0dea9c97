"""The demo's picture: observed, predicted and true future skeletons, and the actions.

The top two rows show a few instants of the run, each from the front (y against up z)
and from the side (x against z): the newest observed skeleton, the predicted skeletons
at a few horizon steps (fading with distance) and the true skeleton the bag shows at
the last predicted step. Every skeleton panel has equal axis scales and the same span
in metres, so figures are neither squashed nor zoomed differently. The bottom row is
the action timeline: the node's label over time, and the ground truth if the bag has
one, mapped onto the model's classes through the checkpoint's taxonomy as replay scores
it (a true label that maps onto none is shown as it is).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from msg_adapters.skeleton import joints_from_pose_array
from ngc_ros.bags.output_comparison import predicted_motions
from ngc_ros.bags.reader import BagReader
from ngc_ros.bags.truth_labels import truth_class
from ngc_ros.data.layouts import get_layout, joint_mapping, remap
from ngc_ros.pipeline.contract import ACTION_TOPIC, GROUND_TRUTH_TOPIC, SKELETON_TOPIC

OBSERVED, PREDICTED, TRUE = 'tab:blue', 'tab:orange', 'tab:green'
SHOWN_STEPS = 3
#: (title, horizontal axis index, its label): front and side views, z up in both.
VIEWS = (('front', 1, 'y (m)'), ('side', 0, 'x (m)'))


def _input_frames(reader: BagReader, layout: str, model_layout: str
                  ) -> tuple[np.ndarray, np.ndarray]:
    """Stamps and joints (in the model's layout) of every well-formed input frame."""
    width = get_layout(layout).num_joints
    frames = [joints_from_pose_array(m.decode()) for m in reader.messages([SKELETON_TOPIC])]
    kept = [f for f in frames if f.joints.shape == (width, 3) and np.isfinite(f.joints).all()]
    stamps = np.array([f.stamp_ns for f in kept])
    joints = np.stack([f.joints for f in kept])
    if layout != model_layout:
        joints = remap(joints, joint_mapping(get_layout(layout), get_layout(model_layout)))
    order = np.argsort(stamps, kind='stable')
    return stamps[order], joints[order]


def _labels(reader: BagReader, topic: str) -> list[tuple[int, str]]:
    """(log time, label) of every String on `topic`, if the bag has it."""
    if topic not in reader.topics:
        return []
    return [(m.log_time_ns, m.decode().data) for m in reader.messages([topic])]


def _draw(axis: Axes, joints: np.ndarray, edges: list[tuple[int, int]], horizontal: int,
          color: str, alpha: float = 1.0, label: str | None = None) -> None:
    for index, (child, parent) in enumerate(edges):
        axis.plot(joints[[child, parent], horizontal], joints[[child, parent], 2], color=color,
                  alpha=alpha, linewidth=1.5, label=label if index == 0 else None)


def _frame_axes(axes: list[tuple[Axes, np.ndarray, int]]) -> None:
    """Equal scales and one common span (metres) on every panel, each centred on its data."""
    span = max(max(np.ptp(points[:, horizontal]), np.ptp(points[:, 2]))
               for _, points, horizontal in axes) * 1.1
    for axis, points, horizontal in axes:
        for limits, values in ((axis.set_xlim, points[:, horizontal]),
                               (axis.set_ylim, points[:, 2])):
            centre = 0.5 * (values.min() + values.max())
            limits(centre - span / 2, centre + span / 2)
        axis.set_aspect('equal', adjustable='box')


def _timeline(axis: Axes, labels: list[tuple[int, str]], origin_ns: int, names: list[str],
              style: dict) -> None:
    if labels:
        times = [(t - origin_ns) / 1e9 for t, _ in labels]
        axis.step(times, [names.index(label) for _, label in labels], where='post', **style)


def render_demo_figure(input_bag: BagReader, outputs: BagReader, input_layout: str,
                       model_layout: str, png: Path, class_names: tuple[str, ...],
                       taxonomy: Mapping[str, tuple[str, ...]], instants: int = 4,
                       label_set: str = 'controller') -> Path:
    """Draw the demo figure of `outputs` (predictions made from `input_bag`) into `png`.

    The ground truth is drawn as the model class it denotes (`truth_class` over
    ``class_names`` and ``taxonomy``, published as ``label_set`` publishes it), so that it
    lines up with the published labels.
    """
    stamps, truth = _input_frames(input_bag, input_layout, model_layout)
    motions = predicted_motions(outputs)
    edges = list(get_layout(model_layout).edges())
    origin = int(stamps[0])
    # A bare Figure renders with Agg into a file: no pyplot state, no display.
    figure = Figure(figsize=(3.2 * instants, 9.5), layout='constrained')
    grid = figure.add_gridspec(3, instants, height_ratios=(3, 3, 1.3))
    chosen = sorted(motions)[len(motions) // (2 * instants)::max(1, len(motions) // instants)]
    panels = []
    for column, stamp in enumerate(chosen[:instants]):
        motion = motions[stamp]
        observed = truth[np.searchsorted(stamps, stamp)]
        steps = np.linspace(0, len(motion.future) - 1, SHOWN_STEPS).round().astype(int)
        horizon_ns = int(round(len(motion.future) * motion.dt_s * 1e9))
        future = None
        if stamp + horizon_ns <= stamps[-1]:
            future = np.stack([np.interp(stamp + horizon_ns, stamps, truth[:, j, c])
                               for j in range(truth.shape[1]) for c in range(3)]).reshape(-1, 3)
        shown = [observed, *motion.future[steps], *([] if future is None else [future])]
        for row, (view, horizontal, axis_label) in enumerate(VIEWS):
            axis = figure.add_subplot(grid[row, column])
            _draw(axis, observed, edges, horizontal, OBSERVED, label='observed')
            for rank, step in enumerate(steps):
                _draw(axis, motion.future[step], edges, horizontal, PREDICTED,
                      alpha=0.35 + 0.65 * rank / (SHOWN_STEPS - 1),
                      label='predicted' if rank == SHOWN_STEPS - 1 else None)
            if future is not None:
                _draw(axis, future, edges, horizontal, TRUE, label='true future')
            axis.set_title(f'{view}, t = {(stamp - origin) / 1e9:.1f} s, up to '
                           f'+{horizon_ns / 1e6:.0f} ms', fontsize='medium')
            axis.set_xlabel(axis_label)
            axis.set_ylabel('z (m)')
            if column == 0 and row == 0:
                axis.legend(loc='upper left', fontsize='small')
            panels.append((axis, np.concatenate(shown), horizontal))
    _frame_axes(panels)
    predicted = _labels(outputs, ACTION_TOPIC)
    actual = [(stamp, truth_class(label, class_names, taxonomy, label_set) or label)
              for stamp, label in _labels(input_bag, GROUND_TRUTH_TOPIC)]
    names = sorted({label for _, label in predicted + actual})
    timeline = figure.add_subplot(grid[2, :])
    _timeline(timeline, predicted, origin, names, {'color': PREDICTED, 'label': 'predicted'})
    _timeline(timeline, actual, origin, names, {'color': TRUE, 'linestyle': '--',
                                                'label': 'ground truth'})
    timeline.set_yticks(range(len(names)), names)
    timeline.set_xlabel('time from the first frame (s)')
    timeline.set_title('action')
    timeline.legend(loc='upper right', fontsize='small')
    png.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(png, dpi=90)
    return png
