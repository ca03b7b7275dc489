"""Named, unit-bearing signals of a multibody simulation (built from a state history)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import _kernel as K
from .elements import Cylindrical, Prismatic, Revolute
from .rotation import matrix_from_parameters


@dataclass(frozen=True, eq=False)
class Signal:
    name: str
    unit: str
    values: np.ndarray
    description: str = ""


@dataclass(frozen=True, eq=False)
class MultibodyResult:
    """A simulation of a multibody model: time vector, named signals, the state history.

    ``result["platform:x"]`` is an array; ``result.signals[name]`` keeps unit and description;
    ``to_pandas()`` gives one column ``"name [unit]"`` per signal.

    Signals (``<body>``, ``<joint>`` ... are the items' names):

    * ``<body>:x|y|z`` [m], ``<body>:vx|vy|vz`` [m/s], ``<body>:ax|ay|az`` [m/s^2]: centre of
      mass, global frame.
    * ``<body>:rx|ry|rz`` [rad]: fixed-axis X-Y-Z angles of the body frame (``A = Rz Ry Rx``),
      unwrapped in time (``rx``, ``rz`` continuous; ``ry`` in [-pi/2, pi/2]).
    * ``<body>:wx|wy|wz`` [rad/s], ``<body>:dwx|dwy|dwz`` [rad/s^2]: angular velocity and
      acceleration, global frame.
    * ``<joint>:Fx|Fy|Fz`` [N], ``<joint>:Mx|My|Mz`` [N m]: reaction of the joint (its own
      equations; a driver's force is separate) **on the joint's second body**, global frame; the
      moment is about the joint point on that body. ``<joint>:Fu|Fv|Fw|Mu|Mv|Mw``: the same in
      the joint frame fixed in the second body (``u, v, w`` = ``f, g, a``).
    * ``<joint>:q`` [m or rad]: the joint coordinate of revolute (angle) and prismatic
      (translation) joints, translation of cylindrical joints (``<joint>:angle`` their angle).
    * ``<driver>:drive`` [N or N m]: force (torque) the driver exerts along its coordinate on
      the joint's second body, positive in the direction of increasing coordinate.
    * ``<spring>:force`` [N] (tension), ``<spring>:length`` [m]; ``<joint force>:force``.

    Attributes
    ----------
    time : ndarray
        [s], the initial instant and every step.
    q, v, a, lam : ndarray
        The raw state history (see :class:`mechsim.multibody.system.State`).
    stats : dict
        ``steps``, ``corrections`` (Newton), ``refactorisations``, ``max_constraint_residual``
        (largest ``|Phi|`` of any accepted step, m or 1), ``wall_time_s``, ``integration_time_s``.
    """

    name: str
    time: np.ndarray
    signals: dict[str, Signal]
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    lam: np.ndarray
    method: str
    stats: dict = field(default_factory=dict)
    reactions_global: dict = field(default_factory=dict)
    reactions_joint: dict = field(default_factory=dict)

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.signals[name].values
        except KeyError:
            raise KeyError(f"no signal {name!r}; signals: {', '.join(self.signals)}") from None

    def __contains__(self, name: str) -> bool:
        return name in self.signals

    def unit(self, name: str) -> str:
        return self.signals[name].unit

    def reaction(self, joint: str, frame: str = "global") -> np.ndarray:
        """``(len(time), 6)``: force and moment of ``joint`` on its second body, in the
        ``"global"`` frame or the ``"joint"`` frame (fixed in the second body)."""
        table = {"global": self.reactions_global, "joint": self.reactions_joint}.get(frame)
        if table is None:
            raise ValueError(f"frame must be 'global' or 'joint', got {frame!r}")
        return table[joint]

    @property
    def real_time_factor(self) -> float:
        wall = self.stats.get("wall_time_s", 0.0)
        return (self.time[-1] - self.time[0]) / wall if wall > 0 else math.inf

    def to_pandas(self):
        from ..analysis.simulate import signals_frame

        return signals_frame(self.time, self.signals.values())

    def to_dict(self) -> dict:
        return {
            "name": self.name,
            "method": self.method,
            "signals": [{"name": s.name, "unit": s.unit, "description": s.description} for s in self.signals.values()],
            "stats": dict(self.stats),
            "final": {s.name: float(s.values[-1]) for s in self.signals.values() if s.values.size},
        }


def angular_velocities(p: np.ndarray, pdot: np.ndarray) -> np.ndarray:
    """``omega = 2 E(p/|p|) pdot / |p|`` (global) for arrays ``(..., 4)``."""
    norm = np.linalg.norm(p, axis=-1, keepdims=True)
    e = p / norm
    e0, e1, e2, e3 = np.moveaxis(e, -1, 0)
    d0, d1, d2, d3 = np.moveaxis(pdot / norm, -1, 0)
    wx = -e1 * d0 + e0 * d1 - e3 * d2 + e2 * d3
    wy = -e2 * d0 + e3 * d1 + e0 * d2 - e1 * d3
    wz = -e3 * d0 - e2 * d1 + e1 * d2 + e0 * d3
    return 2.0 * np.stack([wx, wy, wz], axis=-1)


def build_result(model, name: str, method: str, times, hq, hv, ha, hl, hjf, sigs, u_hist, stats) -> MultibodyResult:
    """Signals of a state history (``hq[k]`` at ``times[k]``; ``sigs[k]`` the sampled signals,
    ``u_hist[k]`` the external inputs held over the step ending at ``times[k]``)."""
    T = model.tables
    nb = model.nb
    count = times.size
    signals: dict[str, Signal] = {}

    def add(name, unit, values, description):
        signals[name] = Signal(name, unit, values, description)

    joints = model.system.joints
    nj = len(joints)
    body_out = np.empty((nb, 18, count))
    joint_out = np.empty((nj, 12, count))
    coord_out = np.empty((T.ck.shape[0], count))
    K.outputs(T, model.work, hq, hv, ha, sigs, model._inputs(None), hl,
              np.array([model.joint_primitives[j.name] for j in joints], dtype=np.int64).reshape(nj, 2),
              np.array([model._index(j.body2) for j in joints], dtype=np.int64),
              np.array([model._local_point(j.body2, j.point) for j in joints]).reshape(nj, 3),
              np.array([model._local_frame(j.body2, j.frame()) for j in joints]).reshape(nj, 3, 3),
              body_out, joint_out, coord_out)
    for b, body in enumerate(model.body_names):
        out = body_out[b]
        for c, axis in enumerate("xyz"):
            add(f"{body}:{axis}", "m", out[c], f"{axis} of the centre of mass of {body}, global")
        for c, axis in enumerate("xyz"):
            add(f"{body}:v{axis}", "m/s", out[3 + c], f"velocity {axis} of the centre of mass of {body}, global")
        for c, axis in enumerate("xyz"):
            values = out[6 + c] if c == 1 else np.unwrap(out[6 + c])
            add(f"{body}:r{axis}", "rad", values,
                f"fixed-axis X-Y-Z angle {axis} of {body} (A = Rz(rz) Ry(ry) Rx(rx); unwrapped in time)")
        for c, axis in enumerate("xyz"):
            add(f"{body}:a{axis}", "m/s^2", out[9 + c], f"acceleration {axis} of the centre of mass of {body}, global")
        for c, axis in enumerate("xyz"):
            add(f"{body}:w{axis}", "rad/s", out[12 + c], f"angular velocity {axis} of {body}, global")
        for c, axis in enumerate("xyz"):
            add(f"{body}:dw{axis}", "rad/s^2", out[15 + c], f"angular acceleration {axis} of {body}, global")
    reactions_global, reactions_joint = {}, {}
    for J, joint in enumerate(joints):
        out = joint_out[J]
        reactions_global[joint.name] = out[0:6].T
        reactions_joint[joint.name] = out[6:12].T
        on = f"on {joint.body2} from {joint.body1}"
        for c, axis in enumerate("xyz"):
            add(f"{joint.name}:F{axis}", "N", out[c], f"reaction force {axis} of joint {joint.name} {on}, global")
        for c, axis in enumerate("xyz"):
            add(f"{joint.name}:M{axis}", "N*m", out[3 + c],
                f"reaction moment {axis} of joint {joint.name} {on}, about the joint point, global")
        for c, axis in enumerate("uvw"):
            add(f"{joint.name}:F{axis}", "N", out[6 + c], f"reaction force of joint {joint.name} {on}, joint frame axis {axis}")
        for c, axis in enumerate("uvw"):
            add(f"{joint.name}:M{axis}", "N*m", out[9 + c], f"reaction moment of joint {joint.name} {on}, joint frame axis {axis}")
        if isinstance(joint, (Prismatic, Cylindrical)):
            c = model.coordinate_index[(joint.name, "translation")]
            add(f"{joint.name}:q", "m", coord_out[c], f"translation of {joint.body2} relative to {joint.body1} along the axis of {joint.name}")
        if isinstance(joint, (Revolute, Cylindrical)):
            c = model.coordinate_index[(joint.name, "rotation")]
            label = "q" if isinstance(joint, Revolute) else "angle"
            add(f"{joint.name}:{label}", "rad", np.unwrap(coord_out[c]),
                f"rotation of {joint.body2} relative to {joint.body1} about the axis of {joint.name} (unwrapped)")
    for driver in model.system.drivers:
        row = model.driver_rows[driver.name][0]
        _, coordinate = model.driver_coordinate[driver.name]
        unit = "N" if coordinate == "translation" else "N*m"
        add(f"{driver.name}:drive", unit, -np.ascontiguousarray(hl[:, row]),
            f"{'force' if unit == 'N' else 'torque'} of the driver of joint {driver.joint} on its second body, "
            "positive towards increasing coordinate")
    # spring-dampers: tension and length from the positions
    rot = None
    for force in model.system.forces:
        if force.name in model.spring_index:
            if rot is None:
                rot = matrix_from_parameters(hq.reshape(count, nb, 7)[:, :, 3:])
            k = model.spring_index[force.name]
            pts, vel = [], []
            for side in range(2):
                b = int(T.tb[k, side])
                if b == nb:
                    pts.append(np.broadcast_to(T.tp[k, side], (count, 3)))
                    vel.append(np.zeros((count, 3)))
                else:
                    arm = rot[:, b] @ T.tp[k, side]
                    pts.append(body_out[b, 0:3].T + arm)
                    vel.append(body_out[b, 3:6].T + np.cross(body_out[b, 12:15].T, arm))
            d = pts[1] - pts[0]
            length = np.linalg.norm(d, axis=1)
            ldot = np.einsum("ki,ki->k", d, vel[1] - vel[0]) / length
            kk, cc, l0, f0 = T.tpar[k]
            add(f"{force.name}:length", "m", length, f"length of spring-damper {force.name}")
            add(f"{force.name}:force", "N", kk * (length - l0) + cc * ldot + f0, f"tension of spring-damper {force.name}")
        elif force.name in model.jforce_index:
            add(f"{force.name}:force", "N" if (force.coordinate or model.joints[force.joint].coordinates[0]) == "translation" else "N*m",
                np.ascontiguousarray(hjf[:, model.jforce_index[force.name]]),
                f"force of {force.name} along the coordinate of joint {force.joint}, on its second body")
    for i, name in enumerate(model.input_names):
        force = next(f for f in model.system.forces if f.name == name)
        unit = "N" if (force.coordinate or model.joints[force.joint].coordinates[0]) == "translation" else "N*m"
        add(f"{name}:input", unit, np.ascontiguousarray(u_hist[:, i]), f"external input {name} (held over each step)")
    return MultibodyResult(name=name, time=np.asarray(times, dtype=float), signals=signals, q=hq, v=hv, a=ha, lam=hl,
                           method=method, stats=dict(stats), reactions_global=reactions_global,
                           reactions_joint=reactions_joint)
