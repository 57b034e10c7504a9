"""Vibration as analytic multisines: the wing's at the slave, the airframe's at the master.

Vibration is a sum of cosines (angles and displacements, with their exact derivatives):
each discrete mode acts on all three axes with the mode's amplitude and an independent
random phase per axis; broadband vibration is a random-phase multisine of
:data:`BROADBAND_TONES` tones per axis at random frequencies in the vibration's band,
with equal amplitudes giving the configured RMS (linear: acceleration; angular: rate).
Everything is analytic in time, so it can be evaluated at any rate.

The engine-driven **airframe vibration** at the master (:func:`airframe_vibration`, from a
scenario's ``sensors.engine_vibration``) is built the same way -- the same mode and broadband
multisines -- but as a rigid-body oscillation of the master: an angle ``alpha`` and a
displacement ``d`` in master-body axes (:func:`testbed.truth.slave.vibrated_truth`), which
the slave inherits. The vibration model itself (modes, broadband RMS, band) is
:class:`sinsalign.vibration.Vibration`, in SI units.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["BROADBAND_TONES", "Multisine", "vibration_multisines", "AirframeVibration",
           "airframe_vibration", "uniform_step"]

#: Tones per axis of the broadband multisine.
BROADBAND_TONES = 32


def uniform_step(t):
    """``t`` as a float array and its uniform step [s]; ValueError unless uniform, increasing."""
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or len(t) < 2:
        raise ValueError("t: need a 1-D array of at least 2 times")
    dt = np.diff(t)
    h = (t[-1] - t[0]) / (len(t) - 1)
    if h <= 0 or np.max(np.abs(dt - h)) > 1e-6 * h:
        raise ValueError("t: times must be uniformly spaced and increasing")
    return t, h



@dataclass
class Multisine:
    """Per-axis sums of cosines ``x_i(t) = sum_k a_ik cos(w_ik t + p_ik)``.

    Attributes
    ----------
    amplitude, omega, phase : ndarray, shape (3, K)
        Amplitudes (unit of x), angular frequencies [rad/s], phases [rad].
    """

    amplitude: np.ndarray
    omega: np.ndarray
    phase: np.ndarray

    def __add__(self, other):
        return Multisine(*(np.concatenate([a, b], axis=1) for a, b in
                           zip((self.amplitude, self.omega, self.phase),
                               (other.amplitude, other.omega, other.phase))))

    def evaluate(self, t):
        """x, x', x'' at uniformly spaced times t, each of shape (n, 3).

        The phasors ``exp(i w t_k)`` are products of a coarse and a fine table
        (``t_k = t_0 + (B b + j) h``), about sqrt(n) times fewer transcendental evaluations
        than a direct evaluation, equal to it at rounding level.
        """
        t, h = uniform_step(t)
        n = len(t)
        block = int(np.ceil(np.sqrt(n)))
        out = np.zeros((3, n, 3))
        for i in range(3):
            keep = self.amplitude[i] != 0.0
            a, w, p = self.amplitude[i, keep], self.omega[i, keep], self.phase[i, keep]
            if not len(a):
                continue
            coarse = np.exp(1j * (np.outer(t[0] + h * block * np.arange(-(-n // block)), w) + p))
            fine = np.exp(1j * np.outer(h * np.arange(block), w))
            # t_k for k = b B + j: the (b, j) product, row-major (a reshape, not a gather)
            z = (coarse[:, None, :] * fine[None, :, :]).reshape(-1, len(a))[:n]
            out[0, :, i] = z.real @ a
            out[1, :, i] = -(z.imag @ (a * w))
            out[2, :, i] = -(z.real @ (a * w**2))
        return out[0], out[1], out[2]


def _modes(rng, freqs_hz, amplitudes):
    """Each mode on all three axes, independent uniform phases per axis."""
    w = 2.0 * np.pi * np.asarray(freqs_hz, dtype=float)
    a = np.asarray(amplitudes, dtype=float)
    phase = rng.uniform(0.0, 2.0 * np.pi, (3, len(w)))
    return Multisine(np.tile(a, (3, 1)), np.tile(w, (3, 1)), phase)


def _broadband(rng, rms, band_hz):
    """Random-phase multisine in ``band_hz`` with RMS ``rms`` per axis (of x'')."""
    lo, hi = band_hz
    w = 2.0 * np.pi * rng.uniform(lo, hi, (3, BROADBAND_TONES))
    phase = rng.uniform(0.0, 2.0 * np.pi, (3, BROADBAND_TONES))
    return Multisine(rms * np.sqrt(2.0 / BROADBAND_TONES) / w**2, w, phase)


def vibration_multisines(rng, vibration):
    """Angular and linear vibration of a :class:`sinsalign.vibration.Vibration`.

    Parameters
    ----------
    rng : numpy.random.Generator
        Draws the phases and broadband frequencies (always the same number of draws for a
        given number of modes, so a seed means the same realisation whatever the amplitudes).
    vibration : sinsalign.vibration.Vibration
        Modes and broadband RMS in SI units; broadband tones lie in ``vibration.band_hz``.

    Returns
    -------
    angular : Multisine
        Vibration angle [rad].
    linear : Multisine
        Vibration displacement [m].
    """
    freqs = [m.freq_hz for m in vibration.modes]
    w = 2.0 * np.pi * np.asarray(freqs, dtype=float)
    ang = _modes(rng, freqs, [m.angular_amplitude_rad for m in vibration.modes])
    lin = _modes(rng, freqs, np.asarray([m.accel_amplitude_mps2 for m in vibration.modes])
                 / w**2)
    # Broadband angular rate of RMS r is an angle multisine with amplitudes a_k = r_k / w_k.
    bb_ang = _broadband(rng, vibration.broadband_rate_rms_rad_s, vibration.band_hz)
    bb_ang.amplitude *= bb_ang.omega
    bb_lin = _broadband(rng, vibration.broadband_accel_rms_mps2, vibration.band_hz)
    return ang + bb_ang, lin + bb_lin


@dataclass
class AirframeVibration:
    """Rigid-body vibration of the master IMU, master-body (RFU) axes, at times t.

    Attributes
    ----------
    t : ndarray, shape (n,)
        Time [s].
    alpha, alpha_dot : ndarray, shape (n, 3)
        Vibration rotation vector [rad] (``C_vib = C_rigid exp([alpha x])``) and its rate.
    d, d_dot : ndarray, shape (n, 3)
        Vibration displacement of the IMU in the rigid body's axes [m] and its rate [m/s].
    """

    t: np.ndarray
    alpha: np.ndarray
    alpha_dot: np.ndarray
    d: np.ndarray
    d_dot: np.ndarray

    def every(self, factor):
        """The samples at every ``factor``-th time (bit for bit), an AirframeVibration."""
        nodes = slice(None, None, int(factor))
        return AirframeVibration(*(getattr(self, a)[nodes] for a in
                                   ("t", "alpha", "alpha_dot", "d", "d_dot")))


def airframe_vibration(t, engine_vibration, rng):
    """Airframe vibration at the master from a scenario's ``sensors.engine_vibration``.

    Parameters
    ----------
    t : ndarray, shape (n,)
        Uniformly spaced times [s].
    engine_vibration : sinsalign.vibration.Vibration
        The airframe's vibration driven by the engine(s).
    rng : numpy.random.Generator
        The ``engine_vibration`` stream (phases and broadband frequencies).

    Returns
    -------
    AirframeVibration
    """
    ang, lin = vibration_multisines(rng, engine_vibration)
    va, vl = ang.evaluate(t), lin.evaluate(t)
    return AirframeVibration(np.asarray(t, dtype=float), va[0], va[1], vl[0], vl[1])
