"""Floor plans of synthetic office buildings and their rasterisation.

Private helpers of :func:`sklearn_gvgplace.datasets.make_office_building`.

A plan is a set of axis-aligned rectangles (*spaces*: corridors, rooms, shafts)
in integer cell units that tile the building's footprint. Walls are what is
left between the spaces once each space is carved inset from its boundary, so
two neighbouring spaces share a wall of the sum of their insets; doors are
gaps carved across a shared boundary; furniture (see ``_furniture``) is drawn
inside. Corridors may overlap one another (junctions) and alcoves and lounges
overlap the corridor they open onto, so no wall separates them.

Cell units: ``i`` counts cells along x from the building's left edge, ``j``
along y from its bottom edge. A rectangle ``(i0, j0, i1, j1)`` holds the cells
``i0 <= i < i1``, ``j0 <= j < j1``.
"""

from dataclasses import dataclass, field, replace

import numpy as np
from scipy import ndimage

#: Classes of the paper.
ROOM, GROUP, CORRIDOR = 1, 2, 3


@dataclass(frozen=True)
class RoomType:
    """What a kind of space is: class, size ranges and door."""

    label: int
    area: tuple  # m^2, the range the width along the corridor is drawn from
    width: tuple  # m along the door side, clipped to this range
    door: tuple | None  # door width range in m; None: open to the corridor


ROOM_TYPES = {
    "office": RoomType(ROOM, (9.0, 20.0), (2.4, 6.0), (0.8, 1.0)),
    "double_office": RoomType(ROOM, (20.0, 30.0), (3.4, 7.5), (0.8, 1.1)),
    "kitchen": RoomType(ROOM, (8.0, 20.0), (2.4, 6.0), (0.8, 1.1)),
    "bathroom": RoomType(ROOM, (10.0, 25.0), (3.0, 7.0), (0.8, 1.0)),
    "printer": RoomType(ROOM, (5.0, 12.0), (2.0, 4.0), (0.8, 1.2)),
    "stairwell": RoomType(ROOM, (12.0, 28.0), (2.8, 5.5), (0.9, 1.2)),
    "elevator": RoomType(ROOM, (10.0, 22.0), (3.0, 6.5), (1.0, 1.2)),
    "meeting": RoomType(GROUP, (16.0, 100.0), (3.0, 14.0), (0.9, 1.2)),
    # Labs have double doors, open labs a wide opening instead of a door.
    "lab": RoomType(GROUP, (50.0, 200.0), (6.0, 22.0), (1.6, 2.2)),
    "open_lab": RoomType(GROUP, (60.0, 200.0), (7.0, 22.0), (2.5, 5.0)),
    # Open-plan office space (desk clusters for many people): wide openings.
    "open_office": RoomType(GROUP, (80.0, 400.0), (8.0, 40.0), (3.0, 8.0)),
    "lounge": RoomType(CORRIDOR, (12.0, 45.0), (3.0, 8.0), None),
    "alcove": RoomType(CORRIDOR, (0.0, 0.0), (2.0, 3.4), None),
    "corridor": RoomType(CORRIDOR, (0.0, 0.0), (1.5, 3.0), None),
    # A riser or duct: stays solid.
    "shaft": RoomType(0, (0.0, 0.0), (0.0, 0.0), None),
}

#: Room mixes of the blocks (relative weights).
MIX_OFFICES = {
    "office": 10.0,
    "double_office": 4.0,
    "meeting": 2.2,
    "lab": 0.5,
    "kitchen": 1.0,
    "bathroom": 1.0,
    "printer": 1.0,
    "stairwell": 0.6,
    "elevator": 0.4,
    "alcove": 0.9,
    "lounge": 0.5,
}
MIX_SERVICE = {
    "bathroom": 3.0,
    "stairwell": 2.0,
    "elevator": 2.0,
    "kitchen": 2.0,
    "printer": 2.0,
    "meeting": 3.0,
    "office": 1.5,
    "double_office": 1.0,
}
MIX_LABS = {
    "lab": 5.0,
    "open_lab": 2.0,
    "meeting": 2.0,
    "double_office": 1.0,
    "lounge": 0.8,
}
MIX_OPEN = {
    "meeting": 3.0,
    "office": 3.0,
    "double_office": 1.5,
    "kitchen": 1.0,
    "printer": 1.0,
}
MIX_BACK = {"office": 3.0, "double_office": 1.0, "printer": 1.0, "kitchen": 1.0}
MIX_END = {"lab": 2.0, "meeting": 2.0, "double_office": 0.4}

