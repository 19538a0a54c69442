"""Tests of the variety of the synthetic buildings.

New styles, furniture density, scanned-map artefacts, map resolutions, room
sizes and ``make_buildings(variety=..., n_jobs=...)``.
"""

import warnings

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from sklearn_gvgplace.datasets import (
    ALL_BUILDING_STYLES,
    ARTEFACT_KINDS,
    BUILDING_STYLES,
    make_buildings,
    make_office_building,
)
from sklearn_gvgplace.datasets._synthetic._buildings import (
    _SEED_MAX,
    _cache_key,
    _generate,
    _plan_buildings,
    _realistic_params,
    _restrict_style,
    _stratified_draws,
)
from sklearn_gvgplace.datasets._synthetic._floorplan import (
    CORRIDOR,
    GROUP,
    ROOM,
    _contacts,
    add_dead_ends,
    ensure_classes,
    merge_large_rooms,
    place_doors,
    set_walls,
)
from sklearn_gvgplace.datasets._synthetic._furniture import furnish
from sklearn_gvgplace.datasets._synthetic._layouts import make_plan

NEW_STYLES = ("ring", "open_plan", "double_loaded")
CLASSES = {1, 2, 3}


def _same(a, b):
    """Two graphs are the same building (nodes, scans, grid, labels)."""
    assert a.name == b.name
    np.testing.assert_array_equal(a.positions, b.positions)
    np.testing.assert_array_equal(a.edges, b.edges)
    np.testing.assert_array_equal(a.labels, b.labels)
    np.testing.assert_array_equal(a.scans, b.scans)
    np.testing.assert_array_equal(a.headings, b.headings)
    np.testing.assert_array_equal(a.grid.data, b.grid.data)
    np.testing.assert_array_equal(a.label_raster, b.label_raster)
    assert a.grid.resolution == b.grid.resolution
    for key in a.node_attrs:
        np.testing.assert_array_equal(a.node_attrs[key], b.node_attrs[key])


def _valid(g):
    """Invariants of every building: a valid grid, labels and nodes."""
    data = g.grid.data
    assert set(np.unique(data).tolist()) <= {-1, 0, 100}
    assert (g.label_raster[data != 0] == 0).all()
    assert set(np.unique(g.labels).tolist()) <= {-1, 1, 2, 3}
    rows, cols = g.grid.world_to_cell(g.positions)
    assert (data[rows, cols] == 0).all(), "a node off free space"
    assert g.scans.shape == (g.n_nodes, 180)
    assert np.all(np.isinf(g.scans) | (g.scans >= 0))


def _plan(style, seed, scale, room_sizes="uniform", corridor_width=1.0, dead_ends=0.0):
    rng = np.random.default_rng(seed)
    plan = make_plan(style, rng, scale, 0.05, room_sizes, corridor_width)
    if dead_ends:
        add_dead_ends(plan, rng.spawn(1)[0], dead_ends)
    ensure_classes(plan, rng)
    set_walls(plan, rng)
    place_doors(plan, rng)
    return plan


# ----------------------------------------------------------------- styles
def test_style_tuples():
    assert BUILDING_STYLES == ("corridor", "loop", "L", "T", "open_lab")
    assert ALL_BUILDING_STYLES == BUILDING_STYLES + NEW_STYLES


@pytest.mark.parametrize("style", NEW_STYLES)
@pytest.mark.parametrize("seed", [0, 1])
def test_new_styles_have_all_classes(style, seed):
    g = make_office_building(style, scale=0.4, random_state=seed)
    assert g.name == f"office-{style}"
    assert set(g.labels.tolist()) >= CLASSES
    _valid(g)


