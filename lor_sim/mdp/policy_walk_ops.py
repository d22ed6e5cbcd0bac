"""PolicyWalk over a state reward ``r[x]``, incrementally (paper Method 4.2.2; R&A, Fig. 3).

:func:`lor_sim.mdp.birl.policy_walk` with ``reward="state"`` (and its default warm start) walks
with :class:`StateRewardWalk` in the loop of :func:`lor_sim.mdp.walk_chain.run_walk`.  A PolicyWalk step moves one reward coordinate, ``r' = r + d e_i``,
and carries the policy ``pi`` optimal for ``r``; what it needs follows from
``M = (I - gamma P_pi)^{-1}`` (``M[y, z]``: the expected discounted visits to ``z`` from ``y``
under ``pi``; ``P_pi[x, y] = P[pi(x), x, y]``):

* ``V^pi(.; r') = V^pi(.; r) + d M[:, i]``, one column of ``M`` (``O(n)``), and
  ``Q^pi(x, a; r') = r'(x) + gamma sum_y P_a(x, y) V^pi(y; r')`` (eq. (1b)), one product with
  the sparse rows of ``P`` (:class:`PairRows`; the recycling game's hold one entry each, but
  for the empty table's uniform restart).  Actions whose rows ``P[a, x, :]`` are equal have
  equal ``Q(x, a)`` for every state reward, so ``Q`` is kept once per distinct row (a *pair*
  ``u``; the game's many actions that leave a state as it is share one).  Small models keep the
  operator ``L[i, u] = Q^pi(u; e_i)`` instead and add ``d L[i]``.
* When ``pi`` is no longer greedy (up to :data:`GREEDY_TOLERANCE`), policy iteration from ``pi``
  is replayed step for step as :func:`~lor_sim.mdp.solvers.policy_iteration` runs it (switch
  where ``max_a Q`` beats ``Q(x, pi(x))`` by more than the tolerance, to the first maximising
  action).  A policy ``pi'`` that differs from ``pi`` in the ``k`` states ``S`` is evaluated by
  the Woodbury identity: with ``D = P_pi'[S, :] - P_pi[S, :]`` (``k x n``, few non-zero
  columns) and ``C = I_k - gamma D M[:, S]``, ``V^pi' = V^pi + M[:, S] C^{-1} gamma D V^pi``
  and ``gamma D V^pi = Q^pi[S, pi'] - Q^pi[S, pi]``: ``O(k^2 + nk + k^3)``, no ``n x n`` solve.
  A change of more than :data:`LEVEL_RANK` states is solved by :class:`LevelSystem` where the
  policy allows it (the game's always do: ``O(nnz)`` per right-hand side).
* An accepted move that changed the policy changes ``M`` by the same rank-``k`` term,
  ``M' = M + M[:, S] (C^{-1} gamma D M)``.  Large models keep these terms aside,
  ``M = M0 + U W``, and fold them into ``M0`` in one matrix product once their rank reaches
  their cap (at most :data:`LOW_RANK_CAP`); a change of more than half the states, or one
  solved by levels, inverts ``M`` afresh (by levels where it can).  A rejected move changes
  nothing.

Against drift: ``V`` and ``Q`` are recomputed from ``M`` and ``r`` every :data:`REFRESH_EVERY`
accepted moves and whenever the low-rank terms are folded, and the residual
``max |(I - gamma P_pi) V - r|`` is measured then; ``M`` is inverted afresh when it passes
:data:`RESIDUAL_TOLERANCE` or when the updates since the last inversion reach
:data:`REINVERT_RANK` ``n`` in rank.  Every decision of the walk is a comparison whose margin
(the tolerance; ``log u`` against a log-posterior difference) dwarfs the round-off, so the
chain is the one that evaluating every proposal from scratch gives.  The log-likelihood (R&A
eq. (3)) reads the pairs of the states the demonstration visits only.

Arrays: ``P[a, x, y]``, ``r[x]``, ``V[x]``, ``counts[x, a]`` (the demonstrated pairs), pair
arrays ``Q[u]`` (pairs ``u`` in state order), the carried policy ``pi[x]`` (the pair of its
action), ``MT[z, y] = M[y, z]`` (``M`` stored transposed, so that a column of ``M`` is a row).
Numpy only; nothing here knows the game.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

GREEDY_TOLERANCE = 1e-9
"""``pi`` counts as greedy for ``Q`` while no action beats ``pi(x)`` by more than this,
``max_a Q(x, a) <= Q(x, pi(x)) + tol`` in every state.  Exact ties therefore never
trigger a re-solve; the same tolerance is policy iteration's improvement threshold."""

