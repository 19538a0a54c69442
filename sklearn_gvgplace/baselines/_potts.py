"""Inference in a pairwise Potts CRF: exact on forests, loopy BP elsewhere.

The MAP labelling (max-product) and the marginals (sum-product) of

    P(y) ∝ exp(sum_i log_unary[i, y_i] - sum_(ij) w_ij [y_i != y_j])

over undirected edges. Tree components are solved exactly by dynamic
programming one BFS level at a time; in every component with a cycle the
hanging trees and the chains of degree-2 nodes are folded exactly and damped
loopy BP runs on the junctions only (see :class:`GraphCRFClassifier`).
"""

import warnings
from functools import reduce

import numpy as np
import scipy.sparse as sp
from scipy.sparse import csgraph
from sklearn.exceptions import ConvergenceWarning

from ..utils import induced_edges, symmetric_csr

# ---------------------------------------------------------------------------
# Potts messages in log space
# ---------------------------------------------------------------------------


# Messages and beliefs are stored class-major, shape (K, e), and reduced over
# the classes row by row: with few classes numpy's axis-0 reductions are an
# order of magnitude slower than K - 1 elementwise operations on long rows.


def _cmax(h):
    return reduce(np.maximum, h)


def _csum(h):
    return reduce(np.add, h)


def _ctake(h, idx):
    """``h[:, idx]``, one contiguous row at a time."""
    out = np.empty((h.shape[0], len(idx)))
    for k in range(h.shape[0]):
        np.take(h[k], idx, out=out[k])
    return out


def _normalise(msg):
    msg -= _cmax(msg)
    return msg


def _logsumexp(h):
    mx = _cmax(h)
    return mx + np.log(_csum(np.exp(h - mx)))


def _potts_message(h, ws, mode, normalise=True):
    """Message of a Potts edge from the sender's log-belief ``h``.

    ``h`` (K, e): the sender's unary plus all its incoming messages except
    the one from the receiver; ``ws`` (e,): w * s_ij of each edge. The
    pairwise log-potential is ``-ws * [a != b]``. Returns the log-messages
    (K, e) over the receiver's label ``b``: ``op_a h(a) - ws [a != b]`` with
    ``op`` = max or log-sum-exp, shifted to a maximum of 0 if ``normalise``.
    """
    hmax = _cmax(h)
    if mode == "max":
        # max_a h(a) - ws [a != b] = max(h(b), max_a h(a) - ws)
        out = np.maximum(h, hmax - ws)
        return out - hmax if normalise else out
    # log sum_a exp(h(a) - ws [a != b]) = log((1 - e^-ws) e^h(b) + e^-ws S)
    # with S = sum_a e^h(a), computed on exp(h - max h) in (0, 1].
    p = np.exp(h - hmax)
    stay = np.exp(-ws)
    out = np.log((1.0 - stay) * p + stay * _csum(p))
    return _normalise(out) if normalise else out + hmax


def _general_message(h, pot, mode):
    """Normalised ``op_a h(a) + pot(a, b)``; h (K, e), pot (K_a, K_b, e)."""
    out = h[0] + pot[0]
    for a in range(1, h.shape[0]):
        term = h[a] + pot[a]
        out = np.maximum(out, term) if mode == "max" else np.logaddexp(out, term)
    return _normalise(out)


# ---------------------------------------------------------------------------
# exact inference on forests (level-synchronous dynamic programming)
# ---------------------------------------------------------------------------


def _bfs(adj, sources):
    """Multi-source BFS: hop distances and predecessors (-1 at sources)."""
    n = adj.shape[0]
    k = len(sources)
    extra = sp.csr_matrix((np.ones(k), (np.full(k, n), sources)), shape=(n + 1, n + 1))
    aug = sp.bmat([[adj, None], [None, sp.csr_matrix((1, 1))]], format="csr") + extra
    dist, pred = csgraph.shortest_path(
        aug, directed=False, unweighted=True, indices=n, return_predecessors=True
    )
    pred = pred[:n].astype(np.int64)
    pred[(pred == n) | (pred < 0)] = -1
    reached = np.isfinite(dist[:n])
    depth = np.full(n, -1, dtype=np.int64)  # -1: not reachable
    depth[reached] = dist[:n][reached].astype(np.int64) - 1
    return depth, pred


