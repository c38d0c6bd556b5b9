"""How the body moves (paper section 5): balance control, along the trajectory or free.

Each tick the supporting feet all move by one rigid transform in the body frame (the body
moves by its inverse): a posture step (height, roll, pitch) toward level references under
the feet, and a planar step that lowers the error E along the commanded arc (eq. 7,
``balance = "trajectory"``) or in x, y and yaw (eq. 5, ``balance = "free"`` and deadlock
escapes). A correction is added: the unloading sway or the return to the path. The step is
scaled down until no supporting foot leaves its workspace and the robot stays stable.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from freegait.controller.balance import (
    free_curvature,
    free_gradient,
    posture_terms,
    progress_terms,
    rate_limited_step,
)
from freegait.controller.config import ControllerConfig
from freegait.controller.legs import Legs
from freegait.controller.odometry import Odometry
from freegait.controller.plan import CommandPlan
from freegait.controller.righting import levelling_rotation, tilt_of
from freegait.geometry import planar_exp, rot_x, rot_y, rot_z, transform_points
from freegait.robot.workspace import CylinderWorkspaces
from freegait.stability import static_margin

Array = NDArray[np.float64]

#: Shares of the wanted planar step tried, largest first, until one is feasible.
STEP_SCALES = (1.0, 0.5, 0.25, 0.125)
#: Planar motions [m] (yaw counted as arc length at the characteristic length) below this
#: count as none.
MOTION_EPS_M = 1e-7
#: Deviations [m] from the path below this are not corrected.
DEVIATION_DEADBAND_M = 1e-6
#: Heading errors [rad] below this are not corrected.
HEADING_DEADBAND_RAD = 1e-4
#: The return to the path runs at this share of the speed (and yaw-rate) limit.
PATH_RETURN_SHARE = 0.5
#: A body tilted more than this [rad] from level (IMU) may level about its feet when the
#: attitude step about its origin would push a foot out of its workspace.
PIVOT_TILT_RAD = 0.06
#: Fewest supporting feet for the body to move.
MIN_SUPPORT = 3


@dataclass(frozen=True)
class BodyStep:
    """The body motion of one tick.

    Attributes:
        transform: 4x4 rigid transform of the supporting feet in the body frame.
        progressing: the planar motion moved the body.
        blocked: the planar motion was cut short by a workspace or stability limit.
    """

    transform: Array
    progressing: bool
    blocked: bool


@dataclass(frozen=True)
class _Tick:
    """What the feasibility check of one tick compares against: the supporting feet, their
    workspaces' faces, and those of the feet that bear among them."""

    feet: Array
    excess_before: list[float]
    margin_before: float
    gravity: Array
    com: Array
    faces: _Faces
    bearing: NDArray[np.bool_]
    all_feet: Array | None
    stance: NDArray[np.bool_]
    loose: list[bool]
    margin_floor: float
    #: Landing targets held on the ground (a crawl's), with their workspaces' axes and
    #: radii and how far [m] outside their walls they are before the move.
    landings: list[tuple[Array, float, float, float, float]]


def _excess(feet: Array, faces: _Faces, loose: list[bool]) -> list[float]:
    """:meth:`CylinderWorkspaces.excess` of these feet against these workspaces' faces, on
    plain floats (the same operations, the horizontal distance by the C library's hypot as
    numpy's). For a ``loose`` foot (supporting, not bearing) only the cylinder's wall
    counts: its height is clamped into the workspace instead (the controller does it)."""
    out = []
    for (x, y, z), (cx, cy, cz), r, above, minus_below, free in zip(
        feet.tolist(), faces.centre, faces.radius, faces.z_above, faces.minus_z_below, loose,
        strict=True,
    ):
        radial = abs(complex(x - cx, y - cy)) - r
        if free:
            out.append(radial)
            continue
        dz = z - cz
        out.append(max(radial, dz - above, minus_below - dz))
    return out


