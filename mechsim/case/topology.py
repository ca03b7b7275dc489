"""Topology of a lumped drive train, checked at the case boundary with YAML key paths.

Names and references (bodies, grounds, inputs, outputs), rigid transmissions merged into degrees
of freedom (``p_driven = factor * p_driver``, chains collapsed: ``p = T q``), and connectivity
(nothing left floating unconnected). Problems are ``(key path, sentence)`` pairs; the case loader
attaches file lines to them. The model builder (:func:`mechsim.models.drivetrain.build_lumped`)
takes the resolved :class:`Topology`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .schema import GROUND, CouplingSpec, LumpedModelSpec

Issue = tuple[str, str]

# Largest (smallest) kinematic factor of a chain of rigid transmissions: the reflected inertia
# m * factor**2 and a coupling's k * factor**2 then stay finite doubles for any body and
# coupling values the schema admits (magnitudes up to 1e60, mechsim.case.fields).
MAX_FACTOR = 1e100
MIN_FACTOR = 1e-100


@dataclass(frozen=True)
class Topology:
    """How bodies map onto degrees of freedom after rigid transmissions are merged."""

    body_names: tuple[str, ...]
    body_kinds: dict[str, str]
    dof_of_body: dict[str, int]
    factor_of_body: dict[str, float]
    dof_names: tuple[str, ...]
    dof_kinds: tuple[str, ...]
    members: tuple[tuple[str, ...], ...]  # bodies of each degree of freedom, driver first

    @property
    def transform(self) -> np.ndarray:
        """``T`` with body coordinates ``p = T q``."""
        t = np.zeros((len(self.body_names), len(self.dof_names)))
        for i, body in enumerate(self.body_names):
            t[i, self.dof_of_body[body]] = self.factor_of_body[body]
        return t

    def body_vector(self, body: str) -> np.ndarray:
        """Row of ``T`` for one body: ``p_body = row @ q``."""
        row = np.zeros(len(self.dof_names))
        if body != GROUND:
            row[self.dof_of_body[body]] = self.factor_of_body[body]
        return row


def coupling_kind(coupling: CouplingSpec, body_kinds: dict[str, str]) -> str:
    """Kind of a coupling's elongation: explicit, else that of its second body (first if ground)."""
    if coupling.kind is not None:
        return coupling.kind
    a, b = coupling.between
    side = b if b != GROUND else a
    return body_kinds.get(side, "linear")


def transmission_factor(kind_driver: str, kind_driven: str, t) -> tuple[float | None, str | None]:
    """Kinematic factor of a rigid transmission, or an error sentence."""
    mixed = kind_driver != kind_driven
    if t.gear_ratio is not None:
        if kind_driver != "torsional" or kind_driven != "torsional":
            return None, "gear_ratio joins two rotating bodies (inertia); use radius, pitch or factor otherwise"
        if t.gear_ratio == 0:
            return None, "gear_ratio must not be zero"
        return 1.0 / t.gear_ratio, None
    if t.radius is not None or t.pitch is not None:
        key = "radius" if t.radius is not None else "pitch"
        if not mixed:
            return None, f"{key} joins a rotating and a translating body; these two are both {kind_driver}"
        lever = t.radius if t.radius is not None else t.pitch / (2 * math.pi)
        return (lever if kind_driver == "torsional" else 1.0 / lever), None
    if t.factor == 0:
        return None, "factor must not be zero"
    return t.factor, None


