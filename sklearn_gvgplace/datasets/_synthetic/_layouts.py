"""Building layouts ("styles") of the synthetic office buildings.

Private helpers of :func:`sklearn_gvgplace.datasets.make_office_building`. Each
style draws a footprint, a corridor network and the blocks between them, and
fills the blocks with rooms (``_floorplan.fill_strip``). Lengths along the
corridors scale with ``scale``; depths of the room strips shrink less, so
that small buildings still have rooms of plausible sizes.
"""

from ._floorplan import (
    MIX_END,
    MIX_LABS,
    MIX_OFFICES,
    MIX_OPEN,
    MIX_SERVICE,
    FloorPlan,
    fill_modules,
    fill_strip,
)


def _dims(scale):
    """(length factor, depth factor) for a ``scale``."""
    return scale, min(1.0, max(0.6, scale))


def _corridor_width(plan, rng, low, high):
    """A corridor's width in metres: the style's range times the plan's
    ``corridor_width`` factor (drawn before the factor, so that a factor of
    1 leaves every other draw of the building as it was)."""
    return rng.uniform(low, high) * plan.corridor_width


def _end_block(plan, rect, door_side, rng):
    """A single large room closing a wing at the end of its corridor."""
    fill_strip(plan, rect, door_side, MIX_END, rng, single=True)


def _end_length(rng, low, high, s, p=0.5):
    """Length (m) of a wing's end room, with probability ``p``; else 0 (none)."""
    return rng.uniform(low, high) * max(s, 0.7) if rng.random() < p else 0.0


def _wing_ends(rng, L, s):
    """Lengths (m) of the end rooms of a wing; 0 = the corridor runs to the wall."""
    ends = [_end_length(rng, 4.5, 8.0, s, p=0.55) for _ in range(2)]
    if sum(ends) > 0.4 * L:
        ends = [e * 0.4 * L / sum(ends) for e in ends]
    return ends


def corridor_style(plan, rng, scale):
    """A straight corridor with rooms on both sides and dead-end branches."""
    s, d = _dims(scale)
    L = max(14.0, rng.uniform(30.0, 62.0) * s)
    cw = _corridor_width(plan, rng, 1.6, 2.8)
    dN, dS = rng.uniform(4.5, 7.5) * d, rng.uniform(4.5, 7.5) * d
    H = dS + cw + dN
    eL, eR = _wing_ends(rng, L, s)
    plan.footprint = [plan.rect(0, 0, L, H)]
    plan.size = (plan.snap(L), plan.snap(H))
    plan.add("corridor", plan.rect(eL, dS, L - eR, dS + cw))
    # Dead-end branches through one of the room strips.
    span = L - eR - eL
    n_branch = int(rng.integers(0, 3)) if span > 30 else int(rng.random() < 0.5)
    if span < 16.0:
        n_branch = 0
    cuts = {"N": [], "S": []}
    xs = sorted(rng.uniform(eL + 6.0, L - eR - 8.2, size=n_branch)) if n_branch else []
    last = -1e9
    for x in xs:
        if x - last < 7.0:
            continue
        last = x
        side = "N" if rng.random() < 0.5 else "S"
        bw = _corridor_width(plan, rng, 1.5, 2.2)
        depth = dN if side == "N" else dS
        short = rng.uniform(2.8, 4.5) if rng.random() < 0.5 and depth > 5.5 else 0.0
        if side == "N":
            plan.add("corridor", plan.rect(x, dS, x + bw, H - short))
            if short:
                plan.add("printer", plan.rect(x, H - short, x + bw, H), "S")
        else:
            plan.add("corridor", plan.rect(x, short, x + bw, dS + cw))
            if short:
                plan.add("printer", plan.rect(x, 0, x + bw, short), "N")
        cuts[side].append((x, x + bw))
    for side, (y0, y1) in (("N", (dS + cw, H)), ("S", (0.0, dS))):
        door = "S" if side == "N" else "N"
        x = eL
        for b0, b1 in cuts[side] + [(L - eR, None)]:
            fill_strip(plan, plan.rect(x, y0, b0, y1), door, MIX_OFFICES, rng)
            x = b1
    if eL:
        _end_block(plan, plan.rect(0, 0, eL, H), "E", rng)
    if eR:
        _end_block(plan, plan.rect(L - eR, 0, L, H), "W", rng)