def test_new_styles_have_their_character():
    ring = _plan("ring", 0, 1.0)
    # The courtyard is outside the footprint, inside its bounding box.
    fp = ring.footprint_mask()
    assert not fp[fp.shape[0] // 2, fp.shape[1] // 2]
    assert sum(s.kind == "corridor" for s in ring.spaces) == 4
    open_plan = _plan("open_plan", 0, 1.0)
    opens = [k for k, s in enumerate(open_plan.spaces) if s.kind == "open_office"]
    assert opens
    # Open-plan space is mostly open towards the corridor: wide openings.
    widths = [d.hi - d.lo for d in open_plan.doors if d.a in opens or d.b in opens]
    assert max(widths) * 0.05 >= 3.0
    lengths = []
    for seed in range(6):
        dl = _plan("double_loaded", seed, 1.0)
        (corr,) = [s for s in dl.spaces if s.kind == "corridor"]
        lengths.append((corr.rect[2] - corr.rect[0]) * 0.05)
    assert min(lengths) >= 40.0 and max(lengths) <= 80.0


@settings(max_examples=40, deadline=None)
@given(
    style=st.sampled_from(ALL_BUILDING_STYLES),
    seed=st.integers(0, 2**31 - 2),
    scale=st.floats(0.2, 1.5),
    room_sizes=st.sampled_from(["uniform", "real"]),
    corridor_width=st.one_of(st.just(1.0), st.floats(0.5, 3.0)),
    dead_ends=st.one_of(st.just(0.0), st.floats(0.0, 6.0)),
)
def test_plans_tile_the_footprint_and_connect_every_room(
    style, seed, scale, room_sizes, corridor_width, dead_ends
):
    plan = _plan(style, seed, scale, room_sizes, corridor_width, dead_ends)
    fp = plan.footprint_mask()
    cover = np.zeros(fp.shape, dtype=np.int64)
    corridor = np.zeros(fp.shape, dtype=bool)
    for s in plan.spaces:
        i0, j0, i1, j1 = s.rect
        assert 0 <= i0 < i1 <= plan.size[0] and 0 <= j0 < j1 <= plan.size[1]
        assert fp[j0:j1, i0:i1].all()
        if s.label == CORRIDOR:
            corridor[j0:j1, i0:i1] = True
        else:
            cover[j0:j1, i0:i1] += 1
    assert cover.max() <= 1
    assert not np.any(corridor & (cover > 0))
    assert np.all(corridor | (cover == 1) | ~fp)
    assert {s.label for s in plan.spaces} >= CLASSES
    adj = {k: set() for k in range(len(plan.spaces))}
    for d in plan.doors:
        a, b = plan.spaces[d.a], plan.spaces[d.b]
        assert any(
            c[0] == d.side and c[1] == d.fixed for c in _contacts(a.rect, b.rect)
        )
        adj[d.a].add(d.b)
        adj[d.b].add(d.a)
    reached = {k for k, s in enumerate(plan.spaces) if s.label == CORRIDOR}
    todo = list(reached)
    while todo:
        for m in adj[todo.pop()] - reached:
            reached.add(m)
            todo.append(m)
    rooms = {k for k, s in enumerate(plan.spaces) if s.label != CORRIDOR}
    assert {k for k in rooms if not plan.spaces[k].solid} <= reached


# -------------------------------------------------------------- defaults
def test_defaults_leave_the_building_unchanged():
    base = make_office_building("loop", scale=0.35, random_state=4)
    for kwargs in (
        {"artefacts": None},
        {"artefacts": 0.0},
        {"artefacts": {}},
        {"artefacts": dict.fromkeys(ARTEFACT_KINDS, 0.0)},
        {"furniture": 1.0, "room_sizes": "uniform"},
        {"dead_ends": 0.0},
    ):
        _same(base, make_office_building("loop", scale=0.35, random_state=4, **kwargs))


def test_make_buildings_default_is_unchanged():
    plain = make_buildings(2, scale=0.25, random_state=3)
    assert [g.name for g in plain] == ["office-0-corridor", "office-1-loop"]
    for a, b in zip(plain, make_buildings(2, scale=0.25, random_state=3, variety=None)):
        _same(a, b)
    # The same seeds as before: building i is make_office_building(seed_i).
    seeds = np.random.RandomState(3).randint(np.iinfo(np.int32).max, size=2)
    ref = make_office_building(
        "loop", scale=0.25, random_state=int(seeds[1]), name="office-1-loop"
    )
    _same(plain[1], ref)


# ------------------------------------------------------------ determinism
def test_same_seed_same_building():
    kwargs = dict(scale=0.35, furniture=2.5, artefacts=0.7, room_sizes="real")
    a = make_office_building("ring", random_state=11, **kwargs)
    b = make_office_building("ring", random_state=11, **kwargs)
    _same(a, b)
    c = make_office_building("ring", random_state=12, **kwargs)
    assert not np.array_equal(a.grid.data, c.grid.data) or a.n_nodes != c.n_nodes


def test_realistic_variety_is_deterministic_and_parallel_is_serial():
    kwargs = dict(scale=0.3, variety="realistic", random_state=5)
    serial = make_buildings(3, **kwargs)
    again = make_buildings(3, **kwargs)
    parallel = make_buildings(3, n_jobs=2, **kwargs)
    for a, b, c in zip(serial, again, parallel):
        _same(a, b)
        _same(a, c)


def test_kwargs_override_the_variety():
    gs = make_buildings(
        3, scale=0.25, variety="realistic", random_state=1, resolution=0.05
    )
    assert {g.grid.resolution for g in gs} == {0.05}


@settings(max_examples=30, deadline=None)
@given(
    seed=st.integers(0, 2**31 - 2),
    low=st.floats(0.0, 3.0),
    width=st.floats(0.0, 3.0),
)
def test_furniture_range_bounds_the_drawn_density_and_nothing_else(seed, low, width):
    high = low + width
    default_style, default = _realistic_params(seed, 1.0)
    style, params = _realistic_params(seed, 1.0, (low, high))
    assert style == default_style
    furniture = params.pop("furniture")
    assert furniture == 0.0 or low <= furniture <= high
    # Empty one time in ten whatever the range: the same buildings are empty.
    default_furniture = default.pop("furniture")
    if low > 0:
        assert (furniture == 0.0) == (default_furniture == 0.0)
    assert params == default


def _corridor_widths(plan):
    """The narrow side, in metres, of every corridor space of a plan."""
    return [
        min(s.rect[2] - s.rect[0], s.rect[3] - s.rect[1]) * plan.resolution
        for s in plan.spaces
        if s.kind == "corridor"
    ]


@pytest.mark.parametrize("style", ALL_BUILDING_STYLES)
def test_corridor_width_scales_the_corridors(style):
    for seed in range(3):
        narrow = _corridor_widths(_plan(style, seed, 1.0))
        wide = _corridor_widths(_plan(style, seed, 1.0, corridor_width=2.0))
        # Twice as wide, to a cell of rounding at each edge.
        assert np.median(wide) == pytest.approx(2 * np.median(narrow), abs=0.1)
        assert min(narrow) >= 1.5 and max(narrow) <= 3.0


def _assert_every_style_holds_every_class(**kwargs):
    for style in ALL_BUILDING_STYLES:
        g = make_office_building(style, **kwargs)
        assert set(g.labels.tolist()) >= CLASSES, style
        _valid(g)


def test_wide_corridor_buildings_hold_every_class():
    _assert_every_style_holds_every_class(scale=0.4, corridor_width=2.0, random_state=0)


def test_corridor_width_passes_through_make_buildings():
    kwargs = dict(scale=0.3, variety="realistic", random_state=3)
    narrow = make_buildings(2, **kwargs)
    wide = make_buildings(2, corridor_width=2.0, **kwargs)
    for a, b in zip(narrow, wide):
        # The same styles and draws, wider corridors.
        assert a.name == b.name
        assert not np.array_equal(a.grid.data, b.grid.data)
    for a, b in zip(narrow, make_buildings(2, corridor_width=1.0, **kwargs)):
        _same(a, b)


@settings(max_examples=30, deadline=None)
@given(
    seed=st.integers(0, 2**31 - 2),
    low=st.floats(0.5, 3.0),
    width=st.floats(0.0, 3.0),
)
def test_corridor_width_range_bounds_the_drawn_factor_and_nothing_else(
    seed, low, width
):
    high = min(low + width, 3.0)
    default_style, default = _realistic_params(seed, 1.0)
    style, params = _realistic_params(seed, 1.0, corridor_width_range=(low, high))
    assert style == default_style
    assert default.pop("corridor_width") == 1.0
    factor = params.pop("corridor_width")
    assert factor == 1.0 or low <= factor <= high
    assert params == default


def test_realistic_variety_widens_half_of_the_buildings():
    drawn = [
        _realistic_params(seed, 1.0, corridor_width_range=(1.0, 2.0))[1]
        for seed in range(400)
    ]
    factors = np.array([p["corridor_width"] for p in drawn])
    assert np.all((factors >= 1.0) & (factors <= 2.0))
    assert 0.4 <= np.mean(factors == 1.0) <= 0.6
    kwargs = dict(scale=0.3, variety="realistic", random_state=3)
    plain = make_buildings(4, **kwargs)
    wide = make_buildings(4, corridor_width_range=(2.0, 2.0), **kwargs)
    # Exactly the buildings whose own draw widens them change.
    seeds = np.random.RandomState(3).randint(_SEED_MAX, size=4)
    widened = [
        _realistic_params(seed, 0.3, corridor_width_range=(2.0, 2.0))[1][
            "corridor_width"
        ]
        == 2.0
        for seed in seeds
    ]
    changed = [
        not np.array_equal(a.grid.data, b.grid.data) for a, b in zip(plain, wide)
    ]
    assert changed == widened and any(widened) and not all(widened)
    assert [a.name for a in plain] == [b.name for b in wide]


def test_furniture_range_feeds_the_realistic_draw():
    kwargs = dict(scale=0.25, variety="realistic", random_state=2)
    empty = make_buildings(2, furniture_range=(0.0, 0.0), **kwargs)
    for a, b in zip(empty, make_buildings(2, furniture=0.0, **kwargs)):
        _same(a, b)
    for a, b in zip(
        make_buildings(2, **kwargs),
        make_buildings(2, furniture_range=(0.25, 3.0), **kwargs),
    ):
        _same(a, b)


@pytest.mark.parametrize(
    "bad", [(1.0,), (2.0, 1.0), (-0.5, 1.0), (0.0, np.inf), (np.nan, 1.0), "ab"]
)
def test_furniture_range_is_validated(bad):
    with pytest.raises(ValueError, match="furniture_range"):
        make_buildings(1, variety="realistic", furniture_range=bad)


def test_variety_styles_cycles_all_styles():
    names = [
        g.name for g in make_buildings(8, scale=0.2, variety="styles", random_state=0)
    ]
    assert names == [f"office-{i}-{s}" for i, s in enumerate(ALL_BUILDING_STYLES)]


# ------------------------------------------------------- the styles of a set
NO_OPEN_PLAN = tuple(s for s in ALL_BUILDING_STYLES if s != "open_plan")


def _jobs(n, random_state, **kwargs):
    seeds = np.random.RandomState(random_state).randint(_SEED_MAX, size=n).tolist()
    return _plan_buildings(n, seeds, "realistic", 1.0, {}, **kwargs)


def test_restricted_styles_are_uniform_over_the_allowed_ones():
    # A fixed set of seeds: the check is deterministic, not a flaky draw.
    drawn = [
        _restrict_style(_realistic_params(seed, 1.0)[0], NO_OPEN_PLAN, seed)
        for seed in range(7000)
    ]
    counts = np.array([drawn.count(s) for s in NO_OPEN_PLAN])
    assert counts.sum() == 7000
    # 1000 expected per style; 4.5 standard deviations either side.
    assert np.all(np.abs(counts - 1000) < 4.5 * np.sqrt(1000 * 6 / 7)), counts


def test_restricted_styles_change_only_the_buildings_of_other_styles():
    free = _jobs(40, 5)
    restricted = _jobs(40, 5, styles=NO_OPEN_PLAN)
    moved = 0
    for (style, params), (new_style, new_params) in zip(free, restricted):
        assert new_style in NO_OPEN_PLAN
        moved += style != new_style
        assert (style == "open_plan") == (style != new_style)
        # Every draw but the style (and hence the name) stays the building's.
        assert {k: v for k, v in params.items() if k != "name"} == {
            k: v for k, v in new_params.items() if k != "name"
        }
    assert moved > 0
    kwargs = dict(scale=0.3, variety="realistic", random_state=5)
    # Seed 5's second building is open-plan; its first is not.
    plain = make_buildings(2, **kwargs)
    kept = make_buildings(2, styles=NO_OPEN_PLAN, **kwargs)
    assert plain[1].name == "office-1-open_plan"
    _same(plain[0], kept[0])
    assert kept[1].name.startswith("office-1-") and "open_plan" not in kept[1].name


def test_stratified_sets_hold_every_style_once_per_block():
    rs = np.random.RandomState(2)
    drawn = _stratified_draws(20, ("ring", "L", "T"), (1.0, 2.0), rs)
    styles = [style for style, _ in drawn]
    for start in range(0, 18, 3):
        assert sorted(styles[start : start + 3]) == ["L", "T", "ring"]
    made = make_buildings(
        9, scale=0.25, variety="realistic", stratify=True, random_state=2
    )
    names = [g.name.split("-", 2)[2] for g in made]
    assert sorted(names[:8]) == sorted(ALL_BUILDING_STYLES)
    again = make_buildings(
        9, scale=0.25, variety="realistic", stratify=True, random_state=2
    )
    for a, b in zip(made, again):
        _same(a, b)


@settings(max_examples=30, deadline=None)
@given(
    n=st.integers(1, 40),
    seed=st.integers(0, 2**31 - 2),
    low=st.floats(0.5, 3.0),
    width=st.floats(0.0, 2.5),
)
# A range a few ulps wide, which hypothesis found: the parts cannot be told
# apart there, the count and the bounds still hold.
@example(n=6, seed=0, low=2.9999999999999996, width=1.0)
def test_stratified_widths_spread_over_the_range(n, seed, low, width):
    high = min(low + width, 3.0)
    drawn = _stratified_draws(
        n, ALL_BUILDING_STYLES, (low, high), np.random.RandomState(seed)
    )
    assert len(drawn) == n
    widths = np.array([w for _, w in drawn])
    plain = widths == 1.0
    wide = np.sort(widths[~plain])
    # Half of the buildings are wide (the odd one out by a coin) ...
    if low > 1.0:
        assert len(wide) in (n // 2, (n + 1) // 2)
        # ... one in each equal part of the range.
        if high - low > 1e-9 * high and len(wide):
            parts = np.floor((wide - low) / (high - low) * len(wide)).astype(int)
            parts = np.minimum(parts, len(wide) - 1)
            assert parts.tolist() == list(range(len(wide)))
    assert np.all(plain | ((widths >= low) & (widths <= high)))


def test_stratify_keeps_the_buildings_other_draws():
    seeds = np.random.RandomState(4).randint(_SEED_MAX, size=16).tolist()
    jobs = _plan_buildings(16, seeds, "realistic", 1.0, {})
    drawn = _stratified_draws(
        16, ALL_BUILDING_STYLES, (1.0, 2.0), np.random.RandomState(9)
    )
    strat = _plan_buildings(16, seeds, "realistic", 1.0, {}, stratified=drawn)
    for (_, params), (style, new_params), wanted in zip(jobs, strat, drawn):
        assert (style, new_params.pop("corridor_width")) == wanted
        params.pop("corridor_width")
        assert {k: v for k, v in params.items() if k != "name"} == {
            k: v for k, v in new_params.items() if k != "name"
        }


def test_styles_restrict_the_cycles_of_the_other_varieties():
    for variety in (None, "styles"):
        names = [
            g.name
            for g in make_buildings(
                3, scale=0.2, variety=variety, styles=["ring", "T"], random_state=0
            )
        ]
        assert names == ["office-0-ring", "office-1-T", "office-2-ring"]
    # stratify changes nothing there: the cycle already is stratified.
    a = make_buildings(2, scale=0.2, styles=["L", "T"], stratify=True)
    b = make_buildings(2, scale=0.2, styles=["L", "T"])
    for x, y in zip(a, b):
        _same(x, y)


@pytest.mark.parametrize(
    "styles, match",
    [
        (["ring", "tower"], "unknown style.*tower"),
        ([], "no style"),
        (["ring", "ring"], "twice"),
        ("ring", "styles"),
    ],
)
def test_styles_are_validated(styles, match):
    with pytest.raises(ValueError, match=match):
        make_buildings(1, scale=0.2, variety="realistic", styles=styles)


def test_realistic_variety_varies_and_has_all_classes():
    with warnings.catch_warnings():
        warnings.simplefilter("error", UserWarning)
        gs = make_buildings(8, scale=0.35, variety="realistic", random_state=0)
    for g in gs:
        assert set(g.labels.tolist()) >= CLASSES, g.name
        _valid(g)
    assert len({g.name.split("-", 2)[2] for g in gs}) >= 4
    assert len({g.grid.resolution for g in gs}) >= 2


@settings(max_examples=8, deadline=None)
@given(seed=st.integers(0, 2**31 - 2))
def test_any_seed_of_the_realistic_variety_gives_a_valid_building(seed):
    (g,) = make_buildings(1, scale=0.3, variety="realistic", random_state=seed)
    assert set(g.labels.tolist()) >= CLASSES, g.name
    _valid(g)


@settings(max_examples=10, deadline=None)
@given(
    style=st.sampled_from(ALL_BUILDING_STYLES),
    seed=st.integers(0, 2**31 - 2),
    furniture=st.floats(0.0, 3.0),
    amounts=st.fixed_dictionaries({k: st.floats(0.0, 1.0) for k in ARTEFACT_KINDS}),
)
# Found by hypothesis: a node on a small patch of unknown cells that the GVG
# extraction had dropped as a speck (generator version 1).
@example(
    style="double_loaded",
    seed=1094,
    furniture=0.0,
    amounts={
        "thick_walls": 0.0,
        "broken_walls": 1.0,
        "glass_walls": 1.0,
        "speckle": 0.75,
        "unknown": 1.0,
    },
)
def test_any_building_is_valid_and_has_all_classes(style, seed, furniture, amounts):
    g = make_office_building(
        style,
        scale=0.3,
        random_state=seed,
        furniture=furniture,
        artefacts=amounts,
    )
    assert set(g.labels.tolist()) >= CLASSES
    _valid(g)


# ---------------------------------------------------------- resolutions
@pytest.mark.parametrize("resolution", [0.025, 0.1])
def test_resolutions_of_real_maps_work(resolution):
    g = make_office_building(
        "double_loaded", scale=0.35, random_state=2, resolution=resolution
    )
    assert g.grid.resolution == resolution
    assert set(g.labels.tolist()) >= CLASSES
    _valid(g)
    # Node spacing is in metres: edges are about 0.5 m at every resolution.
    d = np.linalg.norm(g.positions[g.edges[:, 0]] - g.positions[g.edges[:, 1]], axis=1)
    assert 0.3 < np.median(d) < 0.7
    ref = make_office_building("double_loaded", scale=0.35, random_state=2)
    assert 0.6 < g.n_nodes / ref.n_nodes < 1.5
    # The building is the same in metres, only rasterised differently.
    assert np.allclose(g.grid.extent, ref.grid.extent, atol=2 * resolution)


def test_wall_noise_stays_out_of_the_gvg_at_coarse_cells():
    g = make_office_building("loop", scale=0.35, random_state=0, resolution=0.1)
    bare = make_office_building(
        "loop", scale=0.35, random_state=0, resolution=0.1, wall_noise=0.0
    )
    assert abs(g.n_nodes - bare.n_nodes) <= 0.05 * bare.n_nodes


# ------------------------------------------------------------- furniture
def test_furniture_density_from_empty_to_packed():
    occ = {}
    for f in (0.0, 1.0, 3.0):
        g = make_office_building("corridor", scale=0.4, random_state=0, furniture=f)
        occ[f] = int(g.grid.occupied.sum())
        assert set(g.labels.tolist()) >= CLASSES
    assert occ[0.0] < occ[1.0] < occ[3.0]
    empty = make_office_building("corridor", scale=0.4, random_state=0, clutter=0.0)
    bare = make_office_building("corridor", scale=0.4, random_state=0, furniture=0.0)
    _same(empty, bare)


def test_extra_furniture_comes_on_top_of_the_own_furniture():
    def shapes(f):
        plan, *_ = _generate(
            "loop",
            np.random.default_rng(3),
            scale=0.5,
            resolution=0.05,
            clutter=1.0,
            noise=1.0,
            furniture=f,
        )
        return plan.furniture

    own, more, packed = shapes(1.0), shapes(2.0), shapes(3.0)
    assert set(own) < set(more) and set(own) < set(packed)
    assert len(own) < len(more) < len(packed)
    half = shapes(0.5)
    assert set(half) < set(own)


# ------------------------------------------------------------- artefacts
def _grid(style="loop", **kwargs):
    _, grid, labels, _, raster = _generate(
        style,
        np.random.default_rng(8),
        scale=0.5,
        resolution=0.05,
        clutter=1.0,
        noise=1.0,
        **kwargs,
    )
    return grid.data, labels, raster


@pytest.mark.parametrize("kind", ["glass_walls", "broken_walls"])
def test_glass_and_broken_walls_open_walls_but_keep_the_labels(kind):
    data, labels, _ = _grid()
    art, art_labels, _ = _grid(artefacts={kind: 1.0})
    np.testing.assert_array_equal(labels, art_labels)
    # Only occupied cells change, to free.
    changed = data != art
    assert changed.any()
    assert (data[changed] == 100).all() and (art[changed] == 0).all()
    # And the whole building the same through make_office_building.
    kw = dict(scale=0.4, random_state=1, wall_noise=0.0)
    g = make_office_building("loop", **kw)
    h = make_office_building("loop", artefacts={kind: 1.0}, **kw)
    np.testing.assert_array_equal(g.label_raster, h.label_raster)
    assert h.grid.occupied.sum() < g.grid.occupied.sum()


def test_thick_walls_speckle_and_unknown():
    data, labels, raster = _grid()
    inside = raster.known
    thick, _, _ = _grid(artefacts={"thick_walls": 1.0})
    assert (thick == 100).sum() > (data == 100).sum()
    assert np.all((data == 100) <= (thick == 100))
    speck, speck_labels, _ = _grid(artefacts={"speckle": 1.0})
    new = (speck == 100) & (data == 0)
    holes = (speck == 0) & (data == 100)
    assert new.sum() > 50 and holes.sum() > 5
    assert (speck_labels[speck != 0] == 0).all()
    unk, unk_labels, _ = _grid(artefacts={"unknown": 1.0})
    assert ((unk == -1) & inside).sum() > ((data == -1) & inside).sum() + 100
    assert (unk_labels[unk == -1] == 0).all()
    # Unknown never hides a whole class.
    assert {1, 2, 3} <= set(np.unique(unk_labels).tolist())


def test_more_artefacts_change_more():
    data, _, _ = _grid()
    some, _, _ = _grid(artefacts=0.2)
    many, _, _ = _grid(artefacts=1.0)
    assert (some != data).sum() < (many != data).sum()


# --------------------------------------------------------------- room sizes
def test_real_room_sizes():
    areas = {"office": [], "double_office": [], "meeting": [], "lab": []}
    for style in ("corridor", "double_loaded", "ring", "open_lab"):
        for seed in range(4):
            plan = _plan(style, seed, 1.0, room_sizes="real")
            for s in plan.spaces:
                if s.kind in areas:
                    areas[s.kind].append(s.area(0.05))
    office = np.array(areas["office"])
    assert 10.0 <= np.median(office) <= 17.0 and office.max() <= 24.5
    assert 19.0 <= np.median(areas["double_office"]) <= 32.0
    group = np.array(areas["meeting"] + areas["lab"])
    small = np.array(areas["office"] + areas["double_office"])
    # The classes overlap: some group room is smaller than some class-1 room.
    assert group.min() < small.max()
    assert np.median(group) > np.median(small)


def test_new_styles_label_their_spaces():
    plan = _plan("open_plan", 1, 0.8)
    labels = {s.label for s in plan.spaces if s.kind == "open_office"}
    assert labels == {GROUP}
    plan = _plan("double_loaded", 1, 0.8)
    assert {ROOM, GROUP, CORRIDOR} <= {s.label for s in plan.spaces}


# --------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"style": "castle"}, "style"),
        ({"furniture": -0.5}, "furniture"),
        ({"furniture": 4.0}, "furniture"),
        ({"artefacts": 1.5}, "artefacts"),
        ({"artefacts": "lots"}, "artefacts"),
        ({"artefacts": {"glass": 1.0}}, "glass"),
        ({"artefacts": {"speckle": 2.0}}, "speckle"),
        ({"artefacts": {"speckle": True}}, "speckle"),
        ({"room_sizes": "huge"}, "room_sizes"),
        ({"corridor_width": 0.2}, "corridor_width"),
        ({"corridor_width": 4.0}, "corridor_width"),
    ],
)
def test_make_office_building_rejects_bad_values(kwargs, match):
    with pytest.raises(ValueError, match=match):
        make_office_building(scale=0.2, random_state=0, **kwargs)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"variety": "wild"}, "variety"),
        ({"n_jobs": "two"}, "n_jobs"),
        ({"n_buildings": 0}, "n_buildings"),
        ({"artefacts": {"dust": 0.5}}, "dust"),
        ({"furniture": 9.0}, "furniture"),
        ({"corridor_width_range": (0.2, 1.0)}, "corridor_width_range"),
        ({"corridor_width_range": (2.0, 1.0)}, "corridor_width_range"),
        ({"corridor_width_range": (1.0, 4.0)}, "corridor_width_range"),
        ({"corridor_width_range": "wide"}, "corridor_width_range"),
    ],
)
def test_make_buildings_rejects_bad_values(kwargs, match):
    kwargs = {"n_buildings": 1, "scale": 0.2, **kwargs}
    with pytest.raises(ValueError, match=match):
        make_buildings(**kwargs)