def resolve_topology(spec: LumpedModelSpec, prefix: str = "model") -> tuple[Topology | None, list[Issue]]:
    """Check names and references and merge rigid transmissions into degrees of freedom."""
    issues: list[Issue] = []
    names: list[str] = []
    kinds: dict[str, str] = {}
    for i, body in enumerate(spec.bodies):
        path = f"{prefix}.bodies[{i}].name"
        if body.name == GROUND:
            issues.append((path, "'ground' is reserved for the fixed frame; choose another name"))
            continue
        if any(ch in body.name for ch in " :,[]\t"):
            issues.append((path, f"body name {body.name!r} must not contain spaces, ':', ',' or brackets"))
            continue
        if body.name in kinds:
            issues.append((path, f"body name {body.name!r} is used twice"))
            continue
        names.append(body.name)
        kinds[body.name] = "linear" if body.mass is not None else "torsional"
    if not spec.bodies:
        issues.append((f"{prefix}.bodies", "the model needs at least one body"))

    def known(body: str, path: str, allow_ground: bool = True) -> bool:
        if body == GROUND:
            if not allow_ground:
                issues.append((path, "'ground' cannot be used here"))
            return allow_ground
        if body not in kinds:
            hint = _did_you_mean(body, names)
            issues.append((path, f"unknown body {body!r}{hint}"))
            return False
        return True

    driver_of: dict[str, tuple[str, float]] = {}
    for i, t in enumerate(spec.transmissions):
        path = f"{prefix}.transmissions[{i}]"
        ok = known(t.driver, f"{path}.driver", allow_ground=False) & known(t.driven, f"{path}.driven", allow_ground=False)
        if not ok:
            continue
        if t.driver == t.driven:
            issues.append((f"{path}.driven", "a body cannot drive itself"))
            continue
        if t.driven in driver_of:
            issues.append((f"{path}.driven", f"body {t.driven!r} is already driven by {driver_of[t.driven][0]!r}; a body has one driver"))
            continue
        factor, problem = transmission_factor(kinds[t.driver], kinds[t.driven], t)
        if problem:
            key = next(k for k in ("gear_ratio", "radius", "pitch", "factor") if getattr(t, k) is not None)
            issues.append((f"{path}.{key}", problem))
            continue
        driver_of[t.driven] = (t.driver, factor, i)

    root_of: dict[str, str] = {}
    factor_of: dict[str, float] = {}
    for body in names:
        chain, factor, current = [body], 1.0, body
        while current in driver_of:
            current, step, index = driver_of[current]
            factor *= step
            if current in chain:
                issues.append((f"{prefix}.transmissions", f"rigid transmissions form a loop through {' -> '.join(chain + [current])}"))
                break
            chain.append(current)
            if not MIN_FACTOR <= abs(factor) <= MAX_FACTOR:
                # the reflected inertia is factor**2 times the body's: it must stay a finite double
                issues.append((f"{prefix}.transmissions[{index}]", f"the rigid transmissions from {current!r} to {body!r} "
                               f"multiply to a kinematic factor of {factor:.3g}, beyond {MAX_FACTOR:g} (or below "
                               f"{MIN_FACTOR:g}): the reflected inertia would overflow; check the ratios and units"))
                break
        root_of[body], factor_of[body] = current, factor

    for i, c in enumerate(spec.couplings):
        path = f"{prefix}.couplings[{i}].between"
        a, b = c.between
        if known(a, f"{path}[0]") & known(b, f"{path}[1]"):
            if a == b:
                issues.append((path, "a coupling needs two different ends"))
            elif a == GROUND and b == GROUND:
                issues.append((path, "a coupling between ground and ground does nothing"))
        if c.stiffness == 0 and c.damping == 0:
            issues.append((f"{prefix}.couplings[{i}]", "coupling has neither stiffness nor damping"))
        if c.backlash > 0 and c.stiffness == 0:
            issues.append((f"{prefix}.couplings[{i}].backlash", "backlash needs a contact stiffness on the coupling"))
    for i, f in enumerate(spec.friction):
        path = f"{prefix}.friction[{i}]"
        if f.body is not None:
            known(f.body, f"{path}.body", allow_ground=False)
        else:
            a, b = f.between
            if known(a, f"{path}.between[0]") & known(b, f"{path}.between[1]") and a == b:
                issues.append((f"{path}.between", "friction between a body and itself does nothing"))
        if f.viscous == 0 and f.coulomb == 0 and not f.static:
            issues.append((path, "friction entry has neither viscous nor coulomb friction"))
        if f.static is not None and f.static < f.coulomb:
            issues.append((f"{path}.static", f"static friction ({f.static:g}) must be at least the coulomb friction ({f.coulomb:g})"))
    for i, d in enumerate(spec.dampers):
        path = f"{prefix}.dampers[{i}]"
        if d.body is not None:
            known(d.body, f"{path}.body", allow_ground=False)
        else:
            a, b = d.between
            if known(a, f"{path}.between[0]") & known(b, f"{path}.between[1]") and a == b:
                issues.append((f"{path}.between", "a damper between a body and itself does nothing"))
    for i, stop in enumerate(spec.end_stops):
        path = f"{prefix}.end_stops[{i}]"
        known(stop.body, f"{path}.body", allow_ground=False)
        if stop.min is None and stop.max is None:
            issues.append((path, "an end stop needs min, max or both"))
        elif stop.min is not None and stop.max is not None and stop.min >= stop.max:
            issues.append((f"{path}.max", f"max ({stop.max:g}) must be greater than min ({stop.min:g})"))
    seen_inputs: set[str] = set()
    for i, u in enumerate(spec.inputs):
        path = f"{prefix}.inputs[{i}]"
        if u.name in seen_inputs:
            issues.append((f"{path}.name", f"input name {u.name!r} is used twice"))
        seen_inputs.add(u.name)
        if u.force_on is not None or u.torque_on is not None:
            key = "force_on" if u.force_on is not None else "torque_on"
            body = u.force_on or u.torque_on
            if known(body, f"{path}.{key}", allow_ground=False):
                want = "linear" if key == "force_on" else "torsional"
                if kinds[body] != want:
                    other = "torque_on" if key == "force_on" else "force_on"
                    issues.append((f"{path}.{key}", f"body {body!r} is {'rotating' if want == 'linear' else 'translating'}; use {other}"))
        else:
            key = "force_between" if u.force_between is not None else "torque_between"
            a, b = getattr(u, key)
            if known(a, f"{path}.{key}[0]") & known(b, f"{path}.{key}[1]") and a == b:
                issues.append((f"{path}.{key}", "an actuator needs two different ends"))
    seen_outputs: set[str] = set()
    for i, y in enumerate(spec.outputs):
        path = f"{prefix}.outputs[{i}]"
        if y.name in seen_outputs:
            issues.append((f"{path}.name", f"output name {y.name!r} is used twice"))
        seen_outputs.add(y.name)
        key = next(k for k in ("position_of", "velocity_of", "acceleration_of") if getattr(y, k) is not None)
        known(getattr(y, key), f"{path}.{key}", allow_ground=False)
    if issues:
        return None, issues

    roots = [b for b in names if root_of[b] == b]
    dof_index = {root: i for i, root in enumerate(roots)}
    grouped: dict[str, list[str]] = {root: [] for root in roots}
    for b in names:  # one pass (a comprehension per root was quadratic: 20,000 bodies took 20 s)
        grouped[root_of[b]].append(b)
    members = tuple(tuple(grouped[root]) for root in roots)
    topology = Topology(
        body_names=tuple(names),
        body_kinds=kinds,
        dof_of_body={b: dof_index[root_of[b]] for b in names},
        factor_of_body=factor_of,
        dof_names=tuple(roots),
        dof_kinds=tuple(kinds[r] for r in roots),
        members=members,
    )
    issues.extend(_connectivity(spec, topology, prefix))
    return (topology if not issues else None), issues