def _ring_with_outer_rooms(plan, rng, W, H, dO, cw):
    """A corridor ring ``dO`` in from a W x H footprint, offices outside it.

    The outer rooms are strips along the bottom and top across the full
    width and along the sides between them. Returns the ring's outer edges
    ``(a0, a1, b0, b1)``.
    """
    a0, a1, b0, b1 = dO, W - dO, dO, H - dO
    plan.add("corridor", plan.rect(a0, b0, a1, b0 + cw))
    plan.add("corridor", plan.rect(a0, b1 - cw, a1, b1))
    plan.add("corridor", plan.rect(a0, b0, a0 + cw, b1))
    plan.add("corridor", plan.rect(a1 - cw, b0, a1, b1))
    corner = dict(min_first=dO + 2.0, min_last=dO + 2.0)
    fill_strip(plan, plan.rect(0, 0, W, dO), "N", MIX_OFFICES, rng, **corner)
    fill_strip(plan, plan.rect(0, H - dO, W, H), "S", MIX_OFFICES, rng, **corner)
    fill_strip(plan, plan.rect(0, dO, dO, H - dO), "E", MIX_OFFICES, rng)
    fill_strip(plan, plan.rect(W - dO, dO, W, H - dO), "W", MIX_OFFICES, rng)
    return a0, a1, b0, b1


def loop_style(plan, rng, scale):
    """A corridor loop around a core of service and meeting rooms (Intel-lab like)."""
    s, d = _dims(scale)
    L = max(18.0, rng.uniform(30.0, 50.0) * s)
    H = max(16.0, rng.uniform(21.0, 28.0) * d * (0.5 + 0.5 * s))
    cw = _corridor_width(plan, rng, 1.6, 2.6)
    # The footprint grows by the corridors' extra width, so that the rooms
    # around the ring and in its core keep the sizes they have at 1.
    extra = cw - cw / plan.corridor_width
    L, H = L + 2 * extra, H + 2 * extra
    dO = rng.uniform(4.5, 6.5) * d
    core_h = H - 2 * dO - 2 * cw
    if core_h < 5.0:
        dO = (H - 2 * cw - 5.0) / 2
        core_h = 5.0
    plan.footprint = [plan.rect(0, 0, L, H)]
    plan.size = (plan.snap(L), plan.snap(H))
    a0, a1, b0, b1 = _ring_with_outer_rooms(plan, rng, L, H, dO, cw)
    # The core, cut by a cross corridor when it is long.
    c0, c1 = a0 + cw, a1 - cw
    y0, y1 = b0 + cw, b1 - cw
    pieces = [(c0, c1)]
    if c1 - c0 > 20.0 and rng.random() < 0.7:
        xw = _corridor_width(plan, rng, 1.6, 2.4)
        xc = rng.uniform(c0 + 0.35 * (c1 - c0), c0 + 0.65 * (c1 - c0) - xw)
        plan.add("corridor", plan.rect(xc, b0, xc + xw, b1))
        pieces = [(c0, xc), (xc + xw, c1)]
    for p0, p1 in pieces:
        if core_h >= 10.0:
            ym = y0 + core_h * rng.uniform(0.4, 0.6)
            fill_strip(plan, plan.rect(p0, y0, p1, ym), "S", MIX_SERVICE, rng)
            fill_strip(plan, plan.rect(p0, ym, p1, y1), "N", MIX_SERVICE, rng)
        else:
            fill_strip(
                plan,
                plan.rect(p0, y0, p1, y1),
                "SN"[int(rng.integers(0, 2))],
                MIX_SERVICE,
                rng,
            )


