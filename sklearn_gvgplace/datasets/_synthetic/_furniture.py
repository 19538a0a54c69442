"""Furniture and fixtures of the synthetic office buildings.

Private helpers of :func:`sklearn_gvgplace.datasets.make_office_building`.
Every room kind gets its own furniture, drawn as shapes in metres (building
frame): ``("rect", x0, y0, x1, y1)``, ``("disc", cx, cy, r)``. A
:class:`Placer` keeps the pieces inside the room, off each other and off the
space in front of the doors, so every room stays reachable. What a 2D laser
sees of furniture is its footprint at sensor height: desk and cabinet blocks,
chair and table legs, thin stall partitions, the edges of stair steps.
"""

import numpy as np

_OPPOSITE = {"W": "E", "E": "W", "S": "N", "N": "S"}
# Inward normal of a wall of a room.
_INWARD = {"W": (1.0, 0.0), "E": (-1.0, 0.0), "S": (0.0, 1.0), "N": (0.0, -1.0)}


def _uniform(rng, lo, hi):
    """A uniform draw in [lo, hi]; ``lo`` when the range is empty."""
    return lo + max(hi - lo, 0.0) * rng.random()


def _overlaps(a, b):
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


def _grow(r, d):
    return (r[0] - d, r[1] - d, r[2] + d, r[3] + d)


