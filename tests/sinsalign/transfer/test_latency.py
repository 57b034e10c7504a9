"""The bus latency: its measurement columns against finite differences, and its estimate."""

import numpy as np
import pytest

from sinsalign.errors import InputError
from sinsalign.rotations import rotvec_to_dcm
from sinsalign.strapdown import NavSolution
from sinsalign.transfer.latency import COLUMNS, check_latency
from sinsalign.transfer.noise import match_noise
from sinsalign.transfer.reference import MasterSource
from sinsalign.transfer.schemes import COMPONENT_MODELS
from sinsalign.transfer.windows import SegmentData
from sinsalign.units import ARCMIN

from conftest import LEVER, WEAVE, make_run, priors


def bus_nav(nav, rate_hz, latency_s=0.0):
    """The 100 Hz truth as a bus delivers it: every k-th sample, stamped latency_s late."""
    k = int(round(100.0 / rate_hz))
    return NavSolution(nav.t[::k] + latency_s, nav.lat[::k], nav.lon[::k], nav.h[::k],
                       nav.v_n[::k], nav.C_bn[::k])


@pytest.fixture(scope="module")
def weave_bus():
    slave, _, nav, _ = make_run(2, **WEAVE)
    ts = np.concatenate([[slave.t0], slave.t])[200:1201]
    return slave, MasterSource(None, bus_nav(nav, 50), ts, LEVER), ts


def _segment(source, slave, ts, shift_s, a=0, b=800):
    """SegmentData of samples a..b with the slave as its truth reference shifted 0.02 s."""
    ref, omega, dth_m, dv_m = source.at(a, b, shift_s)
    base, _, dth_s, dv_s = source.at(a, b, 0.02)
    C_sm = rotvec_to_dcm(np.array([0.3, -0.2, 0.5]) * ARCMIN)
    C_sn = base[4] @ C_sm
    return SegmentData(base[0], base[1], base[3], C_sn, *ref, omega, dth_s @ C_sm, dv_s @ C_sm,
                       dth_m, dv_m, np.diff(ts[a:b + 1]), C_sm, LEVER)


@pytest.mark.parametrize("component", sorted(COLUMNS))
def test_latency_column_is_the_reference_rate(weave_bus, component):
    """``z(L_hat + d) = z(L_hat) - d H_latency``: central differences of each component's z
    in the shift agree with its column to 1e-3 relative (second-order differences over
    10 ms slave samples; the windows are 10 samples)."""
    slave, source, ts = weave_bus
    noise = match_noise(priors(), None, "mu", 0.1)
    w1 = np.arange(10, 801, 10)
    w0 = w1 - 10
    model = COMPONENT_MODELS[component]
    d = 1e-4
    z_plus = model(_segment(source, slave, ts, 0.01 + d), w0, w1, noise).z
    z_minus = model(_segment(source, slave, ts, 0.01 - d), w0, w1, noise).z
    numeric = -(z_plus - z_minus) / (2 * d)
    column = COLUMNS[component](_segment(source, slave, ts, 0.01), w0, w1)
    scale = np.max(np.abs(numeric))
    assert scale > 0
    assert np.max(np.abs(column - numeric)) <= 1e-3 * scale, (column[:2], numeric[:2])


@pytest.mark.parametrize("value", [-0.001, 1.5, float("nan")])
def test_bad_latency_is_an_input_error(value):
    with pytest.raises(InputError, match="within"):
        check_latency(value)