def l_style(plan, rng, scale):
    """Two wings at a right angle; their corridors meet at the corner."""
    s, d = _dims(scale)
    # The same steps as t_style's wings, kept apart: each layout has its own ranges.
    cwA = _corridor_width(plan, rng, 1.6, 2.6)
    cwB = _corridor_width(plan, rng, 1.6, 2.6)
    dAS, dAN = rng.uniform(4.5, 7.5) * d, rng.uniform(4.5, 7.5) * d
    dBW, dBE = rng.uniform(4.5, 7.5) * d, rng.uniform(4.5, 7.5) * d
    WA = dAS + cwA + dAN
    WB = dBW + cwB + dBE
    LA = max(WB + 8.0, rng.uniform(28.0, 45.0) * s)
    LB = max(6.0, rng.uniform(12.0, 25.0) * s)
    eA = _end_length(rng, 4.5, 8.0, s)
    eB = _end_length(rng, 3.5, 6.0, s)
    top = WA + LB
    xW = LA - WB  # west edge of wing B
    xB0, xB1 = xW + dBW, xW + dBW + cwB
    plan.footprint = [plan.rect(0, 0, LA, WA), plan.rect(xW, 0, LA, top)]
    plan.size = (plan.snap(LA), plan.snap(top))
    plan.add("corridor", plan.rect(eA, dAS, xB1, dAS + cwA))
    plan.add("corridor", plan.rect(xB0, dAS, xB1, top - eB))
    fill_strip(plan, plan.rect(eA, 0, xB1, dAS), "N", MIX_OFFICES, rng)
    fill_strip(plan, plan.rect(eA, dAS + cwA, xW, WA), "S", MIX_OFFICES, rng)
    fill_strip(plan, plan.rect(xW, dAS + cwA, xB0, top - eB), "E", MIX_OFFICES, rng)
    fill_strip(
        plan,
        plan.rect(xB1, 0, LA, top - eB),
        "W",
        MIX_OFFICES,
        rng,
        min_first=dAS + 2.0,
    )
    if eA:
        _end_block(plan, plan.rect(0, 0, eA, WA), "E", rng)
    if eB:
        _end_block(plan, plan.rect(xW, top - eB, LA, top), "S", rng)


def t_style(plan, rng, scale):
    """A main wing with a perpendicular wing from its middle (a T junction)."""
    s, d = _dims(scale)
    cwA = _corridor_width(plan, rng, 1.8, 2.8)
    cwB = _corridor_width(plan, rng, 1.6, 2.4)
    dAS, dAN = rng.uniform(4.5, 7.5) * d, rng.uniform(4.5, 7.5) * d
    dBW, dBE = rng.uniform(4.5, 7.0) * d, rng.uniform(4.5, 7.0) * d
    WA = dAS + cwA + dAN
    WB = dBW + cwB + dBE
    LA = max(WB + 12.0, rng.uniform(34.0, 55.0) * s)
    LB = max(6.0, rng.uniform(12.0, 24.0) * s)
    eL, eR = _wing_ends(rng, LA - WB, s)
    eB = _end_length(rng, 3.5, 6.0, s)
    lo, hi = eL + 3.0, LA - eR - 3.0 - WB
    xs = lo + rng.random() * max(hi - lo, 0.0)
    top = WA + LB
    xB0, xB1 = xs + dBW, xs + dBW + cwB
    plan.footprint = [plan.rect(0, 0, LA, WA), plan.rect(xs, 0, xs + WB, top)]
    plan.size = (plan.snap(LA), plan.snap(top))
    plan.add("corridor", plan.rect(eL, dAS, LA - eR, dAS + cwA))
    plan.add("corridor", plan.rect(xB0, dAS, xB1, top - eB))
    fill_strip(plan, plan.rect(eL, 0, LA - eR, dAS), "N", MIX_OFFICES, rng)
    fill_strip(plan, plan.rect(eL, dAS + cwA, xs, WA), "S", MIX_OFFICES, rng)
    fill_strip(plan, plan.rect(xs + WB, dAS + cwA, LA - eR, WA), "S", MIX_OFFICES, rng)
    fill_strip(plan, plan.rect(xs, dAS + cwA, xB0, top - eB), "E", MIX_OFFICES, rng)
    fill_strip(
        plan, plan.rect(xB1, dAS + cwA, xs + WB, top - eB), "W", MIX_OFFICES, rng
    )
    if eL:
        _end_block(plan, plan.rect(0, 0, eL, WA), "E", rng)
    if eR:
        _end_block(plan, plan.rect(LA - eR, 0, LA, WA), "W", rng)
    if eB:
        _end_block(plan, plan.rect(xs, top - eB, xs + WB, top), "S", rng)


