"""biomorph.Surface (python/src/surface_bindings.cc): the plugin's charts and their geometric
parameters (thesis eqs. 1.39-1.41) against closed forms and finite differences."""

import math

import numpy as np
import pytest

from biomorph._biomorph import Surface, SurfaceError

R, A, C = 0.028, 0.02, 0.035   # sphere radius, spheroid semi-axes
SURFACES = {
    "plane": ("plane", [0.05, 0.05], (0.01, -0.02)),
    "sphere": ("sphere", [R], (0.7, -0.4)),
    "cylinder": ("cylinder", [0.008, 0.008], (0.3, 0.002)),
    "ellipsoid": ("ellipsoid", [A, C], (1.1, 0.5)),
    "saddle": ("saddle", [0.007, 30.0, 0.016], (-0.6, 0.004)),
}
ALPHAS = [(0.0, 0.0), (0.9, -0.6), (-2.5, 0.3)]


def fd(f, alpha, k, h=1e-6):
    """Central difference of f along coordinate k at alpha."""
    e = np.zeros(2)
    e[k] = h
    a = np.asarray(alpha, float)
    return (np.asarray(f(a + e)) - np.asarray(f(a - e))) / (2 * h)


@pytest.mark.parametrize("alpha", ALPHAS)
def test_a_spheres_curvature_is_the_identity_over_its_radius(alpha):
    s = Surface("sphere", [R])
    np.testing.assert_allclose(s.curvature(alpha), np.eye(2) / R, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("alpha", ALPHAS)
def test_a_spheres_metric_and_torsion_are_the_latitude_charts(alpha):
    s = Surface("sphere", [R])
    u, v = alpha
    np.testing.assert_allclose(s.metric(alpha), np.diag([R * math.cos(v), R]), rtol=1e-12)
    # The latitude circles turn with geodesic curvature tan(v) / R; the meridians are geodesics.
    np.testing.assert_allclose(s.torsion(alpha), [math.tan(v) / R, 0.0], atol=1e-9)


@pytest.mark.parametrize("alpha", ALPHAS)
def test_a_spheres_normal_is_its_point_over_the_radius(alpha):
    s = Surface("sphere", [R])
    np.testing.assert_allclose(s.normal(alpha), np.asarray(s.point(alpha)) / R, atol=1e-15)


@pytest.mark.parametrize("alpha", ALPHAS)
def test_a_cylinder_curves_around_its_axis_only(alpha):
    s = Surface("cylinder", [0.008])
    np.testing.assert_allclose(s.curvature(alpha), np.diag([1 / 0.008, 0.0]), atol=1e-9)
    np.testing.assert_allclose(s.normal(alpha), [math.cos(alpha[0]), math.sin(alpha[0]), 0.0], atol=1e-15)


def test_a_spheroid_at_its_equator_has_the_circles_and_the_meridians_curvatures():
    s = Surface("ellipsoid", [A, C])
    # Along the equator 1/a; along the meridian, the ellipse's curvature at its end a / c^2.
    np.testing.assert_allclose(s.curvature((0.4, 0.0)), np.diag([1 / A, A / C ** 2]), rtol=1e-12)


def test_a_saddle_at_its_waist_is_convex_around_and_concave_along_its_axis():
    r_c, a = 0.007, 30.0
    s = Surface("saddle", [r_c, a, 0.016])
    np.testing.assert_allclose(s.curvature((1.0, 0.0)), np.diag([1 / r_c, -2 * a]), rtol=1e-12)


def test_a_plane_is_flat():
    s = Surface("plane", [])
    np.testing.assert_allclose(s.curvature((0.3, -2.0)), np.zeros((2, 2)), atol=0)
    np.testing.assert_allclose(s.normal((0.3, -2.0)), [0, 0, 1], atol=0)


@pytest.mark.parametrize("name", SURFACES)
def test_the_chart_derivatives_are_the_finite_differences_of_the_point(name):
    kind, params, alpha = SURFACES[name]
    s = Surface(kind, params)
    c = s.chart(alpha)
    scale = max(params) if params else 1.0
    for k, key in enumerate(("c_u", "c_v")):
        np.testing.assert_allclose(c[key], fd(s.point, alpha, k), atol=1e-7 * scale)
    np.testing.assert_allclose(c["c_uu"], fd(lambda a: s.chart(a)["c_u"], alpha, 0), atol=1e-6 * scale)
    np.testing.assert_allclose(c["c_uv"], fd(lambda a: s.chart(a)["c_u"], alpha, 1), atol=1e-6 * scale)
    np.testing.assert_allclose(c["c_vv"], fd(lambda a: s.chart(a)["c_v"], alpha, 1), atol=1e-6 * scale)


@pytest.mark.parametrize("name", SURFACES)
def test_the_normal_is_orthogonal_to_the_charts_finite_difference_derivatives(name):
    kind, params, alpha = SURFACES[name]
    s = Surface(kind, params)
    n = np.asarray(s.normal(alpha))
    for k in (0, 1):
        d = fd(s.point, alpha, k)
        assert abs(n @ d) < 1e-8 * np.linalg.norm(d)
    assert abs(np.linalg.norm(n) - 1.0) < 1e-14


@pytest.mark.parametrize("name", SURFACES)
def test_the_gauss_frame_is_a_rotation_at_the_point_with_the_normal_last(name):
    kind, params, alpha = SURFACES[name]
    s = Surface(kind, params)
    R_SC, p_SC = s.gauss_frame(alpha)
    np.testing.assert_allclose(R_SC.T @ R_SC, np.eye(3), atol=1e-14)
    assert np.linalg.det(R_SC) == pytest.approx(1.0, abs=1e-14)
    np.testing.assert_allclose(R_SC[:, 2], s.normal(alpha), atol=1e-15)
    np.testing.assert_allclose(p_SC, s.point(alpha), atol=0)
    c = s.chart(alpha)
    np.testing.assert_allclose(R_SC[:, 0], c["c_u"] / np.linalg.norm(c["c_u"]), atol=1e-15)


@pytest.mark.parametrize("name", SURFACES)
def test_the_curvature_is_the_normals_turning_along_the_chart(name):
    # K = [x y]^T [n_u/|c_u|, n_v/|c_v|] (eq. 1.41), the normal's derivative by finite difference.
    kind, params, alpha = SURFACES[name]
    s = Surface(kind, params)
    R_SC, _ = s.gauss_frame(alpha)
    M = s.metric(alpha)
    dn = np.column_stack([fd(s.normal, alpha, 0) / M[0, 0], fd(s.normal, alpha, 1) / M[1, 1]])
    np.testing.assert_allclose(s.curvature(alpha), R_SC[:, :2].T @ dn, atol=1e-5 * np.abs(s.curvature(alpha)).max()
                               + 1e-9)


@pytest.mark.parametrize("name", ["sphere", "cylinder", "ellipsoid"])
def test_projecting_a_point_off_the_surface_returns_its_foot(name):
    kind, params, alpha = SURFACES[name]
    s = Surface(kind, params)
    p = np.asarray(s.point(alpha)) + 0.003 * np.asarray(s.normal(alpha))
    np.testing.assert_allclose(s.project(p, (alpha[0] + 0.05, alpha[1] - 0.05)), alpha, atol=1e-8)


@pytest.mark.parametrize("kind, params, words", [
    ("sphere", [-0.01], "-0.01"),
    ("sphere", [0.01, 0.02], "2 parameters"),
    ("torus", [0.01], "torus"),
])
def test_a_bad_surface_is_a_clear_error(kind, params, words):
    with pytest.raises(SurfaceError, match=words):
        Surface(kind, params)
    assert issubclass(SurfaceError, ValueError)


def test_the_sphere_has_a_second_chart_with_its_poles_on_the_first_ones_equator():
    """The atlas the plugin switches to near a pole: the same sphere, poles on S's x axis."""
    sphere = Surface("sphere", [R])
    (other,) = sphere.alternative_charts
    assert other.kind == "sphere"
    assert np.allclose(other.point((0.0, math.pi / 2)), (R, 0.0, 0.0), atol=1e-17)
    # Chart 0's pole is on chart 1's equator: regular there.
    alpha = other.project((0.0, 0.0, R), (0.0, 0.0))
    assert np.allclose(other.point(alpha), (0.0, 0.0, R), atol=1e-17)
    assert other.regularity(alpha) == pytest.approx(1.0, abs=1e-15)
    assert sphere.regularity((0.3, 1.0)) == pytest.approx(math.cos(1.0), abs=1e-15)
    for kind, params, _ in SURFACES.values():
        if kind not in ("sphere", "ellipsoid"):
            assert Surface(kind, params).alternative_charts == []


def test_the_ellipsoid_has_a_conformal_second_chart_regular_at_its_poles():
    """The spheroid's atlas: the unit sphere's turned chart mapped conformally onto the spheroid
    (plugin/surfaces/spheroid_conformal.h): orthogonal, on the spheroid, regular at its poles."""
    spheroid = Surface("ellipsoid", [A, C])
    (other,) = spheroid.alternative_charts
    assert other.kind == "ellipsoid"
    assert np.allclose(other.point((0.0, math.pi / 2)), (A, 0.0, 0.0), atol=1e-17)
    for pole in ((0.0, 0.0, C), (0.0, 0.0, -C)):
        alpha = other.project(pole, (0.0, 0.0))
        assert np.allclose(other.point(alpha), pole, atol=1e-17)
        assert other.regularity(alpha) == pytest.approx(1.0, abs=1e-15)
        np.testing.assert_allclose(other.normal(alpha), np.sign(pole[2]) * np.array([0.0, 0.0, 1.0]), atol=1e-12)
    for alpha in ALPHAS:
        p = other.point(alpha)
        assert p[0] ** 2 / A ** 2 + p[1] ** 2 / A ** 2 + p[2] ** 2 / C ** 2 == pytest.approx(1.0, abs=1e-14)
        d = other.chart(alpha)
        assert abs(np.dot(d["c_u"], d["c_v"])) <= 1e-14 * np.linalg.norm(d["c_u"]) * np.linalg.norm(d["c_v"])
        # The same point in the latitude chart has the same normal and principal curvatures.
        beta = spheroid.project(p, (0.0, 0.0))
        np.testing.assert_allclose(spheroid.point(beta), p, atol=1e-16)
        np.testing.assert_allclose(spheroid.normal(beta), other.normal(alpha), atol=1e-13)
        np.testing.assert_allclose(np.linalg.eigvalsh(spheroid.curvature(beta)),
                                   np.linalg.eigvalsh(other.curvature(alpha)), rtol=1e-11)
    # Regularity: cos of the conformal latitude, 1 on the equator, 0 at the pole.
    assert spheroid.regularity((0.3, 0.0)) == pytest.approx(1.0, abs=1e-15)
    assert spheroid.regularity((0.3, math.pi / 2)) == pytest.approx(0.0, abs=1e-15)