# ------------------------------------------------------------- dead ends
# A plan of any style, seed and scale, and a mean number of changes to it.
PLAN_CHANGES = dict(
    style=st.sampled_from(ALL_BUILDING_STYLES),
    seed=st.integers(0, 2**31 - 2),
    scale=st.floats(0.3, 1.5),
    expected=st.floats(0.5, 8.0),
)


@settings(max_examples=40, deadline=None)
@given(**PLAN_CHANGES)
def test_dead_ends_are_narrow_stubs_cut_from_rooms(style, seed, scale, expected):
    rng = np.random.default_rng(seed)
    plan = make_plan(style, rng, scale, 0.05)
    before = [s.rect for s in plan.spaces]
    add_dead_ends(plan, np.random.default_rng([seed, 1]), expected)
    res = plan.resolution
    corridors = [r for r, s in zip(before, plan.spaces) if s.kind == "corridor"]
    for space in plan.spaces[len(before) :]:
        i0, j0, i1, j1 = space.rect
        if space.kind != "corridor":
            # The small room that closes a stub's end.
            assert space.kind == "printer"
            continue
        # 1.2-2.0 m across, to a cell of rounding, longer than it is wide.
        across, along = sorted(((i1 - i0) * res, (j1 - j0) * res))
        assert 1.2 - res <= across <= 2.0 + res
        assert along > across
        # It opens onto a corridor it overlaps, wall-free.
        assert any(
            max(i0, c[0]) < min(i1, c[2]) and max(j0, c[1]) < min(j1, c[3])
            for c in corridors
        )
    # A room a stub was cut from keeps 2.4 m or more along its corridor.
    for old, space in zip(before, plan.spaces):
        if space.rect != old:
            i0, j0, i1, j1 = space.rect
            assert space.kind != "corridor"
            assert max(i1 - i0, j1 - j0) * res >= 2.4 - res


