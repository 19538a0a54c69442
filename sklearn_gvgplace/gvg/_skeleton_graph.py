"""From a skeleton pixel graph to a sampled place graph.

The pixel graph comes from :func:`skan.csr.skeleton_to_csgraph` (8-connected
skeleton pixels, junction clusters already reduced to their minimum spanning
tree). Everything here works on that sparse graph with vectorised numpy /
scipy operations and one compiled kernel that traces branches (runs of
degree-2 pixels between pixels of any other degree, and closed loops).
"""

import numba
import numpy as np
from scipy import sparse
from scipy.sparse import csgraph


@numba.njit(cache=True)
def _next_pixel(indptr, indices, data, cur, prev):  # pragma: no cover - compiled
    """The neighbour of degree-2 pixel ``cur`` that is not ``prev``, and its step."""
    a = indptr[cur]
    if indices[a] == prev:
        return indices[a + 1], data[a + 1]
    return indices[a], data[a]


@numba.njit(cache=True)
def _walk(
    indptr, indices, data, deg, visited, pix, step, k, prev, cur, w, loop_start
):  # pragma: no cover - compiled
    """Append pixels from ``cur`` on to ``pix`` / ``step`` from index ``k``.

    Stops after a pixel that is not of degree 2 (a branch's end), or after
    ``loop_start`` (back at the start of a closed loop; -1 for a branch).
    Returns the next free index.
    """
    while True:
        pix[k] = cur
        step[k] = w
        k += 1
        if deg[cur] != 2 or cur == loop_start:
            return k
        visited[cur] = True
        nxt, w = _next_pixel(indptr, indices, data, cur, prev)
        prev = cur
        cur = nxt