#: Areas (m^2) of real rooms for ``room_sizes="real"``: the median and the
#: standard deviation of the log-normal each kind's area is drawn from, before
#: it is clipped to the kind's range in ``ROOM_TYPES`` (single offices mostly
#: 10-16 m^2, double offices 21-27, meeting rooms 20-60 with a tail to 100,
#: labs 60-130 with a tail to 200).
#: (Rows alike in shape on purpose: this is a data table, one kind a row.)
REAL_AREAS = {
    "office": (12.5, 0.22),
    "double_office": (24.0, 0.12),
    "kitchen": (12.0, 0.3),
    "bathroom": (15.0, 0.3),
    "printer": (8.0, 0.3),
    "stairwell": (18.0, 0.2),
    "elevator": (14.0, 0.25),
    "meeting": (32.0, 0.45),
    "lab": (85.0, 0.35),
    "open_lab": (110.0, 0.35),
    "open_office": (160.0, 0.4),
    "lounge": (22.0, 0.35),
}

SIDES = ("W", "S", "E", "N")
_OPPOSITE = {"W": "E", "E": "W", "S": "N", "N": "S"}


@dataclass
class Space:
    """One rectangle of the plan."""

    kind: str
    rect: tuple  # (i0, j0, i1, j1) cells
    door_side: str = ""  # sides the block prefers doors on
    insets: dict = field(default_factory=dict)  # side -> cells
    exterior: dict = field(default_factory=dict)  # side -> touches the outside

    @property
    def label(self):
        return ROOM_TYPES[self.kind].label

    @property
    def is_corridor(self):
        return self.label == CORRIDOR

    @property
    def solid(self):
        return self.kind == "shaft"

    def interior(self):
        """The carved rectangle (cells)."""
        i0, j0, i1, j1 = self.rect
        k = self.insets
        return (i0 + k["W"], j0 + k["S"], i1 - k["E"], j1 - k["N"])

    def area(self, res):
        i0, j0, i1, j1 = self.rect
        return (i1 - i0) * (j1 - j0) * res * res


@dataclass
class Door:
    """A gap in the wall on the boundary between two spaces."""

    a: int  # the space whose side it is on
    b: int
    side: str  # side of space ``a``
    fixed: int  # boundary coordinate (cells): x for W/E, y for S/N
    lo: int  # extent along the boundary (cells)
    hi: int
    depth: int  # half-extent across the boundary (cells)

    def rect(self):
        d = self.depth
        if self.side in ("W", "E"):
            return (self.fixed - d, self.lo, self.fixed + d, self.hi)
        return (self.lo, self.fixed - d, self.hi, self.fixed + d)

    def side_of(self, k):
        """The wall of space ``k`` the door is in."""
        return self.side if k == self.a else _OPPOSITE[self.side]


@dataclass
class FloorPlan:
    """A building: footprint, spaces, doors and furniture, in cell units."""

    resolution: float
    size: tuple  # (n_i, n_j) cells of the footprint's bounding box
    footprint: list  # rectangles (cells) whose union is the building
    spaces: list = field(default_factory=list)
    doors: list = field(default_factory=list)
    furniture: list = field(default_factory=list)  # shapes in metres
    style: str = ""
    exterior_wall: int = 5  # cells
    room_sizes: str = "uniform"  # "uniform" (log-uniform) or "real"
    corridor_width: float = 1.0  # factor on the styles' corridor widths

    def snap(self, v):
        """Metres to whole cells."""
        return int(round(v / self.resolution))

    def rect(self, x0, y0, x1, y1):
        """Rectangle in metres to cells."""
        return (self.snap(x0), self.snap(y0), self.snap(x1), self.snap(y1))

    def add(self, kind, rect, door_side=""):
        self.spaces.append(Space(kind, tuple(int(v) for v in rect), door_side))
        return len(self.spaces) - 1

    def footprint_mask(self):
        """Boolean (n_j, n_i) mask of the building, row 0 = bottom (j = 0)."""
        ni, nj = self.size
        mask = np.zeros((nj, ni), dtype=bool)
        for i0, j0, i1, j1 in self.footprint:
            mask[j0:j1, i0:i1] = True
        return mask


# --------------------------------------------------------------------- filling
def _room_width(kind, depth_m, rng, sizes="uniform"):
    """Width along the door side (m) of a room of ``kind`` in a strip this deep.

    ``sizes="uniform"`` draws the area log-uniformly from the kind's range;
    ``"real"`` from the log-normal of ``REAL_AREAS``, clipped to the range.
    """
    rt = ROOM_TYPES[kind]
    if kind == "shaft":
        return 0.0
    if kind == "alcove":
        return rng.uniform(*rt.width)
    if sizes == "real" and kind in REAL_AREAS:
        median, sigma = REAL_AREAS[kind]
        area = float(np.clip(median * np.exp(sigma * rng.standard_normal()), *rt.area))
    else:
        # Log-uniform: small rooms of each kind are more common than large
        # ones, which lets the sizes of classes 1 and 2 overlap.
        area = float(np.exp(rng.uniform(*np.log(rt.area))))
    return float(np.clip(area / depth_m, *rt.width))


