import pickle

import numpy as np
import pytest

from sb3_fer.buffers.sum_tree import SumTree
from tests.helpers import chi_square_pvalue

CAPACITIES = [1, 2, 7, 8, 1000, 1024, 1025]
ROOT_WIDTHS = [1, 4, 1024]  # a plain binary tree, a narrow and the default wide root


def random_tree(capacity, n_filled=None, seed=0, zero_fraction=0.0, root_width=1024):
    """A tree whose first ``n_filled`` leaves are random (some zero), the rest empty; returns (tree, values)."""
    rng = np.random.default_rng(seed)
    n_filled = capacity if n_filled is None else n_filled
    values = np.zeros(capacity)
    values[:n_filled] = rng.exponential(size=n_filled) ** 0.6
    values[:n_filled][rng.random(n_filled) < zero_fraction] = 0.0
    values[n_filled - 1] = max(values[n_filled - 1], 0.5)  # the last filled leaf is non-empty
    tree = SumTree(capacity, root_width=root_width)
    tree.set(np.arange(capacity), values)
    return tree, values


@pytest.mark.parametrize("root_width", ROOT_WIDTHS)
@pytest.mark.parametrize("capacity", CAPACITIES)
def test_find_agrees_with_prefix_sums(capacity, root_width):
    tree, values = random_tree(capacity, zero_fraction=0.2, seed=capacity, root_width=root_width)
    prefix = np.cumsum(values)
    assert tree.total == pytest.approx(prefix[-1], rel=1e-12)
    targets = np.random.default_rng(1).random(5000) * tree.total
    leaves, found = tree.find(targets)
    np.testing.assert_array_equal(found, values[leaves])
    assert (found > 0).all()
    # Leaf i covers [prefix[i-1], prefix[i]); the tree's sums differ from cumsum's by rounding only.
    lower = np.concatenate([[0.0], prefix])[leaves]
    tolerance = 1e-12 * prefix[-1]
    assert (lower - tolerance <= targets).all() and (targets < prefix[leaves] + tolerance).all()


@pytest.mark.parametrize("root_width", ROOT_WIDTHS)
@pytest.mark.parametrize("capacity", CAPACITIES)
def test_ascending_and_shuffled_queries_find_the_same_leaves(capacity, root_width):
    # Ascending targets take the merge walk over the root's prefix sums, others a binary search each.
    tree, _ = random_tree(capacity, zero_fraction=0.3, seed=5, root_width=root_width)
    rng = np.random.default_rng(2)
    boundaries = tree._root_prefix_sums()  # targets exactly on a child's edge, where side="right" matters
    targets = np.sort(np.concatenate([rng.random(3000) * tree.total, boundaries, boundaries, [tree.total]]))
    ascending, ascending_values = tree.find(targets)
    order = rng.permutation(targets.size)
    shuffled, shuffled_values = tree.find(targets[order])
    np.testing.assert_array_equal(ascending[order], shuffled)
    np.testing.assert_array_equal(ascending_values[order], shuffled_values)


@pytest.mark.parametrize("root_width", ROOT_WIDTHS)
@pytest.mark.parametrize("capacity", [7, 1025])
def test_stratified_sample_is_find_of_its_segment_points(capacity, root_width):
    tree, _ = random_tree(capacity, zero_fraction=0.2, seed=6, root_width=root_width)
    uniform = np.random.default_rng(3).random(64)
    points = (uniform + np.arange(64)) * (tree.total / 64)  # Schaul et al.'s segments, in numpy
    for got, expected in zip(tree.stratified_sample(64, uniform=uniform), tree.find(points)):
        np.testing.assert_array_equal(got, expected)
    with pytest.raises(ValueError, match="uniform must have shape"):
        tree.stratified_sample(64, uniform=uniform[:10])
    for bad in (np.nan, -0.5, 1.5):
        with pytest.raises(ValueError, match=r"uniform must hold values in \[0, 1\]"):
            tree.stratified_sample(2, uniform=np.array([0.5, bad]))


def test_a_refused_draw_consumes_no_randomness():
    np.random.seed(0)
    with pytest.raises(ValueError, match="empty"):
        SumTree(4).stratified_sample(3)
    after = np.random.random()
    np.random.seed(0)
    assert after == np.random.random()


