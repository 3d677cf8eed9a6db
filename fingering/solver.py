"""Shortest path through a trellis: networkx Dijkstra as in the paper (3.1.4, eqs. 3-4),
and the same optimum by dynamic programming over the layers (Viterbi), which is what
the planner uses: the programme's sums into every node come from scipy's compiled
Dijkstra (a Python loop over the layers costs numpy's per-call overhead thousands of
times), its path from Dijkstra's predecessors, mended where the programme's argmin takes
another of equal sums."""

import operator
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
    the order (layer j, node c of layer j, node d of layer j + 1), nodes numbered
    layer * M + node: the rows of Dijkstra's graph, by the node a step leaves."""

    origin: np.ndarray  # j * M + c
    into: np.ndarray  # (j + 1) * M + d
    edge: np.ndarray  # the step's place in Trellis.edge, flat
    targets: np.ndarray  # ``into`` as int32: scipy's graphs index with it (int64 would be copied)
    outflow: np.ndarray  # L * M: how many steps leave each node


@lru_cache(maxsize=2)  # one a hand
def _layout(width: bytes, M: int) -> _Steps:
    """_Steps of a trellis of M nodes a layer whose layers have ``width`` (int64 bytes)
    valid nodes: the same for both solves of a hand, so made once (the last two kept)."""
    a, b = np.frombuffer(width, np.int64)[:-1], np.frombuffer(width, np.int64)[1:]
    count = a * b
    j = np.repeat(np.arange(len(count)), count)
    within = np.arange(count.sum()) - np.repeat(np.cumsum(count) - count, count)
    c, d = np.divmod(within, b[j])
    origin, into = j * M + c, (j + 1) * M + d
    outflow = np.concatenate([np.where(np.arange(M) < a[:, None], b[:, None], 0).ravel(), np.zeros(M, np.int64)])
    return _Steps(origin, into, origin * M + d, into.astype(np.int32), outflow)


def _steps(trellis: Trellis) -> tuple[_Steps, np.ndarray]:
    """The steps of ``trellis`` and their costs: the edge's and the node stepped onto's,
    added as the programme adds them."""
    steps = _layout(trellis.valid.sum(axis=1).astype(np.int64).tobytes(), trellis.node.shape[1])
    return steps, trellis.edge.ravel()[steps.edge] + trellis.node.ravel()[steps.into]


# The last graph of _least_sums, with what it was made for (the trellises' _Steps and
# first layers): both solves of a plan share it, with other costs.
_GRAPH: list[tuple[list, list[bytes], csr_matrix]] = []


def _graph(trellises: Sequence[Trellis], steps: list[_Steps]) -> csr_matrix:
    """The graph of _least_sums (its costs left to set): rows by the node a step leaves,
    the source first, to the first layers' valid nodes, then each trellis's steps."""
    firsts = [t.valid[0].tobytes() for t in trellises]
    if _GRAPH and len(_GRAPH[0][0]) == len(steps) and all(map(operator.is_, _GRAPH[0][0], steps)):
        if _GRAPH[0][1] == firsts:
            return _GRAPH[0][2]
    M = trellises[0].node.shape[1]
    starts = np.cumsum([1, *(M * len(t.layers) for t in trellises)])  # each trellis's first node
    targets = [np.flatnonzero(t.valid[0]).astype(np.int32) + np.int32(start) for t, start in zip(trellises, starts)]
    counts = [np.array([sum(map(len, targets))])]
    for start, s in zip(starts, steps):
        targets.append(s.targets + np.int32(start))
        counts.append(s.outflow)
    indptr = np.zeros(starts[-1] + 1, np.int32)
    np.cumsum(np.concatenate(counts), out=indptr[1:])
    targets = np.concatenate(targets)
    graph = csr_matrix((np.zeros(len(targets)), targets, indptr), shape=(starts[-1], starts[-1]))
    _GRAPH[:] = [(list(steps), firsts, graph)]
    return graph


