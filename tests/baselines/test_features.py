"""Tests of LaserScanFeatures against hand-computed cases and invariances."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import stats
from skimage.measure import moments_hu

from sklearn_gvgplace.baselines import LaserScanFeatures

DEG = np.pi / 180


def features(X, **params):
    est = LaserScanFeatures(**params).fit(np.atleast_2d(X))
    F = est.transform(np.atleast_2d(X))
    return [dict(zip(est.get_feature_names_out(), row)) for row in F]


def angles(m, fov):
    return -fov / 2 + (np.arange(m) + 0.5) * fov / m


# --- hand-computed cases ---------------------------------------------------


def test_semicircular_scan_in_round_room():
    # 180 beams of a 180-degree scan at the centre of a round room, radius R.
    R = 3.0
    f = features(np.full(180, R))[0]
    wedge = DEG  # angle between consecutive beams
    # polygon: sensor origin + 180 points on the circle -> 179 triangles
    area = 179 * 0.5 * R * R * np.sin(wedge)
    perimeter = 2 * R + 179 * 2 * R * np.sin(wedge / 2)
    assert f["area"] == pytest.approx(area, rel=1e-12)
    assert f["perimeter"] == pytest.approx(perimeter, rel=1e-12)
    assert f["area_perimeter_ratio"] == pytest.approx(area / perimeter, rel=1e-12)
    assert f["compactness"] == pytest.approx(4 * np.pi * area / perimeter**2, rel=1e-12)
    # close to the continuous half disc (the fan spans 179 degrees)
    assert f["area"] == pytest.approx(np.pi * R**2 / 2, rel=2e-2)
    assert f["perimeter"] == pytest.approx(np.pi * R + 2 * R, rel=2e-2)
    assert f["compactness"] == pytest.approx(
        4 * np.pi * (np.pi * R**2 / 2) / (np.pi * R + 2 * R) ** 2, rel=3e-2
    )
    # half disc: second moments about the centroid, |x| along the heading
    xbar = 4 * R / (3 * np.pi)
    var_x = R**2 / 4 - xbar**2  # along the heading
    var_y = R**2 / 4
    assert f["ellipse_major"] == pytest.approx(2 * np.sqrt(var_y), rel=2e-2)
    assert f["ellipse_minor"] == pytest.approx(2 * np.sqrt(var_x), rel=2e-2)
    assert f["eccentricity"] == pytest.approx(np.sqrt(1 - var_x / var_y), rel=2e-2)
    # beam statistics of a constant scan
    assert f["beam_mean"] == R and f["beam_std"] == 0
    assert f["diff_mean"] == 0 and f["diff_std"] == 0
    assert f["capped_mean"] == min(R, 5.0)
    assert f["ratio_mean"] == 1 and f["ratio_std"] == 0
    assert f["kurtosis"] == 0
    assert f["norm_mean"] == 1 and f["norm_std"] == 0
    assert f["minima_distance"] == 0 and f["minima_angle"] == 0
    assert all(f[f"gap_count_{t:g}"] == 0 for t in (0.5, 1, 2))


def test_full_scan_regular_polygon():
    # 360 beams over 360 degrees, all R: a regular 360-gon of circumradius R.
    R, m = 2.0, 360
    f = features(np.full(m, R), fov=2 * np.pi)[0]
    alpha = 2 * np.pi / m
    area = m * 0.5 * R**2 * np.sin(alpha)
    assert f["area"] == pytest.approx(area, rel=1e-12)
    assert f["perimeter"] == pytest.approx(2 * m * R * np.sin(alpha / 2), rel=1e-12)
    # polar moment of each central triangle: R^4 sin(a) (2 + cos(a)) / 12
    lam = R**2 * (2 + np.cos(alpha)) / 12
    semi = 2 * np.sqrt(lam)
    assert f["ellipse_major"] == pytest.approx(semi, rel=1e-9)
    assert f["ellipse_minor"] == pytest.approx(semi, rel=1e-9)
    assert f["ellipse_axis_ratio"] == pytest.approx(1.0, abs=1e-9)
    assert f["eccentricity"] == pytest.approx(0.0, abs=1e-4)
    assert f["hu_1"] == pytest.approx(2 * lam / area, rel=1e-9)
    assert f["hu_1"] == pytest.approx(1 / (2 * np.pi), rel=1e-4)  # a disc
    for k in range(2, 8):
        assert abs(f[f"hu_{k}"]) < 1e-12
    assert f["centroid_dist_mean"] == pytest.approx(R, rel=1e-12)
    assert f["centroid_dist_std"] == pytest.approx(0.0, abs=1e-9)
    assert f["form_factor"] == pytest.approx(area / (np.pi * R**2), rel=1e-9)
    assert f["compactness"] == pytest.approx(1.0, rel=1e-4)
    assert f["minima_distance"] == 0  # circular constant scan: no local minimum


def test_scan_with_known_gap():
    # a step from 2 m to 5 m between beams 89 and 90
    X = np.r_[np.full(90, 2.0), np.full(90, 5.0)]
    f = features(X, cap_range=4.0, gap_thresholds=(1.0, 2.5, 3.0))[0]
    n_pairs = 179
    assert f["gap_count_1"] == 1 and f["gap_count_2.5"] == 1
    assert f["gap_count_3"] == 0  # strictly larger than the threshold
    assert f["diff_mean"] == pytest.approx(3 / n_pairs, rel=1e-12)
    mean = 3 / n_pairs
    std = np.sqrt(((3 - mean) ** 2 + (n_pairs - 1) * mean**2) / n_pairs)
    assert f["diff_std"] == pytest.approx(std, rel=1e-12)
    # capped at 4 m the step is 2 m
    assert f["capped_diff_mean"] == pytest.approx(2 / n_pairs, rel=1e-12)
    assert f["capped_mean"] == pytest.approx(3.0)
    assert f["capped_std"] == pytest.approx(1.0)
    assert f["beam_mean"] == pytest.approx(3.5) and f["beam_std"] == pytest.approx(1.5)
    # min/max ratio: one pair 2/5, 178 pairs 1
    assert f["ratio_mean"] == pytest.approx((178 + 0.4) / n_pairs, rel=1e-12)
    # a 50/50 two-valued distribution has excess kurtosis -2
    assert f["kurtosis"] == pytest.approx(-2.0, rel=1e-12)
    assert f["norm_mean"] == pytest.approx(0.7) and f["norm_std"] == pytest.approx(0.3)
    # the only local minimum is the first beam of the 2 m plateau
    assert f["minima_distance"] == 0 and f["minima_angle"] == 0
    # polygon: origin + 89 wedges at 2 m + 89 wedges at 5 m + one mixed wedge
    s = np.sin(DEG)
    area = 0.5 * s * (89 * 4 + 89 * 25 + 10)
    assert f["area"] == pytest.approx(area, rel=1e-12)
    chord2 = 9 + 4 * 10 * np.sin(DEG / 2) ** 2
    perimeter = 2 + 5 + 2 * np.sin(DEG / 2) * (89 * 2 + 89 * 5) + np.sqrt(chord2)
    assert f["perimeter"] == pytest.approx(perimeter, rel=1e-12)


def test_two_minima_are_two_local_minima():
    X = np.full(180, 5.0)
    X[19:22] = [1.5, 1.0, 1.5]  # a valley at beam 20
    X[119:122] = [2.5, 2.0, 2.5]  # a second valley at beam 120
    f = features(X)[0]
    theta = angles(180, np.pi)
    assert f["minima_angle"] == pytest.approx(100 * DEG, rel=1e-12)
    p1 = 1.0 * np.array([np.cos(theta[20]), np.sin(theta[20])])
    p2 = 2.0 * np.array([np.cos(theta[120]), np.sin(theta[120])])
    assert f["minima_distance"] == pytest.approx(np.linalg.norm(p1 - p2), rel=1e-12)
    # the two smallest *beams* (20 and 19) would give one degree
    assert f["minima_angle"] > 10 * DEG


def test_two_minima_of_full_scan_wrap_around():
    X = np.full(360, 4.0)
    X[[5, 300]] = [1.0, 2.0]
    f = features(X, fov=2 * np.pi)[0]
    assert f["minima_angle"] == pytest.approx(65 * DEG, rel=1e-12)
    assert f["minima_distance"] == pytest.approx(
        np.sqrt(1 + 4 - 4 * np.cos(65 * DEG)), rel=1e-12
    )


def test_no_return_is_clipped_to_max_range():
    X = np.full((3, 90), 2.0)
    X[0, 30:40] = np.inf
    X[1, 30:40] = 12.0
    X[2, 30:40] = 10.0
    F = LaserScanFeatures(max_range=10.0, fov=np.pi / 2).fit_transform(X)
    np.testing.assert_array_equal(F[0], F[2])
    np.testing.assert_array_equal(F[1], F[2])


def test_beam_statistics_against_numpy_and_scipy():
    rng = np.random.default_rng(0)
    X = rng.uniform(0.2, 8.0, size=(20, 90))
    est = LaserScanFeatures(cap_range=4.0).fit(X)
    F = dict(zip(est.get_feature_names_out(), est.transform(X).T))
    d = np.abs(np.diff(X, axis=1))
    np.testing.assert_allclose(F["beam_mean"], X.mean(1), rtol=1e-12)
    np.testing.assert_allclose(F["beam_std"], X.std(1), rtol=1e-12)
    np.testing.assert_allclose(F["diff_mean"], d.mean(1), rtol=1e-12)
    np.testing.assert_allclose(F["diff_std"], d.std(1), rtol=1e-12)
    c = np.minimum(X, 4.0)
    np.testing.assert_allclose(F["capped_std"], c.std(1), rtol=1e-12)
    np.testing.assert_allclose(
        F["capped_diff_std"], np.abs(np.diff(c, axis=1)).std(1), rtol=1e-12
    )
    np.testing.assert_allclose(F["kurtosis"], stats.kurtosis(X, axis=1), rtol=1e-10)
    np.testing.assert_allclose(F["norm_std"], (X / X.max(1, keepdims=True)).std(1))
    r = np.minimum(X[:, 1:], X[:, :-1]) / np.maximum(X[:, 1:], X[:, :-1])
    np.testing.assert_allclose(F["ratio_std"], r.std(1), rtol=1e-12)
    np.testing.assert_array_equal(F["gap_count_1"], (d > 1).sum(1))


def test_degenerate_scans_give_finite_zeros():
    X = np.zeros((2, 180))
    X[1, 50] = 3.0  # a single return: a zero-area polygon
    f0, f1 = features(X)
    for f in (f0, f1):
        assert np.all(np.isfinite(list(f.values())))
        assert f["area"] == 0 and f["hu_1"] == 0 and f["compactness"] == 0
    assert f0["perimeter"] == 0 and f1["perimeter"] == pytest.approx(6.0)
    assert f0["norm_mean"] == 1 and f0["ratio_mean"] == 1


# --- polygon moments against an independent quadrature ----------------------

# Strang-Fix 4-point rule on a triangle, exact for polynomials of degree 3.
_BARY = np.array(
    [[1 / 3, 1 / 3, 1 / 3], [0.6, 0.2, 0.2], [0.2, 0.6, 0.2], [0.2, 0.2, 0.6]]
)
_W = np.array([-27 / 48, 25 / 48, 25 / 48, 25 / 48])


def quadrature_moments(vertices):
    """Region moments m_pq (p + q <= 3) of a polygon by a triangle fan."""
    mom = np.zeros((4, 4))
    a = vertices[0]
    for b, c in zip(vertices[1:-1], vertices[2:]):
        signed_area = 0.5 * ((b - a)[0] * (c - a)[1] - (b - a)[1] * (c - a)[0])
        pts = _BARY @ np.array([a, b, c])
        for p in range(4):
            for q in range(4 - p):
                mom[p, q] += signed_area * np.sum(_W * pts[:, 0] ** p * pts[:, 1] ** q)
    return mom


def reference_features(scan, fov):
    m = len(scan)
    theta = angles(m, fov)
    pts = np.c_[scan * np.cos(theta), scan * np.sin(theta)]
    if not np.isclose(fov, 2 * np.pi):
        pts = np.vstack([[0.0, 0.0], pts])
    mom = quadrature_moments(pts)
    A = mom[0, 0]
    cx, cy = mom[1, 0] / A, mom[0, 1] / A
    central = quadrature_moments(pts - [cx, cy])
    nu = np.zeros((4, 4))
    for p in range(4):
        for q in range(4 - p):
            nu[p, q] = central[p, q] / A ** (1 + (p + q) / 2)
    cov = np.array([[central[2, 0], central[1, 1]], [central[1, 1], central[0, 2]]]) / A
    lam = np.sort(np.linalg.eigvalsh(cov))[::-1]
    return A, (cx, cy), moments_hu(nu), 2 * np.sqrt(lam), pts


@settings(max_examples=30, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    m=st.integers(3, 40),
    full=st.booleans(),
)
def test_polygon_features_match_quadrature(seed, m, full):
    rng = np.random.default_rng(seed)
    scan = rng.uniform(0.3, 10.0, size=m)
    fov = 2 * np.pi if full else rng.uniform(0.3, 1.9 * np.pi)
    f = features(scan, fov=fov)[0]
    A, (cx, cy), hu, axes, pts = reference_features(scan, fov)
    assert f["area"] == pytest.approx(A, rel=1e-9)
    assert f["ellipse_major"] == pytest.approx(axes[0], rel=1e-7)
    assert f["ellipse_minor"] == pytest.approx(axes[1], rel=1e-7, abs=1e-9)
    for k in range(7):
        assert f[f"hu_{k + 1}"] == pytest.approx(hu[k], rel=1e-6, abs=1e-12)
    dist = np.hypot(pts[:, 0] - cx, pts[:, 1] - cy)
    assert f["centroid_dist_mean"] == pytest.approx(dist.mean(), rel=1e-9)
    assert f["centroid_dist_std"] == pytest.approx(dist.std(), rel=1e-6, abs=1e-9)
    assert f["form_factor"] == pytest.approx(A / (np.pi * dist.max() ** 2), rel=1e-9)
    closed = np.vstack([pts, pts[:1]])
    perimeter = np.linalg.norm(np.diff(closed, axis=0), axis=1).sum()
    assert f["perimeter"] == pytest.approx(perimeter, rel=1e-12)


# --- invariances -----------------------------------------------------------

ORDER_FREE = [
    "beam_mean",
    "beam_std",
    "capped_mean",
    "capped_std",
    "kurtosis",
    "norm_mean",
    "norm_std",
]
SHAPE = [
    "ratio_mean",
    "ratio_std",
    "kurtosis",
    "norm_mean",
    "norm_std",
    "minima_angle",
    "ellipse_axis_ratio",
    "hu_1",
    "hu_2",
    "hu_3",
    "hu_4",
    "hu_5",
    "hu_6",
    "hu_7",
    "compactness",
    "eccentricity",
    "form_factor",
]


def _compare(f, g, names, sign=None):
    for name in names:
        s = -1 if sign and name in sign else 1
        assert g[name] == pytest.approx(s * f[name], rel=1e-7, abs=1e-10), name


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), m=st.integers(4, 120), shift=st.integers(1, 500))
def test_full_scan_rotation_invariance(seed, m, shift):
    rng = np.random.default_rng(seed)
    scan = rng.uniform(0.5, 12.0, size=m)
    f, g = features(np.vstack([scan, np.roll(scan, shift)]), fov=2 * np.pi)
    _compare(f, g, list(f))


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), m=st.integers(4, 120), full=st.booleans())
def test_mirror_flips_only_hu7(seed, m, full):
    rng = np.random.default_rng(seed)
    scan = rng.uniform(0.5, 12.0, size=m)
    fov = 2 * np.pi if full else np.pi
    f, g = features(np.vstack([scan, scan[::-1]]), fov=fov)
    _compare(f, g, list(f), sign={"hu_7"})


def test_hu7_is_not_mirror_invariant_in_general():
    rng = np.random.default_rng(3)
    scan = rng.uniform(0.5, 12.0, size=180)
    f, g = features(np.vstack([scan, scan[::-1]]))
    assert abs(f["hu_7"]) > 1e-9 and g["hu_7"] == pytest.approx(-f["hu_7"])


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), shift=st.integers(1, 179))
def test_partial_scan_shift_keeps_only_order_free_features(seed, shift):
    rng = np.random.default_rng(seed)
    scan = rng.uniform(0.5, 12.0, size=180)
    f, g = features(np.vstack([scan, np.roll(scan, shift)]))
    _compare(f, g, ORDER_FREE)
    # a circular shift of a partial scan is no rigid motion
    assert g["area"] != pytest.approx(f["area"], rel=1e-9)


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), scale=st.floats(0.1, 2.0), full=st.booleans())
def test_scaling_keeps_shape_features(seed, scale, full):
    rng = np.random.default_rng(seed)
    scan = rng.uniform(0.5, 2.4, size=90)  # stays below cap_range=5 when scaled
    fov = 2 * np.pi if full else np.pi
    f, g = features(np.vstack([scan, scale * scan]), fov=fov)
    _compare(f, g, SHAPE)
    assert g["area"] == pytest.approx(scale**2 * f["area"], rel=1e-9)
    assert g["perimeter"] == pytest.approx(scale * f["perimeter"], rel=1e-9)
    assert g["minima_distance"] == pytest.approx(scale * f["minima_distance"], rel=1e-9)


# --- vectorisation, parameters and errors ------------------------------------


def test_rows_are_independent_of_blocks():
    rng = np.random.default_rng(0)
    X = rng.uniform(0.1, 35.0, size=(3000, 180))  # several blocks
    X[::7, ::5] = np.inf
    est = LaserScanFeatures().fit(X)
    F = est.transform(X)
    for i in (0, 1455, 1456, 2999):
        np.testing.assert_allclose(F[i], est.transform(X[i : i + 1])[0], rtol=1e-12)


def test_feature_names_match_columns():
    est = LaserScanFeatures(gap_thresholds=(0.25, 3)).fit(np.ones((2, 10)))
    names = est.get_feature_names_out()
    assert len(names) == est.transform(np.ones((2, 10))).shape[1] == 35
    assert len(set(names)) == len(names)
    assert "gap_count_0.25" in names and "gap_count_3" in names


def test_fov_none_is_one_degree_per_beam():
    rng = np.random.default_rng(0)
    X = rng.uniform(0.5, 5.0, size=(4, 360))
    np.testing.assert_array_equal(
        LaserScanFeatures().fit_transform(X),
        LaserScanFeatures(fov=2 * np.pi).fit_transform(X),
    )
    with pytest.raises(ValueError, match="pass the field of view as fov"):
        LaserScanFeatures().fit(np.ones((2, 361)))
    LaserScanFeatures(fov=np.pi).fit(np.ones((2, 361)))


@pytest.mark.parametrize(
    "X, match",
    [
        (np.array([[1.0, np.nan, 2.0]]), "NaN.*scan 0, beam 1"),
        (np.array([[1.0, 2.0], [1.0, -0.5]]), "Negative values.*scan 1, beam 1"),
        (np.ones((3, 1)), "at least 2 beams"),
    ],
)
def test_bad_scans(X, match):
    with pytest.raises(ValueError, match=match):
        LaserScanFeatures().fit(X)
    with pytest.raises(ValueError, match=match):
        LaserScanFeatures().transform(X)


@pytest.mark.parametrize(
    "thresholds", [(), (-1.0,), ((1.0, 2.0),), (np.inf,), (1, 1.0), ("a",)]
)
def test_bad_gap_thresholds(thresholds):
    with pytest.raises(ValueError, match="gap_thresholds"):
        LaserScanFeatures(gap_thresholds=thresholds).fit(np.ones((2, 10)))


def test_beam_count_must_match_fit():
    est = LaserScanFeatures().fit(np.ones((2, 180)))
    with pytest.raises(ValueError, match="180 features"):
        est.transform(np.ones((2, 90)))