def _pick(mix, rng, allowed=None):
    kinds = [k for k in mix if allowed is None or k in allowed]
    p = np.array([mix[k] for k in kinds], dtype=float)
    return kinds[rng.choice(len(kinds), p=p / p.sum())]


def _contained(rect, rects):
    i0, j0, i1, j1 = rect
    return any(
        a0 <= i0 and b0 <= j0 and i1 <= a1 and j1 <= b1 for a0, b0, a1, b1 in rects
    )


def fill_strip(
    plan, rect, door_side, mix, rng, *, min_first=0.0, min_last=0.0, single=False
):
    """Partition a block into rooms side by side along its ``door_side``.

    The rooms span the block's whole depth (away from the door side) and are
    cut along the door side with widths drawn from each kind's area range.
    ``min_first`` and ``min_last`` (m) make the first and the last room at
    least that wide (corner rooms that must still reach the corridor).
    Alcoves (a shallow corridor recess with a small room or a shaft behind)
    and lounges open onto the corridor; they are only placed where a corridor
    lies right across the door side. Small rooms in a strip deeper than 8 m
    come as suites: a room at the corridor and one behind it.
    """
    res = plan.resolution
    i0, j0, i1, j1 = rect
    along_x = door_side in ("N", "S")
    a0, a1 = (i0, i1) if along_x else (j0, j1)
    depth = (j1 - j0) if along_x else (i1 - i0)
    depth_m = depth * res
    if a1 - a0 <= 0 or depth <= 0:
        return
    corridors = [s.rect for s in plan.spaces if s.kind == "corridor"]
    ext = plan.snap(0.3)  # how far open spaces reach into their corridor
    min_w = plan.snap(2.0)
    last_w = max(min_w, plan.snap(min_last))
    pos = a0
    first = True
    while pos < a1:
        remaining = a1 - pos
        if single:
            kind, w = _pick(mix, rng), remaining
        else:
            # Only kinds that fit in what is left of the strip.
            fits = [k for k in mix if plan.snap(ROOM_TYPES[k].width[0]) <= remaining]
            if fits:
                kind = _pick(mix, rng, fits)
            else:
                kind = "printer" if remaining >= min_w else "shaft"
            if kind in ("alcove", "lounge") and depth_m < 2.5:
                kind = "office"
            if fits:
                w = plan.snap(_room_width(kind, depth_m, rng, plan.room_sizes))
            else:
                w = remaining
            if first and min_first > 0:
                w = max(w, plan.snap(min_first))
            if remaining - w < last_w:
                w = remaining
        lo, hi = pos, pos + w
        pos = hi
        first = False

        def sub(d0, d1, lo=lo, hi=hi):
            """Rectangle [lo, hi) along, [d0, d1) cells deep from the door side."""
            if along_x:
                if door_side == "S":
                    return (lo, j0 + d0, hi, j0 + d1)
                return (lo, j1 - d1, hi, j1 - d0)
            if door_side == "W":
                return (i0 + d0, lo, i0 + d1, hi)
            return (i1 - d1, lo, i1 - d0, hi)

        if kind in ("alcove", "lounge"):
            deep = depth if kind == "lounge" else plan.snap(rng.uniform(0.6, 1.5))
            open_rect = sub(-ext, deep)
            reach = sub(-ext, 0)
            if not _contained(reach, corridors) or hi - lo > plan.snap(8.5):
                kind = "office" if hi - lo <= plan.snap(6.0) else "meeting"
            else:
                plan.add(kind, open_rect, door_side)
                if deep < depth:
                    back = sub(deep, depth)
                    room_ok = (hi - lo) * res >= 2.0 and (depth - deep) * res >= 2.4
                    plan.add("printer" if room_ok else "shaft", back, door_side)
                continue
        if plan.room_sizes == "real" and kind == "office":
            # A single office that came out too big is a double office.
            if (hi - lo) * res * depth_m > 24.0:
                kind = "double_office"
        small = ROOM_TYPES[kind].label == ROOM and kind not in ("stairwell", "elevator")
        suite_depth = 8.0 if plan.room_sizes != "real" else 7.0
        if small and depth_m > suite_depth and rng.random() < 0.8:
            # A deep strip holds a suite: a room at the corridor and one behind
            # it, reached through the first.
            front = plan.snap(rng.uniform(3.5, min(5.5, depth_m - 3.0)))
            plan.add(kind, sub(0, front), door_side)
            back = _pick(MIX_BACK, rng)
            if plan.room_sizes == "real" and back == "office":
                if (hi - lo) * (depth - front) * res * res > 24.0:
                    back = "double_office"
            plan.add(back, sub(front, depth), door_side)
            continue
        plan.add(kind, sub(0, depth), door_side)