def _least_sums(
    trellises: Sequence[Trellis], steps: list[tuple[_Steps, np.ndarray]]
) -> list[tuple[np.ndarray, np.ndarray]] | None:
    """Per trellis (L, M) the least total of node and edge costs into each node, from
    the first layer on, and per node of the layers but the first (flat, (L - 1) * M) the
    node of the layer before that its total came from: the dynamic programme's sums, by
    scipy's Dijkstra over one graph of all the trellises (a source, then every node). Its
    totals are the programme's additions (a node's total is the least of its
    predecessors' totals, each final, plus the step), so they are equal float for float;
    of predecessors with equal sums it keeps the one it met first, not always the lowest
    (see _path). None if a step costs less than nothing (Dijkstra cannot take it)."""
    graph = _graph(trellises, [s for s, _ in steps])
    costs = [t.node[0, t.valid[0]] for t in trellises] + [cost for _, cost in steps]
    np.concatenate(costs, out=graph.data)
    if graph.data.min(initial=0.0) < 0:
        return None
    total, came = dijkstra(graph, indices=0, return_predecessors=True)
    M = trellises[0].node.shape[1]
    starts = np.cumsum([1, *(M * len(t.layers) for t in trellises)])
    return [(total[a:b].reshape(-1, M), (came[a + M : b] - a) % M) for a, b in zip(starts[:-1], starts[1:])]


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
    order = np.argsort(steps.into, kind="stable")  # the steps into each node, from c = 0 on
    origin, into = steps.origin[order], steps.into[order]
    key = np.where(flat[origin] + cost[order] == flat[into], origin % M, M)
    group = np.flatnonzero(np.diff(into, prepend=-1))
    back = np.zeros((len(best) - 1) * M, int)
    if len(group):
        back[into[group] - M] = np.minimum.reduceat(key, group)
    return back


def _lowest_ties(trellis: Trellis, best: np.ndarray, path: np.ndarray, layers: np.ndarray) -> np.ndarray:
    """Per layer j of ``layers`` (but the last), the lowest node of j whose least sum
    (``best``) plus the step to the path's next node gives that node's sum: the one the
    programme's argmin picks (-1 if none does)."""
    after = path[layers + 1]
    step = trellis.edge[layers, :, after] + trellis.node[layers + 1, after][:, None]
    ties = best[layers] + step == best[layers + 1, after][:, None]
    return np.where(ties.any(axis=1), ties.argmax(axis=1), -1)


_MENDS = 64  # rounds of mends along one path before the back pointers of every node are taken


def _path(trellis: Trellis, best: np.ndarray, came: list[int], node: int) -> np.ndarray | None:
    """The programme's path to ``node`` of the last layer from Dijkstra's predecessors
    (``came``, per node of the layers but the first, flat): where one of equal sums is
    not the lowest node, that node takes its place and the path before it follows the
    predecessors again, up to where it meets the old one; the layers walked again are
    checked in the next round. None after _MENDS rounds."""
    L, M = best.shape
    path = _walk(came, node, L, M)
    todo = np.arange(L - 1)  # the layers whose node is to be checked
    for _ in range(_MENDS):
        low = _lowest_ties(trellis, best, path, todo)
        wrong = np.flatnonzero(low != path[todo])
        if not len(wrong):
            return path
        if low.min() < 0:
            return None
        again = []
        floor = L  # the layers from floor on are checked again (walked again, or after such)
        for w in wrong[::-1].tolist():  # from the last: the path after it is the programme's
            j = int(todo[w])
            if j >= floor:
                continue
            path[j] = low[w]
            i, node = j, int(path[j])
            while i > 0 and came[(i - 1) * M + node] != path[i - 1]:
                node = path[i - 1] = came[(i - 1) * M + node]
                i -= 1
            floor = max(i - 1, 0)
            again.append(np.arange(floor, j))
        todo = np.concatenate(again[::-1])
    return None


def _walk(came: list[int], node: int, L: int, M: int) -> np.ndarray:
    """The path from ``node`` of the last of L layers back to the first, ``came`` giving
    per layer but the first and node (flat) the node of the layer before."""
    path = [node]
    for at in range(M * (L - 2), -1, -M):
        node = came[at + node]
        path.append(node)
    return np.array(path[::-1])


def solve_dp_all(trellises: Sequence[Trellis]) -> list[tuple[np.ndarray, float]]:
    """solve_dp of several trellises at once: the least sums into every node and the
    path their predecessors give, the lowest of equal sums taken as the programme takes
    them (_least_sums, _path); or the back pointers of all the layers at once
    (_back_pointers)."""
    steps = [_steps(t) for t in trellises]
    solved: Sequence[tuple[np.ndarray, np.ndarray | None]] | None = _least_sums(trellises, steps)
    if solved is None:
        solved = [(best, None) for best in _layer_by_layer(trellises)]
    out = []
    for t, (best, came), (s, cost) in zip(trellises, solved, steps):
        L, M = best.shape
        node = int(best[-1].argmin())
        value = float(best[-1, node])
        path = _path(t, best, came.tolist(), node) if came is not None and np.isfinite(value) else None
        if path is None:
            path = _walk(_back_pointers(best, s, cost).tolist(), node, L, M)
        out.append((path, value))
    return out


def solve_dp(trellis: Trellis) -> tuple[np.ndarray, float]:
    """Node index per layer and the path's total cost, by dynamic programming."""
    return solve_dp_all([trellis])[0]


def path_cost(trellis: Trellis, path) -> float:
    """Total of node and edge costs along a path (to compare solvers)."""
    layers = np.arange(len(path))
    total = trellis.node[layers, path].sum()
    return float(total + trellis.edge[layers[:-1], path[:-1], path[1:]].sum())
