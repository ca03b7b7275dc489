r"""Physical lumping (SICOMAT III.C, method 3): fewer bodies, each still a physical part.

Two simple rules, applied greedily from the stiffest to the softest while the frequency of the
detail being removed is above ``fmax``:

* **rigid joint** -- a coupling whose own frequency ``sqrt(k (1/m_a + 1/m_b))`` is above fmax is
  made rigid: the two bodies become one, named ``a+b``, with the masses added (rigidly joined
  masses add); their other couplings, friction and inputs now act on the merged body, and
  springs or dampers that end up in parallel between the same bodies add;
* **massless node** -- a light body held between exactly two springs, whose frequency
  ``sqrt((k1 + k2) / m)`` is above fmax, is dropped: the springs in series combine as
  ``1/k = 1/k1 + 1/k2`` (dampers likewise) and its mass goes to its neighbours in proportion
  of the springs, ``m k1/(k1 + k2)`` and ``m k2/(k1 + k2)``.

Or the user names the groups to merge. Only couplings between bodies of the same kind with unit
ratios are lumped (a ratio would make the merged coordinate a scaled one, which a case file
cannot name); others are left as they are. The result is a valid lumped case.
"""

from __future__ import annotations

import dataclasses
import math
import time


from ..case.schema import GROUND, BodySpec, CouplingSpec, LumpedModelSpec
from ..errors import AnalysisError


@dataclasses.dataclass
class _Model:
    """A mutable working copy: bodies {name: mass}, kinds, couplings as dicts."""

    masses: dict[str, float]
    kinds: dict[str, str]
    couplings: list[CouplingSpec]
    log: list[str]

    def lumpable(self, c: CouplingSpec) -> bool:
        a, b = c.between
        if c.backlash or c.stiffness <= 0 or tuple(c.ratio) != (1.0, 1.0):
            return False
        if GROUND in (a, b):
            return False
        return self.kinds[a] == self.kinds[b] and (c.kind is None or c.kind == self.kinds[a])

    def joint_frequency(self, c: CouplingSpec) -> float:
        a, b = c.between
        return math.sqrt(c.stiffness * (1 / self.masses[a] + 1 / self.masses[b])) / (2 * math.pi)

    def node_candidates(self):
        """Bodies held by exactly two unit-ratio springs and nothing else that carries force."""
        for body, mass in self.masses.items():
            attached = [c for c in self.couplings if body in c.between]
            if len(attached) != 2 or not all(c.stiffness > 0 and not c.backlash and tuple(c.ratio) == (1.0, 1.0) for c in attached):
                continue
            others = [c.between[0] if c.between[1] == body else c.between[1] for c in attached]
            if any(o != GROUND and self.kinds[o] != self.kinds[body] for o in others) or others[0] == others[1]:
                continue
            k1, k2 = attached[0].stiffness, attached[1].stiffness
            yield body, attached, others, math.sqrt((k1 + k2) / mass) / (2 * math.pi)


def _rename(name: str, old: str, new: str) -> str:
    return new if name == old else name


def _merge(model: _Model, keep: str, drop: str, spec_refs: dict) -> str:
    """Make ``drop`` part of ``keep``; returns the merged name."""
    merged = f"{keep}+{drop}"
    model.masses[merged] = model.masses.pop(keep) + model.masses.pop(drop)
    model.kinds[merged] = model.kinds.pop(keep)
    model.kinds.pop(drop)
    couplings = []
    for c in model.couplings:
        a, b = (_rename(_rename(x, keep, merged), drop, merged) for x in c.between)
        if a == b:
            continue  # the joint itself (or another spring between the two): now internal
        couplings.append(dataclasses.replace(c, between=(a, b)))
    model.couplings = _parallel(couplings)
    for key in list(spec_refs):
        spec_refs[key] = _rename(_rename(spec_refs[key], keep, merged), drop, merged)
    return merged


def _parallel(couplings: list[CouplingSpec]) -> list[CouplingSpec]:
    """Springs and dampers between the same two bodies (unit ratios) add."""
    out: list[CouplingSpec] = []
    for c in couplings:
        for i, o in enumerate(out):
            same = set(o.between) == set(c.between) and tuple(o.ratio) == tuple(c.ratio) == (1.0, 1.0) and not (o.backlash or c.backlash)
            if same:
                out[i] = dataclasses.replace(o, name=f"{o.name}|{c.name}", stiffness=o.stiffness + c.stiffness, damping=o.damping + c.damping)
                break
        else:
            out.append(c)
    return out


def _series(a: float, b: float) -> float:
    return a * b / (a + b) if a > 0 and b > 0 else 0.0


