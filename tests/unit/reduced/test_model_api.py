"""Reduced model functions: exactness at start, Jacobians, implicit form, input checks, files."""

import numpy as np
import pytest

from rotorgym.reduced import DefectConfig, ReducedModel
from rotorgym.reduced.parameters import load_parameters, save_parameters
from rotorgym.reduced.simulate import WindowSimulator
from rotorgym.reduced.trim import trim_level_flight

Y = np.array([10.0, 120.0, 35.0, -1.0, 0.02, 0.05, 26.5])
U = np.array([0.16, 0.12, 0.0, -0.06, 1.0e6])


def perturbed_p(model, scale=0.3, seed=1):
    rng = np.random.default_rng(seed)
    p = model.p0.copy()
    return p + scale * rng.normal(size=p.size)


def test_initial_reduced_model_equals_reference(model):
    assert np.array_equal(model.ydot(Y, U), np.asarray(model.reference_ode(Y, U)).ravel())
    assert np.all(np.asarray(model.defect_fn(np.zeros(7), Y, U, model.p0)) == 0.0)


def test_parameter_vector_layout(model):
    nh = model.net.config.hidden_size
    # 2 other accelerations + 5 states (x, z left out) + 5 controls = 12 inputs per network
    assert all(len(n) == 12 for n in model.net.input_names)
    assert model.n_p == 3 * (nh + 12 * nh + nh + 1)


def test_jacobians_match_finite_differences(model):
    p = perturbed_p(model, 0.1)
    a, b = model.jacobians(Y, U, p)
    h = 1e-6
    for j in range(7):
        e = np.zeros(7)
        e[j] = h * max(1.0, abs(Y[j]))
        fd = (model.ydot(Y + e, U, p) - model.ydot(Y - e, U, p)) / (2 * e[j])
        assert np.allclose(a[:, j], fd, rtol=1e-5, atol=1e-6)
    for j in range(5):
        e = np.zeros(5)
        e[j] = h * max(1.0, abs(U[j]))
        fd = (model.ydot(Y, U + e, p) - model.ydot(Y, U - e, p)) / (2 * e[j])
        assert np.allclose(b[:, j], fd, rtol=1e-5, atol=1e-9)


def test_explicit_form_solves_implicit_residual(model):
    """With a defect that depends on accelerations, the explicit form's fixed point satisfies
    the paper's implicit form f(ydot, y, u, p) = 0."""
    p = perturbed_p(model, 0.05)
    assert np.abs(model.implicit_residual(model.ydot(Y, U, p), Y, U, p)).max() < 1e-6
    exact = ReducedModel(defect=DefectConfig(derivative_order=0))
    p0 = perturbed_p(exact, 0.3)
    assert np.abs(exact.implicit_residual(exact.ydot(Y, U, p0), Y, U, p0)).max() < 1e-12


@pytest.mark.parametrize("bad,name", [
    (np.full(7, np.nan), "y"), (np.zeros(6), "y"), (np.array([1, 2, 3, np.inf, 5, 6, 7.0]), "y"),
])
def test_bad_state_raises_value_error(model, bad, name):
    with pytest.raises(ValueError, match=f"^{name} "):
        model.ydot(bad, U)


def test_bad_control_and_parameters(model):
    with pytest.raises(ValueError, match="^u "):
        model.ydot(Y, np.zeros(4))
    with pytest.raises(ValueError, match="^u "):
        model.ydot(Y, np.array([np.nan, 0, 0, 0, 1e6]))
    with pytest.raises(ValueError, match="^p "):
        model.ydot(Y, U, np.zeros(model.n_p + 1))


def test_parameters_round_trip_and_mismatch(tmp_path, model):
    p = perturbed_p(model)
    path = save_parameters(tmp_path / "p.npz", model, p, extra={"pass": 3})
    assert np.array_equal(load_parameters(path, model), p)
    assert not list(tmp_path.glob(".*tmp"))  # atomic write leaves no temporary behind
    other = ReducedModel(defect=DefectConfig(hidden_size=6))
    with pytest.raises(ValueError, match="does not match"):
        load_parameters(path, other)
    with pytest.raises(FileNotFoundError):
        load_parameters(tmp_path / "missing.npz", model)


def test_window_simulator_converges_at_fourth_order(model):
    """RK4 window: halving the step cuts the error by about 2^4 (reference: 400 substeps)."""
    tr = trim_level_flight(model, 40.0, 100.0)
    u = tr.u + np.array([0.02, 0.0, 0.0, 0.01, 5e4])
    ref = WindowSimulator(model, 0.2, 400)(tr.y, u)[-1]
    errs = [np.abs(WindowSimulator(model, 0.2, n)(tr.y, u)[-1] - ref)[2:6].max() for n in (5, 10)]
    assert 12.0 < errs[0] / errs[1] < 20.0


