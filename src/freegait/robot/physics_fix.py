"""Repairs of an imported description's physics: mesh paths, missing meshes, inertias.

* ``package://NAME/rest`` is looked up from the description's folder upwards: in each
  ancestor ``A``, ``A/NAME/rest``, then ``A/rest`` if ``A`` is named ``NAME``, and last any
  ``A/rest`` (a package folder checked out under another name). Relative paths are relative
  to the description's folder (and MJCF's ``meshdir``); ``file:///abs/path`` is that path.
* A mesh that is not found (or not STL/OBJ) gives one warning line; the geoms that use it
  become boxes the size of the link's other geometry (or 2 cm cubes), so the link keeps its
  mass and looks.
* An inertia is implausible when it is not positive definite, fails the triangle
  inequality of principal moments, or its trace is more than :data:`INERTIA_FACTOR` times
  off that of a uniform box of the link's mass and collision-geometry size; it is then
  replaced by that box's inertia (about the stated centre of mass), with one warning line
  naming the link.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from freegait.robot.mujoco_compile import compile_spec

if TYPE_CHECKING:
    import mujoco

#: Largest ratio between a stated inertia's trace and the geometric estimate's.
INERTIA_FACTOR = 30.0
#: Mesh files MuJoCo reads (others, such as Collada .dae, are replaced like missing ones).
MESH_SUFFIXES = (".stl", ".obj", ".msh")
#: Half-size [m] of the box standing in for a missing mesh on a link with no other geometry.
MISSING_MESH_HALF = 0.01


def _package_path(uri: str, start: Path) -> Path | None:
    name, _, rest = uri.removeprefix("package://").partition("/")
    ancestors = [start, *start.parents]
    for a in ancestors:
        if (a / name / rest).is_file():
            return a / name / rest
        if a.name == name and (a / rest).is_file():
            return a / rest
    for a in ancestors:
        if (a / rest).is_file():
            return a / rest
    return None


def _mesh_path(spec: mujoco.MjSpec, file: str, description: Path) -> Path | None:
    file = file.removeprefix("file://")  # an absolute path written as a URI
    if file.startswith("package://"):
        return _package_path(file, description.parent)
    p = Path(file)
    if not p.is_absolute():
        p = description.parent / (spec.meshdir or "") / p
    return p if p.is_file() else None


def resolve_meshes(spec: mujoco.MjSpec, description: Path) -> list[str]:
    """Make every mesh path absolute; missing meshes become small boxes (see module doc)."""
    import mujoco

    notes = []
    missing = set()
    for mesh in list(spec.meshes):
        path = _mesh_path(spec, mesh.file, description)
        if path is not None and path.suffix.lower() in MESH_SUFFIXES:
            mesh.file = str(path.resolve())
            continue
        missing.add(mesh.name)
        users = sorted({g.parent.name for g in spec.geoms if g.meshname == mesh.name})
        why = "not found" if path is None else \
            f"is not {'/'.join(s.lstrip('.').upper() for s in MESH_SUFFIXES)}"
        notes.append(f"mesh {mesh.file} {why}; a box stands in for it on "
                     f"{', '.join(users) or 'no link'}")
        spec.delete(mesh)
    for geom in spec.geoms:
        if geom.type == mujoco.mjtGeom.mjGEOM_MESH and geom.meshname in missing:
            geom.type = mujoco.mjtGeom.mjGEOM_BOX
            geom.meshname = ""
            geom.size = [MISSING_MESH_HALF] * 3
            geom.info = "missing-mesh"
    return notes


def _geometry_model(spec: mujoco.MjSpec, source: str) -> mujoco.MjModel:
    """The compiled geometry of ``spec``, with every stated inertia made harmless."""
    copy = spec.copy()
    for body in copy.bodies:
        if body.explicitinertial and body.mass > 0:
            body.fullinertia = [1e-6, 1e-6, 1e-6, 0.0, 0.0, 0.0]
    copy.compiler.boundmass = 1e-6
    copy.compiler.boundinertia = 1e-9
    return compile_spec(copy, source)


def body_boxes(model: mujoco.MjModel, collision_only: bool = True) -> dict[int, Array6]:
    """Per body id: the (lo, hi) corners [m], in the body frame, of its geoms' bounding box."""
    import mujoco

    boxes: dict[int, list[np.ndarray]] = {}
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    for g in range(model.ngeom):
        colliding = model.geom_contype[g] or model.geom_conaffinity[g]
        if collision_only and not colliding:
            continue
        if model.geom_type[g] in (mujoco.mjtGeom.mjGEOM_PLANE, mujoco.mjtGeom.mjGEOM_HFIELD):
            continue
        centre, half = model.geom_aabb[g, :3], model.geom_aabb[g, 3:]
        mat = np.empty(9)
        mujoco.mju_quat2Mat(mat, model.geom_quat[g])
        corners = model.geom_pos[g] + (centre + signs * half) @ mat.reshape(3, 3).T
        boxes.setdefault(int(model.geom_bodyid[g]), []).append(corners)
    return {b: np.array([np.min(np.vstack(c), axis=0), np.max(np.vstack(c), axis=0)])
            for b, c in boxes.items()}


