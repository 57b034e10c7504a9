"""Allan deviation and noise fit: the definition, honest intervals, each term recovered.

Synthetic noise (rate units, per sample of interval dt):
- white rate noise of density N: increments ``N sqrt(dt) w``;
- flicker rate noise of coefficient B (two-sided PSD ``B^2 / (2 pi f)``): white noise of
  standard deviation B through the fractional-difference filter ``(1 - z^-1)^(-1/2)``
  (Kasdin and Walter 1992: impulse response ``h_0 = 1, h_k = h_{k-1} (k - 1/2) / k``), whose
  PSD is ``B^2 dt / |2 sin(pi f dt)|``, i.e. ``B^2 / (2 pi f)`` well below the Nyquist rate;
- rate random walk of density K: the running sum of ``K sqrt(dt) w``.
"""

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.signal import fftconvolve

from sinsalign.errors import InputError
from sinsalign.io import ImuRecord
from sinsalign.sensors.allan import MIN_SAMPLES, allan_deviation, imu_allan
from sinsalign.sensors.noise_fit import TERMS, fit_noise, gm_allan_peak
from sinsalign.sensors.noise_grade import fit_curves, grade_from_noise, noise_table
from sinsalign.sensors.grades import GRADES
from sinsalign.units import DEG, DPH, UG


def flicker(rng, n, b):
    """Flicker rate noise (n,) of coefficient ``b`` (module notes)."""
    k = np.arange(1, n)
    h = np.concatenate([[1.0], np.cumprod((k - 0.5) / k)])
    return fftconvolve(rng.normal(0.0, b, n), h)[:n]


def noise_increments(rng, n, dt, white, flick, walk):
    """Increments (n,) of white + flicker + random-walk rate noise (module notes)."""
    rate = flicker(rng, n, flick) + np.cumsum(rng.normal(0.0, 1.0, n)) * np.sqrt(dt) * walk
    return rng.normal(0.0, 1.0, n) * white * np.sqrt(dt) + rate * dt


def test_overlapping_adev_is_the_definition():
    rng = np.random.default_rng(1)
    dt = 0.01
    inc = rng.normal(0.0, 1.0, 300) * 1e-3 + 2e-4
    curve = allan_deviation(inc, dt)
    x = np.concatenate([[0.0], np.cumsum(inc)])
    for tau, adev in zip(curve.tau_s, curve.adev):
        m = int(round(tau / dt))
        d2 = x[2 * m:] - 2.0 * x[m:-m] + x[:-2 * m]
        assert adev == pytest.approx(np.sqrt(np.mean(d2**2) / (2.0 * tau**2)), rel=1e-10)
    assert curve.tau_s[0] == pytest.approx(dt) and curve.tau_s[-1] <= 150 * dt
    assert np.all(np.diff(curve.tau_s) > 0)


def test_white_noise_intervals_cover_the_truth():
    """Over 300 seeds, the 95 % intervals of white noise's Allan deviation N / sqrt(tau) and
    of its fitted N each cover the truth about 95 % of the time; N has no bias."""
    n, dt, density = 4000, 0.01, 2.0
    hits, n_hits, n_errors = [], [], []
    for seed in range(300):
        c = allan_deviation(np.random.default_rng(seed).normal(0.0, 1.0, n) * density
                            * np.sqrt(dt), dt)
        truth = density / np.sqrt(c.tau_s)
        hits.append((c.lo <= truth) & (truth <= c.hi))
        white = fit_noise(c).coefficients["white"]
        n_hits.append(white.lo <= density <= white.hi)
        n_errors.append(white.value / density - 1.0)
    coverage = np.mean(hits, axis=0)
    # 300 seeds: a binomial 0.95 falls below 0.915 with probability 0.3 %.
    assert coverage.min() >= 0.915, coverage
    assert coverage.mean() >= 0.95
    assert np.mean(n_hits) >= 0.915
    # Read at 3 samples: 1.7 % standard deviation, so the mean of 300 is within 0.3 %.
    assert abs(np.mean(n_errors)) < 0.003 and np.std(n_errors) < 0.025


