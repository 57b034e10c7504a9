"""Unit constants: multiply a value in the named unit to get SI (rad, m/s^2, rad/s).

``x_rad = x_arcmin * ARCMIN``; ``x_arcmin = x_rad / ARCMIN``. Every module takes its unit
constants from here, so one name has one value.
"""

import numpy as np

#: One degree [rad].
DEG = np.pi / 180.0
#: One arc-minute [rad].
ARCMIN = DEG / 60.0
#: One arc-second [rad].
ARCSEC = ARCMIN / 60.0
#: One milliradian [rad].
MRAD = 1e-3
#: One degree per hour [rad/s].
DPH = DEG / 3600.0
#: Standard gravity [m/s^2] (the unit of load factor and of "g").
G0 = 9.80665
#: One micro-g [m/s^2].
UG = G0 * 1e-6