def open_lab_style(plan, rng, scale):
    """Large labs and open lab space between two corridors joined into a loop."""
    s, d = _dims(scale)
    L = max(18.0, rng.uniform(30.0, 50.0) * s)
    dS = rng.uniform(4.5, 6.5) * d
    cw = _corridor_width(plan, rng, 2.0, 3.0)
    dL = rng.uniform(8.0, 12.0) * d
    cw2 = _corridor_width(plan, rng, 1.6, 2.4)
    dN = rng.uniform(4.5, 6.5) * d
    H = dS + cw + dL + cw2 + dN
    plan.footprint = [plan.rect(0, 0, L, H)]
    plan.size = (plan.snap(L), plan.snap(H))
    yl0, yl1 = dS + cw, dS + cw + dL
    cx = _corridor_width(plan, rng, 1.8, 2.4)
    # Both corridors run from the west wall (dead ends) to the east cross corridor.
    plan.add("corridor", plan.rect(0, dS, L, dS + cw))
    plan.add("corridor", plan.rect(0, yl1, L, yl1 + cw2))
    plan.add("corridor", plan.rect(L - cx, dS, L, yl1 + cw2))
    pieces = [(0.0, L - cx)]
    if L > 30.0 and rng.random() < 0.7:
        mw = _corridor_width(plan, rng, 1.8, 2.4)
        xm = rng.uniform(0.35 * L, 0.6 * L)
        plan.add("corridor", plan.rect(xm, dS, xm + mw, yl1 + cw2))
        pieces = [(0.0, xm), (xm + mw, L - cx)]
    fill_strip(plan, plan.rect(0, 0, L, dS), "N", MIX_OFFICES, rng)
    for p0, p1 in pieces:
        fill_strip(
            plan,
            plan.rect(p0, yl0, p1, yl1),
            "SN"[int(rng.integers(0, 2))],
            MIX_LABS,
            rng,
        )
    fill_strip(plan, plan.rect(0, yl1 + cw2, L, H), "S", MIX_OFFICES, rng)


def ring_style(plan, rng, scale):
    """A ring corridor around a courtyard, rooms on its outer and inner sides."""
    s, d = _dims(scale)
    dO = rng.uniform(4.5, 6.5) * d
    dI = rng.uniform(4.0, 6.0) * d
    cw = _corridor_width(plan, rng, 1.6, 2.6)
    b = dO + cw + dI  # depth of the building around the courtyard
    W = 2 * b + max(4.0, rng.uniform(8.0, 22.0) * s)
    H = 2 * b + max(4.0, rng.uniform(6.0, 16.0) * s)
    plan.footprint = [
        plan.rect(0, 0, W, b),
        plan.rect(0, H - b, W, H),
        plan.rect(0, b, b, H - b),
        plan.rect(W - b, b, W, H - b),
    ]
    plan.size = (plan.snap(W), plan.snap(H))
    a0, a1, b0, b1 = _ring_with_outer_rooms(plan, rng, W, H, dO, cw)
    # The inner rooms, between the ring and the courtyard: one side holds the
    # services, one the meeting rooms and labs, the others offices.
    mixes = [MIX_SERVICE, MIX_LABS, MIX_OFFICES, MIX_OFFICES]
    order = rng.permutation(4)
    c0, c1, e0, e1 = a0 + cw, a1 - cw, b0 + cw, b1 - cw  # inner edges
    inner = [
        (plan.rect(c0, e0, c1, b), "S"),
        (plan.rect(c0, H - b, c1, e1), "N"),
        (plan.rect(c0, b, b, H - b), "W"),
        (plan.rect(W - b, b, c1, H - b), "E"),
    ]
    for (rect, side), m in zip(inner, order):
        fill_strip(plan, rect, side, mixes[m], rng)


