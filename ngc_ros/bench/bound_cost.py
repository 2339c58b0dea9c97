"""What the prediction bounds add to a tick, in microseconds.

The core's per-body forecast update (:class:`~ngc_ros.core.body_forecast.BodyForecast`:
scoring the pending predictions, the online blend and the bounds' tracker) is timed on
the same stream twice, with bounds and without, and so are the outputs they add: the
bounds message and the spheres in the marker array. Each figure is the median over the
ticks of the difference's two sides, timed in turns (a passing load hits both alike).
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from msg_adapters.bounds import bounds_cdr
from msg_adapters.markers import skeleton_markers_cdr
from ngc_ros.bench.shapes import skeleton_motion
from ngc_ros.core.body_forecast import BodyForecast
from ngc_ros.core.online_blend import BlendSettings
from ngc_ros.core.online_bounds import BoundSettings
from ngc_ros.data.layouts import get_layout

START_NS = 1_000_000_000_000


@dataclass(frozen=True)
class BoundCost:
    """Median microseconds per tick."""

    update_without_us: float    # the forecast update, blend only
    update_with_us: float       # the forecast update, blend and bounds
    message_us: float           # the bounds message
    spheres_us: float           # the markers with spheres minus the markers without
    ticks: int

    @property
    def core_us(self) -> float:
        """What the bounds add to the core's tick."""
        return self.update_with_us - self.update_without_us


def _median_us(samples: list[float]) -> float:
    return 1e6 * float(np.median(samples))


def measure_bound_cost(horizon: int = 10, ticks: int = 600, rate_hz: float = 30.0,
                       period_s: float = 0.04) -> BoundCost:
    """The bounds' cost on ``ticks`` ticks of 25-joint synthetic motion at ``rate_hz``, the
    network's future standing in as the newest frame held (its values do not change the
    work)."""
    motion = skeleton_motion(25, rate_hz)
    joints = motion.shape[1]
    stamps = START_NS + np.rint(np.arange(ticks + 20) * 1e9 / rate_hz).astype(np.int64)
    frames = motion[np.arange(ticks + 20) % len(motion)]
    radii = np.full((horizon, joints), 0.1)
    # A motion scale of the calibrated kind (per step intercept, slope), so the cost
    # counts the scale's per-tick work; its values do not change that work.
    spread = tuple((0.005 * (k + 1), 0.01 * (k + 1)) for k in range(horizon))
    plain = BodyForecast(horizon, period_s, BlendSettings(), None)
    bounded = BodyForecast(horizon, period_s, BlendSettings(),
                           (radii, BoundSettings(spread=spread)))
    edges = get_layout('ntu-25').edges()
    times: dict[str, list[float]] = {name: [] for name in
                                     ('without', 'with', 'message', 'markers', 'spheres')}
    for t in range(20, ticks + 20):
        window_ns, window = stamps[t - 11:t + 1], frames[t - 11:t + 1]   # 0.37 s buffered
        future = np.repeat(window[-1:], horizon, axis=0)
        for name, forecast in (('without', plain), ('with', bounded)):
            start = time.perf_counter()
            out = forecast.update(window_ns, window, future, window)
            times[name].append(time.perf_counter() - start)
        start = time.perf_counter()
        bounds_cdr(out.radii, int(stamps[t]))
        times['message'].append(time.perf_counter() - start)
        for name, bounds in (('markers', None), ('spheres', out.radii)):
            start = time.perf_counter()
            skeleton_markers_cdr(out.future, window[-1], edges, int(stamps[t]), 'world', 0,
                                 bounds=bounds)
            times[name].append(time.perf_counter() - start)
    return BoundCost(_median_us(times['without']), _median_us(times['with']),
                     _median_us(times['message']),
                     _median_us(times['spheres']) - _median_us(times['markers']), ticks)