class Placer:
    """Places furniture in one room without blocking its doors.

    Parameters
    ----------
    box : tuple
        The room's free rectangle ``(x0, y0, x1, y1)`` in metres.
    keepouts : list of tuple
        Rectangles that must stay free (in front of doors, junctions).
    rng : numpy.random.Generator
    """

    def __init__(self, box, keepouts, rng):
        self.box = box
        self.blocks = list(keepouts)
        self.shapes = []
        self.rng = rng

    @property
    def size(self):
        x0, y0, x1, y1 = self.box
        return x1 - x0, y1 - y0

    def fits(self, r, clear=0.0):
        x0, y0, x1, y1 = self.box
        eps = 1e-9
        if r[0] < x0 - eps or r[1] < y0 - eps or r[2] > x1 + eps or r[3] > y1 + eps:
            return False
        if r[2] - r[0] <= 0 or r[3] - r[1] <= 0:
            return False
        g = _grow(r, clear)
        return not any(_overlaps(g, b) for b in self.blocks)

    def put(self, r, clear=0.0, shape=None):
        """Add a rectangle (or ``shape`` with bounding box ``r``) if it fits."""
        if not self.fits(r, clear):
            return False
        self.blocks.append(r)
        self.shapes.append(shape if shape is not None else ("rect", *r))
        return True

    def put_disc(self, cx, cy, rad, clear=0.0):
        return self.put(
            (cx - rad, cy - rad, cx + rad, cy + rad), clear, ("disc", cx, cy, rad)
        )

    def wall_length(self, side):
        w, h = self.size
        return h if side in ("W", "E") else w

    def wall_rect(self, side, start, length, depth):
        """Rectangle flush against ``side``, from ``start`` (m along the wall)."""
        x0, y0, x1, y1 = self.box
        if side == "W":
            return (x0, y0 + start, x0 + depth, y0 + start + length)
        if side == "E":
            return (x1 - depth, y0 + start, x1, y0 + start + length)
        if side == "S":
            return (x0 + start, y0, x0 + start + length, y0 + depth)
        return (x0 + start, y1 - depth, x0 + start + length, y1)

    def along_wall(self, side, length, depth, tries=12, clear=0.0):
        """Put a piece against a wall at a random free position; its rectangle."""
        room = self.wall_length(side) - length
        if room < 0:
            return None
        for _ in range(tries):
            r = self.wall_rect(side, _uniform(self.rng, 0, room), length, depth)
            if self.put(r, clear):
                return r
        return None

    def free_standing(self, w, h, tries=15, clear=0.4, margin=0.6):
        """Put a piece away from the walls at a random position; its rectangle."""
        x0, y0, x1, y1 = self.box
        if x1 - x0 - 2 * margin < w or y1 - y0 - 2 * margin < h:
            return None
        for _ in range(tries):
            cx = _uniform(self.rng, x0 + margin, x1 - margin - w)
            cy = _uniform(self.rng, y0 + margin, y1 - margin - h)
            r = (cx, cy, cx + w, cy + h)
            if self.put(r, clear):
                return r
        return None

    def walls(self, long_first=True):
        sides = ["W", "E", "S", "N"]
        self.rng.shuffle(sides)
        if long_first:
            sides.sort(key=self.wall_length, reverse=True)
        return sides

    def chair_at(self, r, side, offset=0.35):
        """A chair in front of a piece standing against ``side``."""
        nx, ny = _INWARD[side]
        rad = self.rng.uniform(0.2, 0.28)
        cx, cy = (r[0] + r[2]) / 2, (r[1] + r[3]) / 2
        half = ((r[2] - r[0]) if side in ("S", "N") else (r[3] - r[1])) / 2
        t = self.rng.uniform(-0.5, 0.5) * half
        depth = (r[2] - r[0]) if side in ("W", "E") else (r[3] - r[1])
        cx += nx * (depth / 2 + offset + rad) + (0 if nx else t)
        cy += ny * (depth / 2 + offset + rad) + (0 if ny else t)
        return self.put_disc(cx, cy, rad)

    def chairs_around(self, r, spacing, p=0.85):
        """Chairs along the long sides (and sometimes the ends) of a table."""
        rng = self.rng
        x0, y0, x1, y1 = r
        rad = rng.uniform(0.2, 0.26)
        off = rng.uniform(0.25, 0.4) + rad
        horizontal = (x1 - x0) >= (y1 - y0)
        length = (x1 - x0) if horizontal else (y1 - y0)
        n = max(1, int(length // spacing))
        ts = (np.arange(n) + 0.5) * length / n
        for t in ts:
            for sgn in (-1, 1):
                if rng.random() > p:
                    continue
                if horizontal:
                    cy = (y0 - off) if sgn < 0 else (y1 + off)
                    self.put_disc(x0 + t, cy, rad)
                else:
                    cx = (x0 - off) if sgn < 0 else (x1 + off)
                    self.put_disc(cx, y0 + t, rad)
        if rng.random() < 0.5:
            if horizontal:
                cy = (y0 + y1) / 2
                self.put_disc(x0 - off, cy, rad)
                self.put_disc(x1 + off, cy, rad)
            else:
                cx = (x0 + x1) / 2
                self.put_disc(cx, y0 - off, rad)
                self.put_disc(cx, y1 + off, rad)

    def table(self, r, solid_p=0.6):
        """A table: a solid block or, as a laser at knee height sees it, its legs."""
        if not self.fits(r, 0.0):
            return False
        if self.rng.random() < solid_p:
            return self.put(r)
        self.blocks.append(r)
        x0, y0, x1, y1 = r
        # Legs of 0.12 m stay above the speck size the GVG extraction drops.
        leg = 0.12
        inset = 0.05
        for lx in (x0 + inset, x1 - inset - leg):
            for ly in (y0 + inset, y1 - inset - leg):
                self.shapes.append(("rect", lx, ly, lx + leg, ly + leg))
        # Long tables have a middle pair of legs too.
        if x1 - x0 > 2.4:
            mx = (x0 + x1 - leg) / 2
            for ly in (y0 + inset, y1 - inset - leg):
                self.shapes.append(("rect", mx, ly, mx + leg, ly + leg))
        elif y1 - y0 > 2.4:
            my = (y0 + y1 - leg) / 2
            for lx in (x0 + inset, x1 - inset - leg):
                self.shapes.append(("rect", lx, my, lx + leg, my + leg))
        return True


# ----------------------------------------------------------------- per kind
def _office(P, rng, double):
    """Desks with chairs, cabinets, sometimes a small round table or a sofa."""
    n_desks = int(rng.integers(2, 4)) if double else (1 if rng.random() < 0.65 else 2)
    for _ in range(n_desks):
        side = P.walls()[int(rng.integers(0, 2))]
        r = P.along_wall(side, rng.uniform(1.2, 1.8), rng.uniform(0.6, 0.8))
        if r is not None and rng.random() < 0.8:
            P.chair_at(r, side)
    for _ in range(int(rng.integers(0, 3))):
        P.along_wall(P.walls(False)[0], rng.uniform(0.8, 1.6), rng.uniform(0.35, 0.5))
    if rng.random() < (0.5 if double else 0.25):
        rad = rng.uniform(0.4, 0.6)
        r = P.free_standing(2 * rad, 2 * rad, clear=0.5)
        if r is not None:
            P.shapes[-1] = ("disc", (r[0] + r[2]) / 2, (r[1] + r[3]) / 2, rad)
            P.chairs_around(r, 0.7, p=0.5)
    if rng.random() < 0.2:
        P.along_wall(P.walls(False)[0], rng.uniform(1.4, 2.0), rng.uniform(0.7, 0.85))


def _meeting(P, rng, area, table_legs=None):
    """A table with chairs around it (or seminar rows), a sideboard, a board.

    ``table_legs``: the chance that a table shows as its legs rather than as
    a block (None: 0.2 for the seminar rows, 0.4 for the one table).
    """
    w, h = P.size
    long_, short = max(w, h), min(w, h)
    horizontal = w >= h
    x0, y0, x1, y1 = P.box
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    if area > 60 and rng.random() < 0.35:
        # Seminar layout: rows of tables with chairs behind them.
        tw, tl = rng.uniform(0.5, 0.7), rng.uniform(1.4, 1.8)
        pitch = tw + rng.uniform(1.0, 1.3)
        n_rows = int((long_ - 2.0) // pitch)
        per_row = max(1, int((short - 1.6) // (tl + 0.3)))
        for k in range(n_rows):
            for m in range(per_row):
                a = 1.2 + k * pitch
                b = 0.8 + m * (tl + 0.3)
                if horizontal:
                    r = (x0 + a, y0 + b, x0 + a + tw, y0 + b + tl)
                else:
                    r = (x0 + b, y0 + a, x0 + b + tl, y0 + a + tw)
                if P.table(r, solid_p=_solid_p(table_legs, 0.8)):
                    P.chairs_around(r, 0.7, p=0.6)
    elif short >= 2.9:
        tl = min(rng.uniform(0.45, 0.75) * long_, long_ - 2.2)
        tw = _uniform(rng, 0.9, min(1.8, short - 2.0))
        for _ in range(6):
            jx, jy = rng.uniform(-0.3, 0.3, size=2)
            if horizontal:
                r = (
                    cx + jx - tl / 2,
                    cy + jy - tw / 2,
                    cx + jx + tl / 2,
                    cy + jy + tw / 2,
                )
            else:
                r = (
                    cx + jx - tw / 2,
                    cy + jy - tl / 2,
                    cx + jx + tw / 2,
                    cy + jy + tl / 2,
                )
            if P.table(r, solid_p=_solid_p(table_legs, 0.6)):
                P.chairs_around(r, rng.uniform(0.6, 0.8))
                break
    else:
        rad = min(rng.uniform(0.45, 0.8), (short - 1.6) / 2)
        if rad > 0.3:
            r = (cx - rad, cy - rad, cx + rad, cy + rad)
            if P.put(r, shape=("disc", cx, cy, rad)):
                P.chairs_around(r, 0.7)
    if rng.random() < 0.5:
        P.along_wall(P.walls()[0], rng.uniform(1.2, 2.5), rng.uniform(0.4, 0.5))
    if rng.random() < 0.4:
        P.along_wall(P.walls(False)[0], rng.uniform(1.2, 2.4), rng.uniform(0.06, 0.12))
    if rng.random() < 0.4:
        side = P.walls(False)[0]
        for _ in range(int(rng.integers(2, 6))):
            r = P.along_wall(side, 0.5, 0.5, tries=4)
            if r is not None:
                P.shapes[-1] = ("disc", (r[0] + r[2]) / 2, (r[1] + r[3]) / 2, 0.24)


def _solid_p(table_legs, default):
    """The chance of a solid table: ``default``, or ``1 - table_legs``."""
    return default if table_legs is None else 1.0 - table_legs


def _benches_along(P, rng, side, depth):
    """Bench segments along a wall, with gaps, around the door keep-outs."""
    length = P.wall_length(side)
    pos = 0.0
    while pos < length - 1.0:
        seg = min(rng.uniform(1.5, 4.0), length - pos)
        if P.put(P.wall_rect(side, pos, seg, depth)):
            pos += seg + (0.0 if rng.random() < 0.6 else rng.uniform(0.3, 1.0))
        else:
            pos += 0.3


def _lab(P, rng, area, open_plan):
    """Benches along the walls, islands (or desk pods), pillars, equipment."""
    w, h = P.size
    x0, y0, x1, y1 = P.box
    depth = rng.uniform(0.6, 0.9)
    n_before = len(P.shapes)
    for side in P.walls():
        if rng.random() < (0.5 if open_plan else 0.75):
            _benches_along(P, rng, side, depth)
    aisle = rng.uniform(1.1, 1.5)
    m = aisle + (depth if len(P.shapes) > n_before else 0.0)
    horizontal = w >= h
    if open_plan:
        # Pods of four desks with chairs around them.
        pw, pl = rng.uniform(1.4, 1.6), rng.uniform(2.4, 3.2)
        gap = rng.uniform(1.3, 1.8)
        nx = int((w - 2 * m + gap) // ((pl if horizontal else pw) + gap))
        ny = int((h - 2 * m + gap) // ((pw if horizontal else pl) + gap))
        for a in range(nx):
            for b in range(ny):
                sx = (pl if horizontal else pw) + gap
                sy = (pw if horizontal else pl) + gap
                px, py = x0 + m + a * sx, y0 + m + b * sy
                r = (
                    px,
                    py,
                    px + (pl if horizontal else pw),
                    py + (pw if horizontal else pl),
                )
                if rng.random() < 0.85 and P.put(r):
                    P.chairs_around(r, 0.8, p=0.6)
    else:
        iw = rng.uniform(1.2, 1.6)
        pitch = iw + rng.uniform(1.2, 1.8)
        across = (h if horizontal else w) - 2 * m
        along = (w if horizontal else h) - 2 * m
        n_rows = int((across + pitch - iw) // pitch)
        for k in range(n_rows):
            pos = 0.0
            while pos < along - 1.5:
                seg = min(rng.uniform(2.4, 6.0), along - pos)
                if horizontal:
                    r = (
                        x0 + m + pos,
                        y0 + m + k * pitch,
                        x0 + m + pos + seg,
                        y0 + m + k * pitch + iw,
                    )
                else:
                    r = (
                        x0 + m + k * pitch,
                        y0 + m + pos,
                        x0 + m + k * pitch + iw,
                        y0 + m + pos + seg,
                    )
                P.put(r)
                pos += seg + rng.uniform(1.0, 1.6)
    if rng.random() < (0.6 if open_plan else 0.4):
        spacing = rng.uniform(5.0, 8.0)
        size = rng.uniform(0.3, 0.5)
        for px in np.arange(x0 + spacing / 2, x1 - size, spacing):
            for py in np.arange(y0 + spacing / 2, y1 - size, spacing):
                P.put((px, py, px + size, py + size), clear=0.2)
    for _ in range(int(area / 25 * rng.uniform(0.5, 1.5))):
        P.free_standing(
            rng.uniform(0.5, 1.2), rng.uniform(0.5, 1.0), tries=5, clear=0.6
        )
    for _ in range(int(rng.integers(0, 6))):
        r = P.free_standing(0.36, 0.36, tries=3, clear=0.5, margin=0.8)
        if r is not None:  # a stool
            P.shapes[-1] = ("disc", (r[0] + r[2]) / 2, (r[1] + r[3]) / 2, 0.18)


def _kitchen(P, rng):
    """A counter, a fridge, sometimes a table with chairs and a bin."""
    side = P.walls()[0]
    length = P.wall_length(side) * rng.uniform(0.6, 1.0)
    P.along_wall(side, length, 0.6)
    P.along_wall(P.walls()[1], 0.7, 0.7)
    if rng.random() < 0.7:
        tw, tl = rng.uniform(0.8, 1.0), rng.uniform(1.2, 1.8)
        r = P.free_standing(tl, tw, clear=0.5, margin=0.7)
        if r is not None:
            P.chairs_around(r, 0.7, p=0.7)
    if rng.random() < 0.6:
        P.along_wall(P.walls(False)[0], 0.4, 0.4)


def _bathroom(P, rng, door_sides):
    """A row of stalls (thin partitions, toilets) and a counter of sinks."""
    walls = [s for s in P.walls() if s not in door_sides] or P.walls()
    side = walls[0]
    across = P.size[0] if side in ("W", "E") else P.size[1]
    sd = rng.uniform(1.3, 1.6)
    sw = rng.uniform(0.85, 1.0)
    t = 0.06
    length = P.wall_length(side)
    n = int((length - 0.4) // sw)
    if across >= sd + 1.3 and n >= 1:
        start = _uniform(rng, 0.1, length - n * sw - 0.1)
        block = P.wall_rect(side, start, n * sw + t, sd)
        if P.fits(block):
            P.blocks.append(block)
            door = rng.uniform(0.55, 0.65)
            for k in range(n + 1):
                P.shapes.append(("rect", *P.wall_rect(side, start + k * sw, t, sd)))
            for k in range(n):
                a = start + k * sw
                seg = (sw - door) / 2
                # Front panel pieces beside each stall door, and the toilet.
                for s0 in (a, a + sw - seg):
                    r = P.wall_rect(side, s0, seg + t, sd)
                    front = _front_strip(r, side, t)
                    P.shapes.append(("rect", *front))
                toilet = P.wall_rect(side, a + sw / 2 - 0.2, 0.4, 0.55)
                P.shapes.append(("rect", *toilet))
    P.along_wall(P.walls()[1], rng.uniform(1.2, 2.4), 0.5)


def _front_strip(r, side, t):
    """The strip of thickness ``t`` of ``r`` farthest from wall ``side``."""
    x0, y0, x1, y1 = r
    if side == "W":
        return (x1 - t, y0, x1, y1)
    if side == "E":
        return (x0, y0, x0 + t, y1)
    if side == "S":
        return (x0, y1 - t, x1, y1)
    return (x0, y0, x1, y0 + t)


def _printer(P, rng):
    """Printers and copiers along the walls, a shelf, sometimes a table."""
    for _ in range(int(rng.integers(1, 4))):
        P.along_wall(P.walls(False)[0], rng.uniform(0.6, 1.2), rng.uniform(0.6, 0.8))
    P.along_wall(P.walls(False)[0], rng.uniform(1.0, 2.0), rng.uniform(0.35, 0.5))
    if rng.random() < 0.4:
        P.free_standing(1.6, 0.8, clear=0.5)


def _stairwell(P, rng, door_side, res):
    """Two flights (or one) of steps, drawn as thin lines, beside a divider."""
    x0, y0, x1, y1 = P.box
    if door_side is None:
        door_side = "S"
    land = rng.uniform(1.2, 1.6)
    far = rng.uniform(0.9, 1.3)
    step = rng.uniform(0.25, 0.3)
    gap = 2.5 * res
    t = res
    # Local frame: "d" runs away from the door wall, "a" across.
    if door_side in ("S", "N"):
        a0, a1, d_len = x0, x1, y1 - y0
    else:
        a0, a1, d_len = y0, y1, x1 - x0
    d_start, d_end = land, d_len - far
    if d_end - d_start < 1.0:
        return

    def rect(a_lo, a_hi, d_lo, d_hi):
        if door_side == "S":
            return (a_lo, y0 + d_lo, a_hi, y0 + d_hi)
        if door_side == "N":
            return (a_lo, y1 - d_hi, a_hi, y1 - d_lo)
        if door_side == "W":
            return (x0 + d_lo, a_lo, x0 + d_hi, a_hi)
        return (x1 - d_hi, a_lo, x1 - d_lo, a_hi)

    width = a1 - a0
    flights = []
    if width >= 2.4:
        dt = rng.uniform(0.1, 0.2)
        mid = (a0 + a1) / 2
        div = rect(mid - dt / 2, mid + dt / 2, d_start, d_end)
        if not P.fits(div):
            return
        P.put(div)
        flights = [(a0, mid - dt / 2 - gap), (mid + dt / 2 + gap, a1)]
    else:
        flights = [(a0, a1 - gap)]
    for lo, hi in flights:
        area = rect(lo, hi, d_start, d_end)
        if not P.fits(area):
            continue
        P.blocks.append(area)
        for d in np.arange(d_start + step / 2, d_end, step):
            P.shapes.append(("rect", *rect(lo, hi, d, d + t)))


def _elevator(P, rng, door_side):
    """One to three elevator shafts (solid) on the wall facing the door."""
    side = _OPPOSITE.get(door_side or "S", "N")
    size = rng.uniform(1.6, 2.2)
    gap = rng.uniform(0.2, 0.4)
    length = P.wall_length(side)
    # The lobby in front of the shafts stays at least 1.6 m deep.
    across = P.wall_length("W" if side in ("S", "N") else "S")
    depth = min(size, across - 1.6)
    n = min(int(rng.integers(1, 4)), int((length - 0.3) // (size + gap)))
    start = (length - n * (size + gap) + gap) / 2
    for k in range(max(n, 0)):
        P.put(P.wall_rect(side, start + k * (size + gap), size, depth))
    if rng.random() < 0.5:
        P.along_wall(P.walls(False)[0], rng.uniform(1.0, 1.6), 0.45)


def _corridor(P, rng, width):
    """Pillars, cabinets, benches, bins and extinguisher boxes on the walls."""
    walls = P.walls()[:2]  # the long walls
    length = P.wall_length(walls[0])
    pillars = width >= 2.2 and rng.random() < 0.4
    if pillars:
        spacing = rng.uniform(4.0, 8.0)
        pd, pl = rng.uniform(0.2, 0.35), rng.uniform(0.3, 0.5)
        for side in walls:
            for pos in np.arange(rng.uniform(0.5, spacing), length - pl, spacing):
                P.put(P.wall_rect(side, pos, pl, pd))
    pos = rng.uniform(1.0, 6.0)
    while pos < length - 1.0:
        side = walls[int(rng.integers(0, 2))]
        u = rng.random()
        if u < 0.35 and width >= 2.0:
            item = (rng.uniform(0.8, 1.6), rng.uniform(0.4, 0.5))
        elif u < 0.55:
            item = (rng.uniform(0.25, 0.4), rng.uniform(0.12, 0.2))
        elif u < 0.75 and width >= 2.4:
            item = (rng.uniform(1.2, 2.0), 0.45)
        else:
            item = (0.4, 0.4)
        length_i, depth_i = item
        if width - depth_i >= 1.4:
            P.put(P.wall_rect(side, pos, length_i, depth_i))
        pos += rng.uniform(3.0, 10.0)


def _lounge(P, rng):
    """Sofas, a coffee table, armchairs and plants, sometimes a pillar."""
    for side in P.walls()[:2]:
        if rng.random() < 0.8:
            P.along_wall(side, rng.uniform(1.6, 2.2), rng.uniform(0.8, 0.9))
    P.free_standing(rng.uniform(0.9, 1.2), rng.uniform(0.5, 0.6), clear=0.5)
    for _ in range(int(rng.integers(0, 4))):
        rad = rng.uniform(0.3, 0.4)
        r = P.free_standing(2 * rad, 2 * rad, tries=5, clear=0.4, margin=0.4)
        if r is not None:
            P.shapes[-1] = ("disc", (r[0] + r[2]) / 2, (r[1] + r[3]) / 2, rad)
    if rng.random() < 0.3:
        P.free_standing(0.4, 0.4, clear=0.8, margin=1.5)


def _alcove(P, rng):
    """A vending machine, printer or cabinet at the back, usually."""
    if rng.random() < 0.7:
        back = P.walls()[0]
        P.along_wall(back, rng.uniform(0.6, 1.2), rng.uniform(0.4, 0.7), tries=4)


def _open_office(P, rng, area):
    """Desk clusters with chairs, cabinet rows, columns, plants, a small table."""
    w, h = P.size
    x0, y0, x1, y1 = P.box
    horizontal = rng.random() < 0.5
    dw, dd = rng.uniform(1.4, 1.6), rng.uniform(0.7, 0.8)  # one desk
    n_along = int(rng.integers(2, 5))
    cl = n_along * dw  # a cluster: two rows of desks face to face
    cd = 2 * dd
    aisle = rng.uniform(1.5, 2.1)
    m = rng.uniform(1.0, 1.6)
    sx = (cl if horizontal else cd) + aisle
    sy = (cd if horizontal else cl) + aisle
    nx = int((w - 2 * m + aisle) // sx)
    ny = int((h - 2 * m + aisle) // sy)
    ox = x0 + (w - (nx * sx - aisle)) / 2
    oy = y0 + (h - (ny * sy - aisle)) / 2
    for a in range(max(nx, 0)):
        for b in range(max(ny, 0)):
            if rng.random() > 0.9:
                continue
            px, py = ox + a * sx, oy + b * sy
            r = (
                px,
                py,
                px + (cl if horizontal else cd),
                py + (cd if horizontal else cl),
            )
            if P.put(r):
                P.chairs_around(r, dw, p=0.75)
    if rng.random() < 0.6:
        # Structural columns on a grid.
        spacing = rng.uniform(6.0, 8.0)
        size = rng.uniform(0.35, 0.5)
        for px in np.arange(x0 + spacing / 2, x1 - size, spacing):
            for py in np.arange(y0 + spacing / 2, y1 - size, spacing):
                P.put((px, py, px + size, py + size), clear=0.3)
    for side in P.walls():
        if rng.random() < 0.4:
            P.along_wall(side, rng.uniform(1.6, 4.0), rng.uniform(0.4, 0.5), tries=6)
    for _ in range(int(rng.integers(0, 5))):
        rad = rng.uniform(0.2, 0.35)
        r = P.free_standing(2 * rad, 2 * rad, tries=4, clear=0.6, margin=0.3)
        if r is not None:  # a plant
            P.shapes[-1] = ("disc", (r[0] + r[2]) / 2, (r[1] + r[3]) / 2, rad)
    if area > 120 and rng.random() < 0.5:
        rad = rng.uniform(0.45, 0.6)
        r = P.free_standing(2 * rad, 2 * rad, clear=0.9)
        if r is not None:
            P.shapes[-1] = ("disc", (r[0] + r[2]) / 2, (r[1] + r[3]) / 2, rad)
            P.chairs_around(r, 0.7, p=0.6)


# ------------------------------------------------------------------ extras
#: Extra pieces per square metre of a room at ``furniture=2`` (one extra
#: amount), by kind; kinds not listed get none.
_EXTRA_RATE = {
    "office": 0.45,
    "double_office": 0.4,
    "meeting": 0.25,
    "lab": 0.2,
    "open_lab": 0.2,
    "open_office": 0.15,
    "kitchen": 0.3,
    "printer": 0.4,
    "lounge": 0.25,
    "corridor": 0.08,
    "alcove": 0.4,
    "bathroom": 0.05,
}


def _extra_piece(P, rng, kind, width, tight=0.0):
    """One more piece: a desk, cabinet, shelf, box or chair; False if none fits.

    ``tight`` in [0, 1] narrows the gaps left between free-standing pieces
    (from 0.55-0.65 m down to 0.45-0.5 m, still wide enough for the GVG).
    """
    if kind in ("corridor", "alcove"):
        # Along the walls only, leaving a passage (no other piece within
        # 0.9 m), and only in corridors wide enough.
        length, depth = (
            (rng.uniform(0.6, 1.6), rng.uniform(0.35, 0.5))
            if rng.random() < 0.5
            else (rng.uniform(0.3, 0.6), rng.uniform(0.3, 0.5))
        )
        if kind == "corridor" and width - depth < 1.3:
            return False
        side = P.walls()[int(rng.integers(0, 2))]
        return P.along_wall(side, length, depth, tries=4, clear=0.9) is not None
    u = rng.random()
    if u < 0.25 and kind in ("office", "double_office", "open_office", "lab"):
        side = P.walls()[int(rng.integers(0, 4))]
        r = P.along_wall(side, rng.uniform(1.2, 1.6), rng.uniform(0.6, 0.8), tries=6)
        if r is not None:
            P.chair_at(r, side)
        return r is not None
    if u < 0.5:  # a cabinet or a shelf
        depth = rng.uniform(0.4, 0.5) if rng.random() < 0.5 else rng.uniform(0.28, 0.38)
        side = P.walls(False)[0]
        return P.along_wall(side, rng.uniform(0.8, 2.0), depth, tries=6) is not None
    if u < 0.75:  # boxes along a wall
        a = rng.uniform(0.3, 0.6)
        side = P.walls(False)[0]
        return P.along_wall(side, a, a * rng.uniform(0.7, 1.0), tries=6) is not None
    if u < 0.9:  # a chair
        rad = rng.uniform(0.2, 0.27)
        clear = 0.55 - 0.1 * tight
        r = P.free_standing(2 * rad, 2 * rad, tries=6, clear=clear, margin=0.5)
        if r is not None:
            P.shapes[-1] = ("disc", (r[0] + r[2]) / 2, (r[1] + r[3]) / 2, rad)
        return r is not None
    # A free-standing box, cart or piece of equipment.
    return (
        P.free_standing(
            rng.uniform(0.4, 1.0),
            rng.uniform(0.4, 0.8),
            tries=6,
            clear=0.65 - 0.15 * tight,
        )
        is not None
    )


def add_extras(P, rng, kind, amount, area, width):
    """Add about ``amount * rate * area`` more pieces to a furnished room."""
    rate = _EXTRA_RATE.get(kind, 0.0)
    if amount <= 0 or rate <= 0:
        return
    n = int(rng.poisson(amount * rate * area))
    # The placer draws positions from its own generator: the extras' one
    # (the room's own generator goes on to the next room untouched).
    P.rng = rng
    tight = min(max(amount - 1.0, 0.0), 1.0)
    placed = misses = 0
    # Up to three times as many attempts as pieces: a full room stops early.
    while placed < n and misses < 2 * n + 2:
        if _extra_piece(P, rng, kind, width, tight):
            placed += 1
        else:
            misses += 1


def furnish(
    kind,
    box,
    keepouts,
    door_sides,
    rng,
    resolution,
    area,
    width,
    extra=0.0,
    extra_rng=None,
    table_legs=None,
):
    """Shapes (metres) of the furniture of one space.

    Parameters
    ----------
    kind : str
        Room kind (see ``_floorplan.ROOM_TYPES``).
    box : tuple
        Free rectangle ``(x0, y0, x1, y1)`` of the space in metres.
    keepouts : list of tuple
        Rectangles to keep free.
    door_sides : list of str
        Walls of the space that have a door, first door first.
    rng : numpy.random.Generator
    resolution : float
    area : float
        Area of the space in square metres.
    width : float
        Width of a corridor (the shorter side of ``box``).
    extra : float, default=0.0
        Amount of extra pieces on top of the room's own furniture (desks,
        cabinets, shelves, boxes along the walls, chairs): about ``extra``
        times a per-kind rate per square metre. 0 adds none.
    extra_rng : numpy.random.Generator, default=None
        Draws the extra pieces (so that the room's own furniture stays the
        same whatever ``extra``); required when ``extra > 0``.
    table_legs : float or None, default=None
        Chance that a meeting room's table is drawn as a laser below the
        table top sees it, by its legs, rather than as a solid block. None:
        each layout's own (0.4 for one table, 0.2 for seminar rows).

    Returns
    -------
    shapes : list of tuple
        The room's own pieces first, then the extra ones.
    n_own : int
        Number of the room's own pieces (the first ``n_own`` of ``shapes``).
    """
    P = Placer(box, keepouts, rng)
    first_door = door_sides[0] if door_sides else None
    if kind in ("office", "double_office"):
        _office(P, rng, kind == "double_office" or area > 22)
    elif kind == "meeting":
        _meeting(P, rng, area, table_legs)
    elif kind in ("lab", "open_lab"):
        _lab(P, rng, area, kind == "open_lab")
    elif kind == "kitchen":
        _kitchen(P, rng)
    elif kind == "bathroom":
        _bathroom(P, rng, door_sides)
    elif kind == "printer":
        _printer(P, rng)
    elif kind == "stairwell":
        _stairwell(P, rng, first_door, resolution)
    elif kind == "elevator":
        _elevator(P, rng, first_door)
    elif kind == "corridor":
        _corridor(P, rng, width)
    elif kind == "lounge":
        _lounge(P, rng)
    elif kind == "alcove":
        _alcove(P, rng)
    elif kind == "open_office":
        _open_office(P, rng, area)
    n_own = len(P.shapes)
    if extra > 0:
        add_extras(P, extra_rng, kind, extra, area, width)
    return P.shapes, n_own
