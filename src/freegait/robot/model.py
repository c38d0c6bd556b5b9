"""The robot model: a body and n legs in a ring, with references and workspaces."""

from __future__ import annotations

import contextlib
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from freegait import validation
from freegait.errors import RobotModelError
from freegait.robot.chain import ChainArrays, ChainLeg
from freegait.robot.leg import LegArrays, LegGeometry
from freegait.robot.workspace import CylinderWorkspaces

Array = NDArray[np.float64]

try:  # numpy.einsum's kernel, without the wrapper's argument parsing (the same sums)
    from numpy._core.multiarray import c_einsum
except ImportError:  # numpy < 2
    from numpy.core.multiarray import c_einsum  # type: ignore[no-redef,unused-ignore]

#: Inverse kinematics answers remembered per robot (see :meth:`RobotModel.ik`).
IK_CACHE_SIZE = 4


@dataclass(frozen=True)
class LegSpec:
    """A leg with its reference foot position and workspace.

    Attributes:
        geometry: the leg's mount, links, limits and masses.
        reference_in_body: reference foot position [m] in the body frame (the workspace centre).
        workspace_radius: horizontal radius [m] of the cylindrical workspace.
        workspace_below: depth [m] the foot may reach below the reference height.
        workspace_above: height [m] the foot may rise above the reference height.
    """

    geometry: LegGeometry | ChainLeg
    reference_in_body: tuple[float, float, float]
    workspace_radius: float = 0.05
    workspace_below: float = 0.06
    workspace_above: float = 0.08

    def __post_init__(self) -> None:
        name = f"legs.{self.geometry.name}"
        if len(self.reference_in_body) != 3:
            raise RobotModelError(f"{name}.reference", "must be [x, y, z] finite numbers in m")
        for k, v in enumerate(self.reference_in_body):
            validation.real(v, f"{name}.reference[{k}]", error=RobotModelError)
        for attr in ("workspace_radius", "workspace_below", "workspace_above"):
            validation.real(getattr(self, attr), f"{name}.{attr}", lo=0.0, lo_open=True, unit="m",
                            error=RobotModelError)