def lump(spec: LumpedModelSpec, *, fmax: float | None = None, merge: tuple[tuple[str, ...], ...] | None = None) -> tuple[LumpedModelSpec, list[str]]:
    """The lumped model and a log of what was merged or dropped, in order."""
    if (fmax is None) == (merge is None):
        raise AnalysisError("lumping: give exactly one of fmax or merge")
    if spec.transmissions:
        bodies_in_transmissions = {t.driver for t in spec.transmissions} | {t.driven for t in spec.transmissions}
    else:
        bodies_in_transmissions = set()
    named = [dataclasses.replace(c, name=c.name or f"k_{c.between[0]}_{c.between[1]}") for c in spec.couplings]
    model = _Model({b.name: (b.mass if b.mass is not None else b.inertia) for b in spec.bodies},
                   {b.name: ("linear" if b.mass is not None else "torsional") for b in spec.bodies}, named, [])
    # every body name as the lumped model will call it
    refs = {b.name: b.name for b in spec.bodies}
    if merge is not None:
        for group in merge:
            current = refs[group[0]]
            for body in group[1:]:
                target = refs[body]
                if target == current:
                    continue
                joints = [c for c in model.couplings if set(c.between) == {current, target}]
                if not joints:
                    raise AnalysisError(f"lumping: {body!r} is not coupled to {group[0]!r}'s group; merge only coupled bodies")
                if not all(model.lumpable(c) for c in joints):
                    raise AnalysisError(f"lumping: the coupling of {body!r} has a ratio, backlash or mixed kinds; it cannot be merged")
                model.log.append(f"merged {current} and {target} (requested)")
                current = _merge(model, current, target, refs)
    else:
        while True:
            actions = []
            for c in model.couplings:
                if model.lumpable(c) and not (set(c.between) & bodies_in_transmissions):
                    actions.append((model.joint_frequency(c), 0, "joint", c))
            for body, attached, others, freq in model.node_candidates():
                if body not in bodies_in_transmissions:
                    actions.append((freq, 1, "node", (body, attached, others)))
            actions = [a for a in actions if a[0] > fmax]
            if not actions:
                break
            freq, _, kind, payload = max(actions, key=lambda a: (a[0], a[1]))
            if kind == "joint":
                a, b = payload.between
                heavier, lighter = (a, b) if model.masses[a] >= model.masses[b] else (b, a)
                model.log.append(f"merged {heavier} and {lighter}: coupling {payload.name} at {freq:.4g} Hz made rigid")
                _merge(model, heavier, lighter, refs)
            else:
                body, (c1, c2), (n1, n2) = payload
                k1, k2 = c1.stiffness, c2.stiffness
                share = {n1: k1 / (k1 + k2), n2: k2 / (k1 + k2)}
                for neighbour, fraction in share.items():
                    if neighbour != GROUND:
                        model.masses[neighbour] += model.masses[body] * fraction
                new = CouplingSpec(name=f"{c1.name}~{c2.name}", between=(n1, n2), stiffness=_series(k1, k2),
                                   damping=_series(c1.damping, c2.damping))
                model.log.append(f"dropped {body} ({freq:.4g} Hz between {c1.name} and {c2.name}): springs in series, "
                                 f"k = {new.stiffness:.4g}, mass shared {share[n1]:.3f}/{share[n2]:.3f}")
                del model.masses[body]
                del model.kinds[body]
                model.couplings = _parallel([c for c in model.couplings if c is not c1 and c is not c2] + [new])
                refs = {k: (v if v != body else f"(dropped {body})") for k, v in refs.items()}
    return _rebuild(spec, model, refs), model.log


def _rebuild(spec: LumpedModelSpec, model: _Model, refs: dict[str, str]) -> LumpedModelSpec:
    dropped = {k for k, v in refs.items() if v.startswith("(dropped")}

    def ref(name: str) -> str:
        if name == GROUND:
            return name
        if name in dropped:
            raise AnalysisError(f"lumping dropped {name!r}, which an input, output or friction element names")
        return refs[name]

    bodies = tuple(BodySpec(name=name, mass=mass) if model.kinds[name] == "linear" else BodySpec(name=name, inertia=mass)
                   for name, mass in model.masses.items())
    friction = []
    for f in spec.friction:
        if f.body is not None:
            friction.append(dataclasses.replace(f, body=ref(f.body)))
        else:
            a, b = ref(f.between[0]), ref(f.between[1])
            if a != b:
                friction.append(dataclasses.replace(f, between=(a, b)))
    inputs = []
    for u in spec.inputs:
        if u.force_on or u.torque_on:
            inputs.append(dataclasses.replace(u, force_on=ref(u.force_on) if u.force_on else None,
                                              torque_on=ref(u.torque_on) if u.torque_on else None))
        else:
            key = "force_between" if u.force_between else "torque_between"
            a, b = (ref(x) for x in getattr(u, key))
            if a == b:
                raise AnalysisError(f"lumping merged the two ends of actuator {u.name!r}; keep them apart (lower fmax)")
            inputs.append(dataclasses.replace(u, **{key: (a, b)}))
    outputs = [dataclasses.replace(y, **{k: ref(getattr(y, k))}) for y in spec.outputs
               for k in ("position_of", "velocity_of", "acceleration_of") if getattr(y, k) is not None]
    transmissions = [dataclasses.replace(t, driver=ref(t.driver), driven=ref(t.driven)) for t in spec.transmissions]
    dampers = [dataclasses.replace(d, body=ref(d.body)) if d.body else dataclasses.replace(d, between=tuple(ref(x) for x in d.between))
               for d in spec.dampers]
    stops = [dataclasses.replace(s, body=ref(s.body)) for s in spec.end_stops]
    return LumpedModelSpec(type="lumped", bodies=bodies, couplings=tuple(model.couplings), transmissions=tuple(transmissions),
                           friction=tuple(friction), dampers=tuple(dampers), end_stops=tuple(stops), inputs=tuple(inputs),
                           outputs=tuple(outputs))


