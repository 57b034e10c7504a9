"""Campaign files: grid expansion, seeds, stable run ids, one-line errors; the static run kind."""

import numpy as np
import pytest
from scipy.stats import chi2

from testbed.campaigns.kinds import KINDS, StaticParams
from testbed.campaigns.spec import CampaignError, expand, load_campaign, parse_campaign
from testbed.cli import main


def _probe(**kw):
    return parse_campaign({"name": "p", "kind": "probe", "seed": 11, **kw})


def test_grid_is_union_of_products_times_seeds_without_duplicates():
    c = _probe(seeds=3, grid=[{"n": [1, 2], "label": ["a", "b", "c"]}, {"n": [1], "label": ["a"]}])
    specs = expand(c)
    # 6 points in the first sub-grid; the second repeats one of them.
    assert len(specs) == 6 * 3
    assert len({s.run_id for s in specs}) == 18
    assert len({s.point_id for s in specs}) == 6


def test_run_ids_are_stable_and_defaults_do_not_change_them():
    a = expand(_probe(seeds=2, grid={"n": [5]}))
    b = expand(_probe(seeds=2, grid={"n": [5], "sleep_s": [0.0]}))  # 0.0 is the default
    assert [s.run_id for s in a] == [s.run_id for s in b]
    more = expand(_probe(seeds=4, grid={"n": [5]}))
    assert [s.run_id for s in more[:2]] == [s.run_id for s in a]  # more seeds keep the old ones


def test_seed_streams_independent_across_seeds_and_shared_across_points():
    specs = expand(_probe(seeds=3, grid={"label": ["x", "y"]}))
    draws = {(s.params["label"], s.seed_index): s.rng().standard_normal(1000) for s in specs}
    # Common random numbers: the same seed index gives the same stream at every point.
    assert np.array_equal(draws[("x", 1)], draws[("y", 1)])
    # Different seed indices: independent streams (correlation of 1000 samples ~ 0.03).
    assert abs(np.corrcoef(draws[("x", 0)], draws[("x", 1)])[0, 1]) < 0.15


def test_unseeded_kind_runs_once_per_point():
    c = parse_campaign({"name": "o", "kind": "observability", "seeds": 5,
                        "grid": {"case": ["static", "two-position"]}})
    assert len(expand(c)) == 2


@pytest.mark.parametrize("data, message", [
    ({"kind": "probe", "fixed": {"bogus": 1}}, "fixed.bogus: Extra inputs are not permitted"),
    ({"kind": "probe", "grid": {"bogus": [1]}}, "grid[0].bogus: Extra inputs are not permitted"),
    ({"kind": "static", "grid": [{"method": ["kf"]}, {"method": ["kf"], "duration_s": [-1.0]}]},
     "grid[1].duration_s: Input should be greater than 0"),
    ({"kind": "static", "grid": {"method": ["coarse"], "passes": [3]}},
     "passes applies to method 'kf' only"),
    ({"kind": "static", "grid": {"method": ["kf"], "grade": ["consumer"]}},
     "grid[0].grade: unknown IMU grade 'consumer'"),
    ({"kind": "nosuch"}, "kind: unknown run kind 'nosuch'"),
    ({"kind": "probe", "seeds": 0}, "seeds: Input should be greater than or equal to 1"),
    ({"kind": "probe", "grid": {"n": []}}, "grid[0].n is an empty list"),
    ({"kind": "probe", "fixed": {"n": 2}, "grid": {"n": [1]}}, "grid[0].n is also in [fixed]"),
    ({"kind": "probe", "colour": "red"}, "colour: Extra inputs are not permitted"),
])
def test_bad_campaign_is_one_line_naming_the_field(data, message):
    with pytest.raises(CampaignError) as exc:
        parse_campaign({"name": "bad", **data})
    text = str(exc.value)
    assert message in text
    assert "\n" not in text


