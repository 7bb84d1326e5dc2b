"""A batched numpy sum tree with a min tree alongside, for proportional prioritized replay (docs/algorithm.md 7).

In the style of Dopamine's ``sum_tree.py``. A batch of queries and a batch of writes each run in one
compiled loop (numba): the tree is memory-bound, and per-level numpy calls cost more than the scalar
work itself. Bulk rebuilds (``build``) and the wide root stay in numpy.

Layout
------
Both trees are binary trees stored in heap order in one float64 array each, of length ``2 * P`` where
``P`` is the smallest power of two ``>= capacity``: the children of node ``i`` are ``2 i`` and
``2 i + 1``, leaf ``j`` is node ``P + j``. Leaves ``capacity <= j < P`` are padding. Any capacity
works, at the cost of at most twice the memory.

The root is wide: instead of the top ``log2(R)`` levels of a binary tree it has ``R = root_width``
children, nodes ``R .. 2 R - 1``, and is not stored. A query finds its child with one ``searchsorted``
in their cumulative sums (``R + 1`` values, computed per query), which replaces ``log2(R)`` levels of
descent; an update stops at the children, which saves as many levels of propagation. ``root_width=1``
is the plain binary tree. Nodes above the children (heap indices ``1 .. R - 1``) are unused.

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
        self._sum = np.zeros(2 * self._first_leaf, dtype=np.float64)
        self._min = np.full(2 * self._first_leaf, np.inf, dtype=np.float64)
        self._offsets: dict[int, np.ndarray] = {}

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
        self._sum.fill(0.0)
        self._min.fill(np.inf)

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
        total = self._check_not_empty(root_prefix[-1])
        targets = np.random.random(batch_size) if uniform is None else np.array(uniform, dtype=np.float64)
        offsets = self._offsets.get(batch_size)
        if offsets is None:
            offsets = self._offsets[batch_size] = np.arange(batch_size, dtype=np.float64)
        targets += offsets
        targets *= total / batch_size
        return self._find(targets, root_prefix)

    def _root_prefix_sums(self) -> np.ndarray:
        """``[0, c_0, c_0 + c_1, ...]`` over the root's children ``c``: shape ``(R + 1,)``, last entry the total."""
        width = self._root_width
        prefix = np.empty(width + 1, dtype=np.float64)
        prefix[0] = 0.0
        np.cumsum(self._sum[width : 2 * width], out=prefix[1:])
        return prefix

    @staticmethod
    def _check_not_empty(total: float) -> float:
        if not total > 0.0:
            raise ValueError("the sum tree is empty: every leaf is 0")
        if not np.isfinite(total):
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
        cumulative = root_prefix[1:]
        # Child j of the root takes [cumulative[j-1], cumulative[j]): it is never empty, since its
        # cumulative sum rises. Targets at or past the total go to the last non-empty child instead
        # of past the end.
        children = np.searchsorted(cumulative, targets, side="right")
        np.minimum(children, np.searchsorted(cumulative, cumulative[-1], side="left"), out=children)
        targets -= root_prefix.take(children)
        children += self._root_width
        nodes = _descend(self._sum, children, targets, self.depth)
        values = self._sum.take(nodes)
        nodes -= self._first_leaf
        return nodes, values

    def _write(self, leaves: np.ndarray, values: np.ndarray) -> None:
        """``set`` without the argument checks: ``leaves`` int64 in range, ``values`` finite ``>= 0``."""
        if len(leaves) == 0:
            return
        _write(self._sum, self._min, leaves + self._first_leaf, np.asarray(values, dtype=np.float64), self.depth)


@numba.njit(cache=True, nogil=True)
def _descend(tree: np.ndarray, start: np.ndarray, targets: np.ndarray, depth: int) -> np.ndarray:
    """Node index of the leaf each target falls in below node ``start`` (compiled: one scalar loop).

    A target goes right when it is at least the left child's mass *and* the right child is non-empty;
    the start node is non-empty and a target never enters an empty node, so every descent ends on a
    non-empty leaf, even when float rounding puts a target at or past a node's mass.
    """
    nodes = np.empty(start.shape[0], dtype=np.int64)
    for i in range(start.shape[0]):
        node, target = start[i], targets[i]
        for _ in range(depth):
            left = 2 * node
            if target >= tree[left] and tree[left + 1] > 0.0:
                target -= tree[left]
                node = left + 1
            else:
                node = left
        nodes[i] = node
    return nodes


@numba.njit(cache=True, nogil=True)
def _write(tree_sum: np.ndarray, tree_min: np.ndarray, nodes: np.ndarray, values: np.ndarray, depth: int) -> None:
    """Write leaf ``nodes`` (heap indices) one after the other, each followed by its path to the root's
    children: later writes win, and every parent ends as ``fl(left + right)`` of its final children."""
    for i in range(nodes.shape[0]):
        node, value = nodes[i], values[i]
        tree_sum[node] = value
        tree_min[node] = value if value > 0.0 else np.inf
        for _ in range(depth):
            left = node & ~1
            node >>= 1
            tree_sum[node] = tree_sum[left] + tree_sum[left + 1]
            tree_min[node] = min(tree_min[left], tree_min[left + 1])