REFRESH_EVERY = 256
"""Accepted moves between two recomputations of ``V`` and ``Q`` from ``M`` and ``r``."""
RESIDUAL_TOLERANCE = 1e-9
"""``M`` is inverted afresh when ``max |(I - gamma P_pi) V - r|`` exceeds this times ``1 + max |r|``."""
REINVERT_RANK = 16
"""... or once the rank-``k`` updates since its last inversion add up to this many times ``n``."""
DENSE_OPERATOR_LIMIT = 1 << 17
"""Models with ``n^2 n_actions`` up to this keep the operator ``L[i, u]`` and update ``M`` in
place; larger ones go through ``V`` and keep the updates of ``M`` low rank."""
LOW_RANK_CAP = 128
"""The most rank the low-rank terms ``U W`` of ``M`` gather before they are folded into ``M0``."""
LEVEL_RANK = 32
"""Policy changes of more states than this are evaluated by :class:`LevelSystem` where it applies."""
MAX_LEVELS = 64
MAX_DENSE_ROWS = 16
""":class:`LevelSystem` gives up on graphs deeper than ``MAX_LEVELS`` or with more dense rows."""


class Proposal(NamedTuple):
    """A move :class:`StateRewardWalk` evaluated (:meth:`~StateRewardWalk.propose`)."""

    Q: np.ndarray
    """``Q^pi'`` over the pairs."""
    diff: np.ndarray
    """``diff[u] = Q[u] - Q(x, pi'(x))``."""
    policy: np.ndarray | None
    """``pi'``, the policy policy iteration found (``None`` while ``pi`` stays greedy)."""
    V: np.ndarray | None
    """``V^pi'`` (``None`` on small models, which keep ``L``)."""
    factors: tuple | None
    """How ``pi'`` differs from ``pi`` (``None``: it does not), for :meth:`~StateRewardWalk.accept`."""

    @property
    def solved(self) -> bool:
        """Whether policy iteration was re-run."""
        return self.policy is not None