def test_gm_peak_matches_the_psd_integral():
    tau_over_t, peak = gm_allan_peak()
    sigma, corr = 1.0, 1.0
    tau = tau_over_t * corr

    def integrand(f):                 # one-sided PSD times the Allan transfer function
        psd = 4.0 * sigma**2 * corr / (1.0 + (2.0 * np.pi * f * corr)**2)
        return 2.0 * psd * np.sin(np.pi * f * tau)**4 / (np.pi * f * tau)**2

    avar = quad(integrand, 0.0, np.inf, limit=400)[0]
    assert peak == pytest.approx(np.sqrt(avar), rel=1e-6)
    assert tau_over_t == pytest.approx(1.89, abs=0.01)


# The "must show": a record of 2^20 samples at 2 Hz (6 days) whose terms each dominate a
# part of it: white noise to about 9 s, flicker to about 100 s, random walk beyond.
DT = 0.5
N_SAMPLES = 2**20
GYRO = {"arw_deg_rth": 0.1, "bias_instability_dph": 3.0, "rrw_dph_rth": 20.0}
ACCEL = {"vrw_mps_rth": 0.06, "bias_instability_ug": 50.0, "accel_rw_ug_rts": 5.6}


@pytest.fixture(scope="module")
def synthetic_fit():
    rng = np.random.default_rng(2026)
    gyro = noise_increments(rng, N_SAMPLES, DT, GYRO["arw_deg_rth"] * DEG / 60.0,
                            GYRO["bias_instability_dph"] * DPH, GYRO["rrw_dph_rth"] * DPH / 60.0)
    accel = noise_increments(rng, N_SAMPLES, DT, ACCEL["vrw_mps_rth"] / 60.0,
                             ACCEL["bias_instability_ug"] * UG, ACCEL["accel_rw_ug_rts"] * UG)
    curves = {"gyro_x": allan_deviation(gyro, DT), "accel_x": allan_deviation(accel, DT)}
    return curves, fit_curves(curves)


@pytest.mark.parametrize("series, truth", [("gyro_x", GYRO), ("accel_x", ACCEL)])
def test_each_term_is_recovered_within_10_percent(synthetic_fit, series, truth):
    table = noise_table(synthetic_fit[1])[series]
    for key, value in truth.items():
        c = table[key]
        assert c["note"] == "", (key, c)
        assert c["value"] == pytest.approx(value, rel=0.10), key
        assert c["lo"] <= value <= c["hi"], (key, c)
    quant = next(k for k in table if k.startswith("quant"))
    assert table[quant]["value"] is None          # none was synthesised


def test_grade_of_the_synthetic_record(synthetic_fit):
    curves, fits = synthetic_fit
    base = GRADES["tactical"]
    grade, sources = grade_from_noise(fits, curves, base, "synthetic")
    table = noise_table(fits)
    assert grade.arw_deg_rth == pytest.approx(table["gyro_x"]["arw_deg_rth"]["value"], rel=1e-12)
    assert grade.vrw_ug_rthz == pytest.approx(ACCEL["vrw_mps_rth"] / 60.0 / UG, rel=0.10)
    assert grade.rrw_dph_rth == pytest.approx(GYRO["rrw_dph_rth"], rel=0.10)
    assert grade.accel_rw_ug_rts == pytest.approx(ACCEL["accel_rw_ug_rts"], rel=0.10)
    # The Gauss-Markov stand-in peaks at the flat part's level where the curve is lowest.
    tau_ratio, peak_ratio = gm_allan_peak()
    b = table["gyro_x"]["bias_instability_dph"]["value"]
    assert grade.gyro_bias_instability_dph * peak_ratio == pytest.approx(0.6643 * b, rel=1e-3)
    assert 9.0 < grade.gyro_bias_corr_s * tau_ratio < 1000.0
    # What one static record cannot tell comes from the base, and says so.
    assert grade.gyro_bias_dph == base.gyro_bias_dph
    assert grade.gyro_quant_rad == base.gyro_quant_rad
    assert "not identifiable" in sources["gyro_quant_rad"]
    assert "not in the Allan deviation" in sources["accel_scale_ppm"]


