"""Shortest path through a trellis: networkx Dijkstra as in the paper (3.1.4, eqs. 3-4),
and the same optimum by dynamic programming over the layers (Viterbi), which is what
the planner uses because it is linear in the length and vectorised per layer."""

from collections.abc import Sequence

import numpy as np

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


def solve_dp_all(trellises: Sequence[Trellis]) -> list[tuple[np.ndarray, float]]:
    """solve_dp of several trellises in one pass over the layers: a layer's cost is
    numpy's per-call overhead, not its arithmetic, so the hands share the calls.

    Per layer the sums into each node are kept, in place of the steps, and only the
    best of them carried on (a minimum is one of the sums, the one a per-layer argmin
    picks); the back pointers come afterwards, in one vectorised argmin over the kept
    sums, which breaks ties as the per-layer one did (lowest index)."""
    sizes = [len(t.layers) for t in trellises]
    L, H, M = max(sizes), len(trellises), trellises[0].node.shape[1]
    # The steps into each node d from each node c, with d's own cost, as [layer, hand, d, c]
    # (c last: numpy reduces the contiguous axis fastest); 0 past a hand's end.
    through = np.zeros((L - 1, H, M, M))
    best = np.empty((L, H, M))
    for h, (t, n) in enumerate(zip(trellises, sizes)):
        np.add(t.edge.transpose(0, 2, 1), t.node[1:, :, None], out=through[: n - 1, h])
        best[0, h] = t.node[0]
    add, least = np.add, np.minimum.reduce
    for before, into, after in zip(best[:-1, :, None, :], through, best[1:]):
        add(before, into, into)
        least(into, 2, None, after)
    back = through.argmin(axis=3)  # (L - 1, H, M)
    out = []
    for h, n in enumerate(sizes):
        node = int(best[n - 1, h].argmin())
        value = float(best[n - 1, h, node])
        came = back[: n - 1, h].ravel().tolist()
        path = [node]
        for at in range(M * (n - 2), -1, -M):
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