#: Rooms of a modular strip: kind -> (weight, fewest modules, most modules).
MODULE_MIX = {
    "office": (10.0, 1, 1),
    "double_office": (4.0, 2, 2),
    "meeting": (1.6, 2, 5),
    "lab": (0.5, 4, 8),
    "kitchen": (0.8, 1, 2),
    "bathroom": (0.8, 1, 2),
    "printer": (0.6, 1, 1),
    "stairwell": (0.4, 2, 2),
    "elevator": (0.3, 2, 2),
}


def fill_modules(plan, rect, door_side, rng, module, mix=None):
    """Partition a block into rooms of whole structural modules.

    Buildings with a double-loaded corridor are planned on a grid: every room
    is one or more modules (a window axis, ``module`` metres) wide along its
    ``door_side``. Each room spans the block's depth; its kind and number of
    modules come from ``mix`` (``MODULE_MIX`` by default). The last room takes
    whatever is left over.
    """
    mix = MODULE_MIX if mix is None else mix
    i0, j0, i1, j1 = rect
    along_x = door_side in ("N", "S")
    a0, a1 = (i0, i1) if along_x else (j0, j1)
    if a1 - a0 <= 0 or (j1 - j0 if along_x else i1 - i0) <= 0:
        return
    kinds = list(mix)
    p = np.array([mix[k][0] for k in kinds], dtype=float)
    p /= p.sum()
    step = max(1, plan.snap(module))
    depth_m = (j1 - j0 if along_x else i1 - i0) * plan.resolution
    pos = a0
    while pos < a1:
        kind = kinds[rng.choice(len(kinds), p=p)]
        _, lo_n, hi_n = mix[kind]
        w = min(step * int(rng.integers(lo_n, hi_n + 1)), a1 - pos)
        rest = a1 - (pos + w)
        if 0 < rest < step:
            if rest * plan.resolution >= 2.0:
                # A narrow room (a copier or storage room) closes the strip.
                w_last = rest
            else:
                w, w_last = w + rest, 0
        else:
            w_last = 0
        # Rooms stretched past their kind's size are the next kind up.
        area = w * plan.resolution * depth_m
        if kind == "office" and area > 24.0:
            kind = "double_office"
        if kind == "double_office" and area > 36.0:
            kind = "meeting"
        if along_x:
            r = (pos, j0, pos + w, j1)
        else:
            r = (i0, pos, i1, pos + w)
        plan.add(kind, r, door_side)
        pos += w
        if w_last:
            if along_x:
                r = (pos, j0, pos + w_last, j1)
            else:
                r = (i0, pos, i1, pos + w_last)
            plan.add("printer", r, door_side)
            pos += w_last


def ensure_classes(plan, rng):
    """Make sure the plan has rooms of classes 1 and 2 (corridors it always has).

    A plan without group space turns its largest room into a meeting room; one
    without a class-1 room turns its smallest room into an office.
    """
    res = plan.resolution
    rooms = [
        k for k, s in enumerate(plan.spaces) if s.label in (ROOM, GROUP) and not s.solid
    ]
    labels = {plan.spaces[k].label for k in rooms}
    areas = {k: plan.spaces[k].area(res) for k in rooms}
    if GROUP not in labels and rooms:
        big = max(rooms, key=areas.get)
        plan.spaces[big].kind = "meeting" if areas[big] <= 100 else "lab"
    if ROOM not in labels and rooms:
        small = min(rooms, key=areas.get)
        plan.spaces[small].kind = "office" if areas[small] <= 20 else "double_office"


#: Rooms a dead-end corridor may be cut from (not stairs, lifts, shafts or the
#: open spaces that already belong to their corridor).
_CUTTABLE = (
    "office",
    "double_office",
    "kitchen",
    "bathroom",
    "printer",
    "meeting",
    "lab",
)