class PairRows:
    """The distinct rows ``P[a, x, :]`` of each state (*pairs* ``u``), and ``gamma P`` over them.

    Pairs are numbered in state order, ``start[x] <= u < start[x + 1]``, each named by its lowest
    action ``action[u]`` and counting ``multiplicity[u]`` actions; ``pair_of[x, a]`` is the pair
    of action ``a``.  Rows with few entries are stored padded to a common width (``cols[u, j]``,
    ``vals[u, j]``), the few with many (the game's restart, or all rows of a dense model) as a
    dense block, whichever is cheaper; :meth:`apply` is ``O(nnz)``.
    """

    def __init__(self, P: np.ndarray, scale: float) -> None:
        n_actions, n_states, _ = P.shape
        n_rows = n_actions * n_states  # row a * n + x is P[a, x, :]
        flat = np.flatnonzero(P != 0.0)
        row, y = np.divmod(flat, n_states)
        vals = P.reshape(-1)[flat]
        per_row = np.bincount(row, minlength=n_rows)
        widths = np.unique(np.concatenate([[0], per_row]))
        width = int(widths[int(np.argmin([np.where(per_row <= w, w, n_states).sum() for w in widths]))])
        sparse = per_row[row] <= width
        position = np.arange(row.size) - np.searchsorted(row, row)
        cols = np.zeros((n_rows, width), dtype=np.intp)
        vals_padded = np.zeros((n_rows, width))
        cols[row[sparse], position[sparse]] = y[sparse]
        vals_padded[row[sparse], position[sparse]] = vals[sparse]
        dense_rows = np.flatnonzero(per_row > width)
        dense = P[dense_rows // n_states, dense_rows % n_states]  # [row, y]
        # one key per row: equal keys <=> equal rows within a state (dense rows by the hash of
        # their bytes, then compared exactly: a collision can only fail to merge)
        key = np.concatenate([cols, vals_padded.view(np.int64), np.zeros((n_rows, 1), np.int64)], axis=1)
        if dense_rows.size:
            key[dense_rows, -1] = np.array([hash(row.tobytes()) for row in dense], dtype=np.int64)
        a, x = np.divmod(np.arange(n_rows), n_states)
        key = np.concatenate([x[:, None], key], axis=1)
        _, first, label = np.unique(key, axis=0, return_index=True, return_inverse=True)
        rep = first[label.ravel()]  # the lowest action's row with the same key (rows run a-major)
        for d in dense_rows:
            if rep[d] != d and not np.array_equal(P[a[d], x[d]], P[a[rep[d]], x[rep[d]]]):
                rep[d] = d
        reps = np.unique(rep)
        reps = reps[np.lexsort((a[reps], x[reps]))]  # pairs in state order, then action order
        pair_index = np.empty(n_rows, dtype=np.intp)
        pair_index[reps] = np.arange(reps.size)
        self.pair_of = pair_index[rep].reshape(n_actions, n_states).T.copy()  # [x, a]
        self.state, self.action = x[reps], a[reps]
        self.multiplicity = np.bincount(self.pair_of.ravel(), minlength=reps.size)
        self.start = np.searchsorted(self.state, np.arange(n_states))
        self.stop = np.append(self.start[1:], reps.size)
        self.n_pairs, self.width = reps.size, width
        self.cols, self.vals = cols[reps], vals_padded[reps] * scale
        if width == 1:
            self.cols, self.vals = self.cols[:, 0], self.vals[:, 0]
        self.is_dense = per_row[reps] > width
        self.dense_pairs = np.flatnonzero(self.is_dense)
        self.dense_index = np.cumsum(self.is_dense) - 1  # row of a dense pair in ``dense``
        self.has_dense = np.zeros(n_states, dtype=bool)  # states with a dense pair
        self.has_dense[self.state[self.dense_pairs]] = True
        self.dense_may_change = bool((self.has_dense & (self.stop - self.start > 1)).any())
        self.dense = P[self.action[self.dense_pairs], self.state[self.dense_pairs]] * scale
        if self.dense_pairs.size == 1:
            self.dense_pair, self.dense_row = int(self.dense_pairs[0]), self.dense[0]

    def apply(self, V: np.ndarray) -> np.ndarray:
        """``gamma (P V)[u] = gamma sum_y P[action[u], state[u], y] V[y]``, a fresh array."""
        if self.dense_pairs.size == self.n_pairs:
            return self.dense @ V
        if self.width == 1:
            out = self.vals * V[self.cols]
        elif self.width:
            out = np.einsum("uj,uj->u", self.vals, V[self.cols])
        else:
            out = np.zeros(self.n_pairs)
        if self.dense_pairs.size == 1:  # (its padded entries gave 0)
            out[self.dense_pair] = self.dense_row @ V
        elif self.dense_pairs.size:
            out[self.dense_pairs] += self.dense @ V
        return out

    def matrix(self) -> np.ndarray:
        """``gamma P[action[u], state[u], :]`` densely, ``[u, y]``."""
        out = np.zeros((self.n_pairs, self.start.size))
        if self.width == 1:
            out[np.arange(self.n_pairs), self.cols] = self.vals
        elif self.width:
            np.add.at(out, (np.arange(self.n_pairs)[:, None], self.cols), self.vals)
        out[self.dense_pairs] = self.dense
        return out


class LevelSystem:
    """``A = I - gamma P_pi`` for one policy (pairs ``pi[x]``), solved by substitution.

    When the policy's sparse rows, self-loops aside, form a graph without cycles (as in the
    recycling game, where every action keeps the objects or removes some) and only a few rows are
    dense (the game's restart), ``A^{-1} B`` takes one pass per level of that graph
    (successors first, ``X[x] = (B[x] + gamma sum_{y != x} P_pi(x, y) X[y]) / (1 - gamma
    P_pi(x, x))``, dense rows left as identity rows) and a rank-``d`` correction for the ``d``
    dense rows ``R`` (Woodbury again): ``O(nnz(P_pi) m + n d m)`` for ``m`` right-hand sides
    instead of ``O(n^3)``.  ``ok`` is false when the policy has no such structure.
    """

    def __init__(self, pairs: PairRows, pi: np.ndarray) -> None:
        n = pi.size
        x = np.arange(n)
        dense = pairs.is_dense[pi]
        self.dense_states = np.flatnonzero(dense)
        self.ok = self.dense_states.size <= MAX_DENSE_ROWS
        if not self.ok:
            return
        cols = pairs.cols[pi].reshape(n, -1) if pairs.width else np.zeros((n, 1), dtype=np.intp)
        vals = pairs.vals[pi].reshape(n, -1) if pairs.width else np.zeros((n, 1))
        loop = cols == x[:, None]
        self.inv_diag = 1.0 / np.where(dense, 1.0, 1.0 - (vals * loop).sum(axis=1))
        off = (vals != 0.0) & ~loop & ~dense[:, None]
        cols, vals = np.where(off, cols, x[:, None]), np.where(off, vals, 0.0)
        level = np.zeros(n, dtype=np.intp)
        for _ in range(MAX_LEVELS):
            deeper = np.where(off, level[cols] + 1, 0).max(axis=1)
            if np.array_equal(deeper, level):
                break
            level = deeper
        else:
            self.ok = False
            return
        order = np.argsort(level, kind="stable")
        bounds = np.searchsorted(level[order], np.arange(level.max() + 2))
        self.levels = []
        for lo, hi in zip(bounds[:-1], bounds[1:]):
            L = order[lo:hi]
            terms = [(cols[L, j], vals[L, j][:, None]) for j in range(cols.shape[1]) if off[L, j].any()]
            self.levels.append((L, terms, self.inv_diag[L][:, None]))
        self.R = pairs.dense[pairs.dense_index[pi[self.dense_states]]]  # [d, y], gamma included

    def _substitute(self, B: np.ndarray) -> np.ndarray:
        """``A_s^{-1} B`` (``B[x, m]``) for ``A_s``: ``A`` with its dense rows made identity rows."""
        X = np.zeros(B.shape)
        for L, terms, inv_diag in self.levels:
            acc = B[L]
            for c, v in terms:
                acc += v * X[c]
            acc *= inv_diag
            X[L] = acc
        return X

    def solve(self, b: np.ndarray) -> np.ndarray:
        """``A^{-1} b`` for a vector ``b[x]``."""
        X = self._substitute(b[:, None])
        if self.dense_states.size:
            unit = np.zeros((b.size, self.dense_states.size))
            unit[self.dense_states, np.arange(self.dense_states.size)] = 1.0
            Xd = self._substitute(unit)  # [x, d]
            X += Xd @ np.linalg.solve(np.eye(self.dense_states.size) - self.R @ Xd, self.R @ X)
        return X[:, 0]

    def inverse(self) -> np.ndarray:
        """``A^{-1}``, ``[x, y]``."""
        n = self.inv_diag.size
        X = np.zeros((n, n))
        for L, terms, inv_diag in self.levels:
            if terms:
                acc = terms[0][1] * X[terms[0][0]]
                for c, v in terms[1:]:
                    acc += v * X[c]
                acc *= inv_diag
                X[L] = acc
            X[L, L] += inv_diag[:, 0]
        if self.dense_states.size:
            Xd = X[:, self.dense_states]
            X += Xd @ np.linalg.solve(np.eye(self.dense_states.size) - self.R @ Xd, self.R @ X)
        return X


class StateRewardWalk:
    """What PolicyWalk carries over ``r[x]``: ``pi``, ``M`` (``MT0`` and ``U W``), ``V^pi``, ``Q^pi``.

    ``P[a, x, y]`` is the model, ``r[x]`` the current reward (owned, changed in place),
    ``counts[x, a]`` the demonstration and ``alpha`` the confidence of §4.4
    (:meth:`log_likelihood`).  The carried policy ``pi[x]`` (a pair per state) starts at action 0
    everywhere, as policy iteration does; :meth:`begin` makes it optimal for ``r``.
    :meth:`propose` evaluates ``r + d e_i`` and changes nothing; :meth:`accept` moves there.
    """

    is_reference = False
    """Its log posteriors differ from the cached-operator walk's by round-off (see
    :func:`lor_sim.mdp.walk_chain.map_index`)."""

    def __init__(self, P: np.ndarray, gamma: float, r: np.ndarray, counts: np.ndarray, alpha: float) -> None:
        self.P, self.gamma = P, float(gamma)
        self.n_actions, self.n_states, _ = P.shape
        n = self.n_states
        self.pairs = pairs = PairRows(P, self.gamma)
        self.x = np.arange(n)
        self.r = np.array(r, dtype=float)
        self.r_list = self.r.tolist()  # the same, read one entry at a time
        self.r_pairs = self.r[pairs.state]  # r(x) for every pair (x, a)
        self.pi = pairs.pair_of[:, 0].copy()
        self.pi_pairs = self.pi[pairs.state]  # the policy's pair in the state of each pair
        self.pair_start, self.pair_stop = pairs.start.tolist(), pairs.stop.tolist()  # of each state
        self.small = n * n * self.n_actions <= DENSE_OPERATOR_LIMIT
        cap = 0 if self.small else int(np.clip(n // 16, 16, LOW_RANK_CAP))
        self.UT, self.WT = np.zeros((cap, n)), np.zeros((n, cap))  # M = M0 + UT[:K].T @ WT[:, :K].T
        self.K = 0
        if self.small:
            self.P_pairs = pairs.matrix()  # [u, y], gamma included
            self.L_identity = (pairs.state[None, :] == self.x[:, None]).astype(float)  # [i, u]
        visited = counts.sum(axis=1) > 0
        self.visited_pairs = np.flatnonzero(visited[pairs.state])
        if self.visited_pairs.size >= 0.9 * pairs.n_pairs:  # cheaper to read every pair
            self.visited_pairs, visited = None, np.ones(n, dtype=bool)
        pair_counts = np.bincount(pairs.pair_of.ravel(), weights=counts.ravel(), minlength=pairs.n_pairs)
        log_multiplicity = np.log(pairs.multiplicity)
        owner = pairs.state
        if self.visited_pairs is not None:
            pair_counts, log_multiplicity = pair_counts[self.visited_pairs], log_multiplicity[self.visited_pairs]
            owner = owner[self.visited_pairs]
        self.pair_counts = pair_counts
        self.visited_owner = np.cumsum(np.diff(owner, prepend=-1) != 0) - 1  # visited state of each pair
        self.owner_starts = np.flatnonzero(np.diff(self.visited_owner, prepend=-1))  # pairs sorted by owner
        self.per_state = counts.sum(axis=1)[visited]
        self.log_multiplicity = log_multiplicity if log_multiplicity.any() else None
        self.alpha = float(alpha)
        self.n_inversions = self.n_folds = self.total_rank = 0
        self._invert()

    # ------------------------------------------------------------------ M, and keeping it honest

    def _invert(self) -> None:
        """``M`` afresh (``MT0 = (I - gamma P_pi)^{-T}``, no low-rank terms), then :meth:`_refresh`."""
        system = LevelSystem(self.pairs, self.pi)
        if system.ok:
            self.MT0 = np.ascontiguousarray(system.inverse().T)
        else:
            A = self.P[self.pairs.action[self.pi], self.x] * -self.gamma
            A[self.x, self.x] += 1.0
            self.MT0 = np.linalg.inv(A.T)
        self.K = self.rank_since_inversion = 0
        self.n_inversions += 1
        if self.small:
            self.L = self.MT0 @ self.P_pairs.T + self.L_identity  # L[i, u] = Q^pi(u; e_i)
        self._refresh(check=False)

    def _refresh(self, check: bool = True) -> None:
        """``V = M r`` and ``Q`` afresh; re-invert ``M`` if ``V``'s residual has grown."""
        self.V = self.MT0.T @ self.r
        if self.K:
            self.V += self.UT[: self.K].T @ (self.WT[:, : self.K].T @ self.r)
        self.Q = self.q_of(self.V, self.r_pairs)
        self.since_refresh = 0
        if check:  # Q(x, pi(x)) = r(x) + gamma (P_pi V)(x)
            if np.abs(self.V - self.Q[self.pi]).max() > RESIDUAL_TOLERANCE * (1.0 + np.abs(self.r).max()):
                self._invert()

    def _columns(self, S) -> np.ndarray:
        """``M[:, S]`` as rows, ``[s, y]`` (``S`` an index or an index array)."""
        rows = self.MT0[S]
        return rows + self.WT[S, : self.K] @ self.UT[: self.K] if self.K else rows

    def _rows(self, idx: np.ndarray) -> np.ndarray:
        """``M[idx, :]``, ``[c, z]``."""
        rows = np.take(self.MT0, idx, axis=1).T
        return rows + self.UT[: self.K, idx].T @ self.WT[:, : self.K].T if self.K else rows

    def _block(self, idx: np.ndarray, S: np.ndarray) -> np.ndarray:
        """``M[idx][:, S]``, ``[c, s]``."""
        block = self.MT0[S[:, None], idx].T
        return block + self.UT[: self.K, idx].T @ self.WT[S, : self.K].T if self.K else block

    def q_of(self, V: np.ndarray, r_pairs: np.ndarray) -> np.ndarray:
        """``Q[u] = r(x) + gamma sum_y P_a(x, y) V(y)`` for the pairs ``u = (x, a)`` (eq. (1b))."""
        Q = self.pairs.apply(V)
        Q += r_pairs
        return Q

    # ------------------------------------------------------------------ policy iteration

    def _change(self, new: np.ndarray, old: np.ndarray, rows_of, S: np.ndarray) -> np.ndarray:
        """``gamma D X``, ``[k, m]``, for ``D = P[new] - P[old]`` (pair rows of the states ``S``)
        and ``X[y, m]`` read by ``rows_of(idx) = X[idx, :]``."""
        pairs = self.pairs
        if pairs.width and not pairs.has_dense[S].any():
            k = new.size
            X = rows_of(np.concatenate([pairs.cols[new].ravel(), pairs.cols[old].ravel()]))
            if pairs.width == 1:
                return pairs.vals[new][:, None] * X[:k] - pairs.vals[old][:, None] * X[k:]
            X = X.reshape(2, k, pairs.width, -1)
            return np.einsum("kw,kwm->km", pairs.vals[new], X[0]) - np.einsum("kw,kwm->km", pairs.vals[old], X[1])
        S, action = pairs.state[new], pairs.action
        D = (self.P[action[new], S] - self.P[action[old], S]) * self.gamma  # [k, y]
        cols = np.flatnonzero(np.any(D != 0.0, axis=0))
        return D[:, cols] @ rows_of(cols)

    def _evaluate(self, S: np.ndarray, new: np.ndarray, old: np.ndarray, V_pi: np.ndarray, Q_pi: np.ndarray):
        """``(V^pi', C)`` for ``pi'`` = ``pi`` but the pairs ``new`` in the states ``S`` (``old``
        before), by Woodbury: ``C = I - gamma D M[:, S]``, ``V^pi' = V^pi + M[:, S] C^{-1} gamma D V^pi``
        with ``gamma D V^pi = Q^pi[new] - Q^pi[old]``."""
        pairs, K = self.pairs, self.K
        fast = pairs.width == 1 and not (pairs.dense_may_change and pairs.has_dense[S].any())
        if fast and S.size == 1:  # one state: M[:, s] and two of its entries
            s, u, w = S[0], new[0], old[0]
            column = self._columns(s)
            c = 1.0 - (pairs.vals[u] * column[pairs.cols[u]] - pairs.vals[w] * column[pairs.cols[w]])
            return V_pi + ((Q_pi[u] - Q_pi[w]) / c) * column, np.array([[c]])
        rows = self.MT0[S]  # [s, y] = M0[y, S_s]
        WS = self.WT[S, :K] if K else None
        if fast:
            k = S.size  # one entry a row: gamma D M[:, S] reads M[successor, S]
            idx = np.concatenate((pairs.cols[new], pairs.cols[old]))
            B = rows[:, idx]  # [s, c] = M[idx_c, S_s]
            if K:
                B += WS @ self.UT[:K, idx]
            C = (B[:, k:] * pairs.vals[old] - B[:, :k] * pairs.vals[new]).T
            C.flat[:: k + 1] += 1.0
        else:
            C = np.eye(S.size) - self._change(new, old, lambda idx: self._block(idx, S), S)
        z = _solve(C, Q_pi[new] - Q_pi[old])
        V = V_pi + z @ rows
        if K:
            V += (z @ WS) @ self.UT[:K]
        return V, C

    def solve(self, r: np.ndarray, r_pairs: np.ndarray, V: np.ndarray, Q: np.ndarray, diff: np.ndarray):
        """Policy iteration for ``r`` (``r_pairs`` per pair) from the carried ``pi``, given ``V =
        V^pi(.; r)``, its pair values ``Q`` and ``diff = Q - Q(x, pi(x))``: the steps of
        :func:`~lor_sim.mdp.solvers.policy_iteration` with ``policy0=pi``, ``atol=GREEDY_TOLERANCE``.
        Returns the :class:`Proposal` of the policy it ends with, as :meth:`propose`."""
        pairs, pi, factors, V_pi, Q_pi = self.pairs, self.pi, None, V, Q
        better = (diff > GREEDY_TOLERANCE).nonzero()[0]  # pairs beating the policy by the tolerance
        while better.size:
            pi = pi.copy()
            owner = pairs.state[better]
            first = owner[1:] != owner[:-1]
            if first.all():  # one better pair per state: it is the first maximising one
                pi[owner] = better
            else:  # to the first maximising pair
                first = np.concatenate(([True], first))
                q = Q[better]
                starts = np.nonzero(first)[0]
                peak = np.maximum.reduceat(q, starts)
                tops = np.nonzero(q >= peak[np.cumsum(first) - 1])[0]
                pi[owner[starts]] = better[tops[np.searchsorted(tops, starts)]]
            S = (pi != self.pi).nonzero()[0]
            new, old = pi[S], self.pi[S]
            system = LevelSystem(pairs, pi) if S.size > LEVEL_RANK else None
            if system is not None and system.ok:
                factors = (S, None, None, None)
                V = system.solve(r)
            else:
                V, C = self._evaluate(S, new, old, V_pi, Q_pi)
                factors = (S, new, old, C)
            Q = self.q_of(V, r_pairs)
            diff = Q - Q[pi[pairs.state]]
            better = (diff > GREEDY_TOLERANCE).nonzero()[0]
        return Proposal(Q, diff, pi, V, factors)

    # ------------------------------------------------------------------ PolicyWalk

    def propose(self, i: int, value: float) -> Proposal:
        """Evaluate ``r'`` (``r`` with ``r[i] = value``), changing nothing: its :class:`Proposal`,
        with ``pi'`` the optimal policy policy iteration finds from ``pi``."""
        d = value - self.r_list[i]
        here = slice(self.pair_start[i], self.pair_stop[i])
        V = None
        if self.small:
            Q = self.Q + d * self.L[i]
        else:
            V = self.V + d * self._columns(i)
            Q = self.q_of(V, self.r_pairs)
            Q[here] += d
        diff = Q - Q[self.pi_pairs]
        if np.maximum.reduce(diff) <= GREEDY_TOLERANCE:
            return Proposal(Q, diff, None, V, None)
        r, r_pairs = self.r.copy(), self.r_pairs.copy()
        r[i] = r_pairs[here] = value
        return self.solve(r, r_pairs, Q[self.pi] if V is None else V, Q, diff)

    def log_likelihood(self, proposal: Proposal) -> float:
        """R&A eq. (3), ``sum_{x,a} N[x, a] [alpha Q(x, a) - log sum_b exp(alpha Q(x, b))]``, from
        the proposal's ``diff[u] = Q[u] - Q(x, pi(x))`` (the sum is unchanged by a shift of each
        state's ``Q``; with ``pi`` greedy, ``diff <= tol`` keeps ``exp`` in range).  Overwrites
        ``diff``."""
        if not self.per_state.size:
            return 0.0
        diff = proposal.diff
        scaled = diff if self.visited_pairs is None else diff[self.visited_pairs]
        if self.alpha != 1.0:
            scaled *= self.alpha
        linear = self.pair_counts @ scaled
        if self.log_multiplicity is not None:
            scaled += self.log_multiplicity
        np.exp(scaled, out=scaled)
        norm = np.add.reduceat(scaled, self.owner_starts)  # each state's pairs are contiguous
        np.log(norm, out=norm)
        return float(linear - self.per_state @ norm)

    def accept(self, i: int, value: float, proposal) -> None:
        """Move to the proposal ``r[i] = value`` that :meth:`propose` returned."""
        Q, _, pi, V, factors = proposal
        self.r[i] = self.r_list[i] = value
        self.r_pairs[self.pair_start[i] : self.pair_stop[i]] = value
        self.Q = Q
        self.since_refresh += 1
        if V is not None:
            self.V = V
        if factors is None:
            if self.since_refresh >= REFRESH_EVERY:
                self._refresh()
            return
        self.pi, self.pi_pairs = pi, pi[self.pairs.state]
        S, new, old, C = factors
        k = S.size
        self.total_rank += k
        if new is None or 2 * k > self.n_states or self.rank_since_inversion >= REINVERT_RANK * self.n_states:
            self._invert()
            return
        MS = self._columns(S)  # [k, y]
        W = _solve(C, self._change(new, old, self._rows, S))  # [k, z]: M' = M + M[:, S] W
        self.rank_since_inversion += k
        if self.small:
            self.MT0 += W.T @ MS
            self.L += W.T @ (MS @ self.P_pairs.T)
            self.V = Q[pi]
        elif self.K + k <= self.UT.shape[0]:
            self.UT[self.K : self.K + k] = MS
            self.WT[:, self.K : self.K + k] = W.T
            self.K += k
        else:
            if self.K:
                self.MT0 += self.WT[:, : self.K] @ self.UT[: self.K]
            self.MT0 += W.T @ MS
            self.K = 0
            self.n_folds += 1
            self._refresh()

    def begin(self) -> float:
        """Make the carried policy optimal for ``r`` (policy iteration from action 0 everywhere, as
        :func:`~lor_sim.mdp.solvers.policy_iteration` starts) and return the log-likelihood there."""
        solved = self.solve(self.r.copy(), self.r_pairs.copy(), self.V, self.Q, self.Q - self.Q[self.pi][self.pairs.state])
        if solved.factors is not None:
            self.accept(0, self.r[0], solved)
        return self.log_likelihood(Proposal(self.Q, self.Q - self.Q[self.pi_pairs], None, None, None))

    def policy_actions(self) -> np.ndarray:
        """The carried policy as one action per state (an action of each state's pair)."""
        return self.pairs.action[self.pi]

    def expand(self, Q: np.ndarray) -> np.ndarray:
        """Pair values ``Q[u]`` as ``Q[x, a]``."""
        return Q[self.pairs.pair_of]


def _solve(C: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``C^{-1} b`` (``np.linalg.solve``; ``1 x 1`` and ``2 x 2`` systems by hand, for speed)."""
    if C.shape[0] == 1:
        return b / C[0, 0]
    if C.shape[0] == 2:
        (a, c), (d, e) = C.tolist()
        det = a * e - c * d
        return np.array([e * b[0] - c * b[1], a * b[1] - d * b[0]]) / det
    return np.linalg.solve(C, b)
