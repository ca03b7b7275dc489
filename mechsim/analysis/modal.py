r"""Modal analysis of a second-order model (SICOMAT section III.A).

Undamped modes solve the symmetric generalised problem ``K phi = omega^2 M phi``; shapes are
mass-normalised (``phi^T M phi = 1``). Damped modes are the eigenvalues of the first-order state
matrix, ``s = -zeta*omega_n +- j*omega_n*sqrt(1 - zeta^2)``, paired with the undamped modes by their
shapes (MAC).

Methods, chosen by size:

* undamped, all modes: with a diagonal M (every lumped drive train) the problem is scaled to the
  standard form ``M^-1/2 K M^-1/2``; a banded result (chains) goes to LAPACK's banded solver,
  otherwise to ``eigh`` (MRRR). This beats a bare ``scipy.linalg.eigh(K, M)``: see benchmarks/modal.py.
* undamped, lowest ``modes`` of a large model: sparse shift-invert Lanczos (``eigsh``) with a
  negative shift, so rigid-body modes (singular K) do not break the factorisation.
* damped, small model: dense ``eig`` of the 2n x 2n state matrix.
* damped, large model: shift-invert Arnoldi (``eigs``) on the state matrix, applied through one
  sparse LU of the quadratic pencil ``K + sigma*D + sigma^2*M`` -- exact, unlike projecting D on
  undamped modes, and never forming the dense 2n x 2n matrix. The shift sits at half the lowest
  flexible undamped frequency (``sigma = -omega_1 / 2``, from the spectrum's own scale), so a
  rigid-body mode (singular K, an eigenvalue at s = 0) never makes the pencil singular.

Each damped eigenvalue ``s`` gives the *natural* (undamped-equivalent) frequency ``|s| / (2 pi)``,
the *damped* frequency ``|Im s| / (2 pi)`` -- the one a free vibration oscillates at -- and the
damping ratio ``-Re(s) / |s|``. An overdamped mode is a pair of real eigenvalues ``s1, s2``:
``omega_n = sqrt(s1 s2)``, ``zeta = -(s1 + s2) / (2 omega_n)``, damped frequency 0. A model without
any damping (D = 0) has exactly ``zeta = 0`` and ``s = +-j omega``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import AnalysisError
from ..models.linear import SecondOrderModel

DENSE_LIMIT = 300  # degrees of freedom above which only the lowest modes are computed by default
DEFAULT_SPARSE_MODES = 20
RIGID_TOLERANCE = 1e-10  # omega^2 below this fraction of the stiffest omega^2 counts as zero


@dataclass(frozen=True, eq=False)
class Mode:
    """One mode.

    Attributes
    ----------
    number : int
        1-based, in increasing frequency.
    frequency_hz : float
        Undamped natural frequency [Hz]; exactly 0 for a rigid-body mode.
    shape : ndarray
        Mass-normalised shape over the degrees of freedom.
    participation : ndarray
        Kinetic-energy fraction of each degree of freedom (sums to 1).
    damping_ratio : float or None
        From the paired damped mode; None for rigid-body modes or when no damped mode matches.
    natural_frequency_hz : float or None
        ``|s|/(2*pi)`` of the paired damped eigenvalue(s) (undamped-equivalent natural frequency).
    damped_frequency_hz : float or None
        ``|Im s|/(2*pi)``: the frequency of the free damped vibration (0 for an overdamped mode).
    """

    number: int
    frequency_hz: float
    rigid_body: bool
    shape: np.ndarray
    participation: np.ndarray
    damping_ratio: float | None = None
    natural_frequency_hz: float | None = None
    damped_frequency_hz: float | None = None

    def dominant(self, dof_names: tuple[str, ...], threshold: float = 0.2, limit: int = 3) -> list[str]:
        order = np.argsort(-self.participation)
        chosen = [dof_names[i] for i in order[:limit] if self.participation[i] >= threshold]
        return chosen or [dof_names[order[0]]]


@dataclass(frozen=True, eq=False)
class ModalResult:
    dof_names: tuple[str, ...]
    dof_units: tuple[str, ...]
    modes: tuple[Mode, ...]
    undamped_method: str
    damped_method: str | None
    damped_eigenvalues: np.ndarray  # every damped eigenvalue computed (rad/s), one per conjugate pair
    rigid_body_modes: int

    def first_flexible(self) -> Mode:
        for mode in self.modes:
            if not mode.rigid_body:
                return mode
        raise AnalysisError("the model has no flexible mode")

    @property
    def frequencies_hz(self) -> np.ndarray:
        return np.array([m.frequency_hz for m in self.modes])

    def to_dict(self) -> dict:
        return {
            "undamped_method": self.undamped_method,
            "damped_method": self.damped_method,
            "rigid_body_modes": self.rigid_body_modes,
            "modes": [
                {
                    "number": m.number,
                    "frequency_hz": m.frequency_hz,
                    "natural_frequency_hz": m.natural_frequency_hz,
                    "damped_frequency_hz": m.damped_frequency_hz,
                    "damping_ratio": m.damping_ratio,
                    "rigid_body": m.rigid_body,
                    "participation": dict(zip(self.dof_names, map(float, m.participation))),
                    "shape": dict(zip(self.dof_names, map(float, m.shape))),
                }
                for m in self.modes
            ],
        }

    def to_pandas(self):
        import pandas as pd

        rows = []
        for m in self.modes:
            rows.append({
                "mode": m.number,
                "frequency [Hz]": m.frequency_hz,
                "natural frequency |s|/2pi [Hz]": m.natural_frequency_hz,
                "damped frequency Im(s)/2pi [Hz]": m.damped_frequency_hz,
                "damping ratio [-]": m.damping_ratio,
                "rigid body": m.rigid_body,
                "dominant": ", ".join(m.dominant(self.dof_names)),
                **{f"participation {d}": float(p) for d, p in zip(self.dof_names, m.participation)},
            })
        return pd.DataFrame(rows).set_index("mode")


def _issparse(matrix) -> bool:
    import scipy.sparse as sp

    return sp.issparse(matrix)


def _diagonal(matrix) -> np.ndarray:
    return matrix.diagonal() if _issparse(matrix) else np.diagonal(matrix).copy()


def _diagonal_mass(mass) -> np.ndarray | None:
    """The diagonal of M if M is diagonal (every lumped drive train), else None."""
    diag = _diagonal(mass)
    off = (mass.count_nonzero() if _issparse(mass) else np.count_nonzero(mass)) - np.count_nonzero(diag)
    return diag if off == 0 else None


def _times_mass(mass, diag_mass: np.ndarray | None, vectors: np.ndarray) -> np.ndarray:
    """``M @ vectors`` without the O(n^3) product when M is diagonal."""
    if diag_mass is not None:
        return diag_mass[:, None] * vectors
    return mass @ vectors


def _asymmetry(matrix) -> float:
    scale = abs(matrix).max() if _issparse(matrix) else np.max(np.abs(matrix))
    if scale == 0:
        return 0.0
    difference = matrix - matrix.T
    return float((abs(difference).max() if _issparse(matrix) else np.max(np.abs(difference))) / scale)


def _bandwidth(matrix: np.ndarray) -> int:
    rows, cols = np.nonzero(matrix)
    return int(np.max(np.abs(rows - cols))) if rows.size else 0


def _undamped_dense(mass, stiffness, diag_mass) -> tuple[np.ndarray, np.ndarray, str]:
    import scipy.linalg

    mass = mass.toarray() if _issparse(mass) else mass
    stiffness = stiffness.toarray() if _issparse(stiffness) else stiffness
    if diag_mass is not None:
        scale = 1.0 / np.sqrt(diag_mass)
        standard = stiffness * scale[:, None] * scale[None, :]
        n = len(scale)
        band = _bandwidth(standard)
        if n > 50 and band <= max(2, n // 20):
            bands = np.zeros((band + 1, n))
            for offset in range(band + 1):
                bands[band - offset, offset:] = np.diagonal(standard, offset)
            values, vectors = scipy.linalg.eig_banded(bands, lower=False, check_finite=False)
            method = f"LAPACK banded symmetric eigensolver on M^-1/2 K M^-1/2 (bandwidth {band})"
        else:
            values, vectors = scipy.linalg.eigh(standard, check_finite=False, driver="evr")
            method = "LAPACK eigh (MRRR) on M^-1/2 K M^-1/2"
        return values, vectors * scale[:, None], method
    values, vectors = scipy.linalg.eigh(stiffness, mass, check_finite=False)
    return values, vectors, "LAPACK generalised eigh(K, M)"


def _stiffness_scale(mass, stiffness) -> float:
    ratios = np.abs(_diagonal(stiffness)) / np.abs(_diagonal(mass))
    scale = float(np.max(ratios)) if ratios.size else 0.0
    return scale if scale > 0 else 1.0


def _undamped_sparse(mass, stiffness, count: int) -> tuple[np.ndarray, np.ndarray, str]:
    import scipy.sparse as sp
    import scipy.sparse.linalg as spla

    # Negative shift: K - sigma*M is positive definite even with rigid-body modes, and since every
    # omega^2 >= 0 the eigenvalues nearest sigma are exactly the lowest ones.
    sigma = -1e-9 * _stiffness_scale(mass, stiffness)
    values, vectors = spla.eigsh(sp.csc_matrix(stiffness), k=count, M=sp.csc_matrix(mass), sigma=sigma, which="LM")
    order = np.argsort(values)
    return values[order], vectors[:, order], f"sparse shift-invert Lanczos (eigsh, sigma={sigma:.3g}) for the lowest {count} modes"


def _damped_dense(model: SecondOrderModel) -> tuple[np.ndarray, np.ndarray, str]:
    import scipy.linalg

    n = model.n_dof
    dense = [m.toarray() if _issparse(m) else m for m in (model.mass, model.stiffness, model.damping)]
    minv_k = np.linalg.solve(dense[0], dense[1])
    minv_d = np.linalg.solve(dense[0], dense[2])
    a = np.block([[np.zeros((n, n)), np.eye(n)], [-minv_k, -minv_d]])
    values, vectors = scipy.linalg.eig(a, check_finite=False)
    return values, vectors[:n], "dense eig of the 2n x 2n state matrix"


def _damped_sparse(model: SecondOrderModel, count: int, omega_flexible: float) -> tuple[np.ndarray, np.ndarray, str]:
    """Lowest damped eigenvalues by shift-invert Arnoldi; ``omega_flexible`` (rad/s): the lowest flexible
    undamped frequency, which places the shift away from s = 0 (rigid-body modes) by the spectrum's scale."""
    import scipy.sparse as sp
    import scipy.sparse.linalg as spla

    n = model.n_dof
    m = sp.csc_matrix(model.mass)
    d = sp.csc_matrix(model.damping)
    k = sp.csc_matrix(model.stiffness)
    sigma = -0.5 * omega_flexible
    # (A - sigma I)^-1 [y1; y2]: x = Q(sigma)^-1 (-M y2 - (D + sigma M) y1), v = y1 + sigma x
    try:
        lu = spla.splu((k + sigma * d + sigma**2 * m).tocsc())
    except RuntimeError:  # sigma hit an eigenvalue (a real pole of a heavily damped mode): move it
        sigma *= 0.7
        lu = spla.splu((k + sigma * d + sigma**2 * m).tocsc())
    d_sm = (d + sigma * m).tocsr()
    m_r = m.tocsr()

    def apply(y: np.ndarray) -> np.ndarray:
        y1, y2 = y[:n], y[n:]
        x = lu.solve(-(m_r @ y2) - d_sm @ y1)
        return np.concatenate([x, y1 + sigma * x])

    operator = spla.LinearOperator((2 * n, 2 * n), matvec=apply, dtype=float)
    want = min(2 * count + 4, 2 * n - 2)  # a pair per mode, and room for the real poles of rigid-body modes
    inverse, vectors = spla.eigs(operator, k=want, which="LM")
    values = sigma + 1.0 / inverse
    return values, vectors[:n], f"shift-invert Arnoldi (eigs) on the state matrix via a sparse LU of K + s*D + s^2*M (s={sigma:.3g})"


