"""The MMSA loop on the synthetic plant: learning helps, passes are saved, runs resume."""

import json

import numpy as np
import pytest

from rotorgym.runs.mmsa import MMSAConfig, run_mmsa


def test_adaptive_beats_reference_only_and_resumes(tmp_path, monkeypatch):
    monkeypatch.setenv("ROTORGYM_COMPILE", "0")
    synthetic = {"plant": "synthetic", "compiled": False}
    adaptive = run_mmsa(MMSAConfig(passes=2, replan=False, **synthetic), tmp_path / "a", resume=False)
    fixed = run_mmsa(MMSAConfig(passes=1, adaptive=False, **synthetic), tmp_path / "r", resume=False)
    # The synthetic plant's defects (drag, lift slope, CG) are learned: altitude and pitch-rate
    # tracking on pass 2 beat the reference-only MPC, and the adapted model predicts the
    # plant's pitch rate over a window better than the reference model alone.
    assert adaptive[1].rms["altitude_m"] < fixed[0].rms["altitude_m"]
    assert adaptive[1].rms["pitch_rate_rad_s"] < fixed[0].rms["pitch_rate_rad_s"]
    assert adaptive[0].prediction_rms["adapted"] < 0.5 * adaptive[0].prediction_rms["reference"]
    # the fourth network learns the rotor-speed equation's defect too (the changed lift slope
    # and drag change the power required): rotor-speed prediction beats the reference model's
    # (the same bound as for the pitch rate above; measured: 27 % of it on pass 2)
    late = adaptive[1].prediction_rms
    assert late["omega_adapted_after_2s"] < 0.5 * late["omega_reference_after_2s"]
    assert all(r.terminated is None for r in adaptive + fixed)
    # Hindsight (each window predicted with the weights the pass ended with): the synthetic
    # plant's defect is a fixed smooth function of the state, so weights that have seen the
    # whole pass predict its windows better than the weights the MPC had before each window
    # (measured 0.0016 against 0.0028 rad/s after 2 s). Without adaptation the weights never
    # move, and the three predictions are one.
    first = adaptive[0].prediction_rms
    assert first["hindsight_after_2s"] < first["adapted_after_2s"]
    frozen = fixed[0].prediction_rms
    for prefix in ("", "omega_"):
        assert frozen[f"{prefix}hindsight"] == frozen[f"{prefix}reference"] == frozen[f"{prefix}adapted"]
    saved = np.load(tmp_path / "r" / "pass_01.npz")
    assert np.array_equal(saved["q_pred_hindsight"], saved["q_pred_reference"])
    # the hindsight prediction of a window starts from the state the window started from and
    # follows its controls, with the weights saved at the pass's end: recomputed for window 7
    from rotorgym.reduced import ReducedModel
    from rotorgym.reduced.simulate import WindowSimulator

    flown = np.load(tmp_path / "a" / "pass_01.npz")
    config = MMSAConfig(passes=2, replan=False, **synthetic)
    model = ReducedModel(defect=config.defect, airframe=config.airframe)
    n = int(round(0.2 / (flown["t"][1] - flown["t"][0])))  # plant samples per window
    n_sub = flown["q_pred_hindsight"].size // (flown["t"].size // n)  # predictor steps per window
    k = 7
    start, controls = flown["y"][k * n - 1], flown["u"][k * n - 1:(k + 1) * n][:: n // n_sub]
    p_end = np.load(tmp_path / "a" / "params_01.npz")["p"]
    q = WindowSimulator(model, 0.2, n_sub)(start, controls, p_end)[1:, 5]
    np.testing.assert_allclose(flown["q_pred_hindsight"][k * n_sub:(k + 1) * n_sub], q, rtol=0, atol=1e-12)
    # An interrupted run resumes: remove pass 2's record, the file written last (as if the
    # process had died while saving pass 2), and run again; pass 2 is flown from the saved
    # pass-1 weights and lands on the same result as the uninterrupted run (deterministic).
    p2 = np.load(tmp_path / "a" / "params_02.npz")["p"]
    (tmp_path / "a" / "pass_02.json").unlink()
    resumed = run_mmsa(MMSAConfig(passes=2, replan=False, **synthetic), tmp_path / "a", resume=True)
    assert [r.index for r in resumed] == [1, 2]
    assert resumed[1].rms == adaptive[1].rms
    assert np.array_equal(np.load(tmp_path / "a" / "params_02.npz")["p"], p2)


@pytest.mark.slow
def test_comprehensive_plant_learns_over_passes(tmp_path):
    """The paper's result on the multibody plant, same plan on every pass: the adapted model
    predicts the plant's pitch rate over a window better than the reference model (Fig. 1;
    bound: half of the reference model's error after the first 2 s, the issue asks for 30 %
    and benchmarks/tracking.py measures it), the MPC's tracking cost falls from pass 1 to
    pass 3, and no pass ends early. (Airspeed alone is not asserted: since the reference model
    has its blade torsion, pass 1 is already within 0.5 m/s RMS and learning trades a little
    airspeed for pitch attitude.)"""
    runs = run_mmsa(MMSAConfig(plant="comprehensive", passes=3, replan=False), tmp_path / "c", resume=False)
    assert all(r.terminated is None for r in runs)
    late = runs[2].prediction_rms
    assert late["adapted_after_2s"] < 0.5 * late["reference_after_2s"]
    assert runs[2].tracking_cost < runs[0].tracking_cost
    # part of pass 1's adapted error is the cost of learning on line: the weights pass 1 ended
    # with predict its windows better (benchmarks/tracking.py: 0.009 against 0.012 rad/s)
    first = runs[0].prediction_rms
    assert first["hindsight_after_2s"] < first["adapted_after_2s"]


@pytest.mark.slow
def test_replanning_a_plan_to_the_limits_lowers_its_remaining_error(tmp_path):
    """The paper's MMSA (introduction; Fig. 3 discussion): the minimum-time plan made on the
    reference model to the vehicle's limits is partly infeasible for the comprehensive plant,
    so repeated tracking levels off at an error that learning cannot remove; a new plan made
    with the adapted model is one the plant can follow more closely. Asserted: the first pass
    after the re-plan tracks airspeed and altitude better than the pass before it, and the
    MPC's tracking cost falls (benchmarks/tracking.py, ``mmsa_at_limits``, measures it). Four
    passes: learning still improves pass 2 by more than the 10 % stall tolerance, so the
    re-plan comes once pass 3 has levelled off."""
    runs = run_mmsa(MMSAConfig(plant="comprehensive", passes=4, replan=True, plan_margin=0.0),
                    tmp_path / "l", resume=False)
    assert all(r.terminated is None for r in runs)
    replanned = [r.index for r in runs if r.replanned_before]
    assert len(replanned) == 1 and replanned[0] >= 3
    before, after = runs[replanned[0] - 2], runs[replanned[0] - 1]
    assert after.rms["airspeed_m_s"] < before.rms["airspeed_m_s"]
    assert after.rms["altitude_m"] < before.rms["altitude_m"]
    assert after.tracking_cost < before.tracking_cost


def test_config_checks_the_reference_options_and_keeps_old_run_keys():
    """Run folders of older versions resume: their key (the settings without the tail-rotor and
    blade-torsion options, the vehicle variation and the tracker's threads, which came later, and with the number of
    passes, which the key leaves out now so that a run extends) is among the configuration's
    legacy keys; another option value changes the key, the number of passes does not, a bad
    value names the option."""
    from dataclasses import asdict

    from rotorgym.cache import content_hash

    config = MMSAConfig()
    later = ("tail_rotor", "blade_torsion", "mass_variation", "cg_variation_m")
    before = {k: v for k, v in asdict(config).items() if k not in later}
    del before["tracker"]["threads"]  # the tracker's threads came later too (and change no number)
    assert content_hash(before) in config.legacy_keys()
    assert MMSAConfig(passes=7).key() == config.key() != content_hash(before)
    assert MMSAConfig(tail_rotor="delta3").key() != config.key()
    assert MMSAConfig(blade_torsion="collective_and_cyclic").key() != config.key()
    with pytest.raises(ValueError, match="tail_rotor"):
        MMSAConfig(tail_rotor="pusher")


def test_a_pass_whose_plant_diverges_at_once_is_saved_with_its_reason(tmp_path, monkeypatch):
    """The plant diverges in the first window: the pass ends with the env's reason, its metrics
    are NaN (no window flown: not zero error), its files are written (NaN as JSON null) and a
    resumed run reads it back with NaN, not None."""
    import math

    from rotorgym.envs.plants import ReducedPlant
    from rotorgym.errors import SimulationDiverged

    monkeypatch.setenv("ROTORGYM_COMPILE", "0")

    def diverge(self: object, t0_s: float, u_profile: object, wind: object = None) -> None:
        raise SimulationDiverged("test: the plant diverged", t0_s)

    monkeypatch.setattr(ReducedPlant, "advance", diverge)
    config = MMSAConfig(passes=1, replan=False, plant="synthetic", compiled=False)
    (result,) = run_mmsa(config, tmp_path / "d", resume=False)
    assert result.terminated == "plant_diverged"
    assert all(math.isnan(v) for v in (*result.rms.values(), *result.prediction_rms.values(), result.tracking_cost))
    saved = json.loads((tmp_path / "d" / "pass_01.json").read_text())
    assert saved["rms"]["airspeed_m_s"] is None and saved["terminated"] == "plant_diverged"
    assert np.load(tmp_path / "d" / "pass_01.npz")["t"].size == 0
    (resumed,) = run_mmsa(config, tmp_path / "d", resume=True)
    assert math.isnan(resumed.rms["airspeed_m_s"]) and math.isnan(resumed.prediction_fraction())
