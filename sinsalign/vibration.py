"""Vibration statistics in SI units: the one model that the truth synthesis draws from and
the transfer filter's measurement noise is computed from.

A vibration environment is a set of sinusoidal modes (each axis with its own random phase)
plus broadband vibration, uniform in frequency over :data:`BAND_HZ`. Scenario files state it in
display units (arcsec, deg/s); ``aircraft_scenarios`` converts to this model at once.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

#: Band of broadband vibration [Hz].
BAND_HZ = (5.0, 30.0)


class VibrationMode(NamedTuple):
    """A sinusoidal vibration mode, on each axis with its own random phase.

    Attributes
    ----------
    freq_hz : float
    accel_amplitude_mps2 : float
        Amplitude of the linear acceleration [m/s^2].
    angular_amplitude_rad : float
        Amplitude of the angle [rad] (rate amplitude ``2 pi f`` times this).
    """

    freq_hz: float
    accel_amplitude_mps2: float = 0.0
    angular_amplitude_rad: float = 0.0


#: Quadrature points over a broadband vibration band.
_BAND_POINTS = 2001


@dataclass(frozen=True)
class Vibration:
    """Vibration statistics for the filter's R (per axis, the same on every axis).

    The slave's own (wing) vibration is a relative motion the reference does not know; the
    master's airframe vibration, shared rigidly by both IMUs, cancels except through the
    sampled lever-arm term ``(omega_end - omega_start) x r`` (see
    :meth:`lever_arm_rate_diff_var`). A sinusoid of amplitude A at f averaged over a window
    T keeps ``A sinc(f T)`` of its amplitude, a variance ``A^2 sinc^2(f T) / 2`` over the
    random phase (a mean of n samples spaced dt: the Dirichlet kernel
    ``sin(n pi f dt) / (n sin(pi f dt))``, 1 for a single sample); broadband vibration is
    taken as uniform in frequency over ``band_hz`` (the testbed's random-phase multisine).

    Attributes
    ----------
    modes : tuple of VibrationMode
    broadband_accel_rms_mps2 : float
        RMS per axis of the broadband acceleration [m/s^2].
    broadband_rate_rms_rad_s : float
        RMS per axis of the broadband angular rate [rad/s].
    band_hz : tuple of float
        Band of the broadband vibration [Hz].
    """

    modes: tuple = ()
    broadband_accel_rms_mps2: float = 0.0
    broadband_rate_rms_rad_s: float = 0.0
    band_hz: tuple = BAND_HZ

    def __post_init__(self):
        object.__setattr__(self, "modes", tuple(self.modes))
        values = [self.broadband_accel_rms_mps2, self.broadband_rate_rms_rad_s, *self.band_hz]
        values += [v for m in self.modes for v in m]
        if not np.all(np.isfinite(values)) or np.any(np.asarray(values) < 0):
            raise ValueError("Vibration: amplitudes, RMS and frequencies must be finite, >= 0")
        if any(m.freq_hz <= 0 for m in self.modes) or not 0 < self.band_hz[0] < self.band_hz[1]:
            raise ValueError("Vibration: frequencies must be > 0 and band_hz = (lo, hi), lo < hi")

    @property
    def is_empty(self):
        """True when no mode nor broadband term has a non-zero amplitude."""
        return self.max_freq_hz == 0.0

    @property
    def max_freq_hz(self):
        """Highest frequency present [Hz] (0 without vibration)."""
        f = [m.freq_hz for m in self.modes
             if m.accel_amplitude_mps2 > 0 or m.angular_amplitude_rad > 0]
        if self.broadband_accel_rms_mps2 > 0 or self.broadband_rate_rms_rad_s > 0:
            f.append(self.band_hz[1])
        return max(f, default=0.0)

    def _sum(self, gain, mode_amp, bb_rms):
        """sum_modes amp^2 / 2 gain(f) + rms^2 mean_band gain(f), gain (m, k) of f (k,)."""
        f = np.array([m.freq_hz for m in self.modes])
        a = np.array([mode_amp(m) for m in self.modes])
        out = 0.5 * gain(f) @ a**2 if len(f) else 0.0
        if bb_rms > 0:
            fb = np.linspace(*self.band_hz, _BAND_POINTS)
            out = out + bb_rms**2 * np.trapezoid(gain(fb), fb, axis=-1) / np.ptp(fb)
        return out

    def accel_var(self, T):
        """Variance of the window mean (length T (m,)) of the linear acceleration, (m,)."""
        return self._sum(lambda f: np.sinc(np.outer(T, f)) ** 2,
                         lambda m: m.accel_amplitude_mps2, self.broadband_accel_rms_mps2)

    def rate_var(self, T):
        """Variance of the window mean of the angular rate [rad^2/s^2], (m,)."""
        return self._sum(lambda f: np.sinc(np.outer(T, f)) ** 2,
                         lambda m: 2 * np.pi * m.freq_hz * m.angular_amplitude_rad,
                         self.broadband_rate_rms_rad_s)

    def angle_var(self, n, dt):
        """Variance of the mean of n samples spaced dt of the angle [rad^2], (m,)."""
        modes = self._sum(lambda f: _dirichlet(n, dt, f) ** 2,
                          lambda m: m.angular_amplitude_rad, 0.0)
        # Broadband: angle amplitude = rate amplitude / (2 pi f).
        return modes + self._sum(lambda f: (_dirichlet(n, dt, f) / (2 * np.pi * f)) ** 2,
                                 lambda m: 0.0, self.broadband_rate_rms_rad_s)

    def velocity_var(self, n, dt):
        """Variance of the mean of n samples spaced dt of the vibration velocity, (m,)."""
        return self._sum(lambda f: (_dirichlet(n, dt, f) / (2 * np.pi * f)) ** 2,
                         lambda m: m.accel_amplitude_mps2, self.broadband_accel_rms_mps2)

    def lever_arm_rate_diff_var(self, T, dt):
        """Variance of the error of ``omega_end - omega_start`` from sampled rates [rad^2/s^2].

        The sample rates interpolate interval means with the stencil
        ``(-1, 7, 7, -1) / 12``, whose gain on a sinusoid at f is
        ``h(f) = sinc(f dt) (7 cos(pi f dt) - cos(3 pi f dt)) / 6``; the error sinusoid
        ``(h - 1) W`` (W the rate amplitude) differenced over T has the variance
        ``(h - 1)^2 W^2 (1 - cos(2 pi f T))``.
        """
        def g(f):
            x = f * dt
            h = np.sinc(x) * (7.0 * np.cos(np.pi * x) - np.cos(3.0 * np.pi * x)) / 6.0
            return 2.0 * (h - 1.0) ** 2 * (1.0 - np.cos(2 * np.pi * np.outer(T, f)))
        return self._sum(g, lambda m: 2 * np.pi * m.freq_hz * m.angular_amplitude_rad,
                         self.broadband_rate_rms_rad_s)


def _dirichlet(n, dt, f):
    """Gain (m, k) of the mean of n (m,) samples spaced dt (m,) on a sinusoid at f (k,)."""
    x = np.pi * np.outer(dt, f)
    n = np.asarray(n, dtype=float)[:, None]
    s = np.sin(x)
    return np.where(np.abs(s) > 1e-12, np.sin(n * x) / (n * np.where(s == 0, 1.0, s)), 1.0)
