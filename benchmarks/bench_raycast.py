"""Benchmark of the exact-traversal ray caster and of occupancy-grid insertion.

Builds an office-like map (60 m x 40 m at 0.05 m: a corridor with rooms on both
sides, doors, a diagonal wall and clutter), then times

* ``cast_rays`` on 2000 free positions x 360 beams (30 m range), after a
  warm-up call that compiles (or loads from the numba cache) the kernel;
* a vectorised-numpy reference (ray marching at quarter-cell steps), on a
  subset of the rays, in the same process;
* ``integrate_scans`` of 180-beam scans into a 30 m x 30 m local grid, through
  the public function and through the compiled kernel called directly.

Run: ``python benchmarks/bench_raycast.py [--positions N] [--beams K]``.
"""

import argparse
import time

import numba
import numpy as np

from sklearn_gvgplace.raycast import P_HIT, P_MAX, P_MIN, P_MISS, cast_rays, log_odds
from sklearn_gvgplace.raycast import integrate_scans as integrate_scans_public
from sklearn_gvgplace.raycast._traversal import (
    _cast_rays_serial,
    _integrate_scans_kernel,
)


def make_office_map(resolution=0.05, width=60.0, height=40.0, seed=0):
    """A boolean occupancy grid of a corridor office floor (row 0 = top)."""
    rng = np.random.default_rng(seed)
    H, W = int(round(height / resolution)), int(round(width / resolution))
    occ = np.zeros((H, W), dtype=bool)

    def cells(v):
        return int(round(v / resolution))

    def box(x0, x1, y0, y1):
        # world-frame box -> rows are flipped (row 0 = largest y)
        c0, c1 = cells(x0), max(cells(x1), cells(x0) + 1)
        r0, r1 = H - max(cells(y1), cells(y0) + 1), H - cells(y0)
        occ[max(r0, 0) : min(r1, H), max(c0, 0) : min(c1, W)] = True

    t = 0.15  # wall thickness
    # outer walls
    box(0, width, 0, t)
    box(0, width, height - t, height)
    box(0, t, 0, height)
    box(width - t, width, 0, height)
    # corridor between y = 18.5 and y = 21.5 with rooms above and below
    y_lo, y_hi = 18.5, 21.5
    for y in (y_lo, y_hi):
        box(0, width, y - t / 2, y + t / 2)
    x = 0.0
    while x < width - 3:
        room_w = rng.uniform(3.0, 8.0)
        x_next = min(x + room_w, width)
        for y_wall, side in ((y_lo, -1), (y_hi, 1)):
            # the partition between two rooms
            if side < 0:
                box(x_next - t / 2, x_next + t / 2, 0, y_wall)
            else:
                box(x_next - t / 2, x_next + t / 2, y_wall, height)
            # a 1 m door into the corridor
            dx = rng.uniform(x + 0.5, max(x + 0.6, x_next - 1.5))
            c0, c1 = cells(dx), cells(dx + 1.0)
            r0, r1 = H - cells(y_wall + t), H - cells(y_wall - t)
            occ[r0:r1, c0:c1] = False
            # clutter: desks and cabinets
            for _ in range(rng.integers(1, 4)):
                cx = rng.uniform(x + 0.6, max(x + 0.7, x_next - 1.6))
                cy = rng.uniform(1.0, 16.5) if side < 0 else rng.uniform(23.5, 39.0)
                box(cx, cx + rng.uniform(0.4, 1.6), cy, cy + rng.uniform(0.4, 0.9))
        x = x_next
    # a one-cell-thick diagonal wall in a lab corner and a few pillars
    for i in range(120):
        r, c = H - 1 - cells(2.0) - i, cells(40.0) + i
        occ[r, c] = True
    for px in np.arange(5.0, width - 5.0, 7.5):
        box(px, px + 0.4, 19.8, 20.2)
    return occ


def free_positions(occ, resolution, n, seed=1):
    rng = np.random.default_rng(seed)
    H, W = occ.shape
    rows, cols = np.nonzero(~occ)
    pick = rng.choice(rows.size, size=n, replace=False)
    x = (cols[pick] + rng.uniform(0, 1, n)) * resolution
    y = (H - rows[pick] - rng.uniform(0, 1, n)) * resolution
    return np.column_stack([x, y])


def cast_rays_numpy(occ, resolution, origin, positions, angles, max_range, step=0.25):
    """Vectorised-numpy reference: ray marching at ``step`` cells.

    March all rays together, keep only those still travelling (compaction), stop
    at the first occupied sample. It can miss cell corners (the reason the
    package uses exact traversal), so it is a speed reference, not an oracle.
    """
    H, W = occ.shape
    n, k = angles.shape
    su = np.repeat((positions[:, 0] - origin[0]) / resolution, k)
    sv = np.repeat((positions[:, 1] - origin[1]) / resolution, k)
    du = np.cos(angles).ravel()
    dv = np.sin(angles).ravel()
    out = np.full(n * k, np.inf)
    active = np.arange(n * k)
    t_max = max_range / resolution
    t = 0.0
    flat = occ.ravel()
    while active.size and t <= t_max:
        u = su[active] + t * du[active]
        v = sv[active] + t * dv[active]
        c = np.floor(u).astype(np.int64)
        b = np.floor(v).astype(np.int64)
        inside = (c >= 0) & (c < W) & (b >= 0) & (b < H)
        hit = np.zeros(active.size, dtype=bool)
        hit[inside] = flat[(H - 1 - b[inside]) * W + c[inside]]
        out[active[hit]] = t * resolution
        active = active[inside & ~hit]
        t += step
    return out.reshape(n, k)


