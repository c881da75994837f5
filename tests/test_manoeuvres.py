"""The standard manoeuvres against closed forms, and their command line."""

import json
import math

import pytest
from scipy.optimize import brentq

from baselines.running import manoeuvres
from baselines.running.manoeuvres import (
    TrialWorld,
    crash_stop,
    imo_overshoot_limits,
    speed_power,
    zigzag,
)
from mooring_gym.plant import PAPER_PLANT, REALISTIC_PLANT
from mooring_gym.propulsion import KEMPENAAR_POWER
from mooring_gym.thrusters import REALISTIC_ACTUATORS
from mooring_gym.vessel import KEMPENAAR_LOADED

STILL_AIR = KEMPENAAR_LOADED.replace(area_frontal=0.0, area_lateral=0.0)


def test_imo_overshoot_criteria_at_the_three_ranges_of_l_over_v():
    # MSC.137(76) §5.3.3: 10°/10° first overshoot 10° below L/V = 10 s, 20° from 30 s, 5 + L/2V
    # between; second 25°, 40°, 17.5 + 0.75 L/V; 20°/20° first 25°.
    assert imo_overshoot_limits(5.0) == {
        "zigzag_10_first_deg": 10.0, "zigzag_10_second_deg": 25.0, "zigzag_20_first_deg": 25.0
    }  # fmt: skip
    assert imo_overshoot_limits(20.0)["zigzag_10_first_deg"] == 15.0
    assert imo_overshoot_limits(20.0)["zigzag_10_second_deg"] == 32.5
    assert imo_overshoot_limits(40.0)["zigzag_10_first_deg"] == 20.0
    assert imo_overshoot_limits(40.0)["zigzag_10_second_deg"] == 40.0


def test_speed_on_the_paper_hull_is_the_root_of_envelope_equals_linear_damping():
    world = TrialWorld(STILL_AIR, PAPER_PLANT, REALISTIC_ACTUATORS)
    envelope = KEMPENAAR_POWER.envelope
    curve = speed_power(world, [0.5, 1.0])
    top = brentq(lambda u: envelope.ahead(u) - STILL_AIR.d11 * u, 0.1, 10.0)
    assert curve["top_speed_m_s"] == pytest.approx(top, rel=1e-8)
    # Half the command is below the envelope there: u = F / d11.
    half = 0.5 * REALISTIC_ACTUATORS.max_azimuth_force
    assert curve["points"][0]["speed_m_s"] == pytest.approx(half / STILL_AIR.d11, rel=1e-8)
    # The brake power that gives the hull that thrust: 2π n Q / η at the solved shaft speed.
    point = KEMPENAAR_POWER.required(half, half / STILL_AIR.d11)
    assert curve["points"][0]["brake_power_kW"] == pytest.approx(point.power / 1e3)
    assert (1 - 0.18) * point.thrust == pytest.approx(half, rel=1e-9)


def test_crash_stop_on_the_paper_hull_is_the_closed_form_of_a_linear_decay():
    # m' u̇ = −F_a − d11 u from u0: stops at t_s = (m'/d11) ln(1 + d11 u0 / F_a) after
    # (m'/d11)(u0 + F_a/d11)(1 − e^(−d11 t_s/m')) − F_a t_s / d11 metres; the astern thrust is
    # 0.65 of the bollard pull (the reversed propeller's inflow is astern of it).
    world = TrialWorld(STILL_AIR, PAPER_PLANT, REALISTIC_ACTUATORS)
    u0 = 2.0
    trial = crash_stop(world, u0, "reverse")
    m, d, f = STILL_AIR.mass_matrix[0, 0], STILL_AIR.d11, 0.65 * KEMPENAAR_POWER.bollard_pull
    t_s = m / d * math.log(1.0 + d * u0 / f)
    reach = m / d * (u0 + f / d) * (1.0 - math.exp(-d * t_s / m)) - f * t_s / d
    assert trial["time_to_stop_s"] == pytest.approx(t_s, abs=0.05)
    assert trial["track_reach_m"] == pytest.approx(reach, rel=2e-3)
    assert trial["lateral_deviation_m"] == pytest.approx(0.0, abs=1e-9)


