"""The ``transfer`` run kind records the consistency check of each run (never fails on it)."""

import numpy as np
import pytest

from testbed.campaigns.kinds import get_kind


@pytest.mark.slow
@pytest.mark.parametrize("handling, consistent", [("noise", True), ("none", False)])
def test_transfer_kind_records_consistent(handling, consistent):
    """Light flexure as noise is consistent (window NIS 0.8 per degree of freedom); told to
    ignore the flexure (1-2.5', 0.5 s), rate matching's window NIS is 93 (bound 14) and its
    mu errors 2.4-6.6 sigma: recorded as inconsistent, with the reason in its info."""
    kind = get_kind("transfer")
    params = kind.params.model_validate({"duration_s": 20.0, "flexure": "light",
                                         "flexure_handling": handling,
                                         "scheme": "angular-rate"})
    out = kind.run(params, np.random.default_rng(5))
    assert out.metrics["consistent"] is consistent
    reason = out.info["consistency_reason"]
    assert (reason is None) if consistent else reason.startswith("the slave does not follow")
