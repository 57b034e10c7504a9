"""Vibration multisines: exact cosine sums and derivatives, stated amplitudes and RMS."""

import numpy as np

from aircraft_scenarios.sensors import Vibration, VibrationMode
from sinsalign.vibration import BAND_HZ
from testbed.truth import vibration as vb
from sinsalign.units import ARCSEC


def test_multisine_is_the_cosine_sum_with_exact_derivatives():
    rng = np.random.default_rng(5)
    m = vb.Multisine(rng.uniform(0, 1, (3, 7)), rng.uniform(30, 190, (3, 7)),
                     rng.uniform(0, 6, (3, 7)))
    m.amplitude[1, 2] = 0.0
    t = 3.0 + np.arange(10_001) / 400.0
    x, xd, xdd = m.evaluate(t)
    for i in range(3):
        arg = np.outer(t, m.omega[i]) + m.phase[i]
        a, w = m.amplitude[i], m.omega[i]
        np.testing.assert_allclose(x[:, i], np.cos(arg) @ a, atol=1e-12)
        np.testing.assert_allclose(xd[:, i], -np.sin(arg) @ (a * w), atol=1e-10)
        np.testing.assert_allclose(xdd[:, i], -np.cos(arg) @ (a * w**2), atol=1e-8)


def test_vibration_amplitudes_and_broadband_rms():
    vib = Vibration(modes=(VibrationMode(freq_hz=12.0, accel_amplitude_mps2=0.3,
                                         angular_amplitude_arcsec=8.0),),
                    broadband_accel_rms_mps2=0.0, broadband_gyro_rms_dps=0.0)
    ang, lin = vb.vibration_multisines(np.random.default_rng(1), vib.to_si())
    t = np.arange(20_001) / 1000.0
    _, _, acc = lin.evaluate(t)
    th, _, _ = ang.evaluate(t)
    np.testing.assert_allclose(np.abs(acc).max(axis=0), 0.3, rtol=1e-3)
    np.testing.assert_allclose(np.abs(th).max(axis=0), 8.0 * ARCSEC, rtol=1e-3)

    bb = Vibration(modes=(), broadband_accel_rms_mps2=0.05, broadband_gyro_rms_dps=0.02)
    ang, lin = vb.vibration_multisines(np.random.default_rng(2), bb.to_si())
    t = np.arange(200_001) / 400.0
    f = np.fft.rfftfreq(len(t), 1 / 400.0)
    _, _, acc = lin.evaluate(t)
    _, rate, _ = ang.evaluate(t)
    # Equal-amplitude multisine: exact power sum(a^2/2) = rms^2; 500 s averages the beats.
    np.testing.assert_allclose(np.sqrt(np.mean(acc**2, axis=0)), 0.05, rtol=0.03)
    np.testing.assert_allclose(np.sqrt(np.mean(rate**2, axis=0)), np.radians(0.02), rtol=0.03)
    spec = np.abs(np.fft.rfft(acc[:, 0])) ** 2
    inside = (f >= BAND_HZ[0]) & (f <= BAND_HZ[1])
    assert spec[inside].sum() > 0.999 * spec.sum()


def test_airframe_vibration_amplitudes_and_subsampling():
    from aircraft_scenarios.sensors import EngineVibration
    ev = EngineVibration(modes=(VibrationMode(freq_hz=12.5, accel_amplitude_mps2=0.1,
                                              angular_amplitude_arcsec=2.0),))
    t = np.arange(8001) / 400.0                     # 20 s, 250 cycles of 12.5 Hz
    vib = vb.airframe_vibration(t, ev.to_si(), np.random.default_rng(5))
    w = 2 * np.pi * 12.5
    np.testing.assert_allclose(np.sqrt(2) * vib.alpha.std(axis=0), 2.0 * ARCSEC, rtol=1e-3)
    np.testing.assert_allclose(np.sqrt(2) * vib.d.std(axis=0), 0.1 / w**2, rtol=1e-3)
    np.testing.assert_allclose(vib.alpha_dot.std(axis=0), w * vib.alpha.std(axis=0),
                               rtol=1e-3)
    sub = vib.every(4)
    np.testing.assert_array_equal(sub.t, t[::4])
    np.testing.assert_array_equal(sub.d_dot, vib.d_dot[::4])
    again = vb.airframe_vibration(t, ev.to_si(), np.random.default_rng(5))
    np.testing.assert_array_equal(again.alpha, vib.alpha)
