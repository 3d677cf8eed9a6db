"""Shortest path through a trellis: networkx Dijkstra as in the paper (3.1.4, eqs. 3-4),
and the same optimum by dynamic programming over the layers (Viterbi), which is what
the planner uses: the programme's sums into every node come from scipy's compiled
Dijkstra (a Python loop over the layers costs numpy's per-call overhead thousands of
times), its back pointers from one vectorised pass over all the layers."""

from collections.abc import Sequence
from functools import lru_cache
from typing import NamedTuple

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from .trellis import Trellis


def solve_dijkstra(trellis: Trellis) -> tuple[np.ndarray, float]:
    """Node index per layer and the path's total cost, with networkx.

    Node costs fold into the edges as eq. 3, C'(i, j) = C_E(i, j) + (C_N(i) + C_N(j)) / 2.
    A source and a sink carry the remaining half of the first and last node costs, so the
    path's length is the plan's true total.
    """
    import networkx as nx  # only this reference solver needs it (slow to import)

    graph = nx.DiGraph()
    L = len(trellis.layers)
    node, edge = trellis.node, trellis.edge
    usable = np.isfinite(node)  # invalid nodes, and those a written finger rules out, are infinite
    for c in np.flatnonzero(usable[0]):
        graph.add_edge("source", (0, c), weight=node[0, c] / 2)
    for layer in range(L - 1):
        for c, d in zip(*np.nonzero(np.isfinite(edge[layer] + node[layer][:, None] + node[layer + 1][None]))):
            weight = edge[layer, c, d] + (node[layer, c] + node[layer + 1, d]) / 2
            graph.add_edge((layer, c), (layer + 1, d), weight=weight)
    for c in np.flatnonzero(usable[L - 1]):
        graph.add_edge((L - 1, c), "sink", weight=node[L - 1, c] / 2)
    length, path = nx.single_source_dijkstra(graph, "source", "sink")
    return np.array([c for _, c in path[1:-1]]), float(length)


class _Steps(NamedTuple):
    """The steps between valid nodes of a trellis (a layer's valid nodes come first), in
    the order (layer j, node d of layer j + 1, node c of layer j), nodes numbered
    layer * M + node."""

    origin: np.ndarray  # j * M + c
    into: np.ndarray  # (j + 1) * M + d
    c: np.ndarray
    edge: np.ndarray  # the step's place in Trellis.edge, flat
    by_origin: np.ndarray  # the steps in the order (layer j, node c, node d): rows of Dijkstra's graph
    targets: np.ndarray  # ``into`` in that order
    outflow: np.ndarray  # L * M: how many steps leave each node
    group: np.ndarray  # where the steps into each node begin (c = 0)


@lru_cache(maxsize=2)  # one a hand
def _layout(width: bytes, M: int) -> _Steps:
    """_Steps of a trellis of M nodes a layer whose layers have ``width`` (int64 bytes)
    valid nodes: the same for both solves of a hand, so made once (the last two kept)."""
    a, b = np.frombuffer(width, np.int64)[:-1], np.frombuffer(width, np.int64)[1:]
    count = a * b
    j = np.repeat(np.arange(len(count)), count)
    within = np.arange(count.sum()) - np.repeat(np.cumsum(count) - count, count)
    d, c = np.divmod(within, a[j])
    origin, into = j * M + c, (j + 1) * M + d
    outflow = np.concatenate([np.where(np.arange(M) < a[:, None], b[:, None], 0).ravel(), np.zeros(M, np.int64)])
    by_origin = np.argsort(origin, kind="stable")
    # int32: scipy's graphs index with it (int64 would be copied)
    targets = into[by_origin].astype(np.int32)
    group = np.flatnonzero(c == 0)
    return _Steps(origin, into, c, origin * M + d, by_origin, targets, outflow, group)


def _steps(trellis: Trellis) -> tuple[_Steps, np.ndarray]:
    """The steps of ``trellis`` and their costs: the edge's and the node stepped onto's,
    added as the programme adds them."""
    steps = _layout(trellis.valid.sum(axis=1).astype(np.int64).tobytes(), trellis.node.shape[1])
    return steps, trellis.edge.ravel()[steps.edge] + trellis.node.ravel()[steps.into]


