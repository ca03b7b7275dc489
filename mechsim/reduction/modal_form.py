r"""Second-order models in modal coordinates: the structure that makes large reductions cheap.

With symmetric M, K and proportional damping (D diagonal in the undamped modes -- Rayleigh or
material damping, as in most drive trains), ``q = Phi eta`` decouples the model into 2-state
blocks ``eta'' + 2 zeta w eta' + w^2 eta = phi^T B u``. The state matrix is block diagonal, so:

* each Gramian is assembled from independent 2x2 Sylvester equations, one per pair of blocks
  (a batched 4x4 solve, O(n^2)), instead of a dense O(n^3) Bartels-Stewart solve;
* the frequency response costs O(n) per frequency (closed-form 2x2 inverses).

Rigid-body blocks (w = 0) are split into their marginal and stable parts exactly. The undamped
modes come from the same symmetric eigensolver as the modal analysis.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..models.linear import SecondOrderModel, StateSpaceModel


@dataclass(frozen=True, eq=False)
class BlockDiagonal:
    """A stable model ``x' = A x + B u, y = C x + D u`` with A = diag(A_1 .. A_k), 2x2 blocks.

    ``a`` (k, 2, 2), ``b`` (k, 2, m), ``c`` (k, p, 2); padding states (for 1x1 blocks) have
    zero B and C and pole -1, so they contribute nothing and are dropped from :meth:`dense`.
    """

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    d: np.ndarray
    padded: np.ndarray  # (k,) True where the second state of a block is padding
    input_names: tuple[str, ...]
    output_names: tuple[str, ...]

    @property
    def blocks(self) -> int:
        return self.a.shape[0]

    @property
    def order(self) -> int:
        return 2 * self.blocks - int(np.sum(self.padded))

    def _keep(self) -> np.ndarray:
        keep = np.ones(2 * self.blocks, dtype=bool)
        keep[1::2] = ~self.padded
        return keep

    def dense(self) -> StateSpaceModel:
        k = self.blocks
        a = np.zeros((2 * k, 2 * k))
        for i in range(k):
            a[2 * i: 2 * i + 2, 2 * i: 2 * i + 2] = self.a[i]
        b = self.b.reshape(2 * k, -1)
        c = np.concatenate(list(self.c), axis=1) if k else np.zeros((self.d.shape[0], 0))
        keep = self._keep()
        a, b, c = a[np.ix_(keep, keep)], b[keep], c[:, keep]
        return StateSpaceModel(a, b, c, self.d, tuple(f"m{i + 1}" for i in range(a.shape[0])), self.input_names, self.output_names)

    def gramians(self) -> tuple[np.ndarray, np.ndarray]:
        """Controllability and observability Gramians (dense, padding states removed).

        For blocks i, j:  A_i P_ij + P_ij A_j^T = -B_i B_j^T  (and the transposed equation for Q),
        solved for all pairs at once: (I2 (x) A_i + A_j (x) I2) vec(P_ij) = -vec(B_i B_j^T).
        """
        k = self.blocks
        eye = np.eye(2)
        ai = self.a[:, None]  # (k, 1, 2, 2)
        aj = self.a[None, :]  # (1, k, 2, 2)
        # row-major vec: vec(A X) = (A (x) I) vec X,  vec(X B^T) = (I (x) B) vec X
        kron_left = np.einsum("ikab,cd->ikacbd", np.broadcast_to(ai, (k, k, 2, 2)), eye).reshape(k, k, 4, 4)
        kron_right = np.einsum("ab,jkcd->jkacbd", eye, np.broadcast_to(aj, (k, k, 2, 2))).reshape(k, k, 4, 4)
        operator = kron_left + kron_right
        bb = np.einsum("iam,jbm->ijab", self.b, self.b).reshape(k, k, 4)
        p = np.linalg.solve(operator, -bb[..., None])[..., 0].reshape(k, k, 2, 2)
        # observability: A_i^T Q_ij + Q_ij A_j = -C_i^T C_j, i.e. (A_i^T (x) I + I (x) A_j^T) vec Q_ij
        at = np.swapaxes(self.a, 1, 2)
        kron_left_o = np.einsum("ikab,cd->ikacbd", np.broadcast_to(at[:, None], (k, k, 2, 2)), eye).reshape(k, k, 4, 4)
        kron_right_o = np.einsum("ab,jkcd->jkacbd", eye, np.broadcast_to(at[None, :], (k, k, 2, 2))).reshape(k, k, 4, 4)
        cc = np.einsum("ipa,jpb->ijab", self.c, self.c).reshape(k, k, 4)
        q = np.linalg.solve(kron_left_o + kron_right_o, -cc[..., None])[..., 0].reshape(k, k, 2, 2)
        keep = self._keep()

        def dense(blocks: np.ndarray) -> np.ndarray:
            full = blocks.transpose(0, 2, 1, 3).reshape(2 * k, 2 * k)
            return full[np.ix_(keep, keep)]

        return dense(p), dense(q)

    def response(self, omega: np.ndarray) -> np.ndarray:
        """G(jw), shape (len(omega), p, m), with closed-form 2x2 inverses."""
        omega = np.atleast_1d(np.asarray(omega, dtype=float))
        a = self.a
        out = np.empty((len(omega), self.d.shape[0], self.d.shape[1]), dtype=complex)
        # C_i adj(sI - A_i) B_i / det: the four products C_i[:, a] B_i[b, :] once, then per frequency
        cb = np.einsum("kpa,kbm->kabpm", self.c, self.b)  # (k, 2, 2, p, m)
        for start in range(0, len(omega), 256):
            s = 1j * omega[start: start + 256, None]  # (f, 1)
            m00, m11 = s - a[None, :, 0, 0], s - a[None, :, 1, 1]
            m01 = np.broadcast_to(-a[None, :, 0, 1], m00.shape)
            m10 = np.broadcast_to(-a[None, :, 1, 0], m00.shape)
            det = m00 * m11 - m01 * m10
            # inverse = [[m11, -m01], [-m10, m00]] / det
            weights = np.stack([m11, -m01, -m10, m00], axis=-1) / det[..., None]  # (f, k, 4)
            out[start: start + 256] = np.einsum("fkq,kqpm->fpm", weights, cb.reshape(cb.shape[0], 4, *cb.shape[3:])) + self.d
        return out

    def static_gain(self) -> np.ndarray:
        inv = np.linalg.inv(self.a)
        return self.d - np.einsum("kpa,kab,kbm->pm", self.c, inv, self.b)

    def poles(self) -> np.ndarray:
        values = np.linalg.eigvals(self.a)  # (k, 2)
        keep = np.ones_like(values, dtype=bool)
        keep[:, 1] = ~self.padded
        return values[keep]


def modal_form(model: SecondOrderModel, *, rigid_body_modes: int | None = None, tolerance: float = 1e-9):
    """(stable BlockDiagonal, marginal StateSpaceModel or None), or None if damping is not proportional.

    The marginal part holds the s = 0 pole of each rigid-body mode (and both states of a rigid
    mode without damping, a double integrator).
    """
    from ..analysis.modal import modal_analysis

    n = model.n_dof
    result = modal_analysis(model, modes=n, damped=False, rigid_body_modes=rigid_body_modes)
    phi = np.column_stack([m.shape for m in result.modes])
    omega = 2 * np.pi * result.frequencies_hz
    damping = model.damping.toarray() if hasattr(model.damping, "toarray") else model.damping
    modal_damping = phi.T @ damping @ phi
    diagonal = np.diag(modal_damping).copy()
    off = modal_damping - np.diag(diagonal)
    if np.max(np.abs(off), initial=0.0) > tolerance * max(np.max(np.abs(diagonal), initial=0.0), 1e-300):
        return None
    gb = phi.T @ model.input_matrix  # modal forces (n, m)
    cq, cv, ca = model.output_position @ phi, model.output_velocity @ phi, model.output_acceleration @ phi
    # acceleration outputs: eta'' = gb u - w^2 eta - c eta'
    c_eta = cq - ca * omega**2
    c_deta = cv - ca * diagonal
    d = ca @ gb
    stable_a, stable_b, stable_c, padded = [], [], [], []
    marginal_blocks = []
    for i in range(n):
        a_i = np.array([[0.0, 1.0], [-omega[i] ** 2, -diagonal[i]]])
        b_i = np.vstack([np.zeros((1, gb.shape[1])), gb[i][None, :]])
        c_i = np.column_stack([c_eta[:, i], c_deta[:, i]])
        if not result.modes[i].rigid_body:
            # states (w eta, eta'): the block [[0, w], [-w, -c]] is nearly normal for light damping, where the
            # companion form [[0, 1], [-w^2, -c]] is far from it (its 2x2 Gramians then ill-conditioned)
            w = omega[i]
            stable_a.append(np.array([[0.0, w], [-w, -diagonal[i]]]))
            stable_b.append(b_i)
            stable_c.append(np.column_stack([c_eta[:, i] / w, c_deta[:, i]]))
            padded.append(False)
            continue
        c_rigid = diagonal[i]
        if c_rigid <= 0:
            marginal_blocks.append((a_i, b_i, c_i))
            continue
        # eigenvectors of [[0, 1], [0, -c]]: (1, 0) for s = 0 and (1, -c) for s = -c
        vectors = np.array([[1.0, 1.0], [0.0, -c_rigid]])
        inverse = np.linalg.inv(vectors)
        bt, ct = inverse @ b_i, c_i @ vectors
        marginal_blocks.append((np.zeros((1, 1)), bt[:1], ct[:, :1]))
        stable_a.append(np.array([[-c_rigid, 0.0], [0.0, -1.0]]))
        stable_b.append(np.vstack([bt[1:], np.zeros((1, gb.shape[1]))]))
        stable_c.append(np.column_stack([ct[:, 1], np.zeros(ct.shape[0])]))
        padded.append(True)
    stable = BlockDiagonal(np.array(stable_a).reshape(-1, 2, 2), np.array(stable_b).reshape(-1, 2, gb.shape[1]),
                           np.array(stable_c).reshape(-1, c_eta.shape[0], 2), d, np.array(padded, dtype=bool),
                           model.input_names, model.output_names)
    marginal = None
    if marginal_blocks:
        size = sum(block[0].shape[0] for block in marginal_blocks)
        a = np.zeros((size, size))
        offset = 0
        for block_a, _, _ in marginal_blocks:
            k = block_a.shape[0]
            a[offset: offset + k, offset: offset + k] = block_a
            offset += k
        b = np.vstack([block[1] for block in marginal_blocks])
        c = np.hstack([block[2] for block in marginal_blocks])
        marginal = StateSpaceModel(a, b, c, np.zeros_like(d), tuple(f"marginal{i + 1}" for i in range(size)),
                                   model.input_names, model.output_names)
    return stable, marginal