def _mac(phi: np.ndarray, x: np.ndarray, mass, diag_mass) -> np.ndarray:
    """Modal assurance criterion of undamped shapes (columns of phi) against complex shapes x."""
    mx = _times_mass(mass, diag_mass, x)
    cross = np.abs(phi.T @ mx) ** 2
    norms = np.real(np.sum(x.conj() * mx, axis=0))
    phi_norms = np.sum(phi * _times_mass(mass, diag_mass, phi), axis=0)
    return cross / (phi_norms[:, None] * norms[None, :])


def _pair(values: np.ndarray, shapes: np.ndarray, undamped: np.ndarray, mass, diag_mass, flexible: list[int]):
    """Each flexible undamped mode's damped eigenvalue(s), matched by shape (MAC >= 0.5).

    Returns {mode index: (s,)} for an underdamped mode (s with Im s > 0) and {mode index: (s1, s2)}
    for an overdamped one (two real eigenvalues with the same shape).
    """
    if not flexible or values.size == 0:
        return {}
    # a cluster of equal real poles comes out of eig with +-1e-7 j parts: those are real
    values = np.where(np.abs(values.imag) <= 1e-8 * np.abs(values), values.real + 0j, values)
    phi = undamped[:, flexible]
    pairs: dict[int, tuple] = {}
    upper = np.nonzero(values.imag > 0)[0]
    if upper.size:
        mac = _mac(phi, shapes[:, upper], mass, diag_mass)
        used: set[int] = set()
        for flat in np.argsort(-mac, axis=None):
            i, j = np.unravel_index(flat, mac.shape)
            if i in pairs or j in used or mac[i, j] < 0.5:
                continue
            pairs[int(i)] = (values[upper[j]],)
            used.add(int(j))
    real = np.nonzero((values.imag == 0) & (values.real < 0))[0]
    rest = [i for i in range(len(flexible)) if i not in pairs]
    if real.size >= 2 and rest:
        mac = _mac(phi[:, rest], shapes[:, real].astype(complex), mass, diag_mass)
        taken: set[int] = set()
        for row in np.argsort(-np.max(mac, axis=1)):
            order = [j for j in np.argsort(-mac[row]) if j not in taken and mac[row, j] >= 0.5][:2]
            if len(order) == 2:
                pairs[rest[row]] = (values[real[order[0]]].real, values[real[order[1]]].real)
                taken.update(order)
    return {flexible[i]: value for i, value in pairs.items()}