def add_dead_ends(plan, rng, expected):
    """Cut narrow dead-end corridors into the room strips of a plan.

    Real floors have short corridors that end in a wall or a small room: a
    stub off the main corridor, 1-2 m wide, a few metres long, with few
    doors or none. The styles draw few of them, so a classifier trained on
    them reads such stubs as narrow rooms. The number of stubs is drawn from
    a Poisson law of mean ``expected``; each takes the side, 1.2-2.0 m wide,
    of a room that faces a corridor and runs the room's whole depth (a small
    room closes its end one time in three where the room is deep enough).
    The room keeps the rest (at least 2.4 m) and, one time in two, its door
    moves onto the stub.
    """
    res = plan.resolution
    corridors = [s for s in plan.spaces if s.kind == "corridor"]
    candidates = []
    for k, room in enumerate(plan.spaces):
        if room.kind not in _CUTTABLE:
            continue
        for corridor in corridors:
            for side, _, lo, hi in _contacts(room.rect, corridor.rect):
                if side in room.door_side:
                    candidates.append((k, side, lo, hi, corridor.rect))
    n = min(int(rng.poisson(expected)), len(candidates))
    cut = set()
    for idx in rng.permutation(len(candidates)):
        if len(cut) == n:
            break
        k, side, lo, hi, corridor = candidates[idx]
        if k in cut:
            continue
        i0, j0, i1, j1 = plan.spaces[k].rect
        along_x = side in ("N", "S")
        a0, a1 = (i0, i1) if along_x else (j0, j1)
        depth = ((j1 - j0) if along_x else (i1 - i0)) * res
        width = plan.snap(rng.uniform(1.2, 2.0))
        if depth < 3.5 or (a1 - a0 - width) * res < 2.4:
            continue
        # At one end of the room, where the corridor runs past it.
        low_end = rng.random() < 0.5
        s0 = a0 if low_end else a1 - width
        if s0 < lo or s0 + width > hi:
            low_end = not low_end
            s0 = a0 if low_end else a1 - width
            if s0 < lo or s0 + width > hi:
                continue
        closed = depth >= 6.0 and rng.random() < 1 / 3
        end = plan.snap(rng.uniform(2.5, min(4.0, depth - 3.0))) if closed else 0
        # Across the room, from the corridor's far side (corridors overlap
        # without a wall) to the back of the strip, less the end room.
        c0, c1 = (corridor[1], corridor[3]) if along_x else (corridor[0], corridor[2])
        r0, r1 = (j0, j1) if along_x else (i0, i1)
        if side in ("S", "W"):  # the corridor lies below the room
            d0, d1, back = c0, r1 - end, (r1 - end, r1)
        else:
            d0, d1, back = r0 + end, c1, (r0, r0 + end)

        def rect(b0, b1, d0, d1, along_x=along_x):
            """Cells [b0, b1) along the corridor, [d0, d1) across it."""
            return (b0, d0, b1, d1) if along_x else (d0, b0, d1, b1)

        plan.add("corridor", rect(s0, s0 + width, d0, d1))
        if end:
            plan.add("printer", rect(s0, s0 + width, *back), side)
        room = plan.spaces[k]
        rest = (a0 + width, a1) if low_end else (a0, a1 - width)
        room.rect = rect(*rest, r0, r1)
        if rng.random() < 0.5:
            room.door_side = (
                ("W" if low_end else "E") if along_x else ("S" if low_end else "N")
            )
        cut.add(k)


#: Rooms two of which, side by side, may become one large room of class 1.
_MERGEABLE = ("office", "double_office", "printer", "kitchen")


def merge_large_rooms(plan, rng, expected, area=(25.0, 50.0)):
    """Join pairs of neighbouring small rooms into large rooms of class 1.

    The styles' rooms of class 1 stay under 30 m^2, their spaces for groups
    start at 16: size alone then tells the classes apart, which real
    buildings do not allow (Freiburg's large office and printer areas are
    the size of Saarbruecken's meeting room). A Poisson(``expected``)
    number of pairs of offices, printer rooms or kitchens that share a
    whole wall, in one strip, lose that wall; the room keeps its door side
    and becomes a double office (a printer room if either was one) when
    the two together cover ``area`` square metres.
    """
    res = plan.resolution
    candidates = []
    for k, a in enumerate(plan.spaces):
        if a.kind not in _MERGEABLE:
            continue
        for m in range(k + 1, len(plan.spaces)):
            b = plan.spaces[m]
            if b.kind not in _MERGEABLE or b.door_side != a.door_side:
                continue
            if not area[0] <= a.area(res) + b.area(res) <= area[1]:
                continue
            for side, _, lo, hi in _contacts(a.rect, b.rect):
                span = (
                    (a.rect[1], a.rect[3])
                    if side in ("W", "E")
                    else (a.rect[0], a.rect[2])
                )
                other = (
                    (b.rect[1], b.rect[3])
                    if side in ("W", "E")
                    else (b.rect[0], b.rect[2])
                )
                if (lo, hi) == span == other:
                    candidates.append((k, m))
    n = min(int(rng.poisson(expected)), len(candidates))
    used, removed = set(), []
    for idx in rng.permutation(len(candidates)):
        if len(removed) == n:
            break
        k, m = candidates[idx]
        if k in used or m in used:
            continue
        a, b = plan.spaces[k], plan.spaces[m]
        a.rect = (
            min(a.rect[0], b.rect[0]),
            min(a.rect[1], b.rect[1]),
            max(a.rect[2], b.rect[2]),
            max(a.rect[3], b.rect[3]),
        )
        a.kind = "printer" if "printer" in (a.kind, b.kind) else "double_office"
        used.update((k, m))
        removed.append(m)
    for m in sorted(removed, reverse=True):
        del plan.spaces[m]
    return len(removed)


