"""Kinematics of a case's Stewart platform: inverse at a pose, forward from the initial pose, and
every real forward solution (:mod:`mechsim.multibody.kinematics`).

Given a pose, the *inverse* part is that pose's leg lengths and the condition number of its leg
Jacobian; the *forward* part finds, by damped Newton from the platform's initial pose, the pose
with those lengths (a round trip when it lands on the given pose). Given leg lengths, forward is
the same Newton search and inverse describes the pose it found. ``all_solutions`` adds every
real pose of the lengths (a general 6-6 platform has 40 complex ones); an incomplete search is
said in ``notes``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import AnalysisError


@dataclass(frozen=True, eq=False)
class KinematicsResult:
    """Inverse and forward kinematics of one pose or one set of leg lengths.

    Attributes
    ----------
    inverse : InverseKinematics
        At the given pose, or at the pose forward kinematics found.
    forward : ForwardKinematics
        Damped Newton from the initial pose to the leg lengths.
    solutions : ForwardSolutions or None
        Every real pose of the leg lengths (None unless asked for).
    given : str
        ``"pose"`` or ``"lengths"``.
    lengths : ndarray
        The leg lengths solved for [m].
    notes : tuple of str
    base_points, platform_points : ndarray or None
        The platform's geometry: six base joint points (global) and six platform joint points
        (platform frame) [m], for :meth:`joint_points`.
    """

    inverse: object
    forward: object
    solutions: object
    given: str
    lengths: np.ndarray
    notes: tuple[str, ...] = field(default=())
    base_points: np.ndarray | None = None
    platform_points: np.ndarray | None = None

    def joint_points(self, pose) -> tuple[np.ndarray, np.ndarray]:
        """(base joint points, platform joint points), both 6x3 global [m], of a pose found here
        (``self.forward`` or one of ``self.solutions.solutions``: ``position`` and ``rotation``)."""
        if self.base_points is None or self.platform_points is None:
            raise AnalysisError("kinematics: this result carries no platform geometry")
        return self.base_points, np.asarray(pose.position) + self.platform_points @ np.asarray(pose.rotation).T

    def document(self, case_name: str) -> dict:
        """The document ``mechsim kinematics --json`` prints."""
        doc = {"case": case_name,
               "inverse": {"lengths": self.inverse.lengths.tolist(), "jacobian_condition": float(self.inverse.condition)},
               "forward": {"position": self.forward.position.tolist(), "orientation": self.forward.orientation.tolist(),
                           "iterations": int(self.forward.iterations), "residual": float(self.forward.residual),
                           "converged": bool(self.forward.converged)}}
        if self.solutions is not None:
            doc["solutions"] = [{"position": s.position.tolist(), "orientation": s.orientation.tolist(),
                                 "residual": float(s.residual)} for s in self.solutions.solutions]
        return doc

    def to_dict(self) -> dict:
        out = self.document("")
        out.pop("case")
        out["given"] = self.given
        out["lengths"] = self.lengths.tolist()
        out["inverse"]["singular"] = bool(self.inverse.singular)
        if self.solutions is not None:
            out["search"] = {"complex_solutions": self.solutions.complex_solutions, "complete": self.solutions.complete,
                             "loops": self.solutions.loops, "failed_paths": self.solutions.failed_paths,
                             "wall_time_s": self.solutions.wall_time_s}
        out["notes"] = list(self.notes)
        return out

    def to_pandas(self):
        """One row per real forward solution (or the Newton solution alone)."""
        import pandas as pd

        poses = self.solutions.solutions if self.solutions is not None else (self.forward,)
        rows = [{"solution": k + 1, **{f"{a} [m]": s.position[i] for i, a in enumerate("xyz")},
                 **{f"r{a} [rad]": s.orientation[i] for i, a in enumerate("xyz")}, "residual [m]": s.residual}
                for k, s in enumerate(poses)]
        return pd.DataFrame(rows).set_index("solution")


def stewart_kinematics(platform, *, position=None, orientation=None, lengths=None, all_solutions: bool = False,
                       seed: int = 0) -> KinematicsResult:
    """Kinematics of ``platform`` (:class:`~mechsim.multibody.stewart.StewartPlatform`) at a pose
    (``position`` [m], ``orientation`` fixed-axis XYZ [rad], default the initial one) or at leg
    ``lengths`` [m]; see the module docstring."""
    from ..multibody.kinematics import all_forward_solutions, forward_kinematics, inverse_kinematics

    geometry = platform.geometry
    notes = []
    if (position is None) == (lengths is None):
        raise AnalysisError("kinematics: give a pose (position, orientation) or six leg lengths, one of them")
    if position is not None:
        angles = platform.orientation if orientation is None else orientation
        inverse = inverse_kinematics(geometry, position, angles)
        target = inverse.lengths
        given = "pose"
    else:
        target = np.asarray(lengths, dtype=float).reshape(-1)
        if target.shape != (6,) or np.any(target <= 0):
            raise AnalysisError(f"kinematics: six positive leg lengths are needed, got {target.tolist()}")
        given = "lengths"
    forward = forward_kinematics(geometry, target, platform.position, platform.orientation, tolerance=1e-12)
    if not forward.converged:
        notes.append(f"damped Newton from the initial pose did not reach the leg lengths (residual {forward.residual:.3g} m "
                     f"after {forward.iterations} iterations): the lengths may be out of reach from there")
    if given == "lengths":
        inverse = inverse_kinematics(geometry, forward.position, forward.rotation)
    solutions = None
    if all_solutions:
        solutions = all_forward_solutions(geometry, target, seed=seed)
        notes += list(solutions.notes)
        if not solutions.complete:
            notes.append(f"only {len(solutions.solutions)} real solutions are certain: the search found "
                         f"{solutions.complex_solutions} of the complex solutions")
    if inverse.singular:
        notes.append(f"the pose is near a singularity (leg Jacobian condition number {inverse.condition:.3g})")
    return KinematicsResult(inverse, forward, solutions, given, target, tuple(notes),
                            base_points=np.array(geometry.base, dtype=float), platform_points=np.array(geometry.platform, dtype=float))


__all__ = ["KinematicsResult", "stewart_kinematics"]