def lumping_reduction(spec: LumpedModelSpec, *, fmax: float | None = None, merge=None):
    """Lump, then measure like every reduction: modes side by side, H-infinity and DC errors."""
    from ..analysis.modal import modal_analysis
    from ..models.drivetrain import build_lumped
    from .base import ReductionResult, compare_parts, error_norms, model_parts

    start = time.perf_counter()
    lumped, log = lump(spec, fmax=fmax, merge=merge)
    if not log:
        raise AnalysisError(f"lumping: no coupling is stiff enough to merge above fmax = {fmax:g} Hz" if fmax is not None else "lumping: nothing to merge")
    full_system = build_lumped(spec)
    lumped_system = build_lumped(lumped)
    full_modes = modal_analysis(full_system.linear, rigid_body_modes=full_system.rigid_body_modes, damped=False)
    lumped_modes = modal_analysis(lumped_system.linear, rigid_body_modes=lumped_system.rigid_body_modes, damped=False)
    comparison = []
    for i, mode in enumerate(full_modes.modes):
        other = lumped_modes.modes[i] if i < len(lumped_modes.modes) else None
        comparison.append({
            "mode": mode.number,
            "full_hz": mode.frequency_hz,
            "full_dominant": mode.dominant(full_modes.dof_names),
            "lumped_hz": None if other is None else other.frequency_hz,
            "lumped_dominant": None if other is None else other.dominant(lumped_modes.dof_names),
            "relative_difference": None if other is None or mode.frequency_hz == 0 else other.frequency_hz / mode.frequency_hz - 1,
        })
    full = full_system.linear.to_state_space()
    reduced = lumped_system.linear.to_state_space()
    notes = list(log)
    full_parts = model_parts(full_system.linear, full_system.rigid_body_modes)
    lumped_parts = model_parts(lumped_system.linear, lumped_system.rigid_body_modes)
    if (full_parts is None) != (lumped_parts is None) or (
            full_parts is not None and full_parts["marginal_states"] != lumped_parts["marginal_states"]):
        notes.append("the rigid-body parts of the full and lumped models differ: the H-infinity error is infinite")
        errors = {"hinf_error": math.inf, "hinf_error_relative": math.inf, "hinf_error_frequency_hz": 0.0,
                  "dc_gain_error": math.nan, "norm_method": "", "warnings": ()}
    else:
        # lumping keeps the total masses, so the rigid-body residues agree: measured, not assumed
        parts = None if full_parts is None else compare_parts(full_parts, lumped_parts)
        errors = error_norms(full_system.linear, reduced, stable_parts=parts)
    kept = 0 if full_parts is None else full_parts["marginal_states"]
    return ReductionResult(
        method="lumping", full=full, reduced=reduced, full_order=full.order, order=reduced.order,
        hinf_error=errors["hinf_error"], hinf_error_relative=errors["hinf_error_relative"],
        hinf_error_frequency_hz=errors["hinf_error_frequency_hz"], dc_gain_error=errors["dc_gain_error"],
        kept_marginal_states=kept, notes=tuple(notes), warnings=errors["warnings"],
        wall_time_s=time.perf_counter() - start, norm_method=errors["norm_method"], lumped_case=lumped,
        mode_comparison=tuple(comparison), original=full_system.linear, reduced_second_order=lumped_system.linear,
    )


def case_yaml(spec: LumpedModelSpec, *, name: str, description: str) -> str:
    """A case file (YAML text) for a lumped model, readable and re-loadable by mechsim."""
    import yaml

    def clean(obj):
        if dataclasses.is_dataclass(obj):
            out = {}
            defaults = {f.name: f.default for f in dataclasses.fields(obj)}
            for f in dataclasses.fields(obj):
                value = getattr(obj, f.name)
                if value == defaults[f.name] and f.name != "type":
                    continue
                out[f.name] = clean(value)
            return out
        if isinstance(obj, tuple):
            return [clean(v) for v in obj]
        if isinstance(obj, float):
            return float(f"{obj:.12g}")
        return obj

    document = {"name": name, "description": description, "model": clean(spec), "analyses": {"modal": {}}}
    return yaml.safe_dump(document, sort_keys=False, default_flow_style=None, width=110)