def _least_sums(trellises: Sequence[Trellis], steps: list[tuple[_Steps, np.ndarray]]) -> list[np.ndarray] | None:
    """Per trellis (L, M) the least total of node and edge costs into each node, from
    the first layer on: the dynamic programme's sums, by scipy's Dijkstra over one graph
    of all the trellises (a source, then every node). Its totals are the programme's
    additions (a node's total is the least of its predecessors' totals, each final, plus
    the step), so they are equal float for float. None if a step costs less than
    nothing (Dijkstra cannot take it)."""
    M = trellises[0].node.shape[1]
    sizes = [len(t.layers) for t in trellises]
    starts = np.cumsum([1, *(M * n for n in sizes)])  # each trellis's first node in the graph
    # Rows of the graph by the node a step leaves (the source first, to the first layers)
    costs = [t.node[0, t.valid[0]] for t in trellises]
    targets = [np.flatnonzero(t.valid[0]).astype(np.int32) + np.int32(start) for t, start in zip(trellises, starts)]
    counts = [np.array([sum(len(c) for c in costs)])]
    for start, (s, cost) in zip(starts, steps):
        costs.append(cost[s.by_origin])
        targets.append(s.targets + np.int32(start))
        counts.append(s.outflow)
    cost = np.concatenate(costs)
    if cost.min(initial=0.0) < 0:
        return None
    indptr = np.zeros(starts[-1] + 1, np.int32)
    np.cumsum(np.concatenate(counts), out=indptr[1:])
    graph = csr_matrix((cost, np.concatenate(targets), indptr), shape=(starts[-1], starts[-1]))
    total = dijkstra(graph, indices=0)
    return [total[a:b].reshape(n, M) for a, b, n in zip(starts[:-1], starts[1:], sizes)]


def _layer_by_layer(trellises: Sequence[Trellis]) -> list[np.ndarray]:
    """_least_sums one layer after another, for steps that cost less than nothing
    (Dijkstra cannot take them): numpy's per-call overhead, not its arithmetic, is a
    layer's cost, so the trellises share the calls."""
    sizes = [len(t.layers) for t in trellises]
    L, H, M = max(sizes), len(trellises), trellises[0].node.shape[1]
    # The steps into each node d from each node c as [layer, trellis, d, c] (c last:
    # numpy reduces the contiguous axis fastest); 0 past a trellis's end.
    into = np.zeros((L - 1, H, M, M))
    best = np.empty((L, H, M))
    for h, (t, n) in enumerate(zip(trellises, sizes)):
        np.add(t.edge.transpose(0, 2, 1), t.node[1:, :, None], out=into[: n - 1, h])
        best[0, h] = t.node[0]
    add, least = np.add, np.minimum.reduce
    for before, sums, after in zip(best[:-1, :, None, :], into, best[1:]):
        least(add(before, sums, sums), 2, None, after)
    return [best[:n, h] for h, n in enumerate(sizes)]


def _back_pointers(best: np.ndarray, steps: _Steps, cost: np.ndarray) -> np.ndarray:
    """Per layer but the first and node d, flat ((L - 1) * M), the node of the layer
    before that the least sum into d comes from: the lowest of those with the least sum,
    as an argmin per layer picks (0 where d is not valid)."""
    M = best.shape[1]
    flat = best.ravel()
    key = np.where(flat[steps.origin] + cost == flat[steps.into], steps.c, M)
    group = steps.group  # the steps into each node, from c = 0 on
    back = np.zeros((len(best) - 1) * M, int)
    if len(group):
        back[steps.into[group] - M] = np.minimum.reduceat(key, group)
    return back


def solve_dp_all(trellises: Sequence[Trellis]) -> list[tuple[np.ndarray, float]]:
    """solve_dp of several trellises at once: the least sums into every node first
    (_least_sums), then the back pointers of all the layers at once (_back_pointers)."""
    steps = [_steps(t) for t in trellises]
    sums = _least_sums(trellises, steps)
    if sums is None:
        sums = _layer_by_layer(trellises)
    out = []
    for best, (s, cost) in zip(sums, steps):
        came = _back_pointers(best, s, cost).tolist()
        node = int(best[-1].argmin())
        value = float(best[-1, node])
        M = best.shape[1]
        path = [node]
        for at in range(M * (len(best) - 2), -1, -M):
            node = came[at + node]
            path.append(node)
        out.append((np.array(path[::-1]), value))
    return out


def solve_dp(trellis: Trellis) -> tuple[np.ndarray, float]:
    """Node index per layer and the path's total cost, by dynamic programming."""
    return solve_dp_all([trellis])[0]


def path_cost(trellis: Trellis, path) -> float:
    """Total of node and edge costs along a path (to compare solvers)."""
    layers = np.arange(len(path))
    total = trellis.node[layers, path].sum()
    return float(total + trellis.edge[layers[:-1], path[:-1], path[1:]].sum())