def _first_per_component(comp, key, n_comp):
    """Index of the node with the largest ``key`` in each component."""
    order = np.lexsort((-key, comp))
    first = np.ones(len(order), dtype=bool)
    first[1:] = comp[order][1:] != comp[order][:-1]
    out = np.empty(n_comp, dtype=np.int64)
    out[comp[order][first]] = order[first]
    return out


def _tree_centres(adj, comp, n_comp):
    """A centre of every tree component (halves the number of levels)."""
    n = adj.shape[0]
    start = _first_per_component(comp, np.zeros(n), n_comp)
    d1, _ = _bfs(adj, start)
    a = _first_per_component(comp, d1, n_comp)  # one end of a diameter
    d2, _ = _bfs(adj, a)
    b = _first_per_component(comp, d2, n_comp)  # its other end
    d3, _ = _bfs(adj, b)
    diam = d2[b][comp]
    on_path = (d2 + d3 == diam) & (d2 == diam // 2)
    centres = np.empty(n_comp, dtype=np.int64)
    centres[comp[on_path]] = np.flatnonzero(on_path)
    return centres


def _forest_inference(theta, u, v, ws, mode):
    """Exact max-product (MAP) or sum-product (log-marginals) on a forest.

    Nodes are processed one BFS depth at a time (all nodes of a level at
    once), upwards from the deepest level and then downwards from the roots.
    Returns labels (n,) for ``mode="max"`` and normalised log-marginals
    (n, K) for ``mode="sum"``.
    """
    n, K = theta.shape
    adj = symmetric_csr(n, u, v)
    n_comp, comp = csgraph.connected_components(adj, directed=False)
    roots = _tree_centres(adj, comp, n_comp)
    depth, parent = _bfs(adj, roots)
    # weight of the edge to the parent, indexed by the child
    child = np.where(parent[u] == v, u, v)
    ws_up = np.zeros(n)
    ws_up[child] = ws
    order = np.argsort(depth, kind="stable")
    bounds = np.searchsorted(depth[order], np.arange(depth.max() + 2))
    levels = [order[bounds[d] : bounds[d + 1]] for d in range(len(bounds) - 1)]

    acc = np.zeros((n, K))  # sum of the messages from the children
    up = np.zeros((n, K))  # message of each node to its parent
    for nodes in reversed(levels[1:]):
        msg = _potts_message((theta[nodes] + acc[nodes]).T, ws_up[nodes], mode).T
        up[nodes] = msg
        np.add.at(acc, parent[nodes], msg)

    if mode == "max":
        labels = np.empty(n, dtype=np.int64)
        labels[levels[0]] = np.argmax(theta[levels[0]] + acc[levels[0]], axis=1)
        classes = np.arange(K)
        for nodes in levels[1:]:
            score = theta[nodes] + acc[nodes]
            differs = classes[None, :] != labels[parent[nodes]][:, None]
            labels[nodes] = np.argmax(score - ws_up[nodes, None] * differs, axis=1)
        return labels

    down = np.zeros((n, K))  # message from the parent
    for nodes in levels[1:]:
        p = parent[nodes]
        h = theta[p] + acc[p] + down[p] - up[nodes]
        down[nodes] = _potts_message(h.T, ws_up[nodes], "sum").T
    belief = (theta + acc + down).T
    return (belief - _logsumexp(belief)).T


# ---------------------------------------------------------------------------
# loopy components: peel the trees, contract the chains, BP on what is left
# ---------------------------------------------------------------------------


def _csr_entries(indptr, nodes):
    """Owner (index into ``nodes``) and position of the CSR entries of rows."""
    starts = indptr[nodes]
    counts = indptr[nodes + 1] - starts
    owner = np.repeat(np.arange(len(nodes)), counts)
    first = np.repeat(np.cumsum(counts) - counts, counts)
    return owner, np.arange(counts.sum()) - first + np.repeat(starts, counts)


def _peel_trees(n, u, v, ws):
    """Strip the trees that hang off the 2-core, leaves first.

    Returns the peeling levels (outermost first), the parent of every
    removed node (its neighbour still present when it was removed) with the
    weight of that edge, and the mask of the core.
    """
    adj = symmetric_csr(n, u, v, ws)
    deg = np.diff(adj.indptr)
    core = np.ones(n, dtype=bool)
    parent = np.full(n, -1, dtype=np.int64)
    ws_up = np.zeros(n)
    levels = []
    frontier = np.flatnonzero(deg == 1)
    while frontier.size:
        core[frontier] = False
        owner, pos = _csr_entries(adj.indptr, frontier)
        nbr = adj.indices[pos]
        keep = core[nbr]  # the single neighbour still present
        parent[frontier[owner[keep]]] = nbr[keep]
        ws_up[frontier[owner[keep]]] = adj.data[pos[keep]]
        levels.append(frontier)
        np.subtract.at(deg, nbr[keep], 1)
        cand = np.unique(nbr[keep])
        frontier = cand[deg[cand] == 1]
    return levels, parent, ws_up, core


def _path_components(n, u, v, mask):
    """Components of the subgraph induced by ``mask`` (edges u-v)."""
    inner = mask[u] & mask[v]
    g = symmetric_csr(n, u[inner], v[inner])
    _, lab = csgraph.connected_components(g, directed=False)
    return inner, g, lab


def _chain_decomposition(n, u, v, ws, core):
    """Branch nodes of the 2-core and the chains of degree-2 nodes between.

    Branch nodes have core degree >= 3, plus one node of every cycle made of
    degree-2 nodes only. A chain runs from branch node ``s`` through its
    interior nodes (in order) to branch node ``e`` (``e == s`` for a loop
    through one branch node); an edge between two branch nodes is a chain
    without interior. Chains are sorted by decreasing length, so the chains
    still running at step ``t`` of a sweep are a prefix.
    """
    keep = core[u] & core[v]
    u, v, ws = u[keep], v[keep], ws[keep]
    deg = np.bincount(u, minlength=n) + np.bincount(v, minlength=n)
    interior = core & (deg == 2)

    inner, _, lab = _path_components(n, u, v, interior)
    nodes = np.flatnonzero(interior)
    n_lab = lab.max() + 1
    n_nodes = np.bincount(lab[nodes], minlength=n_lab)
    n_edges = np.bincount(lab[u[inner]], minlength=n_lab)
    ring = (n_edges == n_nodes) & (n_nodes > 0)
    if ring.any():  # cut every ring at its lowest node
        comps, first = np.unique(lab[nodes], return_index=True)
        interior[nodes[first[ring[comps]]]] = False
        inner, _, lab = _path_components(n, u, v, interior)
        nodes = np.flatnonzero(interior)
    inner, g, lab = _path_components(n, u, v, interior)
    branch = core & ~interior

    # order the nodes of every path from one end (its lowest end node)
    ideg = np.bincount(u[inner], minlength=n) + np.bincount(v[inner], minlength=n)
    ends = nodes[ideg[nodes] < 2]
    _, first = np.unique(lab[ends], return_index=True)
    pos, pred = _bfs(g, ends[first]) if nodes.size else (np.zeros(n, np.int64), None)
    comp_ids, comp_of = np.unique(lab[nodes], return_inverse=True)
    length = np.bincount(comp_of, minlength=comp_ids.size)
    rank = np.argsort(-length, kind="stable")  # chain ids by decreasing length
    chain_of_comp = np.empty_like(rank)
    chain_of_comp[rank] = np.arange(rank.size)
    chain = chain_of_comp[comp_of]
    order = np.lexsort((pos[nodes], chain))
    ordered, chain = nodes[order], chain[order]
    length = length[rank]
    offset = np.cumsum(length) - length

    # weight of the edge entering each interior node from its predecessor
    w_in = np.zeros(n)
    iu, iv, iw = u[inner], v[inner], ws[inner]
    forward = pred[iv] == iu if nodes.size else np.zeros(0, dtype=bool)
    w_in[np.where(forward, iv, iu)] = iw
    # edges between an interior and a branch node, sorted by interior node
    mixed = interior[u] ^ interior[v]
    inode = np.where(interior[u[mixed]], u[mixed], v[mixed])
    bnode = np.where(interior[u[mixed]], v[mixed], u[mixed])
    bw = ws[mixed]
    srt = np.argsort(inode, kind="stable")
    inode, bnode, bw = inode[srt], bnode[srt], bw[srt]
    start, stop = ordered[offset], ordered[offset + length - 1]
    i_s = np.searchsorted(inode, start, side="left")
    i_e = np.searchsorted(inode, stop, side="right") - 1
    w_in[start] = bw[i_s]
    both = branch[u] & branch[v]
    return {
        "branch": np.flatnonzero(branch),
        "nodes": ordered,
        "chain": chain,
        "w_in": w_in[ordered],
        "length": length,
        "offset": offset,
        "s": np.r_[bnode[i_s], u[both]],
        "e": np.r_[bnode[i_e], v[both]],
        "w_out": bw[i_e],
        "w_direct": ws[both],
    }


def _lse_axis(a, axis):
    mx = a.max(axis=axis, keepdims=True)
    return np.squeeze(mx + np.log(np.exp(a - mx).sum(axis=axis, keepdims=True)), axis)


def _n_longer(length, max_len):
    """``out[t]`` = number of chains longer than ``t`` (length sorted down)."""
    return np.searchsorted(-length, -np.arange(max_len + 2), side="left")


def _potts_sweep(table, ws, mode):
    """``op_x' table[i, a, x'] - ws_i [x' != x]`` for tables (m, K, K)."""
    m, K, _ = table.shape
    h = table.reshape(m * K, K).T
    out = _potts_message(h, np.repeat(ws, K), mode, normalise=False)
    return out.T.reshape(m, K, K)


def _shift(table):
    # a constant per chain changes no message: keep the numbers small
    return table - table.max(axis=(1, 2), keepdims=True)


def _chain_tables(theta, ch, mode, backward):
    """Forward tables F[i](a, x) of every interior node, and the chains'
    contracted log-potentials Phi_c(a, b) (a at s, b at e); with
    ``backward`` also the tables G[i](x, b)."""
    K = theta.shape[1]
    nodes, w_in, length, offset = ch["nodes"], ch["w_in"], ch["length"], ch["offset"]
    n_int, max_len = len(nodes), int(length.max(initial=0))
    th = theta[nodes]
    off = 1.0 - np.eye(K)
    F = np.empty((n_int, K, K))
    active = _n_longer(length, max_len)
    for t in range(max_len):
        idx = offset[: active[t]] + t  # the t-th node of every chain longer
        if t == 0:
            F[idx] = -w_in[idx, None, None] * off + th[idx, None, :]
        else:
            F[idx] = _shift(
                _potts_sweep(F[idx - 1], w_in[idx], mode) + th[idx, None, :]
            )
    last = offset + length - 1
    phi = _potts_sweep(F[last], ch["w_out"], mode) if len(last) else np.zeros((0, K, K))
    phi = np.concatenate([phi, -ch["w_direct"][:, None, None] * off], axis=0)
    G = None
    if backward:
        G = np.empty((n_int, K, K))
        for t in range(max_len - 1, -1, -1):
            n_t, n_next = active[t], active[t + 1]
            idx = offset[:n_t] + t
            end = idx[n_next:]  # the last node of its chain
            G[end] = -ch["w_out"][n_next:n_t, None, None] * off + th[end, :, None]
            cont = idx[:n_next]
            if cont.size:
                # G(x, b) = th(x) + op_x' G_next(x', b) - w [x != x']
                nxt = G[cont + 1].transpose(0, 2, 1)  # (b, x')
                G[cont] = _shift(
                    _potts_sweep(nxt, w_in[cont + 1], "sum").transpose(0, 2, 1)
                    + th[cont, :, None]
                )
    return F, phi, G


def _core_bp(theta_b, s, e, phi, mode, damping, max_iter, tol, info):
    """Damped BP on the contracted graph, vectorised over its 2E edges.

    ``theta_b`` (K, nb); the edge c joins s_c and e_c with log-potential
    ``phi[c](a, b)``. Returns the beliefs (K, nb) and the messages (K, 2E):
    column c carries s_c -> e_c, column E + c the way back.
    """
    K, nb = theta_b.shape
    E = len(s)
    src, dst = np.concatenate([s, e]), np.concatenate([e, s])
    pot = np.concatenate([phi, phi.transpose(0, 2, 1)], axis=0).transpose(1, 2, 0)

    def beliefs(msg):
        inc = [np.bincount(dst, weights=msg[k], minlength=nb) for k in range(K)]
        return theta_b + np.stack(inc)

    msg = np.zeros((K, 2 * E))
    delta, n_iter = np.inf, 0
    for _ in range(max_iter if E else 0):
        n_iter += 1
        h = _ctake(beliefs(msg), src)
        h[:, :E] -= msg[:, E:]  # the receiver's own message
        h[:, E:] -= msg[:, :E]
        new = _general_message(h, pot, mode)
        if damping:
            new *= 1.0 - damping
            new += damping * msg
            _normalise(new)
        msg -= new
        delta = np.abs(msg).max()
        msg = new
        if delta < tol:
            break
    else:
        if E:
            warnings.warn(
                f"Loopy belief propagation ({mode}-product) did not converge in "
                f"max_iter={max_iter} iterations (last message change {delta:.3g}"
                f" > tol={tol:g}); increase max_iter or damping.",
                ConvergenceWarning,
                stacklevel=5,
            )
    if info is not None:
        info["n_iter"] = info.get("n_iter", 0) + n_iter
    return beliefs(msg), msg


def _loopy_inference(theta, u, v, ws, mode, damping, max_iter, tol, info=None):
    """MAP labels (mode "max") or log-marginals (mode "sum") of loopy parts.

    Trees hanging off the 2-core are summed up exactly into their roots;
    chains of degree-2 nodes of the core are contracted exactly into one
    edge (a ring into a unary term); damped loopy BP runs on the remaining
    branch nodes; chains and trees are then expanded exactly given the
    branch nodes. The fixed points are those of flooding loopy BP on the
    whole graph (reached in far fewer iterations on long corridors; where
    max-product has several, possibly another one), except that a cycle
    through a single branch node is summed exactly rather than iterated; a
    component whose core is one ring, or rings through one node, is solved
    exactly. For ``mode="max"`` the branch nodes take the argmax of their
    max-marginals, chain and tree nodes their exact conditional MAP.
    """
    n, K = theta.shape
    levels, parent, ws_up, core = _peel_trees(n, u, v, ws)
    acc = np.zeros((n, K))
    up = np.zeros((n, K))
    for nodes in levels:
        msg = _potts_message((theta[nodes] + acc[nodes]).T, ws_up[nodes], mode).T
        up[nodes] = msg
        np.add.at(acc, parent[nodes], msg)
    th = theta + acc  # trees folded into their roots

    ch = _chain_decomposition(n, u, v, ws, core)
    F, phi, G = _chain_tables(th, ch, mode, backward=mode == "sum")
    branch, s, e = ch["branch"], ch["s"], ch["e"]
    local = np.full(n, -1, dtype=np.int64)
    local[branch] = np.arange(branch.size)
    loop = s == e
    theta_b = th[branch].T.copy()
    diag = np.diagonal(phi[loop], axis1=1, axis2=2)  # (n_loops, K)
    for k in range(K):
        np.add.at(theta_b[k], local[s[loop]], diag[:, k])
    edge = np.flatnonzero(~loop)
    belief, msg = _core_bp(
        theta_b,
        local[s[edge]],
        local[e[edge]],
        phi[edge],
        mode,
        damping,
        max_iter,
        tol,
        info,
    )
    n_chain = len(ch["length"])
    nodes, chain = ch["nodes"], ch["chain"]

    if mode == "max":
        labels = np.full(n, -1, dtype=np.int64)
        labels[branch] = np.argmax(belief, axis=0)
        ys, ye = labels[s[:n_chain]], labels[e[:n_chain]]
        length, offset, w_in = ch["length"], ch["offset"], ch["w_in"]
        active = _n_longer(length, int(length.max(initial=0)))
        lab_int = np.empty(len(nodes), dtype=np.int64)
        classes = np.arange(K)
        for t in range(int(length.max(initial=0)) - 1, -1, -1):
            n_t, n_next = active[t], active[t + 1]
            idx = offset[:n_t] + t
            succ = ye[:n_t].copy()
            w_succ = ch["w_out"][:n_t].copy()
            succ[:n_next] = lab_int[idx[:n_next] + 1]
            w_succ[:n_next] = w_in[idx[:n_next] + 1]
            score = F[idx, ys[:n_t], :] - w_succ[:, None] * (
                classes[None, :] != succ[:, None]
            )
            lab_int[idx] = np.argmax(score, axis=1)
        labels[nodes] = lab_int
        for lev in reversed(levels):
            p = labels[parent[lev]]
            score = th[lev] - ws_up[lev, None] * (classes[None, :] != p[:, None])
            labels[lev] = np.argmax(score, axis=1)
        return labels

    # sum-product: cavities of each chain at its ends, then the chain joint
    E = edge.size
    h_s = np.empty((K, len(s)))
    h_e = np.empty((K, len(s)))
    h_s[:, edge] = belief[:, local[s[edge]]] - msg[:, E:]
    h_e[:, edge] = belief[:, local[e[edge]]] - msg[:, :E]
    h_s[:, loop] = belief[:, local[s[loop]]] - diag.T
    h_e[:, loop] = 0.0
    out = np.empty((n, K))
    out[branch] = belief.T
    if nodes.size:
        hs, he = h_s.T[chain], h_e.T[chain]  # (n_int, K)
        # joint(a, x, b) = h_s(a) + F(a, x) + G(x, b) - th(x) + h_e(b): over a
        # and b it factorises, except on a loop, which closes on b == a.
        is_loop = loop[chain]
        left = _lse_axis(hs[:, :, None] + F, axis=1)
        right = _lse_axis(G + he[:, None, :], axis=2)
        out[nodes] = left + right - th[nodes]
        if is_loop.any():
            rows = np.flatnonzero(is_loop)
            closed = hs[rows, :, None] + F[rows] + G[rows].transpose(0, 2, 1)
            out[nodes[rows]] = _lse_axis(closed, axis=1) - th[nodes[rows]]
    for lev in reversed(levels):
        p = parent[lev]
        h = (out[p] - up[lev]).T
        down = _potts_message(h, ws_up[lev], "sum").T
        out[lev] = th[lev] + down
    out = out.T
    return (out - _logsumexp(out)).T


def _potts_inference(
    log_unary, u, v, weights, mode, *, damping=0.5, max_iter=200, tol=1e-6, info=None
):
    """MAP labels or marginals of a Potts CRF, exact on forest components.

    The CRF is ``P(y) ∝ exp(sum_i log_unary[i, y_i] - sum_(ij) weights_ij
    [y_i != y_j])`` over the undirected edges ``(u, v)`` (each once). Tree
    components use exact dynamic programming, the other components damped
    loopy BP. ``mode="max"`` returns labels (n,), ``mode="sum"`` the
    marginals (n, K). A dict ``info`` receives the BP iteration count.
    """
    theta = np.asarray(log_unary, dtype=np.float64)
    n, K = theta.shape
    u, v = np.asarray(u, dtype=np.int64), np.asarray(v, dtype=np.int64)
    weights = np.asarray(weights, dtype=np.float64)
    keep = weights > 0
    u, v, weights = u[keep], v[keep], weights[keep]
    out = np.empty(n, dtype=np.int64) if mode == "max" else np.empty((n, K))

    adj = symmetric_csr(n, u, v)
    n_comp, comp = csgraph.connected_components(adj, directed=False)
    nodes_per = np.bincount(comp, minlength=n_comp)
    edges_per = np.bincount(comp[u], minlength=n_comp)
    tree_node = (edges_per == nodes_per - 1)[comp]

    for is_tree in (True, False):
        idx = np.flatnonzero(tree_node == is_tree)
        if idx.size == 0:
            continue
        # both ends of an edge lie in one component, hence in idx or not
        sub, sel = induced_edges(np.column_stack([u, v]), idx, n)
        lu, lv, lw = sub[:, 0], sub[:, 1], weights[sel]
        if is_tree:
            res = _forest_inference(theta[idx], lu, lv, lw, mode)
        else:
            res = _loopy_inference(
                theta[idx], lu, lv, lw, mode, damping, max_iter, tol, info
            )
        if mode == "sum":
            res = np.exp(res)
            res /= res.sum(axis=1, keepdims=True)
        out[idx] = res
    return out


def _potts_energy(log_unary, u, v, weights, labels):
    """Energy -sum_i log_unary[i, y_i] + sum_(ij) w_ij [y_i != y_j]."""
    labels = np.asarray(labels)
    unary = -log_unary[np.arange(len(labels)), labels].sum()
    return unary + np.sum(weights * (labels[u] != labels[v]))
