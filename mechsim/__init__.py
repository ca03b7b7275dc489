"""mechsim: dynamics of mechatronic drive trains from YAML case files.

The Python API (:mod:`mechsim.api`): ``load_case``, ``case_from_text``, ``run_case``,
``build_system``, ``simulate``, ``modal_analysis``, ``reduce``, ``frequency_analysis``, ``tune``,
``compare``, ``identify``, ``write_outputs``; the errors (``MechsimError``, ``CaseError``, ...). Names are
imported on first use, so ``import mechsim`` costs next to nothing and never imports click or
pyplot.

>>> import mechsim
>>> case = mechsim.case_from_text('''
... model:
...   type: lumped
...   bodies: [{name: rotor, inertia: 2.0e-4 kg*m^2}]
...   couplings: [{between: [ground, rotor], stiffness: 50 N*m/rad}]
...   inputs: [{name: T, torque_on: rotor}]
... ''')
>>> round(mechsim.modal_analysis(case).modes[0].frequency_hz, 4)  # sqrt(k / J) / (2 pi)
79.5775
"""

from __future__ import annotations

# public name -> module it lives in
_PUBLIC = {
    "Case": "mechsim.case",
    "load_case": "mechsim.case",
    "case_from_text": "mechsim.case",
    "run_case": "mechsim.api",
    "build_system": "mechsim.api",
    "simulate": "mechsim.api",
    "modal_analysis": "mechsim.api",
    "reduce": "mechsim.api",
    "frequency_analysis": "mechsim.api",
    "tune": "mechsim.api",
    "compare": "mechsim.api",
    "identify": "mechsim.api",
    "kinematics": "mechsim.api",
    "rail_contact": "mechsim.api",
    "write_outputs": "mechsim.api",
    "plan_sweep": "mechsim.api",
    "run_sweep": "mechsim.api",
    "CaseResult": "mechsim.pipeline",
    "MechsimError": "mechsim.errors",
    "CaseError": "mechsim.errors",
    "ModelError": "mechsim.errors",
    "AnalysisError": "mechsim.errors",
    "DataError": "mechsim.errors",
    "ReportError": "mechsim.errors",
}

__all__ = sorted(_PUBLIC) + ["__version__"]


def __getattr__(name: str):
    if name in _PUBLIC:
        import importlib

        value = getattr(importlib.import_module(_PUBLIC[name]), name)
        globals()[name] = value
        return value
    # the version is looked up on first use: importlib.metadata (with the email package it
    # parses metadata with) costs ~40 ms of every command's start-up otherwise
    if name == "__version__":
        from importlib.metadata import PackageNotFoundError, version

        try:
            value = version("mechsim")
        except PackageNotFoundError:  # running from a source tree that was not installed
            value = "0.0.0+unknown"
        globals()["__version__"] = value
        return value
    raise AttributeError(f"module 'mechsim' has no attribute {name!r}")


def __dir__():
    return __all__