def test_dead_ends_add_stubs_and_keep_every_class():
    stubs = []
    for style in ALL_BUILDING_STYLES:
        for seed in range(6):
            plain = _plan(style, seed, 1.0)
            cut = _plan(style, seed, 1.0, dead_ends=1.0)
            stubs.append(len(_corridor_widths(cut)) - len(_corridor_widths(plain)))
    # Poisson draws of mean 1, each kept where a room can give it room.
    assert min(stubs) >= 0 and 0.6 <= np.mean(stubs) <= 1.4
    _assert_every_style_holds_every_class(scale=0.5, dead_ends=3.0, random_state=2)


def test_dead_ends_are_deterministic_and_pass_through_make_buildings():
    kwargs = dict(scale=1.0, variety="realistic", random_state=3)
    a = make_buildings(2, dead_ends=4.0, **kwargs)
    for x, y in zip(a, make_buildings(2, dead_ends=4.0, n_jobs=2, **kwargs)):
        _same(x, y)
    plain = make_buildings(2, **kwargs)
    # The same styles and draws, stubs added.
    assert [x.name for x in a] == [y.name for y in plain]
    # (Rooms under 3.5 m deep give no stub, so a small building may have none.)
    assert any(not np.array_equal(x.grid.data, y.grid.data) for x, y in zip(a, plain))