def test_campaign_file_errors_through_the_cli(tmp_path, capsys):
    path = tmp_path / "c.toml"
    path.write_text('name = "c"\nkind = "static"\n[grid]\nmethod = ["kf"]\nlat_deg = [95.0]\n')
    assert main(["campaign", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "grid[0].lat_deg: Input should be less than 89" in err
    path.write_text("name = [unclosed\n")
    assert main(["campaign", str(path), "--out", str(tmp_path / "out")]) == 2
    assert "invalid TOML" in capsys.readouterr().err
    with pytest.raises(CampaignError, match="not found"):
        load_campaign(tmp_path / "missing.toml")


@pytest.fixture(scope="module")
def kf_runs():
    kind = KINDS["static"]
    return [kind.run(StaticParams(method="kf"), np.random.default_rng(s)).metrics
            for s in range(4)]


def test_static_kalman_settles_at_the_physical_limit(kf_runs):
    for m in kf_runs:
        # Level: the limit -nabla_N/g, nabla_E/g holds to 0.1 arcmin; what remains is the
        # accelerometer bias instability (5 ug ~ 1 arcsec), not in the constant-bias limit.
        assert abs(m["dev_E_arcmin"]) < 0.1 and abs(m["dev_N_arcmin"]) < 0.1
        # The limit itself is what the drawn biases imply: phi_N = nabla_E / g.
        assert m["limit_N_arcmin"] == pytest.approx(
            m["nabla_E_ug"] * 9.80665e-6 / 9.7966 / (np.pi / 180 / 60), rel=2e-3)


def test_two_position_has_no_static_floor():
    m = KINDS["static"].run(StaticParams(method="kf", two_position=True, duration_s=300.0),
                            np.random.default_rng(0)).metrics
    assert np.isnan(m["limit_U_arcmin"])  # the turn makes the biases observable
    assert np.isnan(m["dev_U_arcmin"]) and np.isfinite(m["phi_U_arcmin"])


# --- Monte-Carlo honesty: the static study's seeds, chi-square 95 % bands ---------------

N_SEEDS = 40


def _chi2_band(dof):
    """Central 95 % interval of a chi-square variable with ``dof`` degrees of freedom."""
    return chi2.ppf([0.025, 0.975], dof)


def _study_seed_runs(**params):
    """Metrics of the kf runs of ``params`` on the first N_SEEDS seeds of the static study."""
    c = parse_campaign({"name": "mc", "kind": "static", "seed": 7201, "seeds": N_SEEDS,
                        "fixed": {"method": "kf", **params}})
    kind = KINDS["static"]
    return [kind.run(kind.params.model_validate(s.params), s.rng()).metrics for s in expand(c)]


@pytest.fixture(scope="module")
def single_position_runs():
    return _study_seed_runs()


@pytest.mark.slow
def test_static_heading_deviation_is_honest(single_position_runs):
    # Heading after 300 s is noise-limited: its deviation from the physical limit, normalised
    # by the filter's own deviation sigma, is chi-square with one degree per seed.
    z2 = sum((m["dev_U_arcmin"] / m["dev_sigma_U_arcmin"]) ** 2 for m in single_position_runs)
    lo, hi = _chi2_band(N_SEEDS)
    assert lo <= z2 <= hi


@pytest.mark.slow
def test_two_position_beats_the_static_heading_limit(single_position_runs):
    two = _study_seed_runs(two_position=True, duration_s=300.0)
    z2 = sum((m["phi_U_arcmin"] / m["sigma_U_arcmin"]) ** 2 for m in two)
    lo, hi = _chi2_band(N_SEEDS)
    assert lo <= z2 <= hi  # the filter's heading sigma is honest after the turn
    # ... and the heading error is below the floor a single position cannot pass
    # (same instruments: the seeds are shared).
    rms_two = np.sqrt(np.mean([m["phi_U_arcmin"] ** 2 for m in two]))
    rms_floor = np.sqrt(np.mean([m["limit_U_arcmin"] ** 2 for m in single_position_runs]))
    assert rms_two < rms_floor
