"""A batched numpy sum tree with a min tree alongside, for proportional prioritized replay (docs/algorithm.md 7).

In the style of Dopamine's ``sum_tree.py``. A batch of queries and a batch of writes each run in one
compiled loop (numba): the tree is memory-bound, and per-level numpy calls cost more than the scalar
work itself; so does a stratified draw, prefix sums of the wide root included. Bulk rebuilds
(``build``) stay in numpy.

Layout
------
Both trees are binary trees stored in heap order, interleaved in one C-order float64 array ``_nodes``
of shape ``(2 * P, 2)``: ``_nodes[i, 0]`` is node ``i`` of the sum tree, ``_nodes[i, 1]`` the same node
of the min tree, so a write finds both in the cache line its query loaded. ``P`` is the smallest
power of two ``>= capacity``: the children of node ``i`` are ``2 i`` and ``2 i + 1``, leaf ``j`` is
node ``P + j``. Leaves ``capacity <= j < P`` are padding. Any capacity works, at the cost of at most
twice the memory: 32 bytes per leaf of ``P``.

The root is wide: instead of the top ``log2(R)`` levels of a binary tree it has ``R = root_width``
children, nodes ``R .. 2 R - 1``, and is not stored. A query finds its child in their cumulative sums
(``R + 1`` values, computed per query: a ``searchsorted``, or one merge walk for a batch of ascending
queries), which replaces ``log2(R)`` levels of descent; an update stops at the children, which saves
as many levels of propagation. ``root_width=1`` is the plain binary tree. Nodes above the children
(heap indices ``1 .. R - 1``) are unused.

Invariants
----------
- Every leaf of the sum tree is finite and ``>= 0``. A leaf of value 0 is *empty*: it is never
  returned by a query and does not count in the minimum. Padding leaves are always empty.
- Every stored internal node of the sum tree is exactly ``fl(left + right)`` of its children. Updates
  recompute parents from children (never by propagating a delta), and the root's cumulative sums
  are recomputed from its children per query, so float drift cannot accumulate.
- The min tree has the same layout; its leaf is the sum tree's leaf if that is ``> 0`` and ``+inf``
  otherwise, its internal nodes are ``minimum(left, right)``; the minimum of its root's children is the
  smallest non-empty leaf.
- A query never returns an empty leaf, hence never a padding leaf, a leaf beyond ``capacity`` nor one
  that was never written, even when float rounding makes the query value reach the total mass.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from sb3_fer.validation import check_int


class SumTree:
    """Sum tree over ``capacity`` non-negative leaves, with the minimum non-empty leaf kept alongside.

    Parameters
    ----------
    capacity : int
        Number of leaves (``>= 1``), any integer.
    root_width : int
        Number of children of the root, a power of two (capped at ``P``). The default, 1024, costs
        one cumulative sum of 1024 values per query; 1 gives a plain binary tree.
    """

    def __init__(self, capacity: int, root_width: int = 1024) -> None:
        capacity = check_int("capacity", capacity, 1)
        if check_int("root_width", root_width, 1) & (int(root_width) - 1):
            raise ValueError(f"root_width must be a power of two, got {root_width!r}")
        self.capacity = int(capacity)
        levels = (self.capacity - 1).bit_length()
        self._first_leaf = 1 << levels  # P
        self._root_width = min(int(root_width), self._first_leaf)  # R
        self.depth = levels - (self._root_width.bit_length() - 1)  # binary levels below the root's children
        self._nodes = np.zeros((2 * self._first_leaf, 2), dtype=np.float64)
        self._nodes[:, 1] = np.inf

    @property
    def _sum(self) -> np.ndarray:
        """The sum tree, a strided view of ``_nodes``."""
        return self._nodes[:, 0]

    @property
    def _min(self) -> np.ndarray:
        """The min tree, a strided view of ``_nodes``."""
        return self._nodes[:, 1]

    @property
    def total(self) -> float:
        """Sum of all leaves."""
        return float(self._root_prefix_sums()[-1])

    @property
    def min(self) -> float:
        """Smallest non-empty leaf; ``inf`` when every leaf is empty."""
        width = self._root_width
        return float(self._min[width : 2 * width].min())

    def clear(self) -> None:
        """Empty every leaf."""
        self._nodes[:, 0] = 0.0
        self._nodes[:, 1] = np.inf

    def get(self, leaves: np.ndarray) -> np.ndarray:
        """Values of ``leaves`` (integers in ``[0, capacity)``, any shape); a new array of that shape."""
        leaves = self._check_leaves(leaves)
        return self._sum[leaves + self._first_leaf]

    def set(self, leaves: np.ndarray, values: np.ndarray) -> None:
        """Write ``values`` into ``leaves`` and recompute their ancestors.

        Parameters
        ----------
        leaves : np.ndarray
            Shape ``(n,)``, integers in ``[0, capacity)``. A leaf may appear several times: the last
            occurrence wins, as if the writes were made one after the other.
        values : np.ndarray
            Shape ``(n,)`` (or a scalar), finite and ``>= 0``; 0 empties the leaf.
        """
        leaves = self._check_leaves(leaves).reshape(-1)
        values = np.broadcast_to(np.asarray(values, dtype=np.float64), leaves.shape)
        if not np.isfinite(values).all() or (values < 0).any():
            raise ValueError("values must be finite and >= 0")
        self._write(leaves, values)

    def scale(self, leaves: np.ndarray, factor: float, floor: float = 0.0) -> None:
        """Multiply ``leaves`` by ``factor`` once per occurrence, never below ``floor``; empty leaves stay empty.

        Parameters
        ----------
        leaves : np.ndarray
            Shape ``(n,)``, integers in ``[0, capacity)``; a leaf listed ``c`` times is multiplied by
            ``factor ** c`` (rounded once per multiplication).
        factor : float
            Finite, ``>= 0``.
        floor : float
            Smallest value a non-empty leaf is given, ``>= 0``.
        """
        leaves = self._check_leaves(leaves).reshape(-1)
        if not (np.isfinite(factor) and factor >= 0.0 and np.isfinite(floor) and floor >= 0.0):
            raise ValueError(f"factor and floor must be finite and >= 0, got factor={factor}, floor={floor}")
        self._scale(leaves, float(factor), float(floor))

    def build(self, values: np.ndarray) -> None:
        """Replace every leaf at once, in O(capacity) (cheaper than ``set`` for a full rewrite).

        Parameters
        ----------
        values : np.ndarray
            Shape ``(capacity,)``, finite and ``>= 0``.
        """
        values = np.asarray(values, dtype=np.float64)
        if values.shape != (self.capacity,):
            raise ValueError(f"values must have shape ({self.capacity},), got {values.shape}")
        if not np.isfinite(values).all() or (values < 0).any():
            raise ValueError("values must be finite and >= 0")
        self.clear()
        first = self._first_leaf
        self._sum[first : first + self.capacity] = values
        self._min[first : first + self.capacity] = np.where(values > 0, values, np.inf)
        for tree, combine in ((self._sum, np.add), (self._min, np.minimum)):
            level = first
            while level > self._root_width:
                children = tree[level : 2 * level].reshape(-1, 2)
                level //= 2
                # fl(a + b) == fl(b + a): bit-identical to the parents _write computes child-first.
                combine(children[:, 0], children[:, 1], out=tree[level : 2 * level])

    def find(self, prefix_sums: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The leaf where each cumulative sum falls: ``i`` such that ``sum(leaves[:i]) <= s < sum(leaves[:i+1])``.

        Parameters
        ----------
        prefix_sums : np.ndarray
            Shape ``(n,)``, finite and ``>= 0``. Values ``>= total`` (float rounding) give the last
            non-empty leaf.

        Returns
        -------
        leaves : np.ndarray
            Shape ``(n,)``, int64, never an empty leaf.
        values : np.ndarray
            Shape ``(n,)``, float64, the values of ``leaves`` (all ``> 0``).
        """
        targets = np.array(prefix_sums, dtype=np.float64).reshape(-1)
        if not np.isfinite(targets).all() or (targets < 0).any():
            raise ValueError("prefix_sums must be finite and >= 0")
        root_prefix = self._root_prefix_sums()
        self._check_not_empty(root_prefix[-1])
        return self._find(targets, root_prefix)

    def stratified_sample(self, batch_size: int, uniform: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Draw ``batch_size`` leaves with probability proportional to their value, one per segment.

        The total mass is cut into ``batch_size`` equal segments and one point is drawn uniformly in
        each (Schaul et al. 2016, Appendix B.2.1), so a batch covers the distribution evenly.

        Parameters
        ----------
        batch_size : int
            Number of draws (``>= 1``).
        uniform : np.ndarray, optional
            Shape ``(batch_size,)``, the positions within the segments in ``[0, 1]``; defaults to
            ``np.random.random(batch_size)``, numpy's global state, which SB3's ``set_random_seed`` seeds.

        Returns
        -------
        leaves : np.ndarray
            Shape ``(batch_size,)``, int64, never an empty leaf.
        values : np.ndarray
            Shape ``(batch_size,)``, float64, the values of ``leaves`` (all ``> 0``).
        """
        root_prefix = self._root_prefix_sums()
        total = self._check_not_empty(root_prefix[-1])  # before drawing: a refused draw consumes no randomness
        if uniform is None:
            targets = np.random.random(batch_size)
        else:
            targets = np.array(uniform, dtype=np.float64)
            if targets.shape != (batch_size,):
                raise ValueError(f"uniform must have shape ({batch_size},), got {targets.shape}")
            if not ((targets >= 0.0) & (targets <= 1.0)).all():
                raise ValueError("uniform must hold values in [0, 1]")
        return _stratified(self._nodes, root_prefix, targets, total, self._root_width, self.depth)

    def _root_prefix_sums(self) -> np.ndarray:
        """``[0, c_0, c_0 + c_1, ...]`` over the root's children ``c``: shape ``(R + 1,)``, last entry the total."""
        return _root_prefix(self._nodes, self._root_width)

    @staticmethod
    def _check_not_empty(total: float) -> float:
        if not total > 0.0:
            raise ValueError("the sum tree is empty: every leaf is 0")
        if not math.isfinite(total):
            raise ValueError(f"the total mass of the sum tree overflowed ({total}); use smaller values")
        return float(total)

    def _check_leaves(self, leaves: np.ndarray) -> np.ndarray:
        leaves = np.asarray(leaves)
        if leaves.size and (
            not np.issubdtype(leaves.dtype, np.integer) or leaves.min() < 0 or leaves.max() >= self.capacity
        ):
            raise ValueError(f"leaves must be integers in [0, {self.capacity})")
        return leaves.astype(np.int64, copy=False)

    def _find(self, targets: np.ndarray, root_prefix: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Leaves and values for ``targets`` (consumed); ``root_prefix`` from ``_root_prefix_sums``."""
        return _find(self._nodes, root_prefix, targets, self._root_width, self.depth)

    def _write(self, leaves: np.ndarray, values: np.ndarray) -> None:
        """``set`` without the argument checks: ``leaves`` int64 in range, ``values`` finite ``>= 0``."""
        if len(leaves) == 0:
            return
        _write(self._nodes, leaves, np.asarray(values, dtype=np.float64), self.depth)

    def _scale(self, leaves: np.ndarray, factor: float, floor: float) -> None:
        """``scale`` without the argument checks: ``leaves`` int64 in range (e.g. drawn from this tree),
        ``factor`` and ``floor`` finite floats ``>= 0``."""
        _scale(self._nodes, leaves, factor, floor, self.depth)


@numba.njit(cache=True, nogil=True)
def _root_prefix(tree: np.ndarray, width: int) -> np.ndarray:
    """``[0, c_0, c_0 + c_1, ...]`` over the root's ``width`` children, summed left to right as
    ``np.cumsum`` does (bit-identical to it), in one compiled loop instead of a strided numpy call."""
    prefix = np.empty(width + 1, dtype=np.float64)
    prefix[0] = 0.0
    for j in range(width):
        prefix[j + 1] = prefix[j] + tree[width + j, 0]
    return prefix


@numba.njit(cache=True, nogil=True)
def _stratified(
    tree: np.ndarray, root_prefix: np.ndarray, targets: np.ndarray, total: float, width: int, depth: int
) -> tuple[np.ndarray, np.ndarray]:
    """``stratified_sample``'s points and search in one call: ``targets`` (consumed) holds the positions
    ``u_i`` in ``[0, 1]`` and becomes ``(u_i + i) * total / n``, as numpy would compute it (so ascending)."""
    step = total / targets.shape[0]
    for i in range(targets.shape[0]):
        targets[i] = (targets[i] + i) * step
    return _find(tree, root_prefix, targets, width, depth)


@numba.njit(cache=True, nogil=True)
def _find(
    tree: np.ndarray, root_prefix: np.ndarray, targets: np.ndarray, width: int, depth: int
) -> tuple[np.ndarray, np.ndarray]:
    """Leaf and value each target falls in (compiled; ``targets`` is consumed).

    Child ``j`` of the root takes ``[root_prefix[j], root_prefix[j + 1])``: it is never empty, since
    the prefix sum rises over it; targets at or past the total go to the last non-empty child. Below
    it, a target goes right when it is at least the left child's mass *and* the right child is
    non-empty, and never enters an empty node, so every query ends on a non-empty leaf even when float
    rounding puts a target at or past a node's mass.

    The descent runs level by level over the whole batch rather than query by query: each level's
    loads are then independent of one another, so their cache misses overlap instead of queueing
    one behind the other down a single path. Random targets make every comparison a coin flip for
    the branch predictor, so both searches avoid branches on them: ascending targets (a stratified
    batch always is) find their root child by one merge walk over the prefix sums instead of a binary
    search each, and the descent selects its next node and target without a branch. Both give the
    leaves ``np.searchsorted`` and the branching descent give, bit for bit, for any non-NaN targets (a
    NaN is never taken as ascending).
    """
    cumulative = root_prefix[1:]
    last = np.searchsorted(cumulative, cumulative[-1], side="left")
    n = targets.shape[0]
    ascending = n == 0 or targets[0] == targets[0]
    for i in range(1, n):
        if not targets[i] >= targets[i - 1]:
            ascending = False
            break
    if ascending:
        nodes = np.empty(n, dtype=np.int64)
        child = 0
        for i in range(n):
            # The first child whose cumulative sum exceeds the target: searchsorted(side="right").
            while child < width and cumulative[child] <= targets[i]:
                child += 1
            nodes[i] = child
    else:
        nodes = np.searchsorted(cumulative, targets, side="right")
    for i in range(n):
        child = min(nodes[i], last)
        targets[i] -= root_prefix[child]
        nodes[i] = child + width
    for _ in range(depth):
        for i in range(n):
            left = 2 * nodes[i]
            left_mass = tree[left, 0]
            right = (targets[i] >= left_mass) & (tree[left + 1, 0] > 0.0)
            nodes[i] = left + right
            targets[i] = targets[i] - left_mass if right else targets[i]
    values = np.empty(nodes.shape[0], dtype=np.float64)
    first_leaf = tree.shape[0] // 2
    for i in range(nodes.shape[0]):
        values[i] = tree[nodes[i], 0]
        nodes[i] -= first_leaf
    return nodes, values


@numba.njit(cache=True, nogil=True, inline="always")
def _set_leaf(tree: np.ndarray, node: int, value: float, depth: int) -> None:
    """Set leaf node ``node`` to ``value`` and recompute its path to the root's children: every parent
    ends as ``fl(left + right)`` (and ``min(left, right)``) of its children. The min sits beside the
    sum in the same cache line, so a write's loads hit the lines the query that drew its leaf brought in."""
    tree[node, 0] = value
    tree[node, 1] = value if value > 0.0 else np.inf
    for _ in range(depth):
        left = node & ~1
        node >>= 1
        tree[node, 0] = tree[left, 0] + tree[left + 1, 0]
        tree[node, 1] = min(tree[left, 1], tree[left + 1, 1])


@numba.njit(cache=True, nogil=True)
def _write(tree: np.ndarray, leaves: np.ndarray, values: np.ndarray, depth: int) -> None:
    """Write ``leaves`` one after the other (later writes win), each followed by its path."""
    first_leaf = tree.shape[0] // 2
    for i in range(leaves.shape[0]):
        _set_leaf(tree, leaves[i] + first_leaf, values[i], depth)


@numba.njit(cache=True, nogil=True)
def _scale(tree: np.ndarray, leaves: np.ndarray, factor: float, floor: float, depth: int) -> None:
    """``_write`` of ``max(leaf * factor, floor)`` read from the tree at each occurrence (empty leaves
    skipped), so that a leaf listed twice is scaled twice."""
    first_leaf = tree.shape[0] // 2
    for i in range(leaves.shape[0]):
        node = leaves[i] + first_leaf
        if tree[node, 0] != 0.0:
            _set_leaf(tree, node, max(tree[node, 0] * factor, floor), depth)
