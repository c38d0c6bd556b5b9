"""Controller parameters, validated. Every default is documented in docs/controller.md."""

from __future__ import annotations

from dataclasses import dataclass, fields, replace

from freegait import validation
from freegait.controller.periodic import validate_gait
from freegait.errors import ConfigError

BALANCE_MODES = ("trajectory", "free")
#: Whole-number fields (counts) and the least value of each.
_COUNTS = {"search_rings": 1, "swing_budget_refusals": 1, "catch_budget": 1, "hole_memory": 0,
           "crawl_plan_steps": 0}
#: Number fields that may be 0, with the unit their message names; every other number
#: field must be > 0.
_NON_NEGATIVE = {"duty_delay": "", "min_step": "", "lag_tolerance": "", "contact_off_time": "",
                 "return_rest_time": "", "press_depth": "", "sink_depth": "", "probe_depth": "",
                 "landing_band": "m",
                 "stability_margin": "m", "foot_radius": "m",
                 "min_margin": "m", "caution_time": "s", "righting_tilt": "rad"}
#: Fields checked together by :func:`~freegait.controller.periodic.validate_gait`.
_GAIT_FIELDS = ("gait", "duty_factor")


@dataclass(frozen=True)
class ControllerConfig:
    """Parameters of the free-gait controller.

    Attributes:
        speed: largest progress rate [m/s] along the command (body speed when straight).
        balance: ``"trajectory"`` (4 DOF, paper eq. 7: x-y motion stays on the commanded arc)
            or ``"free"`` (6 DOF, paper eq. 5).
        gait: ``"free"`` (the paper's step rule) or a fixed-phase baseline: ``"tripod"``,
            ``"ripple"``, ``"wave"``, or their adaptive variants ``"tripod_adaptive"``,
            ``"ripple_adaptive"``, ``"wave_adaptive"`` (a lift waits for touch-down of the
            legs the pattern has on the ground, and for the stability margin).
        duty_factor: support share of the cycle for ``gait = "wave"`` or ``"wave_adaptive"``,
            in [0.75, 1) (``None``: ``max(1 - 1/n, 5/6)``).
        swing_time: duration [s] of a nominal swing (lift, transfer, lower to the reference height).
        step_height: foot lift [m] above the higher of lift-off point and reference height.
        stroke_fraction: share of the largest workspace-fitted stroke gamma that is used, in (0, 1].
        duty_delay: wait [s] after a leg is allowed to step before it lifts (raises duty factor).
        lag_tolerance: a leg may step when its lag exceeds its neighbours' minus this share of
            the stroke; 0 is the paper's strict rule (see docs/controller.md).
        stability_margin: static margin [m] the remaining support must keep for a leg to lift.
        min_margin: the body never moves to a pose whose static margin is below this [m]
            unless the move raises the margin (``stability_margin`` while a swing searches
            among holes).
        min_step: a leg steps only if its foothold would move by at least this [m].
        body_height: height [m] of the body over the ground; ``None`` = the robot's reference.
        height_rate: largest rate [m/s] of body height changes.
        attitude_rate: largest rate [rad/s] of body roll and pitch changes.
        yaw_rate: largest yaw rate [rad/s] of trajectory-free balance.
        balance_time_constant: time constant [s] of the balance's approach to its minimum.
        search_radius: furthest offset [m] from the intended AEP where footholds are tried
            (candidates outside the workspace are dropped; the default spans a workspace).
        search_rings: rings of candidate footholds within ``search_radius``.
        hole_clearance: no candidate closer than this [m] to a spot the ground refused is tried
            again in the same swing; those within twice this are tried last.
        contact_loss_time: a supporting foot whose contact has been off this long [s] has
            lost its foothold and steps again.
        catch_time: when the feet sensing contact have not held the centre of mass for this
            long [s], the swinging feet are lowered where they are to catch the robot.
        tip_rate: a body tilting faster than this [rad/s] (IMU) beyond what the posture
            balance commands is tipping over.
        deadlock_time: time [s] the progress is blocked with no step before the controller
            escapes by trajectory-free balance (paper section 5.2).
        escape_time: longest time [s] of one trajectory-free escape.
        swing_budget_time: a swing still in the air after this long [s] is aborted: the foot
            goes back to its lift-off point, the one foothold known to bear.
        swing_budget_refusals: a swing refused this many times is aborted likewise.
        return_rest_time: a leg back on its lift-off point from an aborted search waits this
            long [s] before it may lift again, and meanwhile does not hold its neighbours
            (0: it may lift at once).
        catch_refractory_time: after the catch reflex fired, it rests this long [s].
        catch_budget: times the catch reflex may lower one swing.
        hole_memory: how many spots where a foot found no ground are remembered (odometry
            frame) and avoided by every later swing, and how many footholds that bore a
            foot, tried first by a swing the ground refused near its AEP (0: each swing
            knows only its own).
        press_depth: a supporting foot whose contact is off is pushed down by up to this
            much [m] over ``contact_loss_time`` to find the ground again (0: never).
        sink_depth: a supporting foot that sensed contact and sank this much [m] below the
            other feet that sense it, along gravity, since it touched down has lost its
            foothold (it slid into a hole along its wall) and steps again (0: never judged).
        probe_depth: after a refusal, the next footholds are probed only this far [m] below
            the ground the foot left (its reference height if that is lower) instead of down
            to the workspace's bottom: it is among holes, and a shorter probe finds the next
            hole sooner (0, the default: every attempt goes down to the bottom; see
            docs/controller.md for why it is off). The first attempt of a swing always goes
            down to the bottom, so a step down is still found.
        climb_speed_factor: a retry climbs out of a hole at this multiple of the swing's
            lift speed: nothing can be met on the way up, and every probe among holes starts
            with that climb (1: the lift's own speed; docs/controller.md).
        landing_band: a lowering foot less than this height [m] above its target's goes
            down at ``landing_speed_factor`` times the lift's speed, so it meets the ground
            softly where it expects it (0: never; docs/controller.md, "A soft touch-down").
        landing_speed_factor: that share (0, 1] of the lift's speed.
        landing_lag: a landing foot's target takes the servos' lag that the supporting feet
            show (their targets against their encoders, a planar rigid offset), so the body
            does not fall back by it at every touch-down (off by default; docs/controller.md,
            "A landing foot joins the lag (an option)").
        contact_off_time: a foot's contact counts as lost only once its sensor has been off
            this long [s] (hysteresis against touch-down bounces and flicker).
        progress_window: a deadlock is this long [s] a window with no completed step and
            less than ``progress_threshold`` of body progress under a moving command.
        progress_threshold: least body progress [m] (planar displacement plus the robot's
            characteristic length times the yaw change) in ``progress_window``.
        use_gyro: integrate the gyro's yaw rate in odometry (when the robot has one), so
            that yaw from slipping feet is seen and corrected.
        foot_radius: radius [m] of the sphere soles centred on the foot points; a
            supporting foot's target rolls with its sphere so that the sole does not slide
            (0: point feet; ``None``: the simulator's feet, 1 cm spheres in MuJoCo and
            points in the kinematic simulator). Set it to a real robot's sole radius.
        caution_time: where the ground refuses footholds the body slows down: its progress
            rate is scaled by ``1 / (1 + r)``, ``r`` the refusals counted with an
            exponential decay of this time constant [s] (controller/caution.py; 0, the
            default: never).
        caution_floor: the least share of the progress rate caution leaves, in (0, 1].
        caution_start: the share of the progress rate caution starts the walk with, in
            (0, 1] (1, the default: the full rate; with ``caution_time`` > 0 only). Ground
            not yet felt is treated as if it had refused ``1 / caution_start - 1``
            footholds, and the body earns its speed where the ground bears.
        crawl_plan_steps: on four legs, the crawl plans this many steps ahead (which leg
            steps, the sway before its lift, where it lands) for the most progress along
            the command (controller/crawl_plan.py; 0: one lift at a time, the greedy crawl).
        righting_tilt: a body tilted more than this [rad] from level (sensed by the IMU)
            for ``righting_delay`` while a supporting foot senses no ground is levelled
            about its feet before the robot walks on; righting ends below half this tilt
            (controller/righting.py; default 0.2; 0: never).
        righting_delay: how long [s] the tilt must last before righting starts.
        righting_limit: the longest righting [s]; after one that gave up, the controller
            waits as long before it rights the body again.
    """

    speed: float = 0.4
    balance: str = "trajectory"
    gait: str = "free"
    duty_factor: float | None = None
    swing_time: float = 0.4
    step_height: float = 0.035
    stroke_fraction: float = 0.9
    duty_delay: float = 0.0
    lag_tolerance: float = 0.25
    stability_margin: float = 0.02
    min_margin: float = 0.01
    min_step: float = 0.01
    body_height: float | None = None
    height_rate: float = 0.1
    attitude_rate: float = 0.6
    yaw_rate: float = 1.0
    balance_time_constant: float = 0.02
    search_radius: float = 0.12
    search_rings: int = 10
    hole_clearance: float = 0.02
    contact_loss_time: float = 0.3
    press_depth: float = 0.03
    sink_depth: float = 0.03
    probe_depth: float = 0.0
    climb_speed_factor: float = 2.0
    landing_band: float = 0.005
    landing_speed_factor: float = 0.25
    landing_lag: bool = False
    hole_memory: int = 32
    catch_time: float = 0.02
    tip_rate: float = 0.3
    deadlock_time: float = 0.5
    escape_time: float = 1.5
    swing_budget_time: float = 4.0
    swing_budget_refusals: int = 8
    return_rest_time: float = 1.0
    catch_refractory_time: float = 0.5
    catch_budget: int = 2
    contact_off_time: float = 0.03
    progress_window: float = 2.0
    progress_threshold: float = 0.01
    use_gyro: bool = True
    foot_radius: float | None = None
    caution_time: float = 0.0
    caution_floor: float = 0.5
    caution_start: float = 1.0
    crawl_plan_steps: int = 4
    righting_tilt: float = 0.2
    righting_delay: float = 0.5
    righting_limit: float = 3.0

    def __post_init__(self) -> None:
        for f in fields(self):
            _check_field(f.name, getattr(self, f.name))
        validate_gait(self.gait, self.duty_factor)
        if self.min_margin > self.stability_margin:
            raise ConfigError(
                "controller.min_margin",
                f"must not exceed controller.stability_margin ({self.stability_margin}), "
                f"got {self.min_margin}",
            )

    @classmethod
    def field_names(cls) -> tuple[str, ...]:
        return tuple(f.name for f in fields(cls))

    def with_feet(self, foot_radius: float) -> ControllerConfig:
        """This configuration, with ``foot_radius`` [m] (the simulator's feet) where it is
        ``None``."""
        return self if self.foot_radius is not None else replace(self, foot_radius=foot_radius)


def _check_field(name: str, value: object) -> None:
    """Refuse a bad value of one field with a :class:`ConfigError` naming
    ``controller.<name>`` and what is allowed (values are kept as given)."""
    field = f"controller.{name}"
    if name in _GAIT_FIELDS or (name in ("body_height", "foot_radius") and value is None):
        return
    if name == "balance":
        validation.choice(value, field, BALANCE_MODES)
    elif name in _COUNTS:
        validation.integer(value, field, lo=_COUNTS[name])
    elif name in ("use_gyro", "landing_lag"):
        validation.boolean(value, field)
    elif name in ("stroke_fraction", "caution_floor", "caution_start", "landing_speed_factor"):
        validation.real(value, field, lo=0.0, hi=1.0, lo_open=True)
    elif name in _NON_NEGATIVE:
        validation.real(value, field, lo=0.0, unit=_NON_NEGATIVE[name])
    else:
        validation.real(value, field, lo=0.0, lo_open=True)