# ------------------------------------------------------------------ geometry
def _contacts(a, b):
    """Shared boundary segments of rectangles ``a`` and ``b``.

    Returns a list of ``(side_of_a, fixed, lo, hi)`` in cells.
    """
    ai0, aj0, ai1, aj1 = a
    bi0, bj0, bi1, bj1 = b
    out = []
    lo, hi = max(aj0, bj0), min(aj1, bj1)
    if hi > lo:
        if ai1 == bi0:
            out.append(("E", ai1, lo, hi))
        if ai0 == bi1:
            out.append(("W", ai0, lo, hi))
    lo, hi = max(ai0, bi0), min(ai1, bi1)
    if hi > lo:
        if aj1 == bj0:
            out.append(("N", aj1, lo, hi))
        if aj0 == bj1:
            out.append(("S", aj0, lo, hi))
    return out


def set_walls(plan, rng):
    """Draw the wall insets of every space side and mark exterior sides.

    Interior walls are 0.1-0.3 m thick (the sum of two insets of 0.05-0.15 m);
    stairwells and elevators have thicker (fire) walls. Exterior walls are
    drawn afterwards as a band along the footprint outline
    (``plan.exterior_wall`` cells).
    """
    fp = plan.footprint_mask()
    nj, ni = fp.shape
    base = max(1, plan.snap(rng.uniform(0.05, 0.1)))
    cap = max(1, plan.snap(0.15))  # so no interior wall is thicker than 0.3 m
    for s in plan.spaces:
        i0, j0, i1, j1 = s.rect
        # The cells just outside each side, clipped to the map.
        outside = {
            "W": (slice(max(j0, 0), max(j1, 0)), i0 - 1),
            "E": (slice(max(j0, 0), max(j1, 0)), i1),
            "S": (j0 - 1, slice(max(i0, 0), max(i1, 0))),
            "N": (j1, slice(max(i0, 0), max(i1, 0))),
        }
        for side, (rr, cc) in outside.items():
            if side in ("W", "E"):
                ext = cc < 0 or cc >= ni or not fp[rr, cc].all()
            else:
                ext = rr < 0 or rr >= nj or not fp[rr, cc].all()
            s.exterior[side] = bool(ext)
            k = base + (1 if rng.random() < 0.25 else 0)
            if s.kind in ("stairwell", "elevator"):
                k += 1
            s.insets[side] = min(k, cap)
        if s.kind == "shaft":
            s.insets = dict.fromkeys(SIDES, 0)


def _door_interval(plan, sa, sb, side, fixed, lo, hi, width, min_width, rng):
    """Place a door on a shared boundary: its ``(start, stop)`` in cells, or None.

    The door is ``width`` cells wide, or narrower down to ``min_width`` where
    the boundary is short. It keeps clear of the walls that meet the boundary
    at its ends (their insets plus two cells, or the exterior wall) and of the
    other doors on the same wall line (by 0.5 m).
    """
    margins = []
    for end in (lo, hi):
        m = 2
        for s in (sa, sb):
            i0, j0, i1, j1 = s.rect
            a0, a1 = (j0, j1) if side in ("W", "E") else (i0, i1)
            # Which side of s ends at this point of the boundary?
            if end == a0:
                perp = "S" if side in ("W", "E") else "W"
            elif end == a1:
                perp = "N" if side in ("W", "E") else "E"
            else:
                continue
            k = plan.exterior_wall if s.exterior.get(perp) else s.insets.get(perp, 2)
            m = max(m, k + 2)
        margins.append(m)
    room = hi - lo - margins[0] - margins[1]
    width = min(width, room)
    if width < min_width:
        return None
    vertical = side in ("W", "E")
    gap = plan.snap(0.5)
    taken = [
        (d.lo - gap, d.hi + gap)
        for d in plan.doors
        if d.fixed == fixed and (d.side in ("W", "E")) == vertical
    ]
    for _ in range(8):
        start = lo + margins[0] + int(rng.integers(0, room - width + 1))
        if not any(start < t1 and t0 < start + width for t0, t1 in taken):
            return start, start + width
    return None