def test_quantisation_is_taken_out_of_a_navigation_grade_record():
    """Pulse quantisation as the project synthesises it (sinsalign.sensors.corrupt): at a few
    samples it is half of a navigation-grade gyro's Allan variance; ARW and VRW read
    without it (they would be 40 % high on the gyros otherwise)."""
    from sinsalign.sensors import ImuErrors, corrupt

    grade = GRADES["navigation"].scaled(gyro_bias_instability_dph=0.0,
                                        accel_bias_instability_ug=0.0)
    n, dt = 60_000, 0.01
    t = dt * np.arange(1, n + 1)
    # Static inputs (Earth rate, g) sweep the quantiser through many pulses per sample.
    dth = np.tile([5e-5, 3e-5, 4e-5], (n, 1)) * dt
    dv = np.tile([0.3, -0.2, 9.79], (n, 1)) * dt
    dth, dv = corrupt(t, dth, dv, ImuErrors(), grade, np.random.default_rng(11))
    table = noise_table(fit_curves(imu_allan(ImuRecord(t, dth, dv))))
    for axis in "xyz":
        arw, vrw = table[f"gyro_{axis}"]["arw_deg_rth"], table[f"accel_{axis}"]["vrw_mps_rth"]
        assert arw["value"] == pytest.approx(grade.arw_deg_rth, rel=0.10)
        assert arw["lo"] <= grade.arw_deg_rth <= arw["hi"]
        assert vrw["value"] == pytest.approx(grade.vrw_mps_rts * 60.0, rel=0.10)
        assert vrw["lo"] <= grade.vrw_mps_rts * 60.0 <= vrw["hi"]


def test_a_swaying_base_is_not_read_as_sensor_noise():
    """A 2 Hz, 0.1 mrad angular sway over white noise: at a few samples the curve is the sway,
    and a white-noise line read there would exceed the curve at one period (where a sinusoid
    averages out). Nothing is identified; the upper bounds hold the truth."""
    dt, n, density = 0.01, 100_000, 1e-5
    angle = 1e-4 * np.sin(2.0 * np.pi * dt * np.arange(n + 1) / 0.5 + 0.3)
    inc = np.diff(angle) + np.random.default_rng(0).normal(0.0, 1.0, n) * density * np.sqrt(dt)
    fit = fit_noise(allan_deviation(inc, dt))
    white = fit.coefficients["white"]
    assert white.value is None and "the model does not fit the record" in white.note
    assert density <= white.hi
    assert not any(c.identified for c in fit.coefficients.values())


def _white_record(n, dt=0.01, seed=3):
    rng = np.random.default_rng(seed)
    t = dt * np.arange(1, n + 1)
    return ImuRecord(t, rng.normal(0.0, 1e-6, (n, 3)), rng.normal(0.0, 1e-4, (n, 3)))


def test_terms_a_short_record_cannot_show_are_not_identifiable():
    curves = imu_allan(_white_record(6000))
    fit = fit_noise(curves["gyro_x"])
    assert fit.coefficients["white"].identified
    assert fit.coefficients["white"].value == pytest.approx(1e-6 / np.sqrt(0.01), rel=0.03)
    for term in ("flicker", "random_walk"):
        c = fit.coefficients[term]
        assert c.value is None and c.note == "not identifiable in a record of 60 s"
        assert c.hi > 0.0
    assert set(fit.coefficients) == set(TERMS)


def test_bad_records_are_one_line_input_errors():
    with pytest.raises(InputError, match=f"has 999 samples; .* at least {MIN_SAMPLES}"):
        imu_allan(_white_record(MIN_SAMPLES - 1))
    rec = _white_record(2000)
    t = rec.t.copy()
    t[1500:] += 0.005                                # a half-interval jump at row 1500
    with pytest.raises(InputError, match="not uniform at row 1500") as err:
        imu_allan(ImuRecord(t, rec.dtheta, rec.dv))
    assert "\n" not in str(err.value)
