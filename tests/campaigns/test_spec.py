"""The campaign file is validated before anything runs: each error names the file and the key."""

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))

from campaign_helpers import QUICK, write_campaign  # noqa: E402

from vawt.errors import InputError  # noqa: E402
from vawt_campaigns.spec import load_campaign  # noqa: E402

pytestmark = pytest.mark.usefixtures("bundled_fmus")


def test_bundled_campaigns_expand_into_named_cases():
    quick = load_campaign("dlc12_quick")
    assert [c.name for c in quick.cases] == ["U08.0_s1", "U08.0_s2", "U12.0_s1", "U12.0_s2"]
    # IEC 61400-1 ed. 3 eq. 11, category B: 0.14 (0.75 * 8 + 5.6) / 8
    assert quick.cases[0].turbulence_intensity == pytest.approx(0.14 * 11.6 / 8, rel=1e-15)
    assert len({c.box.key for c in quick.cases}) == 4  # one box per wind speed and seed
    full = load_campaign("dlc12_130m")
    assert len(full.cases) == 11 * 6 and full.duration - full.transient == 600.0
    # the initial rotor speed follows the wind speed (linear between the table's points)
    speeds = {c.wind_speed: dict(((a, b), v) for a, b, _, v in c.parameters)[
        ("SoftStallGenerator", "initial_rotor_speed")] for c in full.cases}
    assert speeds[4.0] == 0.364 and speeds[24.0] == 0.826
    assert speeds[10.0] == pytest.approx(0.80 + (0.809 - 0.80) * 1.2 / 3.2, rel=1e-12)


def test_mann_parameters_in_the_matrix(tmp_path):
    # the paper's isotropic field (L = 36.5 m, Gamma = 0) beside the IEC one (33.6 m, 3.9)
    path = write_campaign(tmp_path, **{"matrix.length_scale": [33.6, 36.5],
                                       "matrix.gamma": [3.9, 0.0], "matrix.seed": [1]})
    cases = load_campaign(path).cases
    assert [c.name for c in cases][:2] == ["U08.0_s1_length_scale-33.6_gamma-3.9",
                                          "U08.0_s1_length_scale-33.6_gamma-0"]
    assert (cases[3].box.length_scale, cases[3].box.gamma) == (36.5, 0.0)
    assert len({c.box.key for c in cases}) == 8


def test_shared_boxes_and_fmu_parameter_in_the_matrix(tmp_path):
    path = write_campaign(tmp_path, **{"matrix.SurgePlatform.natural_frequency": [0.03, 0.2]})
    campaign = load_campaign(path)
    assert len(campaign.cases) == 8
    assert campaign.cases[1].name == "U08.0_s1_SurgePlatform.natural_frequency-0.2"
    # the platform does not change the wind: two cases per box
    assert len({c.box.key for c in campaign.cases}) == 4


@pytest.mark.parametrize("changes, key", [
    ({"campaign.durations": 10.0}, "campaign.durations"),
    ({"matrix.wind_speed": []}, "matrix.wind_speed"),
    ({"matrix.wind_speed": [8.0, 70.0]}, "matrix.wind_speed"),
    ({"matrix.seed": [1.5]}, "matrix.seed"),
    ({"campaign.system": "no_such_system"}, "campaign.system"),
    ({"campaign.channels": ["VawtRotor.thrust", "VawtRotor.no_such_output"]},
     "campaign.channels"),
    ({"campaign.transient": 200.0}, "campaign.transient"),
    ({"campaign.step_size": 0.07}, "campaign.step_size"),
    ({"matrix.SurgePlatform.no_such_parameter": [1.0]}, "matrix.SurgePlatform.no_such_parameter"),
    ({"parameters.VawtRotor.rows": 2.5}, "parameters.VawtRotor.rows"),
    ({"turbulence.category": "D"}, "turbulence.category"),
    ({"turbulence.category": None}, "turbulence.category"),
    ({"fatigue.wohler_exponent": {"VawtRotor.side_force": 4.0}},
     "fatigue.wohler_exponent.VawtRotor.side_force"),
    ({"fatigue.distribution": "weibull"}, "fatigue.iec_class"),
    ({"fatigue.shape": 2.0}, "fatigue.shape"),
])
def test_errors_name_the_key(tmp_path, changes, key):
    path = write_campaign(tmp_path, **changes)
    with pytest.raises(InputError) as err:
        load_campaign(path)
    assert err.value.field == key and err.value.source == str(path)
    assert str(err.value).startswith(f"{path}: {key}: ")


def test_missing_campaign_file(tmp_path):
    with pytest.raises(InputError, match="no such campaign file"):
        load_campaign(tmp_path / "absent.toml")
    with pytest.raises(InputError, match="is a folder, not a campaign file"):
        load_campaign(tmp_path)
    assert QUICK.is_file()


def test_command_line_reports_invalid_input_before_running(tmp_path, capsys):
    from vawt.cli import main as vawt

    path = write_campaign(tmp_path, **{"matrix.seed": []})
    assert vawt(["campaign", str(path), "--out", str(tmp_path / "out")]) == 2
    assert f"{path}: matrix.seed: empty list" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()  # nothing ran, nothing written


def test_sea_states_and_wave_seed_on_the_waves_system(tmp_path):
    path = write_campaign(tmp_path, **{
        "campaign.system": "floating_vawt_waves",
        "campaign.seed_parameters": ["SurgePlatform.seed"],
        "matrix.SurgePlatform.significant_wave_height": [1.0, 3.0],
        "parameters.SurgePlatform.peak_period": 9.0})
    campaign = load_campaign(path)
    assert len(campaign.cases) == 8
    case = campaign.cases[3]  # 8 m/s, seed 2, Hs 3 m
    values = {(c, n): v for c, n, _, v in case.parameters}
    assert values[("SurgePlatform", "seed")] == 2 == case.seed
    assert values[("SurgePlatform", "significant_wave_height")] == 3.0
    assert values[("SurgePlatform", "peak_period")] == 9.0


def test_a_partial_case_file_is_never_taken_for_a_complete_one(tmp_path):
    """The rows so far of a case stopped by Ctrl-C (``cases/<case>.partial.parquet``) are
    readable, and a resume runs that case again; its complete file, once written, is taken."""
    import numpy as np
    import pyarrow.parquet as pq

    from vawt_campaigns.case import _write_parquet, make_job, read_case

    campaign = load_campaign(write_campaign(tmp_path))
    job = make_job(campaign, campaign.cases[0], tmp_path / "out")
    t = np.arange(5) * campaign.step_size
    signals = {name: np.full(t.size, 1.5) for name in job.channels}
    _write_parquet(job, t, signals, 0.1, partial=True)
    assert pq.read_table(job.partial_parquet).column("time").to_numpy()[-1] == t[-1]
    assert not job.parquet.exists() and read_case(job) is None
    _write_parquet(job, t, signals, 0.1)
    assert read_case(job) is not None