def place_doors(plan, rng):
    """Connect every room to the corridor network, through doors.

    Rooms next to a corridor get a door to it (labs double doors, open labs a
    wide opening, large rooms sometimes a second door); rooms without a usable
    corridor contact get a door to a neighbouring room already connected (a
    suite); offices sometimes get a connecting door to the next office. A room
    that cannot be reached at all becomes a shaft (solid).
    """
    spaces = plan.spaces
    n = len(spaces)
    contacts = {k: [] for k in range(n)}
    for a in range(n):
        for b in range(a + 1, n):
            for side, fixed, lo, hi in _contacts(spaces[a].rect, spaces[b].rect):
                contacts[a].append((b, side, fixed, lo, hi))
                contacts[b].append((a, _OPPOSITE[side], fixed, lo, hi))
    connected = np.array([s.is_corridor for s in spaces])
    rooms = [k for k, s in enumerate(spaces) if not s.is_corridor and not s.solid]

    def try_door(a, cands, kind, min_w=0.8):
        """Door from room a through one of ``cands`` (weighted by length)."""
        if not cands:
            return False
        lengths = np.array([c[4] - c[3] for c in cands], dtype=float)
        order = rng.choice(
            len(cands), size=len(cands), replace=False, p=lengths / lengths.sum()
        )
        for idx in order:
            b, side, fixed, lo, hi = cands[idx]
            width = plan.snap(rng.uniform(*ROOM_TYPES[kind].door))
            span = _door_interval(
                plan,
                spaces[a],
                spaces[b],
                side,
                fixed,
                lo,
                hi,
                width,
                plan.snap(min_w),
                rng,
            )
            if span is not None:
                # Deep enough to cut through both insets of the wall.
                depth = max(spaces[a].insets[side], spaces[b].insets[_OPPOSITE[side]])
                door = Door(a, b, side, fixed, span[0], span[1], depth + 1)
                plan.doors.append(door)
                return True
        return False

    def preferred(a, cands):
        pref = [c for c in cands if c[1] in spaces[a].door_side]
        return pref or cands

    for a in rooms:
        kind = spaces[a].kind
        cands = [c for c in contacts[a] if spaces[c[0]].is_corridor]
        if try_door(a, preferred(a, cands), kind):
            connected[a] = True
            area = spaces[a].area(plan.resolution)
            second = (kind == "lab" and rng.random() < 0.6) or (
                kind in ("meeting", "open_lab") and area > 45 and rng.random() < 0.4
            )
            if second:
                try_door(a, cands, kind)
            if kind == "open_office":
                # Open-plan space: mostly open towards its corridors.
                for _ in range(int(rng.integers(1, 4))):
                    try_door(a, cands, kind, min_w=1.2)
    # Rooms without a corridor door: through a connected neighbour.
    changed = True
    while changed:
        changed = False
        for a in rooms:
            if connected[a]:
                continue
            cands = [
                c for c in contacts[a] if connected[c[0]] and not spaces[c[0]].solid
            ]
            if try_door(a, cands, "office"):
                connected[a] = True
                changed = True
    for a in rooms:
        if not connected[a]:
            spaces[a].kind = "shaft"
            spaces[a].insets = dict.fromkeys(SIDES, 0)
    # Connecting doors between neighbouring offices.
    for a in rooms:
        if spaces[a].kind in ("office", "double_office") and rng.random() < 0.12:
            cands = [
                c
                for c in contacts[a]
                if spaces[c[0]].kind in ("office", "double_office")
            ]
            try_door(a, cands, "office")


# -------------------------------------------------------------- rasterising
@dataclass
class Raster:
    """A rasterised plan, in ROS map image layout (row 0 = top)."""

    free: np.ndarray  # bool (H, W)
    known: np.ndarray  # bool (H, W): inside the building
    labels: np.ndarray  # int (H, W)
    rooms: np.ndarray  # int (H, W): index of the space, -1 none
    door_zone: np.ndarray  # bool (H, W): door gaps, kept clear of noise
    margin: int  # cells of unknown around the footprint
    specks: np.ndarray | None = None  # bool (H, W): speck cells of the noise
    # bool (H, W): where a node is labelled "doorway" (rasterise's
    # doorway_depth); None: the wall gaps of door_zone
    doorway: np.ndarray | None = None


def _slices(rect, shape, margin):
    """Array slices (rows, cols) of a rectangle in cells."""
    h = shape[0]
    i0, j0, i1, j1 = rect
    rows = slice(max(h - (margin + j1), 0), max(h - (margin + j0), 0))
    cols = slice(max(margin + i0, 0), max(margin + i1, 0))
    return rows, cols