PROPORTIONAL_TOLERANCE = 1e-8  # ||D phi - c M phi|| / ||D phi|| below which a mode's damping is its own


def _proportional_damping(model: SecondOrderModel, vectors: np.ndarray, flexible: list[int], diag_mass) -> dict | None:
    """{mode index: c_i} when D maps every flexible undamped shape onto c_i M phi_i (Rayleigh or
    material damping), else None. Checked on the computed shapes themselves, so it holds for the
    lowest modes of a sparse model too."""
    if not flexible:
        return None
    phi = vectors[:, flexible]
    d_phi = model.damping @ phi
    m_phi = _times_mass(model.mass, diag_mass, phi)
    c = np.sum(phi * d_phi, axis=0)  # phi^T D phi with phi^T M phi = 1
    residual = np.linalg.norm(d_phi - m_phi * c[None, :], axis=0)
    scale = np.linalg.norm(d_phi, axis=0)
    if np.any(c < 0) or np.any(residual > PROPORTIONAL_TOLERANCE * np.maximum(scale, 1e-300)):
        return None
    return {i: float(ci) for i, ci in zip(flexible, c)}


def _damped_quantities(found: tuple | None, undamped_model: bool, omega: float):
    """(damping ratio, natural |s|/2pi, damped |Im s|/2pi) of a paired mode."""
    if undamped_model:
        return 0.0, omega / (2 * np.pi), omega / (2 * np.pi)
    if found is None:
        return None, None, None
    if len(found) == 1:
        s = complex(found[0])
        return float(-s.real / abs(s)), float(abs(s) / (2 * np.pi)), float(abs(s.imag) / (2 * np.pi))
    s1, s2 = found
    natural = float(np.sqrt(s1 * s2))
    return float(-(s1 + s2) / (2 * natural)), natural / (2 * np.pi), 0.0