def test_zigzag_reverses_the_helm_at_the_check_angle_and_overshoots_it():
    world = TrialWorld(KEMPENAAR_LOADED, REALISTIC_PLANT, REALISTIC_ACTUATORS)
    trial = zigzag(world, 3.0, 10.0)
    run = trial["run"]
    t0 = trial["time_to_first_reversal_s"]
    k = round(t0 / 0.8)
    assert math.degrees(run["psi"][k]) >= 10.0 > math.degrees(run["psi"][k - 1])
    assert 0.0 < trial["first_overshoot_deg"] < 30.0
    assert 0.0 < trial["second_overshoot_deg"] < 40.0


def test_command_line_refuses_bad_input_in_one_line(tmp_path, capsys):
    (tmp_path / "taken").mkdir()
    (tmp_path / "taken" / "manoeuvres.json").write_text("{}")
    for argv, message in (
        (["--out", str(tmp_path / "taken")], "already holds a run"),
        (["--out", str(tmp_path / "a"), "--plant", "river"], "plant"),
        (["--out", str(tmp_path / "b"), "--vessels", "barge"], "vessel"),
        (["--out", str(tmp_path / "c"), "--actuators", "tug"], "actuators"),
    ):
        with pytest.raises(SystemExit) as exc:
            manoeuvres.main(argv)
        assert exc.value.code == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and message in err, err
    assert not (tmp_path / "a").exists() and not (tmp_path / "b").exists()
    assert json.loads((tmp_path / "taken" / "manoeuvres.json").read_text()) == {}


@pytest.mark.slow
def test_command_line_writes_the_trials_with_their_provenance(tmp_path):
    out = tmp_path / "m"
    summary = manoeuvres.main(["--out", str(out), "--vessels", "loaded", "--no-figures"])
    data = json.loads((out / "manoeuvres.json").read_text())
    assert data == json.loads(json.dumps(summary))
    loaded = data["vessels"]["loaded"]
    assert set(loaded["trials"]) == {"deep", "port"}
    assert data["provenance"]["version"]
    # The acceptance: deep-water top speed at full power within 3.5-4.6 m/s, at 4 m
    # lower with u/√(g h) ≤ 0.7.
    deep, port = loaded["speed_power"]["deep"], loaded["speed_power"]["port"]
    assert 3.5 <= deep["top_speed_m_s"] <= 4.6
    assert port["top_speed_m_s"] < deep["top_speed_m_s"] and port["depth_froude_number"] <= 0.7
    stop = loaded["trials"]["deep"]["crash_stop"]["reverse"]
    assert stop["track_reach_L"] < 15.0  # IMO's criterion
    assert "run" not in json.dumps(data)  # the time series stay out of the file


def test_beam_current_held_on_the_paper_model_is_the_closed_form_of_the_allocation():
    # Linear model at rest in a beam current c: τ = D_L ν_r with ν_r = (0, −c, 0), so
    # τ_v = −d22 c, τ_r = −d32 c; the thrusters give τ_v = F_B + F_T sin α and
    # τ_r = l_T F_T sin α + l_B F_B, so F_T |sin α| = c |l_B d22 − d32| / |l_B − l_T| and
    # |F_B| = c |d22 − (l_B d22 − d32) / (l_B − l_T)|. The largest c is where the first
    # thruster reaches its limit.
    from mooring_gym.thrusters import PAPER_ACTUATORS

    world = TrialWorld(STILL_AIR, PAPER_PLANT, PAPER_ACTUATORS)
    v = STILL_AIR
    athwart = abs(v.l_bow * v.d22 - v.d32) / abs(v.l_bow - v.l_azimuth)
    bow = abs(v.d22 - (v.l_bow * v.d22 - v.d32) / (v.l_bow - v.l_azimuth))
    expected = min(PAPER_ACTUATORS.max_azimuth_force / athwart, PAPER_ACTUATORS.max_bow_force / bow)
    held = manoeuvres.holding_limits(world)["beam_current_m_s"]
    assert held == pytest.approx(expected, rel=1e-9)
    # The realistic world holds less: the weaker thrusters, the cross-flow drag, the envelope.
    realistic = TrialWorld(KEMPENAAR_LOADED, REALISTIC_PLANT, REALISTIC_ACTUATORS)
    assert manoeuvres.holding_limits(realistic)["beam_current_m_s"] < 0.25 * held
