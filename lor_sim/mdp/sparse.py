"""Finite MDPs with sparse transitions, for models too large for a dense ``P[a, x, y]``.

Array layout, as in the rest of :mod:`lor_sim.mdp`:

* ``P[a, x, y]`` -- probability of moving from state ``x`` to ``y`` under action ``a``.  A
  :class:`SparseModel` stores it as one scipy.sparse CSR array ``rows`` of shape
  ``(n_actions * n_states, n_states)`` whose row ``a * n_states + x`` is ``P[a, x, :]``
  (``P.reshape(n_actions * n_states, n_states)`` for a dense ``P``), in canonical form:
  columns sorted within each row, no duplicates, no stored zeros;
* ``r[x]`` -- reward of state ``x``;
* ``V[x]``, ``Q[x, a]``, ``policy[x]``.

A game with deterministic moves and one random restart row (the recycling game at six
slots: 4 096 states, 18 actions, a 2.4 GB dense ``P``) holds about two entries per state
and action here.  :func:`lor_sim.mdp.solvers.value_iteration` (exact, Howard
improvement with sparse LU solves), :func:`~lor_sim.mdp.solvers.policy_matrix`,
:func:`~lor_sim.mdp.solvers.policy_evaluation`, :func:`~lor_sim.mdp.solvers.q_from_v` and
:func:`lor_sim.mdp.qlearning.q_learning` accept a :class:`SparseModel` wherever they take
``P``; the other solvers need the dense array and say so.

numpy and scipy.sparse only (scipy is imported on first use, so importing
:mod:`lor_sim.mdp` stays cheap); nothing here knows the recycling game.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING, Any, Mapping

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    import scipy.sparse

ROW_SUM_ATOL = 1e-8
"""Largest ``|sum_y P[a, x, y] - 1|`` accepted (as :func:`lor_sim.mdp.solvers.validate_model`)."""


def _sp():
    import scipy.sparse

    return scipy.sparse


@dataclass(frozen=True, eq=False)
class SparseModel:
    """Validated sparse transitions ``P[a, x, y]`` (module docstring for the layout).

    ``SparseModel(rows, n_actions)`` takes any scipy.sparse matrix or array of shape
    ``(n_actions * n_states, n_states)`` (row ``a * n_states + x`` = ``P[a, x, :]``) and
    keeps a read-only canonical CSR copy.  Construction raises ``ValueError`` naming the
    action, state and values of the first non-finite or negative entry or of the first
    row that does not sum to one (within :data:`ROW_SUM_ATOL`).  See also
    :meth:`from_dense`, :meth:`from_csr`, :meth:`from_successors`.
    """

    rows: "scipy.sparse.csr_array"
    n_actions: int

    def __post_init__(self) -> None:
        sp = _sp()
        if not sp.issparse(self.rows):
            raise TypeError(
                f"rows must be a scipy.sparse matrix or array of shape (n_actions * n_states, n_states), "
                f"got {type(self.rows).__name__}; for a dense P[a, x, y] use SparseModel.from_dense"
            )
        n_actions = self.n_actions
        if isinstance(n_actions, bool) or not isinstance(n_actions, (int, np.integer)) or n_actions < 1:
            raise ValueError(f"n_actions must be a positive integer, got {n_actions!r}")
        n_actions = int(n_actions)
        if len(self.rows.shape) != 2:
            raise ValueError(f"rows must be 2-D (n_actions * n_states, n_states), got shape {self.rows.shape}")
        n_rows, n_states = self.rows.shape
        if n_states == 0 or n_rows != n_actions * n_states:
            raise ValueError(
                f"rows must have shape (n_actions * n_states, n_states) = ({n_actions} * {n_states}, "
                f"{n_states}) for {n_actions} actions, got {self.rows.shape}"
            )
        rows = sp.csr_array(self.rows, dtype=float, copy=True)
        rows.sum_duplicates()  # canonical: sorted columns, no duplicates
        self._check_entries(rows, n_states)
        rows.eliminate_zeros()
        sums = np.asarray(rows.sum(axis=1)).ravel()
        bad = np.flatnonzero(np.abs(sums - 1.0) > ROW_SUM_ATOL)
        if bad.size:
            a, x = divmod(int(bad[0]), n_states)
            lo, hi = rows.indptr[bad[0]], rows.indptr[bad[0] + 1]
            entries = {int(y): float(p) for y, p in zip(rows.indices[lo:hi][:8], rows.data[lo:hi][:8])}
            more = f" and {hi - lo - 8} more" if hi - lo > 8 else ""
            raise ValueError(
                f"row P[a={a}, x={x}, :] sums to {float(sums[bad[0]])!r}, not 1 "
                f"(non-zero entries y: p = {entries or 'none'}{more})"
            )
        for array in (rows.data, rows.indices, rows.indptr):
            array.flags.writeable = False
        object.__setattr__(self, "rows", rows)
        object.__setattr__(self, "n_actions", n_actions)

    @staticmethod
    def _check_entries(rows: Any, n_states: int) -> None:
        for test, what in ((lambda d: ~np.isfinite(d), "is not finite"), (lambda d: d < 0, "is negative")):
            bad = np.flatnonzero(test(rows.data))
            if bad.size:
                k = int(bad[0])
                row = int(np.searchsorted(rows.indptr, k, side="right")) - 1
                a, x = divmod(row, n_states)
                raise ValueError(f"P[a={a}, x={x}, y={int(rows.indices[k])}] = {rows.data[k]} {what}")

    # ------------------------------------------------------------ constructors

    @classmethod
    def from_csr(cls, rows: Any, n_actions: int) -> "SparseModel":
        """The model of a sparse ``rows[a * n + x, y] = P[a, x, y]`` (same as the constructor)."""
        return cls(rows, n_actions)

    @classmethod
    def from_dense(cls, P: np.ndarray) -> "SparseModel":
        """The model of a dense ``P[a, x, y]``; ``.dense()`` gives ``P`` back exactly."""
        P = np.asarray(P, dtype=float)
        if P.ndim != 3 or P.shape[1] != P.shape[2]:
            raise ValueError(f"P must have shape (n_actions, n_states, n_states), got {P.shape}")
        n_actions, n_states, _ = P.shape
        if n_actions == 0 or n_states == 0:
            raise ValueError(f"P must have at least one action and one state, got {P.shape}")
        return cls(_sp().csr_array(P.reshape(n_actions * n_states, n_states)), n_actions)

    @classmethod
    def from_successors(
        cls, successors: np.ndarray, distributions: Mapping[int, np.ndarray] | None = None
    ) -> "SparseModel":
        """A model whose moves are deterministic except at some states.

        ``successors[a, x]`` is the next state of ``x`` under ``a``, or ``-1`` where the
        next state is random: then ``distributions[x]`` (a probability vector over the
        ``n_states`` states) is ``P[a, x, :]``.  ``ValueError`` for a successor out of
        range or a ``-1`` with no distribution.
        """
        nxt = np.asarray(successors)
        if nxt.ndim != 2 or nxt.shape[0] == 0 or nxt.shape[1] == 0 or not np.issubdtype(nxt.dtype, np.integer):
            raise ValueError(f"successors must be a non-empty integer array [a, x], got {nxt.dtype} {nxt.shape}")
        n_actions, n_states = nxt.shape
        distributions = dict(distributions or {})
        bad = np.argwhere((nxt < -1) | (nxt >= n_states))
        if bad.size:
            a, x = bad[0]
            raise ValueError(f"successors[a={a}, x={x}] = {nxt[a, x]} is not a state (0..{n_states - 1}) or -1")
        a_det, x_det = np.nonzero(nxt >= 0)
        row_parts = [a_det * n_states + x_det]
        col_parts = [nxt[a_det, x_det]]
        data_parts = [np.ones(a_det.size)]
        for x in np.unique(np.nonzero(nxt < 0)[1]):
            x = int(x)
            if x not in distributions:
                raise ValueError(f"successors[:, x={x}] has -1 but distributions gives no row for state {x}")
            p = np.asarray(distributions[x], dtype=float)
            if p.shape != (n_states,):
                raise ValueError(f"distributions[{x}] must have shape ({n_states},), got {p.shape}")
            cols = np.flatnonzero(p)
            for a in np.flatnonzero(nxt[:, x] < 0):
                row_parts.append(np.full(cols.size, a * n_states + x))
                col_parts.append(cols)
                data_parts.append(p[cols])
        coo = _sp().coo_array(
            (np.concatenate(data_parts), (np.concatenate(row_parts), np.concatenate(col_parts))),
            shape=(n_actions * n_states, n_states),
        )
        return cls(coo.tocsr(), n_actions)

    # ------------------------------------------------------------ views

    @property
    def n_states(self) -> int:
        return self.rows.shape[1]

    @property
    def shape(self) -> tuple[int, int, int]:
        """``(n_actions, n_states, n_states)``: the shape of the dense ``P``."""
        return (self.n_actions, self.n_states, self.n_states)

    @property
    def nnz(self) -> int:
        return int(self.rows.nnz)

    def dense(self) -> np.ndarray:
        """The dense ``P[a, x, y]`` (``n_actions * n_states**2`` floats: small models only)."""
        return self.rows.toarray().reshape(self.shape)

    def __repr__(self) -> str:
        return f"SparseModel(n_actions={self.n_actions}, n_states={self.n_states}, nnz={self.nnz})"

    # ------------------------------------------------------------ algebra

    def expected(self, V: np.ndarray) -> np.ndarray:
        """``E[a, x] = sum_y P[a, x, y] V[y]`` for one value vector ``V[y]``."""
        V = np.asarray(V, dtype=float)
        if V.shape != (self.n_states,):
            raise ValueError(f"V must have shape ({self.n_states},) for a SparseModel, got {V.shape}")
        return (self.rows @ V).reshape(self.n_actions, self.n_states)

    def q_values(self, r: np.ndarray, gamma: float, V: np.ndarray) -> np.ndarray:
        """``Q[x, a] = r(x) + gamma * sum_y P_a(x, y) V(y)`` (eq. (1b)); ``r`` may be ``R[x, a]``."""
        r = np.asarray(r, dtype=float)
        return (r if r.ndim == 2 else r[:, None]) + gamma * self.expected(V).T

    def _policy(self, policy: np.ndarray) -> np.ndarray:
        policy = np.asarray(policy)
        if policy.shape != (self.n_states,) or not np.issubdtype(policy.dtype, np.integer):
            raise ValueError(f"policy must be {self.n_states} action indices, got {policy.dtype} {policy.shape}")
        if policy.size and (policy.min() < 0 or policy.max() >= self.n_actions):
            raise ValueError(f"policy actions must lie in 0..{self.n_actions - 1}")
        return policy

    def policy_matrix(self, policy: np.ndarray) -> "scipy.sparse.csr_array":
        """``P_pi[x, y] = P[policy[x], x, y]`` as a CSR array ``(n_states, n_states)``."""
        policy = self._policy(policy)
        return self.rows[policy * self.n_states + np.arange(self.n_states), :]

    def policy_value(self, policy: np.ndarray, r: np.ndarray, gamma: float) -> np.ndarray:
        """Exact ``V^pi = (I - gamma P_pi)^{-1} r`` by a sparse LU solve (``spsolve``)."""
        sp = _sp()
        from scipy.sparse.linalg import spsolve

        r = np.asarray(r, dtype=float)
        if r.shape != (self.n_states,):
            raise ValueError(f"r must have shape ({self.n_states},) to match the model, got {r.shape}")
        system = sp.eye_array(self.n_states, format="csc") - gamma * self.policy_matrix(policy).tocsc()
        return np.asarray(spsolve(system.tocsc(), r), dtype=float).reshape(self.n_states)

    # ------------------------------------------------------------ sampling

    @cached_property
    def _cdf(self) -> np.ndarray:
        """Within-row cumulative sums of ``rows.data``: entry ``k`` of row ``i`` holds
        ``P[i, c_0] + ... + P[i, c_k]``, summed left to right as ``np.cumsum`` does on the
        dense row (whose zeros add exactly), so these are the dense CDF's floats."""
        rows = self.rows
        lengths = np.diff(rows.indptr)
        cdf = np.empty(rows.nnz)
        for length in np.unique(lengths):
            which = np.flatnonzero(lengths == length)
            k = rows.indptr[which][:, None] + np.arange(length)
            cdf[k] = np.cumsum(rows.data[k], axis=1)
        cdf.flags.writeable = False
        return cdf

    @cached_property
    def _representative(self) -> np.ndarray:
        """``rep[row]``: the first row with the same entries as ``row`` (itself if none), so that
        the sampler searches each distinct distribution once (the game's restart is one row per
        action, all alike)."""
        rows = self.rows
        rep = np.arange(rows.shape[0])
        first: dict[bytes, int] = {}
        for row in np.flatnonzero(np.diff(rows.indptr) > 1):
            start, stop = rows.indptr[row], rows.indptr[row + 1]
            key = rows.indices[start:stop].tobytes() + rows.data[start:stop].tobytes()
            rep[row] = first.setdefault(key, int(row))
        rep.flags.writeable = False
        return rep

    def sample_next_states(self, a: np.ndarray, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Inverse-CDF sampling ``y ~ P[a, x, :]`` for a batch, given uniforms ``u``.

        Exactly the dense sampler :func:`lor_sim.mdp.qlearning.sample_next_states`
        (``y = min(#{y : cdf[a, x, y] <= u}, n - 1)``): with the row's sorted columns
        ``c_k`` and cumulative sums ``s_k`` (:attr:`_cdf`), ``y = c_m`` for the first ``m``
        with ``s_k > u``, or ``n - 1`` if there is none.  One-entry rows are settled
        directly; the others with one ``searchsorted`` per distinct row drawn.
        """
        rows = self.rows
        cdf = self._cdf
        row = np.asarray(a, dtype=np.int64) * self.n_states + np.asarray(x, dtype=np.int64)
        u = np.asarray(u, dtype=float)
        lo = rows.indptr[row]
        hi = rows.indptr[row + 1]
        y = np.where(cdf[lo] > u, rows.indices[lo], self.n_states - 1).astype(np.int64)  # one-entry rows
        multi = np.flatnonzero(hi - lo > 1)
        if multi.size:
            reps = self._representative[row[multi]]
            for r in np.unique(reps):  # few distinct distributions (the game's: the restart)
                which = multi[reps == r]
                start, stop = rows.indptr[r], rows.indptr[r + 1]
                m = np.searchsorted(cdf[start:stop], u[which], side="right")  # the first s_k > u
                y[which] = np.where(m < stop - start, rows.indices[start + np.minimum(m, stop - start - 1)],
                                    self.n_states - 1)
        return y


def require_dense(P: Any, where: str) -> None:
    """``TypeError`` if ``P`` is a :class:`SparseModel`: ``where`` needs the dense array."""
    if isinstance(P, SparseModel):
        raise TypeError(
            f"{where} needs a dense P[a, x, y] and got a {P!r}; value_iteration, policy_matrix, "
            f"policy_evaluation, q_from_v and q_learning take a SparseModel, or use P.dense() "
            f"on a small model"
        )
