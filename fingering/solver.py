"""Shortest path through a trellis: networkx Dijkstra as in the paper (3.1.4, eqs. 3-4),
and the same optimum by dynamic programming over the layers (Viterbi), which is what
the planner uses because it is linear in the length and vectorised per layer."""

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


def solve_dp(trellis: Trellis) -> tuple[np.ndarray, float]:
    """Node index per layer and the path's total cost, by dynamic programming."""
    L = len(trellis.layers)
    best = trellis.node[0].copy()
    back = np.zeros((max(L - 1, 0), best.size), int)
    step = trellis.edge + trellis.node[1:, None, :]  # into each node, with its own cost
    columns = np.arange(best.size)
    for layer in range(L - 1):
        through = best[:, None] + step[layer]
        came = through.argmin(axis=0)
        back[layer] = came
        best = through[came, columns]
    path = np.empty(L, int)
    path[-1] = int(best.argmin())
    for layer in range(L - 2, -1, -1):
        path[layer] = back[layer, path[layer + 1]]
    return path, float(best[path[-1]])


def path_cost(trellis: Trellis, path) -> float:
    """Total of node and edge costs along a path (to compare solvers)."""
    layers = np.arange(len(path))
    total = trellis.node[layers, path].sum()
    return float(total + trellis.edge[layers[:-1], path[:-1], path[1:]].sum())