@pytest.mark.parametrize("root_width", ROOT_WIDTHS)
@pytest.mark.parametrize("capacity", [16, 1000, 1025])
@pytest.mark.parametrize("n_filled", [None, 601])
def test_stratified_frequencies_are_proportional(capacity, n_filled, root_width):
    n_filled = capacity if n_filled is None or n_filled > capacity else n_filled
    tree, values = random_tree(capacity, n_filled, seed=3, zero_fraction=0.1, root_width=root_width)
    np.random.seed(0)
    leaves = np.concatenate([tree.stratified_sample(256)[0] for _ in range(600)])
    assert leaves.min() >= 0 and leaves.max() < n_filled
    assert (values[leaves] > 0).all()
    assert chi_square_pvalue(leaves, values / values.sum()) > 1e-3


@pytest.mark.parametrize("root_width", ROOT_WIDTHS)
@pytest.mark.parametrize("capacity", CAPACITIES)
def test_total_mass_hit_exactly_gives_last_non_empty_leaf(capacity, root_width):
    n_filled = max(1, (2 * capacity) // 3)
    tree, values = random_tree(capacity, n_filled, seed=4, root_width=root_width)
    for uniform in (np.ones(8), np.full(8, 1.0 - 1e-16)):
        leaves, found = tree.stratified_sample(8, uniform=uniform)
        assert leaves[-1] == n_filled - 1
        assert leaves.max() < n_filled and (found > 0).all()
    assert (
        tree.find(np.array([tree.total, np.nextafter(tree.total, 0.0), 2 * tree.total]))[0].tolist()
        == [n_filled - 1] * 3
    )


@pytest.mark.parametrize("root_width", ROOT_WIDTHS)
def test_rounding_into_an_empty_subtree_is_guarded(root_width):
    # 0.1 + 0.2 rounds up, so a target equal to the total passes the left subtree and the fast descent
    # (root_width=1) would walk into the empty right half.
    tree = SumTree(4, root_width=root_width)
    tree.set(np.array([0, 1]), np.array([0.1, 0.2]))
    assert tree.total == 0.1 + 0.2
    leaves, values = tree.find(np.array([tree.total]))
    assert leaves.tolist() == [1] and values.tolist() == [0.2]
    # Random trees with empty tails, targets just below and at the total: never an empty leaf.
    rng = np.random.default_rng(5)
    for trial in range(300):
        capacity = int(rng.integers(2, 70))
        n_filled = int(rng.integers(1, capacity + 1))
        tree = SumTree(capacity, root_width=root_width)
        tree.set(np.arange(n_filled), rng.random(n_filled) * 10.0 ** rng.integers(-3, 4, n_filled) + 1e-9)
        total = tree.total
        targets = np.array([total, np.nextafter(total, 0.0), np.nextafter(np.nextafter(total, 0.0), 0.0)])
        leaves, values = tree.find(targets)
        assert leaves.max() < n_filled and (values > 0).all(), trial


@pytest.mark.parametrize("root_width", ROOT_WIDTHS)
def test_updates_recompute_parents_without_drift(root_width):
    rng = np.random.default_rng(6)
    tree = SumTree(1000, root_width=root_width)
    for _ in range(2000):
        leaves = rng.integers(0, 1000, 64)
        tree.set(leaves, rng.exponential(size=64) * 10.0 ** rng.integers(-6, 6, 64))
    rebuilt = SumTree(1000, root_width=root_width)
    rebuilt.build(tree.get(np.arange(1000)))
    # Bit-identical to a tree built from scratch: nothing accumulated over the 2000 updates.
    np.testing.assert_array_equal(tree._sum, rebuilt._sum)
    np.testing.assert_array_equal(tree._min, rebuilt._min)


@pytest.mark.parametrize("root_width", ROOT_WIDTHS)
def test_repeated_leaves_last_write_wins(root_width):
    tree = SumTree(10, root_width=root_width)
    tree.set(np.array([3, 3, 5, 3, 5]), np.array([1.0, 2.0, 3.0, 4.0, 0.5]))
    sequential = SumTree(10, root_width=root_width)
    for leaf, value in [(3, 1.0), (3, 2.0), (5, 3.0), (3, 4.0), (5, 0.5)]:
        sequential.set(np.array([leaf]), np.array([value]))
    assert tree.get(np.array([3, 5])).tolist() == [4.0, 0.5]
    np.testing.assert_array_equal(tree._sum, sequential._sum)
    assert tree.total == 4.5 and tree.min == 0.5


@pytest.mark.parametrize("root_width", ROOT_WIDTHS)
def test_scale_multiplies_once_per_occurrence_with_a_floor_and_keeps_empty_leaves_empty(root_width):
    tree = SumTree(10, root_width=root_width)
    tree.set(np.arange(6), np.array([1.0, 2.0, 4.0, 0.1, 3.0, 0.0]))
    tree.scale(np.array([2, 2, 2, 3, 0, 5]), 0.5, floor=0.08)
    # 4 halved three times; 0.1 halved is below the floor; leaf 5 is empty and stays so.
    assert tree.get(np.arange(6)).tolist() == [0.5, 2.0, 0.5, 0.08, 3.0, 0.0]
    rebuilt = SumTree(10, root_width=root_width)
    rebuilt.build(tree.get(np.arange(10)))
    np.testing.assert_array_equal(tree._sum, rebuilt._sum)  # parents recomputed, as by set()
    np.testing.assert_array_equal(tree._min, rebuilt._min)
    assert tree.min == 0.08
    with pytest.raises(ValueError, match="factor"):
        tree.scale(np.array([1]), -1.0)


@pytest.mark.parametrize("root_width", ROOT_WIDTHS)
def test_min_ignores_empty_leaves(root_width):
    tree = SumTree(7, root_width=root_width)
    assert tree.min == np.inf and tree.total == 0.0
    tree.set(np.array([2, 6]), np.array([3.0, 0.25]))
    assert tree.min == 0.25
    tree.set(np.array([6]), np.array([0.0]))
    assert tree.min == 3.0
    tree.clear()
    assert tree.min == np.inf and tree.total == 0.0


@pytest.mark.parametrize("root_width", ROOT_WIDTHS)
def test_build_matches_set(root_width):
    values = np.random.default_rng(7).random(37)
    values[::5] = 0.0
    built, written = SumTree(37, root_width=root_width), SumTree(37, root_width=root_width)
    built.build(values)
    written.set(np.arange(37), values)
    np.testing.assert_array_equal(built._sum, written._sum)
    np.testing.assert_array_equal(built._min, written._min)


def test_bad_inputs_are_refused():
    for capacity in (0, -3, 2.5):
        with pytest.raises(ValueError, match="capacity"):
            SumTree(capacity)
    with pytest.raises(TypeError, match="capacity"):
        SumTree(True)
    for root_width in (0, 3, 6):
        with pytest.raises(ValueError, match="root_width"):
            SumTree(10, root_width=root_width)
    tree = SumTree(5)
    with pytest.raises(ValueError, match="empty"):
        tree.stratified_sample(4)
    with pytest.raises(ValueError, match="leaves"):
        tree.set(np.array([5]), np.array([1.0]))
    with pytest.raises(ValueError, match="leaves"):
        tree.set(np.array([-1]), np.array([1.0]))
    for bad in (-1.0, np.nan, np.inf):
        with pytest.raises(ValueError, match="values"):
            tree.set(np.array([0]), np.array([bad]))
    assert tree.total == 0.0
    tree.set(np.array([1]), np.array([1.0]))
    with pytest.raises(ValueError, match="prefix_sums"):
        tree.find(np.array([np.nan]))


def test_pickle_round_trip():
    tree, _ = random_tree(100, seed=8)
    restored = pickle.loads(pickle.dumps(tree))
    np.testing.assert_array_equal(restored._sum, tree._sum)
    np.testing.assert_array_equal(restored._min, tree._min)
    targets = np.linspace(0, tree.total, 50, endpoint=False)
    np.testing.assert_array_equal(restored.find(targets)[0], tree.find(targets)[0])