def modal_analysis(
    model: SecondOrderModel,
    *,
    modes: int | None = None,
    damped: bool = True,
    rigid_body_modes: int | None = None,
) -> ModalResult:
    """Natural frequencies, mass-normalised shapes, kinetic-energy participation and damping.

    Parameters
    ----------
    model : SecondOrderModel
        ``M`` symmetric positive definite, ``K`` symmetric positive semi-definite.
    modes : int, optional
        Number of lowest modes. Default: all when ``n <= 300``, else the lowest 20 (sparse).
    damped : bool
        Also compute damped eigenvalues and pair them with the undamped modes.
    rigid_body_modes : int, optional
        Known number of rigid-body modes (a lumped builder counts the trees no spring grounds);
        otherwise modes with ``omega^2 < 1e-10 * max(K_ii/M_ii)`` are rigid.

    Returns
    -------
    ModalResult

    Examples
    --------
    Two equal masses on springs k, fixed-free: omega = sqrt(k/m) * (sqrt(5) -+ 1) / 2.

    >>> import numpy as np
    >>> from mechsim.models.linear import SecondOrderModel
    >>> m = SecondOrderModel(np.eye(2), np.zeros((2, 2)), np.array([[2.0, -1], [-1, 1]]),
    ...                      np.zeros((2, 0)), np.zeros((0, 2)), np.zeros((0, 2)), np.zeros((0, 2)),
    ...                      ("a", "b"), ("linear", "linear"))
    >>> [round(float(f) * 2 * np.pi, 6) for f in modal_analysis(m).frequencies_hz]
    [0.618034, 1.618034]
    """
    n = model.n_dof
    if n == 0:
        raise AnalysisError("the model has no degrees of freedom")
    mass, stiffness = model.mass, model.stiffness
    if _asymmetry(mass) > 1e-12 or _asymmetry(stiffness) > 1e-12:
        raise AnalysisError("M and K must be symmetric for undamped modal analysis")
    if np.any(_diagonal(mass) <= 0):
        raise AnalysisError("mass matrix is not positive definite")
    diag_mass = _diagonal_mass(mass)
    if modes is None:
        modes = n if n <= DENSE_LIMIT else DEFAULT_SPARSE_MODES
    modes = min(modes, n)
    sparse = n > DENSE_LIMIT and modes < n - 1
    try:
        if sparse:
            values, vectors, method = _undamped_sparse(mass, stiffness, modes)
        else:
            values, vectors, method = _undamped_dense(mass, stiffness, diag_mass)
    except np.linalg.LinAlgError as exc:
        raise AnalysisError(f"undamped eigenproblem failed: {exc}") from None
    values, vectors = values[:modes], vectors[:, :modes]
    # mass-normalise (solvers already do; make it exact) and fix the sign: largest entry positive
    norms = np.sqrt(np.sum(vectors * _times_mass(mass, diag_mass, vectors), axis=0))
    vectors = vectors / norms
    signs = np.sign(vectors[np.argmax(np.abs(vectors), axis=0), np.arange(vectors.shape[1])])
    vectors = vectors * np.where(signs == 0, 1.0, signs)
    threshold = RIGID_TOLERANCE * _stiffness_scale(mass, stiffness)
    if rigid_body_modes is None:
        rigid_count = int(np.sum(values < threshold))
    else:
        rigid_count = min(rigid_body_modes, modes)
    rigid = np.zeros(len(values), dtype=bool)
    rigid[:rigid_count] = True
    omega = np.sqrt(np.clip(values, 0.0, None))
    omega[rigid] = 0.0
    energy = vectors * _times_mass(mass, diag_mass, vectors)
    participation = energy / np.sum(energy, axis=0)

    damped_values = np.array([], dtype=complex)
    damped_method = None
    paired: dict[int, tuple] = {}
    flexible = [i for i in range(len(values)) if not rigid[i]]
    undamped_model = not (model.damping.count_nonzero() if _issparse(model.damping) else np.count_nonzero(model.damping))
    proportional = None if undamped_model or not damped else _proportional_damping(model, vectors, flexible, diag_mass)
    if damped and undamped_model:
        damped_method = "D = 0: every mode undamped, s = +-j*omega exactly"
        damped_values = np.sort_complex(np.concatenate([np.zeros(int(rigid.sum())), 1j * omega[~rigid]]))
    elif proportional is not None:
        damped_method = (f"proportional damping (D phi = c M phi for every mode, to {PROPORTIONAL_TOLERANCE:g}): "
                         "s = -c/2 +- sqrt(c^2/4 - omega^2) of each mode, exactly")
        found = []
        for i, c in proportional.items():
            disc = complex(c * c / 4 - omega[i] ** 2)
            root = np.sqrt(disc)
            pair = (complex(-c / 2 + root),) if disc.real < 0 else (float(-c / 2 + root.real), float(-c / 2 - root.real))
            paired[i] = pair
            found.extend(pair)
        damped_values = np.sort_complex(np.array(found, dtype=complex))
    elif damped:
        try:
            if sparse:
                lowest = float(omega[flexible[0]]) if flexible else float(np.sqrt(_stiffness_scale(mass, stiffness)))
                eig_values, eig_shapes, damped_method = _damped_sparse(model, modes, lowest)
            else:
                eig_values, eig_shapes, damped_method = _damped_dense(model)
        except (np.linalg.LinAlgError, RuntimeError) as exc:
            raise AnalysisError(f"damped eigenproblem failed: {exc}") from None
        paired = _pair(eig_values, eig_shapes, vectors, mass, diag_mass, flexible)
        keep = eig_values.imag >= 0
        damped_values = np.sort_complex(eig_values[keep])

    round_off = 1e4 * np.finfo(float).eps * np.sqrt(_stiffness_scale(mass, stiffness))
    result_modes = []
    for i in range(len(values)):
        zeta, natural, damped_hz = (None, None, None) if rigid[i] or not damped else \
            _damped_quantities(paired.get(i), undamped_model, float(omega[i]))
        if zeta is not None and zeta < 0 and -zeta * 2 * np.pi * natural <= round_off:
            zeta = 0.0  # Re(s) at the eigensolver's round-off (~eps * the largest |s|): a passive mode, not negative damping
        result_modes.append(
            Mode(
                number=i + 1,
                frequency_hz=float(omega[i] / (2 * np.pi)),
                rigid_body=bool(rigid[i]),
                shape=vectors[:, i].copy(),
                participation=np.clip(participation[:, i], 0.0, None) if diag_mass is not None else participation[:, i].copy(),
                damping_ratio=zeta,
                natural_frequency_hz=natural,
                damped_frequency_hz=damped_hz,
            )
        )
    return ModalResult(
        dof_names=model.dof_names,
        dof_units=model.dof_units,
        modes=tuple(result_modes),
        undamped_method=method,
        damped_method=damped_method,
        damped_eigenvalues=damped_values,
        rigid_body_modes=rigid_count,
    )


