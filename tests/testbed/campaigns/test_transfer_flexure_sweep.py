"""The flexure sweep's parameters of the transfer run kind and the sizes of the filter-period,
flexure and master-error studies."""

import pytest

from testbed.campaigns.kinds import TransferParams
from testbed.campaigns.kinds.transfer import FLEXURE_PRESETS, OWN, scenario_spec
from testbed.campaigns.spec import CampaignError, expand, parse_campaign
from testbed.campaigns.studies import FLEXURE_SWEEP, STUDIES


def test_sweep_scales_the_presets_sigma_and_replaces_its_tau():
    light = FLEXURE_PRESETS["light"]
    got = scenario_spec(TransferParams(flexure_sigma_scale=3.0, flexure_tau_s=8.0)).sensors.flexure
    assert got.sigma_arcmin == pytest.approx([3.0 * s for s in light.sigma_arcmin])
    assert got.tau_s == (8.0, 8.0, 8.0) and got.bending_rad_per_g == light.bending_rad_per_g
    only_tau = scenario_spec(TransferParams(flexure_tau_s=2.0)).sensors.flexure
    assert only_tau.sigma_arcmin == light.sigma_arcmin and only_tau.tau_s == (2.0,) * 3
    # without the sweep's fields the preset is flown unchanged
    assert scenario_spec(TransferParams()).sensors.flexure == light


@pytest.mark.parametrize("bad", [{"flexure": OWN, "flexure_tau_s": 2.0},
                                 {"flexure_sigma_scale": -1.0}, {"flexure_tau_s": 0.0}])
def test_bad_sweep_values_are_refused_in_one_line(bad):
    with pytest.raises(CampaignError, match="flexure") as err:
        parse_campaign({"name": "x", "kind": "transfer", "fixed": bad, "grid": {}}, "test")
    assert "\\n" not in str(err.value)


def test_flexure_study_sweeps_sigma_and_tau_per_handling():
    for quick in (True, False):
        specs = expand(STUDIES["flexure"].campaigns(quick)[0])
        scales, taus = FLEXURE_SWEEP[quick]
        swept = {(s.params["flexure_sigma_scale"], s.params["flexure_tau_s"],
                  s.params["flexure_handling"]) for s in specs if s.params["flexure"] == "light"}
        assert swept == {(a, t, h) for a in scales for t in taus
                         for h in ("none", "noise", "states")}
        assert {s.params["flexure"] for s in specs} == {"rigid", "light"}
        assert all(s.params["flexure_sigma_scale"] is not None for s in specs)


def test_quick_sizes_of_the_three_studies():
    """Runs x record length [s] of the quick sizes (the full sizes' record lengths for
    comparison): filter period 128 x 60 s, flexure 78 x 60 s, master error 8 x 300 s."""
    sizes = {}
    for name in ("filter-period", "flexure", "master-error"):
        (campaign,) = STUDIES[name].campaigns(True)
        specs = expand(campaign)
        sizes[name] = (len(specs), {s.params["duration_s"] for s in specs})
    assert sizes == {"filter-period": (128, {60.0}), "flexure": (78, {60.0}),
                     "master-error": (8, {300.0})}
    (full,) = STUDIES["master-error"].campaigns(False)
    assert full.name == "master-error-600s" and {s.params["duration_s"]
                                                  for s in expand(full)} == {600.0}