Array6 = np.ndarray


def _stated_inertia(body: mujoco.MjsBody) -> np.ndarray:
    import mujoco

    full = np.asarray(body.fullinertia, dtype=float)
    if np.all(np.isfinite(full)) and np.any(full != 0):
        xx, yy, zz, xy, xz, yz = full
        return np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
    mat = np.empty(9)
    mujoco.mju_quat2Mat(mat, np.asarray(body.iquat, dtype=float))
    r = mat.reshape(3, 3)
    out: np.ndarray = r @ np.diag(np.asarray(body.inertia, dtype=float)) @ r.T
    return out


def box_inertia(mass: float, size: np.ndarray) -> np.ndarray:
    """Principal moments [kg m^2] of a uniform box of ``mass`` [kg] and sides ``size`` [m]."""
    a, b, c = (float(v) ** 2 for v in size)
    out: np.ndarray = mass / 12.0 * np.array([b + c, a + c, a + b])
    return out


def implausible(inertia: np.ndarray, reference: np.ndarray | None) -> str:
    """Why ``inertia`` (3x3) is implausible (empty when it is plausible)."""
    ev = np.sort(np.linalg.eigvalsh(0.5 * (inertia + inertia.T)))
    if ev[0] <= 0:
        return "not positive definite"
    if ev[0] + ev[1] < ev[2] * (1 - 1e-9):
        return "fails the triangle inequality"
    if reference is not None:
        ratio = float(np.trace(inertia) / np.sum(reference))
        if not 1 / INERTIA_FACTOR <= ratio <= INERTIA_FACTOR:
            return f"{ratio:.3g} times the geometric estimate {np.sum(reference) / 2:.2g}"
    return ""


def fix_inertias(spec: mujoco.MjSpec, source: str) -> list[str]:
    """Replace implausible inertias and size missing-mesh boxes (module docstring)."""
    model = _geometry_model(spec, source)
    boxes = body_boxes(model)
    all_boxes = body_boxes(model, collision_only=False)
    notes = []
    for body in spec.bodies:
        if body.name == "world":
            continue
        bid = model.body(body.name).id
        box = boxes.get(bid, all_boxes.get(bid))
        _size_missing(body, box)
        if not body.explicitinertial or body.mass <= 0:
            continue
        size = box[1] - box[0] if box is not None else np.full(3, 2 * MISSING_MESH_HALF)
        reference = box_inertia(body.mass, size)
        why = implausible(_stated_inertia(body), reference if box is not None else None)
        if why:
            body.fullinertia = [*reference, 0.0, 0.0, 0.0]
            body.iquat = [1.0, 0.0, 0.0, 0.0]
            notes.append(f"link {body.name}: inertia {why} for {body.mass:.3g} kg and "
                         f"{size[0]:.3f} x {size[1]:.3f} x {size[2]:.3f} m; replaced by "
                         "that of a uniform box of its collision geometry")
    return notes


def _size_missing(body: mujoco.MjsBody, box: np.ndarray | None) -> None:
    for geom in body.geoms:
        if geom.info == "missing-mesh" and box is not None:
            geom.pos = list(0.5 * (box[0] + box[1]))
            geom.quat = [1.0, 0.0, 0.0, 0.0]
            geom.size = list(np.maximum(0.5 * (box[1] - box[0]), 1e-4))
