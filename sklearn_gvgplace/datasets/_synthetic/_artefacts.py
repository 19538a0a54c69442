"""Artefacts of scanned (SLAM) occupancy maps, for the synthetic buildings.

Private helpers of :func:`sklearn_gvgplace.datasets.make_office_building`.
A map built by a robot with a laser is not its floor plan: walls come out
thick and blurred, or broken where the laser saw through them (windows, open
shelves) or never saw them; glass walls are missing or show only as their
frames; there are specks of noise in free space and free holes in walls;
rooms the robot never entered and the space behind furniture are unknown.
:func:`apply_artefacts` adds all of that to the occupancy data of a clean
building. It changes the occupancy grid only: the label raster keeps the
floor plan's classes, except that cells which end up occupied or unknown get
no class (0), as in a clean building.
"""

import numbers

import numpy as np
from scipy import ndimage

from ._floorplan import CORRIDOR, GROUP, ROOM, _contacts, _slices

#: The kinds of artefacts, the keys of the ``artefacts`` dict.
ARTEFACT_KINDS = ("thick_walls", "broken_walls", "glass_walls", "speckle", "unknown")

# Rooms whose walls to a corridor (or to each other) may be glass.
_GLASS_KINDS = {
    "office",
    "double_office",
    "meeting",
    "lab",
    "open_lab",
    "open_office",
    "kitchen",
    "lounge",
}


def check_artefacts(artefacts, caller="make_office_building"):
    """The amounts of every kind of artefact, as a dict of floats in [0, 1].

    ``None`` is no artefacts, a number the same amount of every kind, a dict
    the amounts of some kinds (the others 0).
    """
    if artefacts is None:
        return dict.fromkeys(ARTEFACT_KINDS, 0.0)
    if isinstance(artefacts, numbers.Real) and not isinstance(artefacts, bool):
        items = dict.fromkeys(ARTEFACT_KINDS, artefacts)
    elif isinstance(artefacts, dict):
        unknown = sorted(set(artefacts) - set(ARTEFACT_KINDS), key=str)
        if unknown:
            raise ValueError(
                f"{caller}: unknown artefact kind(s) {unknown} in artefacts; "
                f"the kinds are {list(ARTEFACT_KINDS)}."
            )
        items = {**dict.fromkeys(ARTEFACT_KINDS, 0.0), **artefacts}
    else:
        raise ValueError(
            f"{caller}: artefacts must be None, a float in [0, 1] or a dict of "
            f"{list(ARTEFACT_KINDS)} to floats in [0, 1], got {artefacts!r}."
        )
    out = {}
    for key, value in items.items():
        if (
            isinstance(value, bool)
            or not isinstance(value, numbers.Real)
            or not 0.0 <= float(value) <= 1.0
        ):
            raise ValueError(
                f"{caller}: the amount of artefacts[{key!r}] must be a float in "
                f"[0, 1], got {value!r}."
            )
        out[key] = float(value)
    return out