@numba.njit(cache=True)
def _trace_branches(indptr, indices, data):  # pragma: no cover - compiled
    """Trace every branch of a symmetric pixel graph.

    A branch is a walk that starts at a pixel of degree != 2 (a tip or a
    junction), follows degree-2 pixels and stops at the next pixel of degree
    != 2; a connected run of degree-2 pixels that reaches no such pixel is a
    closed loop, traced from its first pixel back to itself. Every edge of the
    graph belongs to exactly one branch.

    Returns ``ptr`` (n_branches + 1,), ``pix`` and ``step``: branch ``b`` visits
    pixels ``pix[ptr[b]:ptr[b + 1]]``; ``step[k]`` is the length of the edge
    that leads to entry ``k`` (0 at the first entry of each branch).
    """
    n = indptr.size - 1
    deg = indptr[1:] - indptr[:-1]
    visited = np.zeros(n, dtype=np.bool_)
    # A branch with m edges has m + 1 entries and uses its edges only once, so
    # there are at most n_edges branches and 2 * n_edges entries.
    ptr = np.zeros(indices.size // 2 + 2, dtype=np.int64)
    pix = np.empty(indices.size + 1, dtype=np.int64)
    step = np.empty(indices.size + 1, dtype=np.float64)
    nb = 0
    k = 0
    for u in range(n):
        if deg[u] == 2:
            continue
        for e in range(indptr[u], indptr[u + 1]):
            v = indices[e]
            if deg[v] != 2:
                if u < v:  # a direct tip/junction pair: record it once
                    pix[k] = u
                    step[k] = 0.0
                    pix[k + 1] = v
                    step[k + 1] = data[e]
                    k += 2
                    nb += 1
                    ptr[nb] = k
                continue
            if visited[v]:  # walked already from its other end
                continue
            pix[k] = u
            step[k] = 0.0
            k += 1
            prev = u
            cur = v
            w = data[e]
            k = _walk(
                indptr, indices, data, deg, visited, pix, step, k, prev, cur, w, -1
            )
            nb += 1
            ptr[nb] = k
    # What is left of the degree-2 pixels forms closed loops.
    for s in range(n):
        if deg[s] != 2 or visited[s]:
            continue
        visited[s] = True
        pix[k] = s
        step[k] = 0.0
        k += 1
        a = indptr[s]
        prev = s
        cur = indices[a]
        w = data[a]
        k = _walk(indptr, indices, data, deg, visited, pix, step, k, prev, cur, w, s)
        nb += 1
        ptr[nb] = k
    return ptr[: nb + 1], pix[:k], step[:k]


class _Branches:
    """The branches of a pixel graph, as flat arrays (see `_trace_branches`)."""

    def __init__(self, adj):
        adj = adj.tocsr()
        self.degree = np.diff(adj.indptr)
        ptr, pix, step = _trace_branches(
            adj.indptr.astype(np.int64),
            adj.indices.astype(np.int64),
            adj.data.astype(np.float64),
        )
        self.ptr, self.pix, self.step = ptr, pix, step
        self.n_branches = ptr.size - 1
        self.counts = np.diff(ptr)
        self.start = pix[ptr[:-1]]
        self.end = pix[ptr[1:] - 1]
        self.cumlen = np.cumsum(step)
        if self.n_branches:
            self.length = self.cumlen[ptr[1:] - 1] - self.cumlen[ptr[:-1]]
        else:
            self.length = np.zeros(0)


def _subgraph(adj, keep, *arrays):
    """Restrict the pixel graph (and per-pixel arrays) to the pixels ``keep``."""
    idx = np.flatnonzero(keep)
    return (adj[idx][:, idx], *(a[idx] for a in arrays))


def merge_junctions(adj, coords, clearance, merge_distance, resolution):
    """Contract junctions joined by a branch shorter than ``merge_distance``.

    Each group of junction pixels linked by such short junction-to-junction
    branches (and the pixels of those branches) becomes one meet-point: the
    member pixel with the largest clearance. Edges are re-attached to it with
    their Euclidean lengths.

    Returns the contracted ``adj, coords, clearance`` and the number of pixels
    removed.
    """
    br = _Branches(adj)
    n = adj.shape[0]
    if br.n_branches == 0 or merge_distance <= 0:
        return adj, coords, clearance, 0
    deg = br.degree
    short = (
        (deg[br.start] >= 3)
        & (deg[br.end] >= 3)
        & (br.start != br.end)
        & (br.length < merge_distance)
    )
    if not short.any():
        return adj, coords, clearance, 0
    # Consecutive entries of the short branches are the edges to contract.
    in_short = np.repeat(short, br.counts)
    first = np.zeros(br.pix.size, dtype=bool)
    first[br.ptr[:-1]] = True
    k = np.flatnonzero(in_short[:-1] & ~first[1:])
    a, b = br.pix[k], br.pix[k + 1]
    link = sparse.coo_matrix((np.ones(a.size), (a, b)), shape=(n, n))
    _, comp = csgraph.connected_components(link, directed=False)
    # Representative of each group: the member with the largest clearance.
    order = np.lexsort((-clearance, comp))
    lead = np.r_[True, comp[order][1:] != comp[order][:-1]]
    rep = np.empty(comp.max() + 1, dtype=np.int64)
    rep[comp[order][lead]] = order[lead]
    mapping = rep[comp]

    coo = adj.tocoo()
    r, c = mapping[coo.row], mapping[coo.col]
    ok = r != c
    key = np.unique(r[ok].astype(np.int64) * n + c[ok])
    r, c = key // n, key % n
    w = np.hypot(*(coords[r] - coords[c]).T) * resolution
    merged = sparse.csr_matrix((w, (r, c)), shape=(n, n))
    keep = mapping == np.arange(n)
    merged, coords, clearance = _subgraph(merged, keep, coords, clearance)
    return merged, coords, clearance, int(n - keep.sum())


def prune_spurs(adj, coords, clearance, spur_length, prune_rounds):
    """Remove short spurs (tip-to-junction branches) in up to ``prune_rounds``.

    A spur is pruned when it is shorter than ``spur_length`` or shorter than the
    clearance at its junction. Longer dead ends (into rooms, alcoves, the ends
    of corridors) are kept. A junction never loses all its branches: when every
    branch at a junction is a spur to prune, its longest one stays. After each
    round, junctions left with two branches become ordinary branch pixels, so
    the next round measures the merged branches.

    Isolated fragments -- components that are a single tip-to-tip branch or a
    single pixel -- shorter than ``spur_length`` go too (they are what is left
    of a free pocket the clearance filter nearly emptied), unless nothing else
    is left: then the longest fragment stays.

    Returns the pruned ``adj, coords, clearance`` and the number of spurs pruned.
    """
    n_pruned = 0
    for _ in range(prune_rounds):
        br = _Branches(adj)
        deg = br.degree
        lone = np.flatnonzero(deg == 0)
        if br.n_branches == 0 and lone.size <= 1:
            break
        ds, de = deg[br.start], deg[br.end]
        tip_at_start = (ds == 1) & (de >= 3)
        tip_at_end = (de == 1) & (ds >= 3)
        junction = np.where(tip_at_start, br.end, br.start)
        prune = (tip_at_start | tip_at_end) & (
            (br.length < spur_length) | (br.length < clearance[junction])
        )
        fragment = (ds == 1) & (de == 1) & (br.length < spur_length)
        if br.n_branches == 0 or fragment.all():
            # nothing but short fragments: the longest stays
            if br.n_branches:
                fragment[np.argmax(br.length)] = False
            else:
                lone = np.delete(lone, np.argmax(clearance[lone]))
        if not (prune.any() or fragment.any() or lone.size):
            break
        cand = np.flatnonzero(prune)
        count = np.bincount(junction[cand], minlength=adj.shape[0])
        whole = cand[count[junction[cand]] == deg[junction[cand]]]
        if whole.size:  # every branch of the junction is a spur: keep its longest
            order = np.lexsort((-br.length[whole], junction[whole]))
            whole = whole[order]
            j = junction[whole]
            prune[whole[np.r_[True, j[1:] != j[:-1]]]] = False
        keep = np.ones(adj.shape[0], dtype=bool)
        keep[br.pix[np.repeat(prune, br.counts)]] = False
        keep[junction[prune]] = True
        keep[br.pix[np.repeat(fragment, br.counts)]] = False
        keep[lone] = False
        n_pruned += int(prune.sum())
        adj, coords, clearance = _subgraph(adj, keep, coords, clearance)
    return adj, coords, clearance, n_pruned


def sample_nodes(adj, node_spacing):
    """Sample place nodes along the branches of a (pruned) pixel graph.

    Tips and junctions (pixels of degree != 2) are always nodes. Along each
    branch of arc length ``L``, ``round(L / node_spacing) - 1`` further nodes
    (at least 2 on a closed loop, so that it stays a cycle) are put at equal
    arc-length steps, on the nearest pixel, as long as the branch has enough
    pixels. Consecutive nodes along a branch are joined by an edge; isolated
    pixels are nodes without edges.

    Returns ``node_pixels`` (sorted pixel ids) and ``edges`` (E, 2) into them:
    no self-loops, each undirected edge once.
    """
    br = _Branches(adj)
    isolated = np.flatnonzero(br.degree == 0)
    if br.n_branches == 0:
        return isolated, np.empty((0, 2), dtype=np.int64)
    ptr, counts, length = br.ptr, br.counts, br.length
    n_seg = np.maximum(1, np.rint(length / node_spacing)).astype(np.int64)
    n_seg[br.start == br.end] = np.maximum(n_seg[br.start == br.end], 3)
    n_inner = np.clip(np.minimum(n_seg - 1, counts - 2), 0, None)
    total = int(n_inner.sum())
    bid = np.repeat(np.arange(br.n_branches), n_inner)
    k = np.arange(total) - np.repeat(np.cumsum(n_inner) - n_inner, n_inner) + 1
    base = br.cumlen[ptr[:-1]]
    target = base[bid] + k * length[bid] / (n_inner[bid] + 1)
    # Entry whose arc length is nearest the target, kept inside its branch.
    j = np.searchsorted(br.cumlen, target)
    j = np.clip(j, ptr[bid] + 1, ptr[bid + 1] - 1)
    closer_prev = (target - br.cumlen[j - 1]) < (br.cumlen[j] - target)
    j = np.where(closer_prev, j - 1, j)
    j = np.clip(j, ptr[bid] + 1, ptr[bid + 1] - 2)
    entries = np.unique(np.concatenate([ptr[:-1], j, ptr[1:] - 1]))
    branch_of = np.searchsorted(ptr, entries, side="right") - 1
    same = branch_of[1:] == branch_of[:-1]
    a, b = br.pix[entries[:-1][same]], br.pix[entries[1:][same]]
    node_pixels = np.unique(np.concatenate([br.pix[entries], isolated]))
    a = np.searchsorted(node_pixels, a)
    b = np.searchsorted(node_pixels, b)
    ok = a != b
    lo, hi = np.minimum(a[ok], b[ok]), np.maximum(a[ok], b[ok])
    key = np.unique(lo * node_pixels.size + hi)  # each undirected edge once
    edges = np.column_stack([key // node_pixels.size, key % node_pixels.size])
    return node_pixels, edges.astype(np.int64)
