r"""3-D rigid multibody dynamics: bodies, joints, drivers, force elements, HHT-alpha, reactions,
linearisation, and the 6-6 Stewart platform with its kinematics.

The package takes plain physical parameters (frozen dataclasses, SI units), does no file I/O and
knows nothing of case files; the case schema (``model: {type: multibody}`` and ``{type: stewart}``,
:mod:`mechsim.case.multibody`, built by :mod:`mechsim.models.multibody`) and the pipeline are
built on the API below. Two Systems (:mod:`mechsim.models.system`) make its models analysable
like any other: :class:`~.protocol.MultibodyDAE` (the DAE with named states, inputs and outputs,
``integrate`` by HHT or the reference path, ``linearize`` into a SecondOrderModel, named
signals) and :class:`~.drives.DrivenStewart` (the platform with a drive train and cascade
controller in every leg, coupled at every HHT step; see that module for the coupling and its
error).

Building a system
-----------------
Geometry is given in **global coordinates at the initial configuration** (t = 0); ``"ground"``
is the fixed frame::

    from mechsim.multibody import Body, Revolute, MultibodySystem
    system = MultibodySystem(
        bodies=[Body("link1", mass=1.0, inertia=[1, 1, 1], position=[0.5, 0, 0]),
                Body("link2", mass=1.0, inertia=[1, 1, 1], position=[1.5, 0, 0])],
        joints=[Revolute("shoulder", "ground", "link1", point=[0, 0, 0], axis=[0, 0, 1]),
                Revolute("elbow", "link1", "link2", point=[1, 0, 0], axis=[0, 0, 1])],
        gravity=[0, -10, 0])                      # default (0, 0, -9.81)
    model = system.assemble()                      # checks, consistent initial state

* :class:`Body`: mass, inertia about the centre of mass in the body frame (3 principal values or
  3x3), position, orientation (fixed-axis X-Y-Z angles, ``A = Rz(rz) Ry(ry) Rx(rx)``), initial
  velocity and angular velocity (global).
* Joints (:mod:`.elements`, Haug's constraint catalogue): :class:`Spherical`, :class:`Universal`
  (``axis1`` in body 1, ``axis2`` in body 2), :class:`Revolute`, :class:`Prismatic` (the seed's
  5 equations), :class:`Cylindrical`, :class:`Fixed`; ``point`` and ``axis`` global at t = 0.
  Joint coordinates are zero at t = 0: translation along the axis (prismatic, cylindrical),
  rotation of body 2 relative to body 1 about the axis (revolute, cylindrical).
* :class:`Driver`\ ``(joint, motion)``: the joint coordinate follows ``motion`` -- anything with
  ``.sample(t) -> (value, rate, acceleration)`` (the trajectories of
  :mod:`mechsim.models.trajectory`) or a callable of t returning the triple.
* Force elements: :class:`SpringDamper` (point to point), :class:`Bushing` (6 components),
  :class:`AppliedForce` / :class:`AppliedTorque` (constant or a callable of t),
  :class:`JointForce` along a joint coordinate (constant, callable, a spring-damper towards a
  moving reference, or ``external=True``: an input the caller sets between steps).

:meth:`MultibodySystem.assemble` raises :class:`~mechsim.errors.ModelError` naming the joints or
drivers when the initial configuration violates a constraint by more than
``Tolerances.assembly``, or when the constraints are redundant (rank report: rank, equations,
the joints involved). It projects positions, velocities (kinetic-energy metric) and
accelerations onto the constraints; ``model.initial`` is the consistent state.

Formulation: per body the centre of mass and Euler parameters (7 coordinates, ``p.p = 1`` as a
constraint), ``M(q) qdd + Phi_q^T lambda = Q``, ``Phi(q, t) = 0`` (index 3).

Simulating, in pieces, with inputs held
---------------------------------------
:class:`HHT` integrates with HHT-alpha (Negrut, Rampalli, Ottarsson, Sajdak 2007; alpha in
[-1/3, 0]; Newton on accelerations and multipliers; scaled iteration matrix; second order) and
advances in pieces: the external inputs are held constant over each piece, so a sampled
controller couples as a zero-order hold::

    from mechsim.multibody import HHT, JointForce
    sim = HHT(model, step=1e-3, alpha=-0.1)
    for k in range(1, 1001):                         # a 1 kHz controller
        state = sim.state                           # State(t, q, v, a, lam)
        sim.set_input("leg1_actuator", controller(state))   # N along the joint axis
        sim.advance(k * 1e-3)
    result = sim.result()                           # MultibodyResult
    result["platform:z"], result.unit("leg1:force"), result.to_pandas()

:func:`simulate` is the one-call form. When an input changes the integrator restarts from the
index-1 accelerations (a jump of the forcing would otherwise leave an O(h) error).
:func:`reference_simulation` is the slow reference path (index 1 + Baumgarte, ``solve_ivp``)
that the tests hold HHT against.

Reactions
---------
``<joint>:Fx|Fy|Fz`` [N] and ``<joint>:Mx|My|Mz`` [N m] are the reaction of the joint's own
equations **on its second body** (``body2``), global frame, the moment about the joint point;
``<joint>:Fu|Fv|Fw|Mu|Mv|Mw`` the same in the joint frame fixed in the second body (axes
``f, g, a``); ``result.reaction(joint, "global" | "joint")`` as an array. They are
``-Phi_(r2, pi2)^T lambda`` over the joint's rows; since HHT solves the equations of motion at
every step, the reactions balance the bodies' inertia exactly at each output. ``<driver>:drive``
is the force (torque) of a driver on the second body along increasing coordinate. All signals:
:class:`MultibodyResult`.

Linearising
-----------
:func:`linearize` (about a configuration, or ``equilibrium=True`` about the static equilibrium
under gravity) returns a :class:`Linearisation` whose ``.model`` is a
:class:`mechsim.models.linear.SecondOrderModel` in minimal coordinates (coordinate
partitioning of the constraint Jacobian; dofs ``<body>:x|y|z|phix|phiy|phiz``), with the
geometric stiffness of the constraint forces; inputs are the external inputs, outputs
``<body>:x|y|z|rx|ry|rz``, ``<body>:vx|vy|vz|wx|wy|wz``, ``<joint>:q``. Modal analysis,
reduction and frequency analysis take it unchanged::

    from mechsim.analysis.modal import modal_analysis
    lin = linearize(model, equilibrium=True, independent=["platform:x", ..., "platform:phiz"])
    modal_analysis(lin.model).frequencies_hz

The Stewart platform
--------------------
:mod:`.stewart` builds the seed's platform (13 bodies; joints ``lower1..6`` base side,
``leg1..6`` prismatic, ``upper1..6`` platform side, the platform their second body):
``StewartPlatform.from_circles(base_radius=..., base_angles=..., platform_radius=...,
platform_angles=..., height=..., up="y", platform_mass=..., platform_inertia=..., lower=LegPart(...),
upper=LegPart(...), base_joint="spherical" | "universal", leg_stiffness=None, actuators=False)``
or ``StewartPlatform(StewartGeometry(base_points, platform_points), ...)``;
``platform.system(strokes)`` with six stroke motions or a :class:`~.stewart.PoseMotion` (inverse
kinematics); ``platform.signals(result)`` adds ``leg<i>:length`` and ``leg<i>:force`` (tension
positive). With ``actuators=True`` each leg has an external input ``leg<i>_actuator`` (N,
positive extending) for the drive trains. :mod:`.kinematics`: :func:`~.kinematics.inverse_kinematics`
(lengths, unit vectors, Jacobian, condition, singularity warning),
:func:`~.kinematics.forward_kinematics` (damped Newton), :func:`~.kinematics.all_forward_solutions`
(monodromy and parameter homotopy on Study parameters: Dietmaier's 40 real solutions).

The compiled core (:mod:`._kernel`) uses numba (``benchmarks/multibody.py``: the seed's platform,
10 s at 1 ms with every reaction recorded, at about a fifth of Exudyn's time).

References: E. J. Haug, *Computer-Aided Kinematics and Dynamics of Mechanical Systems*, 1989;
D. Negrut et al., J. Comput. Nonlinear Dynam. 2(1):73-85, 2007; M. Arnold & O. Bruels,
Multibody Syst. Dyn. 18:185-202, 2007; A. El-Badawy & K. Youssef, ECCOMAS Multibody Dynamics
2013 (seed 002); C. Wampler, Mech. Mach. Theory 31(3), 1996.
"""

from .elements import (
    GROUND, AppliedForce, AppliedTorque, Body, Bushing, Cylindrical, Driver, Fixed, JointForce, Prismatic, Revolute,
    Spherical, SpringDamper, Tolerances, Universal,
)
from .hht import HHT, simulate
from .linearize import Linearisation, linearize, static_equilibrium
from .reference import reference_simulation
from .results import MultibodyResult, Signal
from .system import Model, MultibodySystem, State

__all__ = [
    "GROUND", "AppliedForce", "AppliedTorque", "Body", "Bushing", "Cylindrical", "Driver", "Fixed", "JointForce",
    "Prismatic", "Revolute", "Spherical", "SpringDamper", "Tolerances", "Universal", "HHT", "simulate",
    "Linearisation", "linearize", "static_equilibrium", "reference_simulation", "MultibodyResult", "Signal", "Model",
    "MultibodySystem", "State",
]
