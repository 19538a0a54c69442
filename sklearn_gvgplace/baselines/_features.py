"""Hand-engineered single-scan features (Mozos et al. 2005, SPCoGVG)."""

from numbers import Real

import numpy as np
from sklearn.base import BaseEstimator, TransformerMixin, _fit_context
from sklearn.utils._param_validation import Interval
from sklearn.utils.validation import _check_feature_names_in, validate_data

from ..utils import check_ranges
from ..utils._sensor import DEFAULT_MAX_RANGE

__all__ = ["LaserScanFeatures"]

_TWO_PI = 2.0 * np.pi

# Order of the output columns; the gap counts are inserted at "gap_count".
_BEAM_NAMES_HEAD = [
    "beam_mean",
    "beam_std",
    "diff_mean",
    "diff_std",
    "capped_mean",
    "capped_std",
    "capped_diff_mean",
    "capped_diff_std",
]
_BEAM_NAMES_TAIL = [
    "ratio_mean",
    "ratio_std",
    "kurtosis",
    "norm_mean",
    "norm_std",
    "minima_distance",
    "minima_angle",
]
_POLYGON_NAMES = [
    "area",
    "perimeter",
    "area_perimeter_ratio",
    "centroid_dist_mean",
    "centroid_dist_std",
    "ellipse_major",
    "ellipse_minor",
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


class LaserScanFeatures(TransformerMixin, BaseEstimator):
    r"""Hand-engineered features of single 2D laser scans.

    The feature set of Mozos et al. (2005) and of SPCoGVG (Shi et al. 2013):
    statistics of the beam lengths and geometric features of the polygon
    spanned by the scan end-points. Stateless: ``fit`` only validates.

    Each row of ``X`` is one scan of ``m`` beams in metres. The beams are
    assumed evenly spaced over ``fov`` radians, beam ``k`` (``k = 0..m-1``)
    at the angle :math:`\theta_k = -\mathrm{fov}/2 + (k + 1/2)\,\Delta`,
    :math:`\Delta = \mathrm{fov}/m`, counter-clockwise from the heading. For
    180 beams over :math:`\pi` these are the package's default beam angles
    (-89.5 to 89.5 degrees). A scan is *full* when ``fov`` equals
    :math:`2\pi`; then the beam sequence is treated as circular.

    The exact formulas are in the Notes below.

    Parameters
    ----------
    max_range : float, default=30.0
        Sensor range in metres. ``inf`` and any beam longer than
        ``max_range`` mean "no return" (ROS ``LaserScan`` convention) and are
        clipped to ``max_range`` before any feature is computed, so a
        no-return beam counts as a beam of length ``max_range``.
    fov : float or None, default=None
        Field of view in radians, in ``(0, 2*pi]``. ``None`` means one degree
        per beam, i.e. ``fov = m * pi / 180``: 180 beams give the paper's
        180-degree scan and 360 beams a full 360-degree scan. With ``None``
        more than 360 beams are an error (give ``fov``).
    cap_range : float, default=5.0
        Range in metres at which the beams are capped for the "capped"
        features: :math:`c_k = \min(b_k, \mathrm{cap\_range})`.
    gap_thresholds : tuple of float, default=(0.5, 1.0, 2.0)
        Thresholds in metres of the gap counts, one feature each.

    Attributes
    ----------
    n_features_in_ : int
        Number of beams seen in :meth:`fit`.
    feature_names_in_ : ndarray of shape (`n_features_in_`,)
        Names of the beams seen in :meth:`fit`, when ``X`` has string
        column names.

    See Also
    --------
    GraphCRFClassifier : The CRF of SPCoGVG that smooths a classifier on
        these features over the graph.

    Notes
    -----
    **Notation.** :math:`b_k = \min(\max(r_k, 0), \mathrm{max\_range})` are
    the clipped beams (negative ranges are an error, not clipped),
    :math:`\mathrm{mean}` and :math:`\mathrm{std}` are the population mean
    and standard deviation (``ddof=0``, the deviation taken around the
    mean of the same quantity). *Consecutive pairs* :math:`(b_k, b_{k+1})`
    are the ``m - 1`` pairs ``k = 0..m-2`` of a partial scan and the ``m``
    pairs of a full scan, whose last pair is :math:`(b_{m-1}, b_0)`.
    :math:`d_k = |b_{k+1} - b_k|` over the consecutive pairs.

    **Beam features** (in output order):

    - ``beam_mean``, ``beam_std``: :math:`\mathrm{mean}(b)`,
      :math:`\mathrm{std}(b)`.
    - ``diff_mean``, ``diff_std``: :math:`\mathrm{mean}(d)`,
      :math:`\mathrm{std}(d)`.
    - ``capped_mean``, ``capped_std``, ``capped_diff_mean``,
      ``capped_diff_std``: the same four with :math:`c_k` in place of
      :math:`b_k`.
    - ``gap_count_<t>`` for each threshold ``t``: the number of consecutive
      pairs with :math:`d_k > t`.
    - ``ratio_mean``, ``ratio_std``: mean and std of
      :math:`\rho_k = \min(b_k, b_{k+1}) / \max(b_k, b_{k+1})` over the
      consecutive pairs, with :math:`0/0 := 1`. Mozos et al. use
      :math:`b_k / b_{k+1}`, which is unbounded as :math:`b_{k+1} \to 0` and
      changes under mirroring; :math:`\rho_k` equals it whenever
      :math:`b_k \le b_{k+1}` and lies in ``[0, 1]``.
    - ``kurtosis``: excess kurtosis
      :math:`\mathrm{mean}((b - \bar b)^4) / \mathrm{std}(b)^4 - 3`; 0 for a
      constant scan.
    - ``norm_mean``, ``norm_std``: mean and std of :math:`b / \max_k b_k`
      (all ones when every beam is 0).
    - ``minima_distance``, ``minima_angle``: the two global minima are the
      two smallest *local minima* of the scan. Beam ``k`` is a local
      minimum when :math:`b_k < b_{k-1}` and :math:`b_k \le b_{k+1}`
      (neighbours circular for a full scan; a missing neighbour of an end
      beam of a partial scan counts as larger), so a flat valley counts
      once, at its first beam. :math:`i_1` is the local minimum with the
      smallest range (it holds the global minimum), :math:`i_2` the one
      with the second smallest (ties: the lower index). Then
      ``minima_distance`` :math:`= \lVert p_{i_1} - p_{i_2} \rVert`, the
      Euclidean distance of their end-points
      :math:`p_k = b_k (\cos\theta_k, \sin\theta_k)`, and ``minima_angle``
      :math:`= |i_1 - i_2|\,\Delta` (for a full scan the smaller of that and
      :math:`2\pi` minus it). Both are 0 when the scan has fewer than two
      local minima (e.g. a constant or monotone scan). Taking the two
      smallest *beams* instead would nearly always return two neighbouring
      beams of the same wall.

    **Polygon features.** The polygon has the vertices
    :math:`p_0, \dots, p_{m-1}` for a full scan; a partial scan is closed
    through the sensor origin, vertices :math:`0, p_0, \dots, p_{m-1}`
    (a half disc for a 180-degree scan in a round room). It is star-shaped
    around the sensor and counter-clockwise, so its area is never negative.
    The region moments :math:`m_{pq} = \iint x^p y^q \,dx\,dy` up to order 3
    are computed exactly by Green's theorem from the vertices, the central
    moments :math:`\mu_{pq}` likewise after moving the vertices to the
    centroid :math:`\bar p = (m_{10}, m_{01}) / m_{00}`.

    - ``area`` :math:`A = \mu_{00}`, ``perimeter`` :math:`P` (sum of edge
      lengths, including the two radial edges of a partial scan),
      ``area_perimeter_ratio`` :math:`A / P`.
    - ``centroid_dist_mean``, ``centroid_dist_std``: mean and std of
      :math:`\lVert v - \bar p \rVert` over the polygon's vertices ``v``.
    - ``ellipse_major``, ``ellipse_minor``: the semi-axes
      :math:`a = 2\sqrt{\lambda_1}`, :math:`b = 2\sqrt{\lambda_2}` of the
      ellipse with the polygon's area-normalised second moments, where
      :math:`\lambda_1 \ge \lambda_2` are the eigenvalues of
      :math:`[[\mu_{20}, \mu_{11}], [\mu_{11}, \mu_{02}]] / \mu_{00}` (a disc
      of radius R gives a = b = R). ``ellipse_axis_ratio`` :math:`b / a`
      (minor over major, in ``[0, 1]``).
    - ``hu_1`` .. ``hu_7``: Hu's seven moment invariants of the polygon
      region, from :math:`\eta_{pq} = \mu_{pq} / \mu_{00}^{1 + (p+q)/2}`.
    - ``compactness`` :math:`4 \pi A / P^2` (1 for a disc).
    - ``eccentricity`` :math:`\sqrt{1 - \lambda_2 / \lambda_1}`.
    - ``form_factor`` :math:`A / (\pi r_{\max}^2)`, the share of the
      smallest centroid-centred disc holding every vertex,
      :math:`r_{\max} = \max_v \lVert v - \bar p \rVert`.

    A polygon of zero area (all beams 0, or a single non-zero beam) has
    ``area``, the ellipse features, the Hu moments, ``compactness``,
    ``eccentricity`` and ``form_factor`` equal to 0, and its centroid is the
    mean of its vertices.

    **Invariances.** A reversed scan (``X[:, ::-1]``) is the mirror image of
    the scan about the heading. Every feature is unchanged by it except
    ``hu_7``, which changes sign (it tells a shape from its mirror image),
    and, only when two local minima have exactly equal ranges, the choice of
    the two minima. For a full scan a circular shift of the beams is a
    rotation of the sensor, and every feature is unchanged by it (with the
    same caveat for equal minima). For a partial scan a circular shift is no
    rigid motion; only the order-free features (``beam_mean``, ``beam_std``,
    ``capped_mean``, ``capped_std``, ``kurtosis``, ``norm_mean``,
    ``norm_std``) are unchanged. Scaling every beam by ``s`` (below
    ``max_range`` and ``cap_range``) scales lengths by ``s`` and areas by
    :math:`s^2` and leaves the ratio, angle and shape features (``ratio_*``,
    ``kurtosis``, ``norm_*``, ``minima_angle``, ``ellipse_axis_ratio``,
    ``hu_*``, ``compactness``, ``eccentricity``, ``form_factor``) unchanged.

    References
    ----------
    .. [1] O. Martinez Mozos, C. Stachniss, W. Burgard, "Supervised learning
       of places from range data using AdaBoost", ICRA 2005.
    .. [2] L. Shi, S. Kodagoda, R. Ranasinghe, "Towards generalization of
       semi-supervised place classification over generalized Voronoi graph",
       Robotics and Autonomous Systems, 2013.
    .. [3] M.-K. Hu, "Visual pattern recognition by moment invariants", IRE
       Trans. Information Theory, 1962.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn_gvgplace.baselines import LaserScanFeatures
    >>> scans = np.full((2, 180), 2.0)      # a round room of radius 2 m
    >>> scans[1, 60:120] = np.inf           # a door: 60 beams without return
    >>> features = LaserScanFeatures().fit_transform(scans)
    >>> features.shape
    (2, 36)
    >>> names = LaserScanFeatures().fit(scans).get_feature_names_out()
    >>> row = dict(zip(names, features[0]))
    >>> round(float(row["area"]), 3)   # ~ half a disc of radius 2 (2 pi)
    6.248
    >>> int(row["gap_count_1"]), int(dict(zip(names, features[1]))["gap_count_1"])
    (0, 2)
    """

    _parameter_constraints: dict = {
        "max_range": [Interval(Real, 0, None, closed="neither")],
        "fov": [Interval(Real, 0, _TWO_PI, closed="right"), None],
        "cap_range": [Interval(Real, 0, None, closed="neither")],
        "gap_thresholds": ["array-like"],
    }

    def __init__(
        self,
        *,
        max_range=DEFAULT_MAX_RANGE,
        fov=None,
        cap_range=5.0,
        gap_thresholds=(0.5, 1.0, 2.0),
    ):
        self.max_range = max_range
        self.fov = fov
        self.cap_range = cap_range
        self.gap_thresholds = gap_thresholds

    @_fit_context(prefer_skip_nested_validation=True)
    def fit(self, X, y=None):
        """Validate the parameters and the scans; nothing is learnt.

        Parameters
        ----------
        X : array-like of shape (n_scans, n_beams)
            Ranges in metres, ``inf`` or beyond ``max_range`` = no return.
        y : None
            Ignored.

        Returns
        -------
        self : LaserScanFeatures
            This transformer.
        """
        X = self._validate_scans(X, reset=True)
        self._check_thresholds()
        self._geometry(X.shape[1])
        return self

    def transform(self, X):
        """Compute the features of each scan.

        Parameters
        ----------
        X : array-like of shape (n_scans, n_beams)
            Ranges in metres, ``inf`` or beyond ``max_range`` = no return.

        Returns
        -------
        features : ndarray of shape (n_scans, n_features_out)
            One row per scan, columns named by :meth:`get_feature_names_out`.
        """
        X = self._validate_scans(X, reset=False)
        thresholds = self._check_thresholds()
        return _scan_features(
            X,
            max_range=float(self.max_range),
            cap_range=float(self.cap_range),
            thresholds=thresholds,
            geometry=self._geometry(X.shape[1]),
        )

    def get_feature_names_out(self, input_features=None):
        """Names of the output features.

        Parameters
        ----------
        input_features : array-like of str or None, default=None
            Only checked against the names seen in :meth:`fit`, if any.

        Returns
        -------
        feature_names_out : ndarray of str objects
            The feature names, in output order (see the class notes).
        """
        # The names do not depend on the input: no fit needed (stateless).
        _check_feature_names_in(self, input_features, generate_names=False)
        return np.asarray(self._feature_names(), dtype=object)

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.requires_fit = False
        # Ranges are lengths: negative values are rejected.
        tags.input_tags.positive_only = True
        return tags

    # -- helpers --------------------------------------------------------

    def _feature_names(self):
        gaps = [f"gap_count_{t:g}" for t in self._check_thresholds()]
        return _BEAM_NAMES_HEAD + gaps + _BEAM_NAMES_TAIL + _POLYGON_NAMES

    def _check_thresholds(self):
        try:
            t = np.asarray(self.gap_thresholds, dtype=float)
        except (TypeError, ValueError):
            t = np.empty(0)
        if (
            t.ndim != 1
            or t.size == 0
            or not np.all(np.isfinite(t))
            or np.any(t < 0)
            or np.unique(t).size != t.size
        ):
            raise ValueError(
                "gap_thresholds must be a non-empty 1-D sequence of distinct, "
                "finite, non-negative ranges in metres, got "
                f"{self.gap_thresholds!r}."
            )
        return t

    def _validate_scans(self, X, reset):
        X = validate_data(
            self,
            X,
            reset=reset,
            dtype=np.float64,
            ensure_all_finite=False,  # inf = no return; NaN is checked below
        )
        if X.shape[1] < 2:
            raise ValueError(
                f"LaserScanFeatures needs at least 2 beams per scan; got "
                f"{X.shape[1]} feature(s) (shape={X.shape})."
            )
        check_ranges(X, name="LaserScanFeatures", row_name="scan")
        return X

    def _geometry(self, n_beams):
        """Return (theta, step, full) for scans of ``n_beams`` beams."""
        if self.fov is None:
            fov = np.deg2rad(n_beams)
            if fov > _TWO_PI + 1e-9:
                raise ValueError(
                    f"fov=None assumes one degree per beam, but X has {n_beams} "
                    "beams (more than 360); pass the field of view as fov."
                )
        else:
            fov = float(self.fov)
        full = bool(np.isclose(fov, _TWO_PI, rtol=0.0, atol=1e-9))
        step = fov / n_beams
        theta = -fov / 2.0 + (np.arange(n_beams) + 0.5) * step
        return theta, step, full


def _pairs(b, full):
    """Consecutive pairs (b_k, b_{k+1}); circular for a full scan."""
    if full:
        return b, np.roll(b, -1, axis=1)
    return b[:, :-1], b[:, 1:]


def _mean_std(v):
    mean = v.mean(axis=1)
    # Two-pass: the deviation is taken around this quantity's own mean.
    std = np.sqrt(np.mean((v - mean[:, None]) ** 2, axis=1))
    return mean, std


def _minima(b, theta, step, full):
    """Distance and angle between the two smallest local minima."""
    n, m = b.shape
    if full:
        left, right = np.roll(b, 1, axis=1), np.roll(b, -1, axis=1)
    else:
        pad = np.full((n, 1), np.inf)
        left = np.concatenate([pad, b[:, :-1]], axis=1)
        right = np.concatenate([b[:, 1:], pad], axis=1)
    values = np.where((b < left) & (b <= right), b, np.inf)
    rows = np.arange(n)
    i1 = np.argmin(values, axis=1)
    values[rows, i1] = np.inf
    i2 = np.argmin(values, axis=1)
    valid = np.isfinite(values[rows, i2])
    b1, b2 = b[rows, i1], b[rows, i2]
    t1, t2 = theta[i1], theta[i2]
    dist = np.hypot(
        b1 * np.cos(t1) - b2 * np.cos(t2), b1 * np.sin(t1) - b2 * np.sin(t2)
    )
    angle = np.abs(i1 - i2) * step
    if full:
        angle = np.minimum(angle, _TWO_PI - angle)
    return np.where(valid, dist, 0.0), np.where(valid, angle, 0.0)


def _rowdot(a, b):
    return np.einsum("ij,ij->i", a, b)


def _polygon_moments(x0, y0, x1, y1, c):
    """Region moments m_pq (p + q <= 3) of polygons by Green's theorem.

    Each polygon is given by its directed edges (x0, y0) -> (x1, y1), arrays
    of shape (n, e), with ``c = x0 * y1 - x1 * y0``; edges with c = 0 (those
    through the origin) may be left out. Returns a dict of (n,) arrays.
    """
    xx, x1x1, xx1 = x0 * x0, x1 * x1, x0 * x1
    yy, y1y1, yy1 = y0 * y0, y1 * y1, y0 * y1
    sx, sy = x0 + x1, y0 + y1
    return {
        "00": c.sum(axis=1) / 2.0,
        "10": _rowdot(c, sx) / 6.0,
        "01": _rowdot(c, sy) / 6.0,
        "20": _rowdot(c, xx + xx1 + x1x1) / 12.0,
        "02": _rowdot(c, yy + yy1 + y1y1) / 12.0,
        "11": _rowdot(c, sx * sy + x0 * y0 + x1 * y1) / 24.0,
        "30": _rowdot(c, sx * (xx + x1x1)) / 20.0,
        "03": _rowdot(c, sy * (yy + y1y1)) / 20.0,
        "21": _rowdot(c, xx * (3 * y0 + y1) + 2 * xx1 * sy + x1x1 * (y0 + 3 * y1))
        / 60.0,
        "12": _rowdot(c, yy * (3 * x0 + x1) + 2 * yy1 * sx + y1y1 * (x0 + 3 * x1))
        / 60.0,
    }


def _central_moments(m, cx, cy):
    """Central moments from raw moments and the centroid (binomial shift)."""
    a = m["00"]
    return {
        "00": a,
        "20": m["20"] - a * cx * cx,
        "02": m["02"] - a * cy * cy,
        "11": m["11"] - a * cx * cy,
        "30": m["30"] - 3 * cx * m["20"] + 2 * a * cx**3,
        "03": m["03"] - 3 * cy * m["02"] + 2 * a * cy**3,
        "21": m["21"] - 2 * cx * m["11"] - cy * m["20"] + 2 * a * cx * cx * cy,
        "12": m["12"] - 2 * cy * m["11"] - cx * m["02"] + 2 * a * cx * cy * cy,
    }


def _hu_moments(mu):
    """Hu's seven invariants from central moments ``mu`` (dict of arrays)."""
    a = mu["00"]
    safe = np.where(a > 0, a, 1.0)
    eta = {k: v / safe ** (1 + (int(k[0]) + int(k[1])) / 2) for k, v in mu.items()}
    n20, n02, n11 = eta["20"], eta["02"], eta["11"]
    n30, n03, n21, n12 = eta["30"], eta["03"], eta["21"], eta["12"]
    s1, s2 = n30 + n12, n21 + n03
    d1, d2 = n30 - 3 * n12, 3 * n21 - n03
    hu = np.stack(
        [
            n20 + n02,
            (n20 - n02) ** 2 + 4 * n11**2,
            d1**2 + d2**2,
            s1**2 + s2**2,
            d1 * s1 * (s1**2 - 3 * s2**2) + d2 * s2 * (3 * s1**2 - s2**2),
            (n20 - n02) * (s1**2 - s2**2) + 4 * n11 * s1 * s2,
            d2 * s1 * (s1**2 - 3 * s2**2) - d1 * s2 * (3 * s1**2 - s2**2),
        ],
        axis=1,
    )
    return hu


# Rows per block: keeps the temporaries of one block in cache.
_BLOCK_ELEMENTS = 1 << 18


def _scan_features(X, *, max_range, cap_range, thresholds, geometry):
    """Features of every scan, vectorised over blocks of scans."""
    n, m = X.shape
    step = max(1, _BLOCK_ELEMENTS // m)
    parts = [
        _block_features(X[i : i + step], max_range, cap_range, thresholds, geometry)
        for i in range(0, n, step)
    ]
    return np.concatenate(parts, axis=0)


def _block_features(X, max_range, cap_range, thresholds, geometry):
    theta, step, full = geometry
    n, m = X.shape
    b = np.minimum(X, max_range)  # inf / beyond max_range = no return
    out = []

    # ---- beam statistics -------------------------------------------------
    bk, bk1 = _pairs(b, full)
    d = np.abs(bk1 - bk)
    capped = np.minimum(b, cap_range)
    ck, ck1 = _pairs(capped, full)
    cd = np.abs(ck1 - ck)
    beam_mean, beam_std = _mean_std(b)
    out += [beam_mean, beam_std, *_mean_std(d)]
    out += [*_mean_std(capped), *_mean_std(cd)]
    out += [(d > t).sum(axis=1).astype(float) for t in thresholds]

    lo, hi = np.minimum(bk, bk1), np.maximum(bk, bk1)
    ratio = np.where(hi > 0, lo / np.where(hi > 0, hi, 1.0), 1.0)
    out += [*_mean_std(ratio)]

    var = beam_std**2
    flat = var <= 1e-24 * np.maximum(beam_mean**2, np.finfo(float).tiny)
    dev2 = (b - beam_mean[:, None]) ** 2
    m4 = _rowdot(dev2, dev2) / m
    out.append(np.where(flat, 0.0, m4 / np.where(flat, 1.0, var**2) - 3.0))

    bmax = b.max(axis=1)
    pos = bmax > 0
    safe_max = np.where(pos, bmax, 1.0)
    out += [
        np.where(pos, beam_mean / safe_max, 1.0),
        np.where(pos, beam_std / safe_max, 0.0),
    ]
    out += [*_minima(b, theta, step, full)]

    # ---- polygon of the end-points ---------------------------------------
    # Chords between consecutive end-points, in a form without cancellation:
    # |p_{k+1} - p_k|^2 = (b_{k+1} - b_k)^2 + 4 b_k b_{k+1} sin^2(step / 2).
    bb1 = bk * bk1
    perimeter = np.sqrt(d * d + (4.0 * np.sin(step / 2.0) ** 2) * bb1).sum(axis=1)
    if not full:  # closed through the sensor origin: two radial edges
        perimeter += b[:, 0] + b[:, -1]
    px, py = b * np.cos(theta), b * np.sin(theta)
    x0, x1 = _pairs(px, full)
    y0, y1 = _pairs(py, full)
    # Edges through the origin have zero cross product and add no moment.
    raw = _polygon_moments(x0, y0, x1, y1, np.sin(step) * bb1)
    area = raw["00"]
    degenerate = area <= 1e-12 * perimeter**2
    safe_a = np.where(degenerate, 1.0, area)
    if full:
        vx, vy = px.mean(axis=1), py.mean(axis=1)
    else:  # the origin is a vertex too
        vx, vy = px.sum(axis=1) / (m + 1), py.sum(axis=1) / (m + 1)
    cx = np.where(degenerate, vx, raw["10"] / safe_a)
    cy = np.where(degenerate, vy, raw["01"] / safe_a)
    mu = _central_moments(raw, cx, cy)
    area = np.where(degenerate, 0.0, area)
    mu["00"] = area

    radius = np.hypot(px - cx[:, None], py - cy[:, None])
    if not full:
        radius = np.concatenate([np.hypot(cx, cy)[:, None], radius], axis=1)
    cd_mean, cd_std = _mean_std(radius)
    r_max = radius.max(axis=1)

    cov_a, cov_c, cov_b = mu["20"] / safe_a, mu["02"] / safe_a, mu["11"] / safe_a
    half_tr = (cov_a + cov_c) / 2.0
    disc = np.hypot((cov_a - cov_c) / 2.0, cov_b)
    lam1 = np.maximum(half_tr + disc, 0.0)
    lam2 = np.clip(half_tr - disc, 0.0, lam1)
    good = ~degenerate & (lam1 > 0)
    safe_l1 = np.where(good, lam1, 1.0)
    hu = np.where(degenerate[:, None], 0.0, _hu_moments(mu))

    safe_p = np.where(perimeter > 0, perimeter, 1.0)
    safe_r = np.where(r_max > 0, r_max, 1.0)
    out += [
        area,
        perimeter,
        np.where(perimeter > 0, area / safe_p, 0.0),
        cd_mean,
        cd_std,
        np.where(good, 2.0 * np.sqrt(lam1), 0.0),
        np.where(good, 2.0 * np.sqrt(lam2), 0.0),
        np.where(good, np.sqrt(lam2 / safe_l1), 0.0),
        *hu.T,
        np.where(degenerate, 0.0, 4.0 * np.pi * area / safe_p**2),
        np.where(good, np.sqrt(np.clip(1.0 - lam2 / safe_l1, 0.0, 1.0)), 0.0),
        np.where(degenerate, 0.0, area / (np.pi * safe_r**2)),
    ]
    return np.column_stack(out)
