"""Stacked normal equations ``AᵀA x = Aᵀb``, factored by a Cholesky decomposition vectorised
over the stack.

For a stack of small matrices (``A`` of shape (N, r, u), u ≤ 6) LAPACK's per-matrix calls
(``numpy.linalg.inv``, ``solve``) cost microseconds each; the Cholesky factor ``M = L Lᵀ`` of
``M = AᵀA`` written entry by entry — ``L_jj = (M_jj − Σ_{k<j} L_jk²)^½``,
``L_ij = (M_ij − Σ_{k<j} L_ik L_jk) / L_jj`` — is ~u³/6 array operations over the whole stack,
an order of magnitude less. The least-squares solution of a full-column-rank ``A`` is
``x = M⁻¹ Aᵀ b`` (forward and back substitution); the normal equations square the condition
number, so they serve where cond₂(A) is moderate and their callers check it:
``‖M⁻¹‖₂ = ‖L⁻¹‖₂² ≤ ‖L⁻¹‖_F²`` and ``‖M‖₂ ≤ ‖M‖_F``, so

    cond₂(A) = cond₂(M)^½ ≤ κ = ‖M‖_F^½ ‖L⁻¹‖_F ≤ u cond₂(A)

(:meth:`Cholesky.bound`). A pivot that is not positive (M singular to working precision) makes
the sample's factor and bound NaN (:attr:`Cholesky.failed`).
"""

from __future__ import annotations

import numpy as np


#: Above this many unknowns the factor is LAPACK's (``numpy.linalg.cholesky`` over the stack,
#: then ``L⁻¹``): the entry-by-entry form costs ~u³/6 numpy calls, ~8 ms a factorisation at
#: u = 36 (a Stewart–Gough platform's component pairs), where LAPACK's loop in C takes
#: ~0.1 ms for a stack of a few hundred.
LAPACK_ABOVE = 10


class Cholesky:
    """``M = L Lᵀ`` for a stack ``M`` (N, u, u) of symmetric positive definite matrices.

    Attributes
    ----------
    failed : ndarray, shape (N,) bool
        A pivot was not positive and finite (M singular, or not finite).
    """

    def __init__(self, M):
        M = np.asarray(M, dtype=float)
        self.N, self.u = M.shape[0], M.shape[1]
        self.norm_M = np.sqrt(np.einsum("nij,nij->n", M, M))
        self.inverse = None
        if self.u > LAPACK_ABOVE:
            self._factor_lapack(M)
            return
        entries = np.ascontiguousarray(np.moveaxis(M, 0, -1))      # (u, u, N)
        u = self.u
        L = [[None] * u for _ in range(u)]
        inverse_diagonal = [None] * u
        failed = np.zeros(self.N, dtype=bool)
        with np.errstate(all="ignore"):
            for j in range(u):
                d = entries[j, j].copy()
                for k in range(j):
                    d -= L[j][k] * L[j][k]
                bad = ~(d > 0) | ~np.isfinite(d)
                failed |= bad
                root = np.sqrt(np.where(bad, np.nan, d))
                L[j][j] = root
                inverse_diagonal[j] = 1.0 / root
                for i in range(j + 1, u):
                    s = entries[i, j].copy()
                    for k in range(j):
                        s -= L[i][k] * L[j][k]
                    L[i][j] = s * inverse_diagonal[j]
        self.L = L
        self.inverse_diagonal = inverse_diagonal
        self.failed = failed

    def _factor_lapack(self, M):
        """``L`` by LAPACK over the stack and its inverse ``X = L⁻¹`` (N, u, u); a matrix that
        is not positive definite (or not finite) is marked failed and its ``X`` is NaN."""
        finite = np.isfinite(M).all(axis=(1, 2))
        eye = np.eye(self.u)
        stack = np.where(finite[:, None, None], M, eye)
        failed = ~finite
        try:
            L = np.linalg.cholesky(stack)
        except np.linalg.LinAlgError:      # some matrix is not positive definite: one by one
            L = np.empty_like(stack)
            for k in range(self.N):
                try:
                    L[k] = np.linalg.cholesky(stack[k])
                except np.linalg.LinAlgError:
                    L[k], failed[k] = eye, True
        X = np.linalg.inv(L)
        X[failed] = np.nan
        self.inverse, self.failed = X, failed

    def solve(self, c):
        """``M⁻¹ c`` for right-hand sides ``c`` (N, u): ``L y = c``, then ``Lᵀ x = y``."""
        if self.inverse is not None:
            X = self.inverse
            return np.einsum("nji,nj->ni", X, np.einsum("nij,nj->ni", X, c))
        L, d, u = self.L, self.inverse_diagonal, self.u
        y = [None] * u
        with np.errstate(all="ignore"):
            for i in range(u):
                s = c[:, i].copy()
                for k in range(i):
                    s -= L[i][k] * y[k]
                y[i] = s * d[i]
            x = np.empty((self.N, u))
            for i in reversed(range(u)):
                s = y[i].copy()
                for k in range(i + 1, u):
                    s -= L[k][i] * x[:, k]
                x[:, i] = s * d[i]
        return x

    def bound(self):
        """κ = ‖M‖_F^½ ‖L⁻¹‖_F, shape (N,): cond₂(A) ≤ κ ≤ u cond₂(A) for ``M = AᵀA``
        (module docstring); NaN where the factorisation failed."""
        if self.inverse is not None:
            X = self.inverse
            return np.sqrt(self.norm_M) * np.sqrt(np.einsum("nij,nij->n", X, X))
        L, d, u = self.L, self.inverse_diagonal, self.u
        X = [[None] * u for _ in range(u)]        # L⁻¹, lower triangular
        total = np.zeros(self.N)
        with np.errstate(all="ignore"):
            for j in range(u):
                X[j][j] = d[j]
                total += d[j] * d[j]
                for i in range(j + 1, u):
                    s = L[i][j] * X[j][j]
                    for k in range(j + 1, i):
                        s = s + L[i][k] * X[k][j]
                    X[i][j] = -s * d[i]
                    total += X[i][j] * X[i][j]
            return np.sqrt(self.norm_M) * np.sqrt(total)
