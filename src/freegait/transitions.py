"""How smoothly the body takes a sudden command change, and how tripod-like the gait is.

The body's horizontal acceleration [m/s^2] is the second central difference of its logged
position over :data:`ACCEL_WINDOW_S` on either side,
``a(t) = (p(t + w) - 2 p(t) + p(t - w)) / w^2``: exact for a parabola, and blind to the
millimetre jitter of a foot's touch-down that a one-tick difference would amplify. Around
each command change at ``t_c`` (the first tick of a command segment after the first), the window
``[t_c, t_c + TRANSITION_WINDOW_S]`` gives the peak acceleration and the largest distance
from the new segment's commanded path. The steady reference is the 95th percentile of the
acceleration over the whole episode after its first second.

``tripod_share`` is the share of the ticks with a leg in the air (after the first
:data:`PATTERN_WARMUP_S`) in which the legs in the air are exactly one alternating half of
the ring (even or odd ring positions: the two tripods of a hexapod, the trot's diagonals of
a quadruped).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from freegait.log import EpisodeLog
from freegait.paths import SegmentPath

Array = NDArray[np.float64]

#: Half-width [s] of the second difference that gives the body's acceleration.
ACCEL_WINDOW_S = 0.1
#: Length [s] of the window after a command change.
TRANSITION_WINDOW_S = 1.0
#: Time [s] left out at the start of an episode (the first steps from the initial stance).
PATTERN_WARMUP_S = 1.0

#: The keys of :func:`transition_metrics`.
TRANSITION_KEYS = (
    "transition_accel_peak_mps2",
    "steady_accel_p95_mps2",
    "transition_tracking_error_m",
    "tripod_share",
)


def body_acceleration(xy: Array, dt: float, window: float = ACCEL_WINDOW_S) -> Array:
    """Horizontal acceleration magnitude [m/s^2] per tick of positions ``xy`` (T, 2) [m]
    logged every ``dt`` [s]; NaN within ``window`` of either end."""
    xy = np.asarray(xy, dtype=float)
    k = max(1, round(window / dt))
    out = np.full(len(xy), np.nan)
    if len(xy) > 2 * k:
        h = k * dt
        second = (xy[2 * k :] - 2.0 * xy[k:-k] + xy[: -2 * k]) / (h * h)
        out[k:-k] = np.hypot(second[:, 0], second[:, 1])
    return out


def alternating_share(swinging: NDArray[np.bool_]) -> float | None:
    """Share of the rows of ``swinging`` (T, n legs in ring order) with any leg in the air
    whose legs in the air are exactly the even or exactly the odd ring positions; None when
    no leg is ever in the air or the number of legs is odd."""
    swinging = np.asarray(swinging, dtype=bool)
    n = swinging.shape[1] if swinging.ndim == 2 else 0
    if n == 0 or n % 2:
        return None
    airborne = swinging.any(axis=1)
    if not airborne.any():
        return None
    even = np.arange(n) % 2 == 0
    half = np.all(swinging == even, axis=1) | np.all(swinging == ~even, axis=1)
    return float(np.count_nonzero(half & airborne) / np.count_nonzero(airborne))


def transition_metrics(log: EpisodeLog, paths: list[SegmentPath], dt: float) -> dict[str, Any]:
    """The metrics of :data:`TRANSITION_KEYS` (None where the episode has no such window);
    ``paths`` are the log's command segments (:func:`freegait.paths.segment_paths`), each
    after the first starting at a command change."""
    n = log.n_ticks
    accel = body_acceleration(log.body_xyz[:, :2], dt) if n else np.zeros(0)
    warm = min(n, round(PATTERN_WARMUP_S / dt))
    steady = accel[warm:]
    steady = steady[np.isfinite(steady)]
    span = max(1, round(TRANSITION_WINDOW_S / dt))
    peak: float | None = None
    tracking: float | None = None
    for path in paths[1:]:
        window = slice(path.first, min(n, path.first + span + 1))
        a = accel[window]
        a = a[np.isfinite(a)]
        if a.size:
            peak = max(peak or 0.0, float(np.max(a)))
        stop = min(window.stop, path.last + 1)
        err = float(np.max(path.distance(log.body_xyz[path.first : stop, :2])))
        tracking = max(tracking or 0.0, err)
    return {
        "transition_accel_peak_mps2": peak,
        "steady_accel_p95_mps2": float(np.percentile(steady, 95)) if steady.size else None,
        "transition_tracking_error_m": tracking,
        "tripod_share": alternating_share(log.swinging()[warm:]) if n else None,
    }
