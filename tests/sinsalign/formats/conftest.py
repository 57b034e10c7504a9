import numpy as np
import pytest

from sinsalign.units import DPH


@pytest.fixture
def static_increments():
    """A static-looking record: 100 Hz, 2000 samples, Earth rate plus noise, g plus noise."""
    def make(n=2000, dt=0.01, seed=1):
        rng = np.random.default_rng(seed)
        w = np.array([-12.4, 0.5, 8.4]) * DPH
        f = np.array([-0.05, 0.15, 9.79])
        dtheta = w * dt + rng.normal(0, 2e-6, (n, 3))
        dv = f * dt + rng.normal(0, 2e-3, (n, 3))
        return dtheta, dv
    return make