# The options added after the cache existed: (name, off, on, bad values).
ADDED_OPTIONS = [
    ("dead_ends", 0.0, 1.0, [-1.0, 21.0, float("nan")]),
    ("table_legs", None, 0.9, [-0.1, 1.5, float("nan"), "legs"]),
    ("large_rooms", 0.0, 2.0, [-1.0, 21.0, float("nan")]),
]


@pytest.mark.parametrize("name, off, on", [o[:3] for o in ADDED_OPTIONS])
def test_an_added_option_switched_off_keeps_the_cache_key(name, off, on):
    key = _cache_key("ring", {"random_state": 0})
    assert _cache_key("ring", {"random_state": 0, name: off}) == key
    assert _cache_key("ring", {"random_state": 0, name: on}) != key


@pytest.mark.parametrize(
    "name, bad", [(o[0], bad) for o in ADDED_OPTIONS for bad in o[3]]
)
def test_an_added_option_is_validated(name, bad):
    with pytest.raises(ValueError, match=name):
        make_office_building("ring", scale=0.3, random_state=0, **{name: bad})


# ------------------------------------------------------------ table legs
LEG = 0.12


def _meeting_room(seed, w, h, table_legs):
    box = (0.0, 0.0, w, h)
    shapes, _ = furnish(
        "meeting",
        box,
        [],
        ["S"],
        np.random.default_rng(seed),
        0.05,
        w * h,
        min(w, h),
        table_legs=table_legs,
    )
    rects = [sh[1:] for sh in shapes if sh[0] == "rect"]
    on_wall = [
        np.isclose(r[0], 0)
        or np.isclose(r[1], 0)
        or np.isclose(r[2], w)
        or np.isclose(r[3], h)
        for r in rects
    ]
    legs = [
        not wall and np.isclose(r[2] - r[0], LEG) and np.isclose(r[3] - r[1], LEG)
        for r, wall in zip(rects, on_wall)
    ]
    blocks = [not wall and not leg for wall, leg in zip(on_wall, legs)]
    discs = [sh for sh in shapes if sh[0] == "disc"]
    return sum(legs), sum(blocks), discs