def test_defect_without_control_inputs_leaves_control_derivatives_alone():
    """``include_controls=False`` (the MMSA's closed-loop defect): 7 inputs per network, and
    with any weights the defect network's own derivative with respect to the controls is
    exactly zero (controls still reach it through the other equations' accelerations)."""
    import casadi as ca

    model = ReducedModel(defect=DefectConfig(include_controls=False))
    assert all(len(n) == 7 for n in model.net.input_names)
    p = perturbed_p(model, 0.3)
    ydot, y, u, pp = (ca.SX.sym(n, k) for n, k in (("ydot", 7), ("y", 7), ("u", 5), ("p", model.n_p)))
    d_u = ca.Function("d_u", [ydot, y, u, pp], [ca.jacobian(model.defect_fn(ydot, y, u, pp), u)])
    assert np.all(np.array(d_u(np.ones(7), Y, U, p)) == 0.0)
    full = ReducedModel(defect=DefectConfig(include_controls=True))
    pf = ca.SX.sym("pf", full.n_p)
    d_u_full = ca.Function("d_u_full", [ydot, y, u, pf], [ca.jacobian(full.defect_fn(ydot, y, u, pf), u)])
    assert np.abs(np.array(d_u_full(np.ones(7), Y, U, perturbed_p(full, 0.3)))).max() > 0.0


def test_rotor_speed_network_corrects_only_the_rotor_speed_equation():
    """``rotor_speed=True`` adds a fourth network on dOmega/dt: zero at the initial weights
    (the model is the reference model), 8 inputs (the three other accelerations and the five
    states), and with any weights only the rotor-speed row moves when only that network's
    weights do; the implicit form holds the same fourth row (f_ref - d = 0 on solutions)."""
    model = ReducedModel(defect=DefectConfig(include_controls=False, rotor_speed=True))
    three = ReducedModel(defect=DefectConfig(include_controls=False))
    assert model.net.n_networks == 4 and model.net.input_names[3] == (
        "ax_m_s2", "az_m_s2", "qdot_rad_s2", "vx_m_s", "vz_m_s", "theta_rad", "q_rad_s", "omega_rad_s")
    assert model.n_p == three.n_p + (10 + 8 * 10 + 10 + 1)
    assert np.array_equal(model.ydot(Y, U), np.asarray(model.reference_ode(Y, U)).ravel())
    p = model.p0.copy()
    p[model.net.slices()[3]] = perturbed_p(model)[model.net.slices()[3]]
    change = model.ydot(Y, U, p) - model.ydot(Y, U)
    assert change[6] != 0.0 and np.all(change[:6] == 0.0)
    p = perturbed_p(model)
    ydot = model.ydot(Y, U, p)
    f_ref = np.asarray(model.f_ref_dynamic(ydot, Y, U)).ravel()
    d = np.asarray(model.defect_fn(ydot, Y, U, p)).ravel()
    assert f_ref.shape == d.shape == (4,)
    # the rotor-speed row is explicit in the converged accelerations: exact to round-off
    # (the other three carry the fixed-point iteration's error, tested above)
    assert abs(f_ref[3] - d[3]) < 1e-12
    assert abs(model.implicit_residual(ydot, Y, U, p)[6]) < 1e-12
    assert model.metadata()["defect"]["defects"][-1] == "rotor_speed"


def test_parameter_files_from_before_the_reference_and_rotor_speed_options_still_load(tmp_path, model):
    """Files written before the metadata had the reference-model options (``airframe``,
    ``tail_rotor``, ``blade_torsion``) and ``defect.rotor_speed`` were made with the paper's
    reference model and three networks: they load into such a model, and a model with another
    option refuses them (weights learned against another reference model)."""
    import json

    p = perturbed_p(model)
    path = save_parameters(tmp_path / "p.npz", model, p)
    with np.load(path) as data:
        meta = json.loads(str(data["metadata"]))
    for key in ("airframe", "tail_rotor", "blade_torsion"):
        del meta["model"][key]
    del meta["model"]["defect"]["rotor_speed"]
    old = tmp_path / "old.npz"
    np.savez(old, p=p, metadata=np.array(json.dumps(meta)))
    assert np.array_equal(load_parameters(old, model), p)
    with pytest.raises(ValueError, match="airframe"):
        load_parameters(old, ReducedModel(airframe="wake"))
    with pytest.raises(ValueError, match="tail_rotor"):
        load_parameters(old, ReducedModel(tail_rotor="delta3"))
    with pytest.raises(ValueError, match="blade_torsion"):
        load_parameters(old, ReducedModel(blade_torsion="collective_and_cyclic"))


def test_reference_model_options_are_checked_and_named():
    from rotorgym.reduced.model import REFERENCE_PRESETS, preset_options

    with pytest.raises(ValueError, match="tail_rotor"):
        ReducedModel(tail_rotor="canted")
    with pytest.raises(ValueError, match="blade_torsion"):
        ReducedModel(blade_torsion="cyclic")
    assert preset_options() == REFERENCE_PRESETS["paper"] == ReducedModel().reference_options
    matched = preset_options("plant_matched", blade_torsion="collective")
    assert matched == {"airframe": "wake", "tail_rotor": "delta3", "blade_torsion": "collective"}
    assert ReducedModel(**matched).metadata()["tail_rotor"] == "delta3"
    with pytest.raises(ValueError, match="preset"):
        preset_options("best")
    with pytest.raises(ValueError, match="airframe"):
        preset_options(airframe="none")
    with pytest.raises(ValueError, match="unknown"):
        preset_options(fuselage="wake")