def open_plan_style(plan, rng, scale):
    """A large open office area with desk clusters and few walls.

    A corridor runs along one long side, enclosed offices and meeting rooms on
    its far side; across it lie open-plan office spaces (wide openings, no
    doors) split by one or two service cores, and sometimes a row of offices
    and meeting rooms reached through the open space.
    """
    s, d = _dims(scale)
    L = max(20.0, rng.uniform(32.0, 60.0) * s)
    dS = rng.uniform(4.5, 6.0) * d
    cw = _corridor_width(plan, rng, 1.8, 2.6)
    dOpen = rng.uniform(9.0, 16.0) * d
    dN = rng.uniform(4.0, 5.5) * d if rng.random() < 0.45 else 0.0
    H = dS + cw + dOpen + dN
    plan.footprint = [plan.rect(0, 0, L, H)]
    plan.size = (plan.snap(L), plan.snap(H))
    plan.add("corridor", plan.rect(0, dS, L, dS + cw))
    fill_strip(plan, plan.rect(0, 0, L, dS), "N", MIX_OFFICES, rng)
    y0, y1 = dS + cw, dS + cw + dOpen
    # Service cores split the open space.
    n_core = 1 if L < 40.0 else int(rng.integers(1, 3))
    core_w = [rng.uniform(6.0, 9.0) * max(s, 0.7) for _ in range(n_core)]
    free = L - sum(core_w)
    cuts = sorted(rng.uniform(0.15, 0.85, size=n_core) * free)
    x, used = 0.0, 0.0
    for k in range(n_core):
        x0 = cuts[k] + used
        if x0 - x >= 4.0:
            plan.add("open_office", plan.rect(x, y0, x0, y1), "S")
        else:
            x0 = x
        fill_strip(plan, plan.rect(x0, y0, x0 + core_w[k], y1), "S", MIX_SERVICE, rng)
        x = x0 + core_w[k]
        used += core_w[k]
    if L - x >= 4.0:
        plan.add("open_office", plan.rect(x, y0, L, y1), "S")
    else:
        # Too narrow for open space: the last core takes the rest.
        fill_strip(plan, plan.rect(x, y0, L, y1), "S", MIX_SERVICE, rng, single=True)
    if dN:
        fill_strip(plan, plan.rect(0, y1, L, H), "S", MIX_OPEN, rng)


def double_loaded_style(plan, rng, scale):
    """One long corridor (40-80 m) with rooms of whole modules on both sides."""
    s, d = _dims(scale)
    L = max(16.0, rng.uniform(40.0, 80.0) * s)
    cw = _corridor_width(plan, rng, 1.8, 2.5)
    dS, dN = rng.uniform(4.8, 6.5) * d, rng.uniform(4.8, 6.5) * d
    H = dS + cw + dN
    # The module: a single office on the shallower side is 9-16 m^2.
    module = max(rng.uniform(2.7, 3.6), 9.5 / min(dS, dN))
    plan.footprint = [plan.rect(0, 0, L, H)]
    plan.size = (plan.snap(L), plan.snap(H))
    plan.add("corridor", plan.rect(0, dS, L, dS + cw))
    fill_modules(plan, plan.rect(0, 0, L, dS), "N", rng, module)
    fill_modules(plan, plan.rect(0, dS + cw, L, H), "S", rng, module)


STYLES = {
    "corridor": corridor_style,
    "loop": loop_style,
    "L": l_style,
    "T": t_style,
    "open_lab": open_lab_style,
    "ring": ring_style,
    "open_plan": open_plan_style,
    "double_loaded": double_loaded_style,
}


def make_plan(style, rng, scale, resolution, room_sizes="uniform", corridor_width=1.0):
    """The floor plan of a building of ``style`` (spaces only, no walls yet)."""
    plan = FloorPlan(
        resolution=resolution,
        size=(0, 0),
        footprint=[],
        style=style,
        room_sizes=room_sizes,
        corridor_width=corridor_width,
    )
    STYLES[style](plan, rng, scale)
    return plan