@settings(max_examples=40, deadline=None)
@given(
    seed=st.integers(0, 2**31 - 2),
    w=st.floats(3.0, 14.0),
    h=st.floats(3.0, 9.0),
)
def test_table_legs_draws_tables_as_legs_or_blocks(seed, w, h):
    legs_1, blocks_1, discs_1 = _meeting_room(seed, w, h, 1.0)
    legs_0, blocks_0, discs_0 = _meeting_room(seed, w, h, 0.0)
    # Every table is its legs at 1, a block at 0 (what stands off the walls).
    assert blocks_1 == 0
    assert legs_0 == 0
    # Four legs a table (six when it is long), where the other has a block.
    assert 4 * blocks_0 <= legs_1 <= 6 * blocks_0
    # The choice draws one number either way: the chairs are the same.
    assert discs_1 == discs_0


def test_table_legs_share_follows_the_chance():
    solid = {p: 0 for p in (None, 0.9)}
    for p in solid:
        for seed in range(200):
            legs, blocks, _ = _meeting_room(seed, 7.0, 4.5, p)
            assert legs == 0 or blocks == 0
            solid[p] += blocks > 0
    # None keeps the one-table layout's 60 % of blocks; 0.9 leaves 10 %.
    assert 0.5 <= solid[None] / 200 <= 0.7
    assert 0.04 <= solid[0.9] / 200 <= 0.17