@dataclass(frozen=True)
class RobotModel:
    """A multi-legged robot: rigid box body and n >= 4 legs ordered as a ring.

    The ring order goes around the body (hexapod: L1 L2 L3 R3 R2 R1), so a leg's two
    neighbours are the legs before and after it, and alternate legs form the two tripods.
    The body frame has x forward, y left, z up, origin at the body's geometric centre.

    Attributes:
        name: model name.
        legs: the legs in ring order.
        body_length, body_width, body_height: box dimensions [m].
        body_mass: body mass [kg] (legs add their own).
        body_com: the body's centre of mass [m] in the body frame.
        source: the robot description an imported robot came from (builds its MuJoCo body).
        stance: the values an imported robot's stance was chosen with, for the record.
        validate: check reachability of every workspace (skip only in trusted hot paths).
    """

    name: str
    legs: tuple[LegSpec, ...]
    body_length: float = 0.30
    body_width: float = 0.16
    body_height: float = 0.05
    body_mass: float = 1.5
    body_com: tuple[float, float, float] = (0.0, 0.0, 0.0)
    source: Any = field(default=None, compare=False)
    stance: Any = field(default=None, compare=False)
    validate: bool = field(default=True, compare=False)
    _arrays: LegArrays | ChainArrays = field(init=False, repr=False, compare=False)
    _workspaces: CylinderWorkspaces = field(init=False, repr=False, compare=False)
    _link_mass: Array = field(init=False, repr=False, compare=False)
    _total_mass: float = field(init=False, repr=False, compare=False)
    _ik_cache: dict[tuple[Any, bytes], tuple[Array, NDArray[np.bool_]]] = field(
        init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if len(self.legs) < 4 or len(self.legs) % 2:
            raise RobotModelError("legs", f"need an even number of legs >= 4, got {len(self.legs)}")
        names = [leg.geometry.name for leg in self.legs]
        if len(set(names)) != len(names):
            raise RobotModelError("legs", f"leg names must be unique, got {names}")
        for attr in ("body_length", "body_width", "body_height", "body_mass"):
            validation.real(getattr(self, attr), f"body.{attr.removeprefix('body_')}", lo=0.0,
                            lo_open=True, error=RobotModelError)
        ws = CylinderWorkspaces(
            centre=np.array([leg.reference_in_body for leg in self.legs], dtype=float),
            radius=np.array([leg.workspace_radius for leg in self.legs], dtype=float),
            z_below=np.array([leg.workspace_below for leg in self.legs], dtype=float),
            z_above=np.array([leg.workspace_above for leg in self.legs], dtype=float),
        )
        object.__setattr__(self, "_arrays", self._kinematics(ws.centre))
        object.__setattr__(self, "_workspaces", ws)
        object.__setattr__(self, "_ik_cache", {})
        object.__setattr__(self, "_total_mass", self.total_mass)
        built_in = [g for g in (leg.geometry for leg in self.legs) if isinstance(g, LegGeometry)]
        object.__setattr__(self, "_link_mass", np.array(
            [[g.coxa_mass, g.femur_mass, g.tibia_mass] for g in built_in], dtype=float
        ).reshape(-1, 3))
        if self.validate:
            self._check_reachable()

    def _kinematics(self, refs: Array) -> LegArrays | ChainArrays:
        geometries = tuple(leg.geometry for leg in self.legs)
        if all(isinstance(g, LegGeometry) for g in geometries):
            return LegArrays.from_legs(geometries)  # type: ignore[arg-type]
        if all(isinstance(g, ChainLeg) for g in geometries):
            return ChainArrays.from_legs(geometries).seeded(refs)  # type: ignore[arg-type]
        raise RobotModelError("legs", "all legs must be of one kind (built-in or imported)")

    def _check_reachable(self) -> None:
        ws, arrays = self.workspaces, self.leg_arrays
        if isinstance(arrays, ChainArrays):
            self._check_reachable_batch(arrays)
            return
        refs = ws.centre
        _, ref_ok = arrays.ik(refs)
        for i in range(self.n_legs):
            self._check_reference(i, bool(ref_ok[i]))
            for point in ws.boundary_samples(i):
                trial = refs.copy()
                trial[i] = point
                _, ok = arrays.ik(trial)
                if not ok[i]:
                    raise self._unreachable(i, point)
        self._check_neighbours()

    def _check_reachable_batch(self, arrays: ChainArrays) -> None:
        """The checks of :meth:`_check_reachable`, all sample points in one IK call."""
        refs = self.workspaces.centre
        samples = [self.workspaces.boundary_samples(i) for i in range(self.n_legs)]
        trial = np.broadcast_to(refs, (len(samples[0]), *refs.shape)).copy()
        for i, pts in enumerate(samples):
            trial[:, i] = pts
        _, ref_ok = arrays.ik(refs)
        _, ok = arrays.ik(trial)
        for i in range(self.n_legs):
            self._check_reference(i, bool(ref_ok[i]))
            if not ok[:, i].all():
                raise self._unreachable(i, samples[i][int(np.argmin(ok[:, i]))])
        self._check_neighbours()

    def _check_reference(self, i: int, reachable: bool) -> None:
        """Leg ``i``'s reference foot lies below its mount and within reach."""
        geometry = self.legs[i].geometry
        field = f"legs.{geometry.name}.reference"
        if self.workspaces.centre[i, 2] >= geometry.mount_in_body[2]:
            raise RobotModelError(field, "the reference foot must lie below the leg's mount")
        if not reachable:
            raise RobotModelError(
                field, "the leg cannot reach its reference position (it cannot reach the ground)"
            )

    def _unreachable(self, i: int, point: Array) -> RobotModelError:
        return RobotModelError(
            f"legs.{self.legs[i].geometry.name}.workspace",
            "workspace not reachable by the leg at "
            f"({point[0]:.3f}, {point[1]:.3f}, {point[2]:.3f}) m in the body frame; "
            "shrink workspace_radius/below/above or move the reference",
        )

    def _check_neighbours(self) -> None:
        ws, refs = self.workspaces, self.workspaces.centre
        n = self.n_legs
        for i in range(n):
            j = (i + 1) % n
            gap = np.hypot(*(refs[i, :2] - refs[j, :2])) - ws.radius[i] - ws.radius[j]
            if gap < 0:
                raise RobotModelError(
                    f"legs.{self.legs[i].geometry.name}.workspace",
                    f"overlaps the workspace of neighbour {self.legs[j].geometry.name} "
                    f"by {-gap:.3f} m; feet could collide",
                )

    # ---- derived quantities -------------------------------------------------------------
    @property
    def n_legs(self) -> int:
        return len(self.legs)

    @property
    def leg_names(self) -> tuple[str, ...]:
        return tuple(leg.geometry.name for leg in self.legs)

    @property
    def leg_arrays(self) -> LegArrays | ChainArrays:
        return self._arrays

    @property
    def workspaces(self) -> CylinderWorkspaces:
        return self._workspaces

    @property
    def references_in_body(self) -> Array:
        """(n, 3) reference foot positions [m] in the body frame."""
        return self.workspaces.centre

    @property
    def neighbours(self) -> NDArray[np.int64]:
        """(n, 2) indices of each leg's two ring neighbours."""
        idx = np.arange(self.n_legs)
        return np.stack([(idx - 1) % self.n_legs, (idx + 1) % self.n_legs], axis=1)

    @property
    def characteristic_length(self) -> float:
        """RMS horizontal distance [m] of the reference feet from the body centre."""
        r = self.references_in_body[:, :2]
        return float(np.sqrt(np.mean(np.sum(r**2, axis=1))))

    @property
    def standing_height(self) -> float:
        """Nominal height [m] of the body centre above flat ground (minus mean reference z)."""
        return float(-np.mean(self.references_in_body[:, 2]))

    @property
    def total_mass(self) -> float:
        return self.body_mass + sum(leg.geometry.mass for leg in self.legs)

    def com_in_body(self, q: ArrayLike) -> Array:
        """Centre of mass [m] in the body frame for joint angles ``q`` (n, 3) [rad].

        Built-in legs: each link's mass sits at its midpoint, the body's at the origin.
        Imported legs: each link's mass at its own centre of mass, the body's at ``body_com``.
        """
        arrays = self.leg_arrays
        if isinstance(arrays, ChainArrays):
            com = arrays.link_coms(q)
            total = np.einsum("nl,nlk->k", arrays.link_mass, com)
            total = total + self.body_mass * np.asarray(self.body_com)
            return np.asarray(total / self.total_mass)
        pts = arrays.joint_points(q)
        mid = 0.5 * (pts[:, :-1, :] + pts[:, 1:, :])  # (n, 3 links, 3)
        return np.asarray(c_einsum("nl,nlk->k", self._link_mass, mid) / self._total_mass)

    def fk(self, q: ArrayLike) -> Array:
        """Foot positions (n, 3) [m] in the body frame for joint angles (n, 3) [rad]."""
        return self.leg_arrays.fk(q)

    def joint_axes(self, q: ArrayLike) -> Array:
        """Unit axes (n, 3 joints, 3) of every leg's joints in the body frame at angles ``q``."""
        return self.leg_arrays.joint_axes(q)

    def ik(self, feet_in_body: ArrayLike) -> tuple[Array, NDArray[np.bool_]]:
        """Joint angles (n, 3) [rad] and reachability flags for feet (n, 3) in the body frame.

        The last few answers are remembered (the controller, the simulator's truth and the
        log ask for the same feet within a tick); each call gets its own copies.
        """
        feet = np.asarray(feet_in_body, dtype=float)
        key = (feet.shape, feet.tobytes())
        cache = self._ik_cache
        hit = cache.get(key)
        if hit is None:
            hit = self.leg_arrays.ik(feet)
            if len(cache) >= IK_CACHE_SIZE:
                with contextlib.suppress(KeyError, RuntimeError, StopIteration):  # threads
                    del cache[next(iter(cache))]
            cache[key] = hit
        return hit[0].copy(), hit[1].copy()

    def com_of_feet(self, feet_in_body: ArrayLike) -> Array:
        """Centre of mass [m] in the body frame with the feet at ``feet_in_body`` (n, 3):
        :meth:`com_in_body` of :meth:`ik`'s angles."""
        q, _ = self.ik(feet_in_body)
        return self.com_in_body(q)