def rasterise(plan, margin, doorway_depth=None):
    """Carve spaces and doors and draw the exterior wall (no furniture yet).

    ``doorway_depth`` (metres across the wall) gives the raster a ``doorway``
    zone around each door gap, at least as deep as the gap; None leaves it
    None (the gaps alone are doorways).
    """
    ni, nj = plan.size
    shape = (nj + 2 * margin, ni + 2 * margin)
    free = np.zeros(shape, dtype=bool)
    labels = np.zeros(shape, dtype=np.int8)
    rooms = np.full(shape, -1, dtype=np.int32)
    # Rooms first, corridors last, so overlapping corridors win.
    order = sorted(range(len(plan.spaces)), key=lambda k: plan.spaces[k].is_corridor)
    for k in order:
        s = plan.spaces[k]
        if s.solid:
            continue
        rr, cc = _slices(s.interior(), shape, margin)
        free[rr, cc] = True
        labels[rr, cc] = s.label
        rooms[rr, cc] = k
    door_zone = np.zeros(shape, dtype=bool)
    doorway = None if doorway_depth is None else np.zeros(shape, dtype=bool)
    if doorway is not None:
        half_depth = int(round(doorway_depth / (2.0 * plan.resolution)))
    for d in plan.doors:
        rr, cc = _slices(d.rect(), shape, margin)
        free[rr, cc] = True
        door_zone[rr, cc] = True
        if doorway is not None:
            wide = replace(d, depth=max(d.depth, half_depth))
            rr, cc = _slices(wide.rect(), shape, margin)
            doorway[rr, cc] = True
    known = np.zeros(shape, dtype=bool)
    for r in plan.footprint:
        rr, cc = _slices(r, shape, margin)
        known[rr, cc] = True
    # The exterior wall: a band along the outline of the footprint.
    k = plan.exterior_wall
    # A square erosion, done as two separable passes.
    inner = ndimage.binary_erosion(known, structure=np.ones((1, 2 * k + 1)))
    inner = ndimage.binary_erosion(inner, structure=np.ones((2 * k + 1, 1)))
    free &= inner
    labels[~free] = 0
    rooms[~free] = -1
    if doorway is not None:
        doorway &= free
    return Raster(free, known, labels, rooms, door_zone, margin, doorway=doorway)


def draw_shapes(raster, shapes, resolution):
    """Draw furniture shapes (in metres, building frame) as obstacles."""
    from skimage.draw import disk

    h, w = raster.free.shape
    m = raster.margin
    blocked = np.zeros_like(raster.free)
    for shape in shapes:
        if shape[0] == "rect":
            x0, y0, x1, y1 = shape[1:]
            i0, i1 = round(x0 / resolution), round(x1 / resolution)
            j0, j1 = round(y0 / resolution), round(y1 / resolution)
            # Thin parts stay at least one cell.
            i1, j1 = max(i1, i0 + 1), max(j1, j0 + 1)
            rr, cc = _slices((i0, j0, i1, j1), (h, w), m)
            blocked[rr, cc] = True
        elif shape[0] == "disc":
            cx, cy, r = shape[1:]
            rr, cc = disk(
                (h - m - cy / resolution - 0.5, m + cx / resolution - 0.5),
                max(r / resolution, 0.8),
                shape=(h, w),
            )
            blocked[rr, cc] = True
    blocked &= raster.known & ~raster.door_zone
    raster.free &= ~blocked


def wall_noise(raster, rng, amount, resolution):
    """Jitter wall edges (small bumps along the walls) and sprinkle specks.

    Bumps are one or two cells deep and about 0.2-0.6 m long; specks are single
    cells or pairs of cells in free space (SLAM noise; small enough for the GVG
    extraction to drop them, so only the laser sees them). Door gaps are left
    as they are. ``amount`` scales both (0 disables). The specks are kept in
    ``raster.specks``.
    """
    raster.specks = np.zeros_like(raster.free)
    if amount <= 0:
        return
    free = raster.free
    h, w = free.shape
    cross = ndimage.generate_binary_structure(2, 1)
    wall_near = ndimage.binary_dilation(~free, structure=cross) & free
    wall_near2 = ndimage.binary_dilation(~free, structure=cross, iterations=2) & free
    block = max(2, int(round(0.4 / resolution)))

    def patches(p):
        lo = rng.random((h // block + 2, w // block + 2)) < p
        big = np.repeat(np.repeat(lo, block, axis=0), block, axis=1)
        di, dj = rng.integers(0, block, size=2)
        return big[di : di + h, dj : dj + w]

    bumps = (wall_near & patches(0.12 * amount)) | (wall_near2 & patches(0.03 * amount))
    specks = free & (rng.random((h, w)) < 1.5e-4 * amount)
    specks |= np.roll(specks & (rng.random((h, w)) < 0.2), 1, axis=1)
    keep = raster.known & ~raster.door_zone
    raster.specks = specks & free & keep & ~bumps
    raster.free &= ~((bumps | specks) & keep)


def finish(raster):
    """Occupancy data, label and room rasters; free pockets cut off become unknown.

    Free cells not 4-connected to the largest free region (behind furniture,
    inside a closed stall) cannot be seen by a robot in the building, so they
    become unknown (-1), as in a SLAM map, and lose their label.
    """
    free = raster.free
    comp, n = ndimage.label(free, structure=ndimage.generate_binary_structure(2, 1))
    if n > 1:
        sizes = np.bincount(comp.ravel())
        sizes[0] = 0
        main = comp == np.argmax(sizes)
    else:
        main = free
    data = np.where(raster.known, 100, -1).astype(np.int8)
    data[main] = 0
    data[free & ~main] = -1
    labels = np.where(main, raster.labels, 0)
    rooms = np.where(main, raster.rooms, -1)
    return data, labels, rooms