@pytest.mark.parametrize("name, off", [o[:2] for o in ADDED_OPTIONS])
def test_an_added_option_switched_off_is_the_building_of_before(name, off):
    kwargs = dict(scale=0.5, furniture=0.7, random_state=3)
    _same(
        make_office_building("loop", **kwargs),
        make_office_building("loop", **{name: off}, **kwargs),
    )


def test_table_legs_pass_through_make_buildings():
    kwargs = dict(scale=1.0, variety="realistic", random_state=3)
    legs = make_buildings(3, table_legs=1.0, **kwargs)
    plain = make_buildings(3, **kwargs)
    # The same styles and plans; only the furniture differs.
    assert [x.name for x in legs] == [y.name for y in plain]
    assert any(
        not np.array_equal(x.grid.data, y.grid.data) for x, y in zip(legs, plain)
    )
    for x, y in zip(legs, plain):
        _valid(x)
        assert x.grid.data.shape == y.grid.data.shape


# ----------------------------------------------------------- large rooms
@settings(max_examples=40, deadline=None)
@given(**PLAN_CHANGES)
def test_large_rooms_join_two_small_rooms_of_one_strip(style, seed, scale, expected):
    plan = make_plan(style, np.random.default_rng(seed), scale, 0.05)
    before = [(s.kind, s.rect, s.door_side) for s in plan.spaces]
    n = merge_large_rooms(plan, np.random.default_rng([seed, 2]), expected)
    res = plan.resolution
    assert len(plan.spaces) == len(before) - n
    old = {rect: (kind, side) for kind, rect, side in before}
    grown = [s for s in plan.spaces if s.rect not in old]
    assert len(grown) == n
    for space in grown:
        # Class 1, 25-50 m2, the union of two small rooms of before that
        # shared a whole wall and a door side.
        assert space.label == ROOM and space.kind in ("double_office", "printer")
        assert 25.0 - 1e-9 <= space.area(res) <= 50.0 + 1e-9
        parts = [
            rect
            for rect, (kind, side) in old.items()
            if side == space.door_side
            and kind in ("office", "double_office", "printer", "kitchen")
            and rect[0] >= space.rect[0]
            and rect[1] >= space.rect[1]
            and rect[2] <= space.rect[2]
            and rect[3] <= space.rect[3]
        ]
        assert len(parts) == 2
        assert sum((r[2] - r[0]) * (r[3] - r[1]) for r in parts) == (
            (space.rect[2] - space.rect[0]) * (space.rect[3] - space.rect[1])
        )
    # Every other space is as it was.
    kept = [s for s in plan.spaces if s.rect in old]
    assert all((s.kind, s.door_side) == old[s.rect] for s in kept)


def test_large_rooms_keep_every_class_and_pass_through_make_buildings():
    _assert_every_style_holds_every_class(scale=0.5, large_rooms=3.0, random_state=2)
    kwargs = dict(scale=1.0, variety="realistic", random_state=3)
    large = make_buildings(2, large_rooms=3.0, **kwargs)
    for x, y in zip(large, make_buildings(2, large_rooms=3.0, n_jobs=2, **kwargs)):
        _same(x, y)
    plain = make_buildings(2, **kwargs)
    assert [x.name for x in large] == [y.name for y in plain]
    assert any(
        not np.array_equal(x.grid.data, y.grid.data) for x, y in zip(large, plain)
    )
