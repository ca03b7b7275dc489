"""The Manchester benchmark vehicle 1 (passenger coach): car body, two bogies, four wheelsets.

Parameters as collected in ``cases/data/rail/manchester_benchmark_vehicle1_params.json`` (copied
from the team's reference data; its sources: DanielCanteroNTNU/TTB-2D
``TrainProp_Manchester_BenchMark.m``, which cites Iwnicki, *The Manchester benchmarks for rail
vehicle simulation*, Vehicle System Dynamics 30 (1998) 295-313, and a second public parameter
file with per-axlebox and per-side values). :data:`PARAMETERS` below repeats that file's numbers
(a test compares them), so a run never reads files outside the project.

What the collection leaves open, and what is chosen here (stated in the case and the report):

* **primary vertical stiffness**: the two sources disagree, 1.22 MN/m per axlebox (the per-axlebox
  file, used here) against 1.20 MN/m (TTB-2D's 2.4 MN/m for two boxes merged in its 2-D model);
  it does not enter the lateral stability on straight track except through roll;
* **heights** are derived from expressions in one source file (marked "verify" there): car-body
  centre of mass 1.8 m, secondary suspension 0.8275 m, bogie frame centre of mass 0.6 m, primary
  suspension at the axle, 0.46 m;
* **secondary "bending" stiffness** 10.5 kN m/rad per air spring is applied about x and y (the
  bending of an air spring); the anti-roll bar (940 kN m/rad per bogie) about x between bogie
  frame and car body; the secondary lateral damping (32 kN s/m per side) in the air spring element;
* **no yaw dampers** (none in the collected data) and **no lateral bump stops** (the source gives a
  progressive table, 25 mm clearance, that a bilinear stop would only approximate);
* wheel/rail profiles: the benchmark's P8 wheel on BS113A rail are not available; the case uses
  S1002 on UIC60 (the later Manchester contact benchmark's pair).
"""

from __future__ import annotations

from .vehicle import RailVehicle, RigidBodySpec, SpringDamper

__all__ = ["PARAMETERS", "manchester_vehicle1"]

#: the numbers of ``manchester_benchmark_vehicle1_params.json`` (SI), ``vehicle1_passenger``
PARAMETERS = {
    "carbody": {"m_kg": 32000, "Ixx": 56800, "Iyy": 1970000, "Izz": 1970000},
    "bogie_frame": {"m_kg": 2615, "Ixx": 1722, "Iyy": 1476, "Izz": 3067},
    "wheelset": {"m_kg": 1813, "Ixx": 1120, "Iyy": 112, "Izz": 1120},
    "primary_per_axlebox": {"kz_N_per_m": 1220000.0, "cz_Ns_per_m": 4000.0, "ky": 3884000.0, "cy": 2000.0,
                            "kx": 31391000.0, "cx": 15000.0},
    "secondary_per_side": {"kz": 430000.0, "cz": 20000.0, "ky": 160000.0, "cy": 32000.0, "kx": 160000.0,
                           "k_bending_Nm_per_rad": 10500.0},
    "anti_roll_bar_Nm_per_rad": 940000.0,
    "geometry": {"wheel_radius_m": 0.46, "back_to_back_half_m": 0.68, "primary_lateral_semi_spacing_m": 1.0,
                 "secondary_lateral_semi_spacing_m": 1.0, "bogie_semi_wheelbase_m": 1.28,
                 "bogie_centre_semi_distance_m": 9.5},
}

#: heights above the top of rail chosen from the source's expressions (m; see the module notes)
HEIGHTS = {"carbody": 1.8, "secondary": 0.8275, "bogie": 0.6, "primary": 0.46}


def manchester_vehicle1(contact, *, speed: float = 30.0, creep_law: str = "shen_hedrick_elkins",
                        friction: float = 0.3, primary_kz: float | None = None) -> RailVehicle:
    """The Manchester benchmark vehicle 1 on ``contact`` (a :class:`~mechsim.rail.vehicle.ConicalContact`
    or :class:`~mechsim.rail.vehicle.TableContact`) at ``speed`` (m/s). ``primary_kz`` (N/m per
    axlebox) overrides the collected 1.22 MN/m (e.g. 1.20e6, TTB-2D's value)."""
    p = PARAMETERS
    g = p["geometry"]
    h = HEIGHTS
    cb, bf, ws = p["carbody"], p["bogie_frame"], p["wheelset"]
    pr, sc = p["primary_per_axlebox"], p["secondary_per_side"]
    kz = pr["kz_N_per_m"] if primary_kz is None else float(primary_kz)
    a, b = g["bogie_centre_semi_distance_m"], g["bogie_semi_wheelbase_m"]
    dp, ds = g["primary_lateral_semi_spacing_m"], g["secondary_lateral_semi_spacing_m"]
    r0 = contact.nominal_radius
    bodies = [RigidBodySpec("carbody", cb["m_kg"], (cb["Ixx"], cb["Iyy"], cb["Izz"]), (0.0, 0.0, h["carbody"]))]
    suspension = []
    for bogie, xb in (("bogie1", a), ("bogie2", -a)):
        bodies.append(RigidBodySpec(bogie, bf["m_kg"], (bf["Ixx"], bf["Iyy"], bf["Izz"]), (xb, 0.0, h["bogie"])))
        for side, sy in (("left", ds), ("right", -ds)):
            suspension.append(SpringDamper(f"{bogie}.secondary_{side}", bogie, "carbody", (xb, sy, h["secondary"]),
                                           (sc["kx"], sc["ky"], sc["kz"]), (0.0, sc["cy"], sc["cz"]),
                                           (sc["k_bending_Nm_per_rad"], sc["k_bending_Nm_per_rad"], 0.0)))
        suspension.append(SpringDamper(f"{bogie}.anti_roll_bar", bogie, "carbody", (xb, 0.0, h["secondary"]),
                                       rotational_stiffness=(p["anti_roll_bar_Nm_per_rad"], 0.0, 0.0)))
        for k, xw in ((1 if bogie == "bogie1" else 3, xb + b), (2 if bogie == "bogie1" else 4, xb - b)):
            name = f"wheelset{k}"
            bodies.append(RigidBodySpec(name, ws["m_kg"], (ws["Ixx"], ws["Iyy"], ws["Izz"]), (xw, 0.0, r0), wheelset=True))
            for side, sy in (("left", dp), ("right", -dp)):
                suspension.append(SpringDamper(f"{name}.primary_{side}", name, bogie, (xw, sy, h["primary"]),
                                               (pr["kx"], pr["ky"], kz), (pr["cx"], pr["cy"], pr["cz_Ns_per_m"])))
    return RailVehicle(tuple(bodies), tuple(suspension), contact, speed=speed, creep_law=creep_law, friction=friction,
                       name="manchester_vehicle1")