def _did_you_mean(name: str, names: list[str]) -> str:
    import difflib

    close = difflib.get_close_matches(name, names, n=1)
    return f" (did you mean {close[0]!r}?)" if close else f" (bodies: {', '.join(names)})"


class _Components:
    def __init__(self, n: int):
        self.parent = list(range(n))

    def find(self, i: int) -> int:
        while self.parent[i] != i:
            self.parent[i] = self.parent[self.parent[i]]
            i = self.parent[i]
        return i

    def join(self, i: int, j: int) -> None:
        self.parent[self.find(i)] = self.find(j)


def _ends(between: tuple[str, str], topology: Topology) -> list[int]:
    ground = len(topology.dof_names)
    return [ground if b == GROUND else topology.dof_of_body[b] for b in between]


def _connectivity(spec: LumpedModelSpec, topology: Topology, prefix: str) -> list[Issue]:
    """Bodies connected to nothing, and sub-systems that nothing holds, drives or joins."""
    n = len(topology.dof_names)
    ground = n
    joined = _Components(n + 1)
    touched = [False] * n
    driven = [False] * n

    def link(ends: list[int]) -> None:
        for e in ends:
            if e != ground:
                touched[e] = True
        joined.join(ends[0], ends[1])

    for c in spec.couplings:
        link(_ends(c.between, topology))
    for f in spec.friction:
        link(_ends((f.body, GROUND) if f.body is not None else f.between, topology))
    for d in spec.dampers:
        link(_ends((d.body, GROUND) if d.body is not None else d.between, topology))
    for stop in spec.end_stops:
        link(_ends((stop.body, GROUND), topology))
    for u in spec.inputs:
        pair = u.force_between or u.torque_between
        if pair is not None:
            link(_ends(pair, topology))
            for e in _ends(pair, topology):
                if e != ground:
                    driven[e] = True
        else:
            dof = topology.dof_of_body[u.force_on or u.torque_on]
            touched[dof] = driven[dof] = True
    for members in topology.members:
        if len(members) > 1:
            touched[topology.dof_of_body[members[0]]] = True

    issues: list[Issue] = []
    for dof, used in enumerate(touched):
        if not used:
            body = topology.dof_names[dof]
            index = next(i for i, b in enumerate(spec.bodies) if b.name == body)
            issues.append((f"{prefix}.bodies[{index}]", f"body {body!r} is connected to nothing (no coupling, friction, transmission or input)"))
    if issues:
        return issues
    groups: dict[int, list[int]] = {}
    for dof in range(n):
        groups.setdefault(joined.find(dof), []).append(dof)
    if len(groups) > 1:
        for root, dofs in groups.items():
            if root == joined.find(ground) or any(driven[d] for d in dofs):
                continue
            bodies = [b for d in dofs for b in topology.members[d]]
            issues.append((
                f"{prefix}.couplings",
                f"bodies {', '.join(bodies)} form a sub-system joined neither to ground nor to the rest of "
                "the model and driven by no input; add the missing coupling",
            ))
    return issues


def count_floating(spec: LumpedModelSpec, topology: Topology) -> int:
    """Degrees of freedom left free by the stiffness graph: one per tree that no spring grounds."""
    n = len(topology.dof_names)
    springs = _Components(n + 1)
    for c in spec.couplings:
        if c.stiffness > 0:
            a, b = _ends(c.between, topology)
            ra, rb = c.ratio
            # an end that does not enter the elongation (ratio 0) is as good as ground
            springs.join(a if ra != 0 else n, b if rb != 0 else n)
    ground = springs.find(n)
    return len({springs.find(d) for d in range(n) if springs.find(d) != ground})