def _pushed_out(after: float, before: float) -> bool:
    """A move leaves a foot outside its workspace by ``after`` [m] (excess), farther out
    than ``before``: a foot already outside may move, but not farther out."""
    return after > 0.0 and after > before + 1e-12


@dataclass(frozen=True)
class _Faces:
    """The workspaces of some legs, as plain floats: centres, radii, heights above and
    minus the depths below [m]."""

    centre: list[list[float]]
    radius: list[float]
    z_above: list[float]
    minus_z_below: list[float]

    @classmethod
    def of(cls, ws: CylinderWorkspaces, legs: NDArray[np.bool_]) -> _Faces:
        return cls(ws.centre[legs].tolist(), ws.radius[legs].tolist(),
                   ws.z_above[legs].tolist(), (-ws.z_below[legs]).tolist())


def _yaw_of(rot: Array) -> float:
    return float(np.arctan2(rot[1, 0], rot[0, 0]))


def _rot_z(angle: float) -> Array:
    """:func:`rot_z` on a plain float (the same values)."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def compose(
    dz: float,
    posture_rot: Array,
    planar_rot: Array,
    planar_shift: Array,
    scale: float,
    pivot_shift: Array | None = None,
) -> Array:
    """Eq. 6: ``Tz(z) M(gamma) Ry(theta) Rx(psi)`` with the planar part scaled;
    ``pivot_shift`` [m] (:func:`pivot_shift`) turns the attitude step about a point of the
    feet instead of the body's origin."""
    if scale != 1.0:
        angle = scale * np.arctan2(planar_rot[1, 0], planar_rot[0, 0])
        planar_rot, planar_shift = rot_z(angle), scale * planar_shift
    t = np.zeros((4, 4))
    t[:3, :3] = planar_rot @ posture_rot
    t[0, 3] = planar_shift[0] + 0.0
    t[1, 3] = planar_shift[1] + 0.0
    t[2, 3] = planar_shift[2] + dz
    if pivot_shift is not None:
        t[:3, 3] += planar_rot @ pivot_shift
    t[3, 3] = 1.0
    return t


def pivot_shift(rot: Array, pivot: Array) -> Array:
    """Shift [m] after the rotation ``rot`` of body-frame points that turns them about
    ``pivot`` (3,) [m] instead of the origin: ``rot @ pivot + shift == pivot``."""
    shift: Array = pivot - rot @ pivot
    return shift