def modal_analysis_state_space(model, *, modes: int | None = None) -> ModalResult:
    """Modes of a first-order model from its poles: one mode per complex pair or real pole.

    Without M and K there are no undamped modes: ``frequency_hz`` is the natural frequency
    ``|s| / (2 pi)`` of each pole, ``damping_ratio`` is ``-Re(s) / |s|``, shapes are the
    eigenvectors over the states (normalised to a peak of 1) and participation their squared
    magnitudes. Poles at s = 0 are reported as rigid-body (integrating) modes.
    """
    import scipy.linalg

    if model.e is None:
        values, vectors = scipy.linalg.eig(model.a)
    else:
        values, vectors = scipy.linalg.eig(model.a, model.e)
    finite = np.isfinite(values)
    values, vectors = values[finite], vectors[:, finite]
    keep = values.imag >= 0
    values, vectors = values[keep], vectors[:, keep]
    order = np.argsort(np.abs(values))
    values, vectors = values[order], vectors[:, order]
    scale = float(np.max(np.abs(values))) if values.size else 1.0
    count = len(values) if modes is None else min(modes, len(values))
    result_modes = []
    rigid_count = 0
    for i in range(count):
        s = values[i]
        magnitude = abs(s)
        rigid = magnitude <= 1e-9 * max(scale, 1e-300)
        rigid_count += int(rigid)
        vector = np.abs(vectors[:, i])
        energy = vector**2
        result_modes.append(Mode(
            number=i + 1,
            frequency_hz=0.0 if rigid else float(magnitude / (2 * np.pi)),
            rigid_body=bool(rigid),
            shape=vector / (vector.max() or 1.0),
            participation=energy / (energy.sum() or 1.0),
            damping_ratio=None if rigid else float(-s.real / magnitude),
            natural_frequency_hz=None if rigid else float(magnitude / (2 * np.pi)),
            damped_frequency_hz=None if rigid else float(abs(s.imag) / (2 * np.pi)),
        ))
    return ModalResult(
        dof_names=model.state_names,
        dof_units=model.state_units or ("",) * len(model.state_names),
        modes=tuple(result_modes),
        undamped_method="poles of the state matrix (first-order model: no undamped modes)",
        damped_method="dense eig of the state matrix",
        damped_eigenvalues=values,
        rigid_body_modes=rigid_count,
    )
