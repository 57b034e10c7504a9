"""WGS-84 earth model against closed-form and published values."""

import numpy as np
import pytest

from sinsalign import earth


def test_somigliana_gravity_at_equator_and_pole():
    # WGS-84 defining values: 9.7803253359 at the equator, 9.8321849378 at the poles.
    assert earth.gravity_somigliana(0.0, 0.0) == pytest.approx(9.7803253359, abs=1e-10)
    assert earth.gravity_somigliana(np.pi / 2, 0.0) == pytest.approx(9.8321849378, abs=1e-9)


def test_free_air_gradient_is_about_3_086_um_s2_per_metre():
    g0 = earth.gravity_somigliana(np.radians(45.0), 0.0)
    g1 = earth.gravity_somigliana(np.radians(45.0), 1000.0)
    assert (g0 - g1) / 1000.0 == pytest.approx(3.086e-6, rel=2e-3)


@pytest.mark.parametrize("lat_deg", [0.0, 34.0, -60.0, 89.0])
def test_j2_gravity_differs_from_normal_gravity_by_the_j4_term(lat_deg):
    # The normal field holds every zonal term; a J2-only field lacks the J4 one,
    # GM/a^2 * J4-sized * P4(sin L): 1.2e-4 m/s^2 at the poles, 4.4e-5 at the equator.
    lat = np.radians(lat_deg)
    g_n = earth.gravity_n(lat, 0.3, 500.0, "j2")
    s2 = np.sin(lat) ** 2
    p4 = (35 * s2**2 - 30 * s2 + 3) / 8
    assert -g_n[2] - earth.gravity_somigliana(lat, 500.0) == pytest.approx(-1.19e-4 * p4, abs=1e-5)
    # ... and it is not quite normal to the ellipsoid: the J4 term's horizontal part,
    # GM/a^2 * |J4| * max(P4'(sin L) cos L) ~ 6.5e-5 m/s^2 (1.4 arcsec of deflection).
    assert abs(g_n[0]) < 1e-12 and abs(g_n[1]) < 7e-5


def test_radii_closed_form_at_equator_and_pole():
    R_M, R_N = earth.radii(0.0)
    assert R_N == pytest.approx(earth.A) and R_M == pytest.approx(earth.A * (1 - earth.E2))
    R_M, R_N = earth.radii(np.pi / 2)
    assert R_M == pytest.approx(R_N) and R_N == pytest.approx(earth.A**2 / earth.B)


def test_geodetic_ecef_round_trip_everywhere():
    rng = np.random.default_rng(0)
    lat = rng.uniform(-np.pi / 2, np.pi / 2, 1000)
    lon = rng.uniform(-np.pi, np.pi, 1000)
    h = rng.uniform(-500.0, 20000.0, 1000)
    lat2, lon2, h2 = earth.ecef_to_geodetic(earth.geodetic_to_ecef(lat, lon, h))
    np.testing.assert_allclose(lat2, lat, atol=1e-12)
    np.testing.assert_allclose(np.cos(lon2 - lon), 1.0, atol=1e-12)
    np.testing.assert_allclose(h2, h, atol=1e-6)


def test_earth_rate_projection():
    w = earth.omega_ie_n(np.radians(30.0))
    np.testing.assert_allclose(w, [0.0, earth.OMEGA_IE * np.sqrt(3) / 2, earth.OMEGA_IE / 2])


def test_C_ne_columns_are_east_north_up():
    C = earth.C_ne(0.0, 0.0)
    np.testing.assert_allclose(C, [[0, 0, 1], [1, 0, 0], [0, 1, 0]], atol=1e-15)
