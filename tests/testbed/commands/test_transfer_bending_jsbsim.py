"""Bending under load on S-turns flown in JSBSim: the bending states keep mu honest.

The A-4's pylon bends 3 mrad/g and its S-turns pull up to ~2 g. Measured on 60 s, seeds
0-3: without bending states the filter reads the steady bending as mounting misalignment,
mu_y 7.6'-9.3' off with a sigma of 0.8'-1.0' (velocity+attitude and attitude matching). With
them (the fly run's default: prior the larger of its own |b| and 1 mrad/g) every mu axis is
inside 2.2 sigma and the bending estimate b_y is -1.5 to -3.4 mrad/g with sigma 0.5
(truth -3). The 737's S-turn (1 mrad/g, +-30 deg) is weakly affected: errors within
1.8 sigma either way.
"""

from __future__ import annotations

import numpy as np
import pytest

from aircraft_scenarios import apply_overrides, load_scenario
from testbed.commands.transfer import run_transfer
from testbed.commands.transfer_inputs import inputs_from_products
from testbed.flight.simulate import fly_truth
from testbed.synth.run import synthesize_run
from sinsalign.units import MRAD

pytestmark = pytest.mark.slow          # every test here flies JSBSim


@pytest.mark.parametrize("scenario, scheme", [("fighter-s-turn", "velocity+attitude"),
                                              ("fighter-s-turn", "attitude"),
                                              ("s-turn", "velocity+attitude")])
def test_bending_states_keep_mu_honest_on_s_turns(scenario, scheme):
    base = apply_overrides(load_scenario(scenario), ["duration_s=60"])
    flight = fly_truth(base)
    b_true = np.asarray(base.sensors.flexure.bending_rad_per_g)
    for seed in range(4):
        spec = apply_overrides(base, [f"sensors.seed={seed}"])
        res = run_transfer(inputs_from_products(synthesize_run(spec, flight.copy()), spec),
                           scheme, 0.1)
        assert res.bending is not None
        ratio = np.abs(res.mu_error[-1]) / res.sigma_mu[-1]
        assert np.all(ratio < 3.0), (seed, ratio)
        b_ratio = np.abs(res.bending[-1] - b_true) / res.sigma_bending[-1]
        assert np.all(b_ratio < 3.0), (seed, res.bending[-1] / MRAD)