def _patches(rng, shape, block, p):
    """Random blocks of ``block`` cells (each True with probability ``p``)."""
    h, w = shape
    lo = rng.random((h // block + 2, w // block + 2)) < p
    big = np.repeat(np.repeat(lo, block, axis=0), block, axis=1)
    di, dj = rng.integers(0, block, size=2)
    return big[di : di + h, dj : dj + w]


def _block_values(rng, shape, block, values):
    """A per-block map of ``values`` (an array drawn per block), cell by cell."""
    h, w = shape
    big = np.repeat(np.repeat(values, block, axis=0), block, axis=1)
    di, dj = rng.integers(0, block, size=2)
    return big[di : di + h, dj : dj + w]


def _glass(plan, data, wall, raster, rng, amount, across):
    """Remove (or reduce to frames) wall segments between rooms and corridors."""
    spaces = plan.spaces
    shape = data.shape
    margin = raster.margin
    res = plan.resolution
    rects = [s.rect for s in spaces]
    for a in range(len(spaces)):
        sa = spaces[a]
        if sa.solid:
            continue
        for b in range(a + 1, len(spaces)):
            sb = spaces[b]
            if sb.solid:
                continue
            corr = (sa.label == CORRIDOR) + (sb.label == CORRIDOR)
            if corr == 2:
                continue
            kinds_ok = all(
                s.label == CORRIDOR or s.kind in _GLASS_KINDS for s in (sa, sb)
            )
            if not kinds_ok:
                continue
            p = 0.5 * amount if corr == 1 else 0.1 * amount
            for side, fixed, lo, hi in _contacts(rects[a], rects[b]):
                if rng.random() >= p:
                    continue
                opp = {"W": "E", "E": "W", "S": "N", "N": "S"}[side]
                ka, kb = sa.insets[side], sb.insets[opp]
                end = 2 + max(max(sa.insets.values()), max(sb.insets.values()))
                lo2, hi2 = lo + end, hi - end
                if hi2 - lo2 < 2:
                    continue
                if side in ("E", "N"):
                    c0, c1 = fixed - ka - across, fixed + kb + across
                else:
                    c0, c1 = fixed - kb - across, fixed + ka + across
                if side in ("W", "E"):
                    rect = (c0, lo2, c1, hi2)
                else:
                    rect = (lo2, c0, hi2, c1)
                rr, cc = _slices(rect, shape, margin)
                seg = wall[rr, cc] & (data[rr, cc] == 100)
                if not seg.any():
                    continue
                if rng.random() >= 0.45:
                    # Dotted: frames every 0.8-1.6 m and a few reflections.
                    axis = 0 if side in ("W", "E") else 1
                    n = seg.shape[axis]
                    period = max(2, int(round(rng.uniform(0.8, 1.6) / res)))
                    frame = max(1, int(round(0.05 / res)))
                    t = np.arange(n)
                    keep = ((t + int(rng.integers(0, period))) % period) < frame
                    keep |= rng.random(n) < 0.08
                    keep = keep[:, None] if axis == 0 else keep[None, :]
                    seg &= ~keep
                sub = data[rr, cc]
                sub[seg] = 0
                data[rr, cc] = sub


def apply_artefacts(plan, raster, data, walls, furniture, amounts, rng):
    """Add the artefacts of a scanned map to the occupancy ``data`` (in place).

    Parameters
    ----------
    plan : FloorPlan
    raster : Raster
        The building's raster (``known``, ``door_zone``, ``margin``).
    data : ndarray of int8 of shape (H, W)
        Occupancy data of the clean building (0 free, 100 occupied, -1
        unknown); changed in place.
    walls : ndarray of bool of shape (H, W)
        Wall cells (before the furniture was drawn).
    furniture : ndarray of bool of shape (H, W)
        Furniture cells.
    amounts : dict
        Amount in [0, 1] of each kind in ``ARTEFACT_KINDS``.
    rng : numpy.random.Generator

    Returns
    -------
    specks : ndarray of bool of shape (H, W)
        The small noise specks added (too small for the GVG extraction; they
        are cleared near the GVG nodes, as a robot standing there would).
    """
    res = plan.resolution
    shape = data.shape
    inside = raster.known
    door = raster.door_zone
    specks = np.zeros(shape, dtype=bool)
    wall = walls & (data == 100)
    dist = None

    def wall_distance():
        nonlocal dist
        if dist is None:
            dist = ndimage.distance_transform_edt(~walls) * res
        return dist

    # Thick walls: grown into free space, by up to 0.12 m, in 1 m patches.
    a = amounts.get("thick_walls", 0.0)
    across = 0
    if a > 0:
        block = max(2, int(round(1.0 / res)))
        hb, wb = shape[0] // block + 2, shape[1] // block + 2
        grow = rng.uniform(0.0, 0.12 * a, size=(hb, wb))
        grow *= rng.random((hb, wb)) < 0.3 + 0.6 * a
        grow = _block_values(rng, shape, block, grow)
        thick = (data == 0) & ~door & inside & (wall_distance() <= grow + 1e-9)
        thick &= grow > 0
        data[thick] = 100
        wall |= thick
        across = int(np.ceil(0.12 * a / res))
    # Glass walls: segments between rooms and corridors absent or dotted.
    a = amounts.get("glass_walls", 0.0)
    if a > 0:
        _glass(plan, data, wall, raster, rng, a, across)
    # Broken walls: gaps of 0.2-0.3 m and of 0.5-0.7 m.
    a = amounts.get("broken_walls", 0.0)
    if a > 0:
        gaps = _patches(rng, shape, max(1, int(round(0.25 / res))), 0.05 * a)
        gaps |= _patches(rng, shape, max(2, int(round(0.6 / res))), 0.015 * a)
        gaps &= wall & (data == 100)
        data[gaps] = 0
    # Speckle: specks (and a few clumps) in free space, holes in obstacles.
    a = amounts.get("speckle", 0.0)
    if a > 0:
        free = (data == 0) & ~door & inside
        cell = res * res
        sp = free & (rng.random(shape) < 0.6 * a * cell)
        sp |= np.roll(sp & (rng.random(shape) < 0.3), 1, axis=1)
        sp &= free
        # One or two cells: make_office_building's GVG extraction drops them.
        specks |= sp
        data[sp] = 100
        rows, cols = np.nonzero(free & ~sp)
        n_clumps = int(rng.poisson(0.02 * a * len(rows) * cell))
        if n_clumps and len(rows):
            from skimage.draw import disk

            pick = rng.integers(0, len(rows), size=n_clumps)
            for r0, c0 in zip(rows[pick], cols[pick]):
                rad = max(rng.uniform(0.06, 0.15) / res, 0.8)
                rr, cc = disk((r0, c0), rad, shape=shape)
                ok = free[rr, cc]
                data[rr[ok], cc[ok]] = 100
        solid = (data == 100) & inside & (wall | furniture)
        holes = solid & (rng.random(shape) < 1.5 * a * cell)
        data[holes] = 0
    # Unknown: unexplored rooms, the space behind furniture, corners.
    a = amounts.get("unknown", 0.0)
    if a > 0:
        rooms = raster.rooms
        free = data == 0
        counts = np.bincount(rooms[free & (rooms >= 0)], minlength=len(plan.spaces))
        keep = set()
        for c in (ROOM, GROUP):
            ks = [k for k, s in enumerate(plan.spaces) if s.label == c]
            if ks:
                keep.add(max(ks, key=lambda k: counts[k]))
        hide = np.zeros(len(plan.spaces) + 1, dtype=bool)
        for k, s in enumerate(plan.spaces):
            if s.label in (ROOM, GROUP) and not s.solid and k not in keep:
                hide[k] = rng.random() < 0.15 * a
        hidden = free & hide[rooms] & (rooms >= 0)
        block = max(2, int(round(0.8 / res)))
        hb, wb = shape[0] // block + 2, shape[1] // block + 2
        reach = rng.uniform(res, res + 0.3 * a, size=(hb, wb))
        reach *= rng.random((hb, wb)) < 0.5 * a
        reach = _block_values(rng, shape, block, reach)
        if furniture.any():
            fdist = ndimage.distance_transform_edt(~furniture) * res
            hidden |= free & (fdist <= reach + 1e-9) & (reach > 0)
        corners = _patches(rng, shape, max(2, int(round(0.6 / res))), 0.04 * a)
        hidden |= free & corners & (wall_distance() <= 0.4)
        hidden &= ~door
        data[hidden] = -1
    return specks