def best_of(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--positions", type=int, default=2000)
    parser.add_argument("--beams", type=int, default=360)
    parser.add_argument("--numpy-positions", type=int, default=200)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()

    res, origin, max_range = 0.05, (0.0, 0.0), 30.0
    occ = make_office_map(res)
    pos = free_positions(occ, res, args.positions)
    angles = np.tile(
        np.linspace(-np.pi, np.pi, args.beams, endpoint=False), (len(pos), 1)
    )
    n_rays = angles.size
    print(
        f"map: {occ.shape[1]} x {occ.shape[0]} cells at {res} m "
        f"({occ.shape[1] * res:.0f} m x {occ.shape[0] * res:.0f} m), "
        f"{occ.mean():.1%} occupied"
    )

    t0 = time.perf_counter()
    ranges = cast_rays(occ, res, origin, pos, angles, max_range)
    print(f"first call (compile or cache load + run): {time.perf_counter() - t0:.2f} s")
    hit = np.isfinite(ranges)
    print(
        f"rays: {args.positions} positions x {args.beams} beams = {n_rays:,}; "
        f"mean range of returns {ranges[hit].mean():.2f} m, "
        f"{hit.mean():.1%} with a return"
    )

    t_par = best_of(
        lambda: cast_rays(occ, res, origin, pos, angles, max_range), args.repeat
    )
    out = np.empty_like(ranges)
    occ_c = np.ascontiguousarray(occ)
    t_ser = best_of(
        lambda: _cast_rays_serial(
            occ_c, 0.5, res, 0.0, 0.0, pos, angles, max_range, out
        ),
        args.repeat,
    )
    print(f"numba threads: {numba.get_num_threads()}")
    print(f"cast_rays (parallel, public):   {n_rays / t_par / 1e6:7.2f} M rays/s")
    print(f"cast_rays (1 thread, kernel):   {n_rays / t_ser / 1e6:7.2f} M rays/s")

    m = min(args.numpy_positions, len(pos))
    t_np = np.inf
    for _ in range(2):
        t0 = time.perf_counter()
        ref = cast_rays_numpy(occ, res, origin, pos[:m], angles[:m], max_range)
        t_np = min(t_np, time.perf_counter() - t0)
    rate_np = angles[:m].size / t_np
    print(
        f"numpy reference (marching 1/4 cell, {angles[:m].size:,} rays): "
        f"{rate_np / 1e6:7.3f} M rays/s"
    )
    print(
        f"speed-up over the numpy reference: {n_rays / t_par / rate_np:.1f}x "
        f"(parallel), {n_rays / t_ser / rate_np:.1f}x (1 thread)"
    )
    both = np.isfinite(ref) & np.isfinite(ranges[:m])
    agree = np.mean(np.abs(ref[both] - ranges[:m][both]) <= 2 * res)
    print(
        f"agreement with the reference (both hit, within 2 cells): {agree:.2%}; "
        f"hit/no-hit disagreements: {np.mean(np.isfinite(ref) != hit[:m]):.3%}"
    )

    # Occupancy-grid insertion: 7 scans of 180 beams (a node and its
    # neighbours, random headings) into a 30 m x 30 m local grid at 0.05 m.
    gen = np.random.default_rng(2)
    lo = (-15.0, -15.0)
    heads = gen.uniform(-np.pi, np.pi, (7, 1))
    scan_angles = heads + np.deg2rad(np.arange(180) - 89.5)[None, :]
    scan_pos = gen.uniform(-2, 2, (7, 2))
    scan_rng = gen.uniform(0.5, 12.0, (7, 180))
    scan_rng[:, ::10] = np.inf  # no return: free cells up to max_range / the edge
    lp = (log_odds(P_HIT), log_odds(P_MISS), log_odds(P_MIN), log_odds(P_MAX))
    beams = scan_rng.size
    n_calls = 200
    for dtype in (np.float32, np.float64):
        local = np.zeros((600, 600), dtype=dtype)

        def insert_public(local=local):
            integrate_scans_public(
                local, 0.05, lo, scan_pos, scan_angles, scan_rng, max_range
            )

        def insert_kernel(local=local):
            _integrate_scans_kernel(
                local, 0.05, lo[0], lo[1], scan_pos, scan_angles, scan_rng, 30.0, *lp
            )

        insert_public()
        insert_kernel()
        t_pub = best_of(lambda f=insert_public: [f() for _ in range(n_calls)], 3)
        t_ker = best_of(lambda f=insert_kernel: [f() for _ in range(n_calls)], 3)
        t_pub, t_ker = t_pub / n_calls, t_ker / n_calls
        print(
            f"integrate_scans, 7 x 180 beams into 600 x 600 {np.dtype(dtype).name}: "
            f"{t_pub * 1e3:.3f} ms/call public, {t_ker * 1e3:.3f} ms/call kernel "
            f"({beams / t_ker / 1e6:.2f} M beams/s)"
        )


if __name__ == "__main__":
    main()