class BodyMotion:
    """Balance control of the body, with the posture kept level with the feet.

    Attributes:
        commanded_tilt: (roll, pitch) step [rad] the posture balance commanded last tick.
    """

    def __init__(
        self,
        config: ControllerConfig,
        refs: Array,
        workspaces: CylinderWorkspaces,
        length: float,
        crawling: bool = False,
    ) -> None:
        self._config = config
        self._crawling = crawling
        self._refs = refs
        self._ws = workspaces
        self._length = length
        self.commanded_tilt = np.zeros(2)
        self._faces: dict[bytes, _Faces] = {}

    def reset(self) -> None:
        self.commanded_tilt = np.zeros(2)

    def step(
        self,
        dt: float,
        legs: Legs,
        plan: CommandPlan,
        odometry: Odometry,
        *,
        gravity: Array,
        com: Array,
        escaping: bool,
        unloading: int | None,
        sway: Array | None = None,
        level: bool = False,
    ) -> BodyStep:
        """The body step of this tick. ``sway``: a crawl's feet shift [m] toward the sway
        a waiting lift needs (controller/crawl.py), tried before any other motion."""
        cfg = self._config
        if dt <= 0.0 or np.count_nonzero(legs.stance) < MIN_SUPPORT:
            return BodyStep(np.eye(4), False, False)
        gain = min(1.0, dt / cfg.balance_time_constant)
        # Posture and margins from the feet that really bear: a stance foot whose touch
        # sensor is off says nothing about the ground.
        support = legs.feet[legs.bearing]
        dz, posture_rot = self._posture(dt, gain, support, legs.bearing)
        if level:
            # Righting (controller/righting.py): the attitude turns toward level, whatever
            # the feet that still bear say, and the margin does not hold it back.
            posture_rot = levelling_rotation(gravity, cfg.attitude_rate * dt)
        free = escaping or cfg.balance == "free"
        planar_rot, planar_shift = self._planar(dt, gain, legs.feet, plan, free)
        extra, extra_yaw = np.zeros(3), 0.0
        if sway is not None:
            extra = sway
        elif unloading is not None and not legs.swings:
            extra = self._unload_shift(unloading, legs, plan, com, dt)
        elif cfg.balance == "trajectory" and not escaping and plan.moving:
            extra, extra_yaw = self._path_return(dt, odometry, plan)
        # The balance motion, then a correction: if the two together would break a limit,
        # each alone is tried.
        options = [(planar_rot, planar_shift + extra)]
        if extra_yaw != 0.0:
            options = [(planar_rot @ rot_z(extra_yaw), planar_shift + extra)]
        if np.any(extra) or extra_yaw != 0.0:
            options += [(planar_rot, planar_shift), (rot_z(extra_yaw), extra)]
        if sway is not None and np.any(sway):
            # The sway alone first (the balance's own pull would cancel it), then with the
            # balance, then the balance alone; the list above ends with the sway alone again.
            options = [(np.eye(3), sway), options[0], options[1]]
        wanted = self._size(*options[0])
        tick = self._tick(legs, support, gravity, com)
        if level:
            tick = replace(tick, margin_floor=-np.inf)
        for rot, shift in options:
            for scale in STEP_SCALES:
                transform = compose(dz, posture_rot, rot, shift, scale)
                if self._feasible(transform, tick):
                    moved = scale * self._size(rot, shift)
                    progressing = moved > MOTION_EPS_M
                    return BodyStep(
                        transform, progressing, wanted > MOTION_EPS_M and moved < wanted - 1e-12
                    )
        blocked = wanted > MOTION_EPS_M
        transform = compose(dz, posture_rot, np.eye(3), np.zeros(3), 1.0)
        if self._feasible(transform, tick):
            return BodyStep(transform, False, blocked)
        for p_shift in self._pivots(transform, posture_rot, support, tick):
            transform = compose(dz, posture_rot, np.eye(3), np.zeros(3), 1.0, p_shift)
            if self._feasible(transform, tick):
                return BodyStep(transform, False, blocked)
        return BodyStep(np.eye(4), False, blocked)

    def _pivots(
        self, posture: Array, posture_rot: Array, support: Array, tick: _Tick
    ) -> list[Array]:
        """Pivot shifts (:func:`pivot_shift`) for the refused posture step ``posture`` (its
        attitude ``posture_rot``), turning about the bearing feet's (``support``) centroid,
        then about each foot it pushes out; none unless the body is tilted beyond
        :data:`PIVOT_TILT_RAD` and the step levels it (docs/controller.md, "A tilted body
        levels about its feet")."""
        gravity = tick.gravity
        if tilt_of(gravity) < PIVOT_TILT_RAD or (posture_rot @ gravity)[2] >= gravity[2]:
            return []
        pivots = [(support if len(support) else tick.feet).mean(axis=0)]
        after = _excess(transform_points(posture, tick.feet), tick.faces, tick.loose)
        for foot, a, b in zip(tick.feet, after, tick.excess_before, strict=True):
            if _pushed_out(a, b):
                pivots.append(foot)
        return [pivot_shift(posture_rot, p) for p in pivots]

    def _posture(
        self, dt: float, gain: float, support: Array, bearing: NDArray[np.bool_]
    ) -> tuple[float, Array]:
        """Height and attitude step: references under each bearing foot at the body height,
        so that only the vertical misfit tilts or lifts the body (docs/controller.md)."""
        cfg = self._config
        gradient, curvature = posture_terms(support, self._refs[bearing, 2])
        limits = (cfg.height_rate * dt, cfg.attitude_rate * dt, cfg.attitude_rate * dt)
        dz, droll, dpitch = (
            min(max(-gain * g / c, -lim), lim)
            for g, c, lim in zip(gradient, curvature, limits, strict=True)
        )
        self.commanded_tilt = np.array([droll, dpitch])
        return dz, rot_y(dpitch) @ rot_x(droll)

    def _planar(
        self, dt: float, gain: float, feet: Array, plan: CommandPlan, free: bool
    ) -> tuple[Array, Array]:
        """Planar step: eq. 5 in x, y, yaw when ``free``, else eq. 7 along the arc."""
        cfg = self._config
        if free:
            gradient = free_gradient(feet, self._refs)
            curvature = free_curvature(feet)
            limits = np.array([cfg.speed, cfg.speed, cfg.yaw_rate]) * dt
            dx, dy, dyaw = rate_limited_step(
                gradient[[0, 1, 5]], curvature[[0, 1, 5]], limits, gain
            )
            return rot_z(dyaw), np.array([dx, dy, 0.0])
        if plan.moving:
            slope, curvature_u = progress_terms(feet, self._refs, plan.twist_floats)
            limit = plan.rate * dt
            du = min(max(-gain * slope / curvature_u, -limit), limit)
            theta, shift = planar_exp(plan.twist_floats, -du)
            return _rot_z(theta), np.array([shift[0], shift[1], 0.0])
        return np.eye(3), np.zeros(3)

    def _size(self, rot: Array, shift: Array) -> float:
        """Planar motion [m]: translation plus yaw as arc length at the characteristic length."""
        return abs(complex(shift[0], shift[1])) + self._length * abs(_yaw_of(rot))

    def _tick(self, legs: Legs, support: Array, gravity: Array, com: Array) -> _Tick:
        """The supporting feet and their workspaces, and the margin before the move."""
        stance = legs.stance
        key = stance.tobytes()
        faces = self._faces.get(key)
        if faces is None:
            faces = self._faces[key] = _Faces.of(self._ws, stance)
        feet = legs.feet[stance]
        bearing = legs.bearing
        # Bearing legs are supporting legs, except one lifted this tick (its foot then
        # stays where it was): only that case needs the whole set of feet.
        subset = not (bearing & ~stance).any()
        # A supporting foot that does not bear (its sensor off, pressed down into a hole,
        # while three others sense) must not freeze the body at its workspace's bottom.
        loose = (~bearing[stance]).tolist()
        return _Tick(
            feet=feet,
            excess_before=_excess(feet, faces, loose),
            margin_before=static_margin(com, support, gravity),
            gravity=gravity,
            com=com,
            faces=faces,
            bearing=bearing[stance] if subset else bearing,
            all_feet=None if subset else legs.feet,
            stance=stance,
            loose=loose,
            margin_floor=self._margin_floor(legs),
            landings=self._landings(legs),
        )

    def _landings(self, legs: Legs) -> list[tuple[Array, float, float, float, float]]:
        """The landing targets of the swings that hold them on the ground (a crawl's,
        chosen against where the other feet stand): the body may walk on during the swing
        only as far as its landing stays inside the workspace's wall."""
        out = []
        for leg, swing in legs.swings.items():
            if not swing.ground_fixed:
                continue
            cx, cy = float(self._ws.centre[leg, 0]), float(self._ws.centre[leg, 1])
            r = float(self._ws.radius[leg])
            target = swing.target
            before = abs(complex(float(target[0]) - cx, float(target[1]) - cy)) - r
            out.append((target, cx, cy, r, before))
        return out

    def _margin_floor(self, legs: Legs) -> float:
        """The least static margin [m] a body step may leave: ``min_margin``, or
        ``stability_margin`` while a swing searches among holes (refused, or a re-step):
        such a swing can last seconds, and a body walking on toward the edge of the
        support the whole time tips over it in physics. A crawl keeps half way between the
        two through every swing: on three feet, walking on to ``min_margin`` tipped the
        quadruped toward the swinging leg in physics, and ``stability_margin`` slowed it
        (docs/mujoco.md, "Random initial stances")."""
        cfg = self._config
        if self._crawling and legs.swings:
            return 0.5 * (cfg.min_margin + cfg.stability_margin)
        searching = any(w.searching for w in legs.swings.values())
        return cfg.stability_margin if searching else cfg.min_margin

    def _feasible(self, transform: Array, tick: _Tick) -> bool:
        """No supporting foot leaves its workspace, nor a crawl's landing target its
        workspace's wall, and the robot stays statically stable.

        The centre of mass is taken where it is before the move: one tick shifts it by well
        under a millimetre in the body frame, and it is computed afresh every tick.
        """
        moved = transform_points(transform, tick.feet)
        after_move = _excess(moved, tick.faces, tick.loose)
        for after, before in zip(after_move, tick.excess_before, strict=True):
            if _pushed_out(after, before):
                return False
        for target, cx, cy, r, before in tick.landings:
            x, y, _ = transform_points(transform, target[None, :])[0].tolist()
            if _pushed_out(abs(complex(x - cx, y - cy)) - r, before):
                return False
        if tick.all_feet is None:
            bearing_feet = moved[tick.bearing]
        else:
            everyone = tick.all_feet.copy()
            everyone[tick.stance] = moved
            bearing_feet = everyone[tick.bearing]
        margin = static_margin(tick.com, bearing_feet, transform[:3, :3] @ tick.gravity)
        return margin >= tick.margin_floor or margin >= tick.margin_before - 1e-12

    def _path_return(
        self, dt: float, odometry: Odometry, plan: CommandPlan
    ) -> tuple[Array, float]:
        """Feet shift [m] and rotation [rad] that bring the body back onto the commanded path.

        Trajectory balance keeps the body on its arc; a deadlock escape, an unloading sway or
        feet that slip can leave it, and this term returns the body to the arc and to the
        path's heading, at half the speed and yaw-rate limits, following odometry (the
        controller's own body motions, with the gyro's yaw when the robot has one).
        """
        cfg = self._config
        deviation, heading_error = odometry.path_deviation(plan.twist)
        shift = np.zeros(3)
        size = abs(complex(deviation[0], deviation[1]))  # hypot
        if size >= DEVIATION_DEADBAND_M:
            step = min(size, PATH_RETURN_SHARE * cfg.speed * dt)
            shift = np.array([deviation[0], deviation[1], 0.0]) * (step / size)
        yaw = 0.0
        if abs(heading_error) >= HEADING_DEADBAND_RAD:
            # Feet turn by the heading error so that the body turns back by it.
            limit = PATH_RETURN_SHARE * cfg.yaw_rate * dt
            yaw = min(max(heading_error, -limit), limit)
        return shift, yaw

    def _unload_shift(
        self, leg: int, legs: Legs, plan: CommandPlan, com: Array, dt: float
    ) -> Array:
        """Shift the body toward the centroid of the support left when ``leg`` lifts.

        Used only when a leg may step but its lift would leave the robot unstable (on four
        legs, always): the feet move opposite to the desired body shift.
        """
        # Toward the feet the lift's stability is judged on (those trusted to bear).
        support = legs.stance & legs.bearing
        support[leg] = False
        if not support.any():
            return np.zeros(3)
        centroid = legs.feet[support].mean(axis=0)
        offset = centroid[:2] - com[:2]
        # Never sway backwards along the motion: that would undo the progress just made
        # and push the feet that stepped last out of their workspaces.
        heading = plan.twist[:2]
        speed = float(np.hypot(*heading))
        if speed > 1e-9 and plan.moving:
            along = float(offset @ heading) / speed**2
            if along < 0.0:
                offset = offset - along * heading
        dist = float(np.hypot(*offset))
        if dist < 1e-9:
            return np.zeros(3)
        step = min(dist, self._config.speed * dt)
        out: Array = -np.array([offset[0], offset[1], 0.0]) * (step / dist)
        return out
