"""The comprehensive helicopter: fuselage, elastic rotor, lifting line, inflow, tail rotor, engine.

Assembly on :class:`~rotorgym.multibody.MultibodyModel`, in one of two configurations
(``configuration``, :mod:`rotorgym.plant.configuration`): ``"longitudinal"`` (default) and
``"full"`` (six rigid-body degrees of freedom; what it adds lives in that module):

* **Fuselage**: rigid body on a :class:`~rotorgym.multibody.FreeJoint` from the ground
  (world = earth frame: x forward, y left, z up; the body frame is the airframe's: x
  forward, y left, z up, origin at the vehicle CG). Longitudinal: kept in the x-z plane by a
  :class:`~rotorgym.multibody.VerticalPlaneConstraint` named ``"fuselage_plane"`` whose three
  multipliers (lateral force, roll-type and yaw-type moments) are reported; full: free. The fuselage
  carries the vehicle mass minus the blades; its centre of mass sits so that the vehicle
  CG (blades at the hub, unconed) is the body origin; its inertia is the vehicle's minus the
  blades' point-mass transfer (assumption: the blades' own diametral inertia is part of the
  rotor, which the multibody model carries itself).
* **Vehicle variation** (parameters ``mass_delta_kg`` and ``cg_x_offset_m``, default 0 =
  the nominal vehicle; :data:`VARIATION_PARAMETERS`): a change of gross mass and a forward
  shift of the vehicle CG along body x, both runtime parameters of the compiled model (no
  rebuild). The airframe geometry is fixed to the body frame: its origin stays the
  *airframe reference point* (the nominal CG), where the airframe/tail-rotor loads and the
  trim hold act and whose motion the outputs ``x, z, vx, vz`` report; hub, tail rotor and
  stabilator keep their body positions, so their arms about the shifted CG change by
  ``-cg_x_offset_m``, as in the reduced model. Only the fuselage body changes: mass
  ``m_f + mass_delta_kg``; centre of mass moved so that the vehicle CG (blades at the hub,
  unconed) is at ``(cg_x_offset_m, 0, 0)``, i.e. ``c_f = c_f0 m_f / (m_f + dm) + (m + dm) dx
  / (m_f + dm) e_x``; inertia about its own centre of mass scaled by ``(m_f + dm) / m_f``
  (the same radii of gyration, like the reduced model's pitch inertia). The vehicle pitch
  inertia about the new CG therefore changes by the fuselage's share (about 97 %) of
  ``dm / m`` plus the parallel-axis terms of the moved CG (below 0.2 % for 0.5 m).
  Limits (:meth:`Helicopter.check_variation`): ``|dm| <= 20 %`` of the nominal mass,
  ``|dx| <= 0.5 m``.
* **Rotor**: :class:`~rotorgym.plant.rotor_structure.RotorStructure` with a *free* hub on the
  fuselage at ``(hub_x_m, 0, hub_z_m)``, shaft tilted forward by ``shaft_tilt_rad``
  (rotation about body +y by the tilt: the shaft axis is ``(sin tilt, 0, cos tilt)``). The
  hub carries the drivetrain inertia; rotor speed is the hub azimuth rate, a degree of
  freedom. The drive torque :func:`~rotorgym.plant.drivetrain.shaft_torque`
  ``eta P_e / Omega - G Q_tr`` is a generalized force on the relative azimuth coordinate, so
  the fuselage takes the opposite torque. (The structure's own ``shaft_torque_N_m``
  parameter stays zero.)
* **Engine**: first-order state ``engine_power_fraction = P_e / P_lim`` (scaled so the
  Newton tolerance means the same in every row) following the smoothly saturated
  ``power_command_W`` with the lag of :mod:`rotorgym.plant.drivetrain`.
* **Lifting line**: ``n_stations`` (>= 12, equal-annulus placement with the vehicle's tip-
  loss factor, :func:`~rotorgym.plant.lifting_line.main_rotor_stations`) per blade, each an
  :class:`~rotorgym.multibody.AppliedLoad` on the blade segment carrying it. The local air
  velocity relative to the section is the wind minus the section's inertial velocity
  (fuselage, hub, hinges and elastic joints all enter through the multibody kinematics)
  minus the induced velocity ``(lambda_0 + x (lambda_1s sin psi + lambda_1c cos psi))
  Omega R`` along the shaft axis; it is resolved in the section's own (pitched, flapped,
  lagged, twisted) frame, so the angle of attack uses the full motion. Section pitch is
  the built-in twist of the station relative to its segment frame.
* **Inflow**: Pitt-Peters three states (:mod:`rotorgym.plant.inflow`) as first-order states
  ``d lambda/dt = Omega dlambda/dpsi``, driven by ``(C_T, C_1s, C_1c)`` of
  :func:`~rotorgym.plant.lifting_line.rotor_load_coefficients` with each station's force
  projected on the shaft axis; advance ratio and ``mu_z`` from the hub velocity relative
  to the air in shaft axes. Option ``inflow="peters_he"``: the Peters-He finite-state
  model truncated at ``inflow_harmonics`` (default 2: the 6-state set ``(0,1), (0,3),
  (1,2), (2,3)`` cosine and ``(1,2), (2,3)`` sine; 1 gives 3 states, 4 gives 15), driven by
  the load coefficients ``tau`` of
  :func:`~rotorgym.plant.peters_he.peters_he_load_coefficients` (the same station forces), its
  radial and azimuthal distribution ``sum phi_n^m(r/R) (alpha cos m psi + beta sin m psi)``
  applied at every station, wake skew through ``X = tan(chi/2)`` in its ``L`` matrices. The
  states ``lambda0``, ``lambda1s``, ``lambda1c`` then hold ``sqrt(3) alpha_1^0``,
  ``sqrt(15/2) beta_2^1`` and ``sqrt(15/2) alpha_2^1`` (the Pitt-Peters variables of the
  lowest states, so diagnostics, airframe downwash and trim starts mean the same); the
  higher states are appended after ``engine_power_fraction`` as ``inflow_c{m}_{n}`` and
  ``inflow_s{m}_{n}`` (:attr:`Helicopter.inflow_state_names`).
* **Ground effect** (option ``ground_effect=True``, default off): Cheeseman & Bennett's
  factor :func:`~rotorgym.plant.inflow.ground_effect_factor` ``k_G = 1 - (R/4z)^2 / (1 +
  (mu/lambda_0)^2)`` multiplies the axisymmetric (``m = 0``) inflow the blades see (the
  states keep their out-of-ground-effect dynamics), with ``z`` the height of the hub above
  the ground plane at earth ``z = ground_elevation_m``, from the fuselage position and
  attitude. In hover at equal thrust it lowers the induced power by ``1 - k_G`` (25 % at
  ``z/R = 0.5``, 0.7 % at ``z/R = 3``).
* **Tail rotor**: :func:`~rotorgym.plant.tail_rotor.tail_rotor_function` (loads about the
  CG and its uniform inflow state ``lambda0_tr``), at ``G Omega``.
* **Airframe**: :func:`~rotorgym.plant.airframe_aero.airframe_aero_function` (fuselage,
  stabilator, fin, with the skewed-cylinder downwash of the Pitt-Peters uniform inflow).
* **Air density** from the ISA law at the current altitude (earth z).
* **Trim hold** (used only by :mod:`rotorgym.plant.trim`): with parameter ``hold = 1`` a
  velocity damper, a pitch spring-damper and a rotor-speed damper hold the vehicle near a
  target flight condition; their mean loads are the trim residuals. ``hold = 0`` in flight.
  The full configuration adds a roll spring-damper and a yaw-rate damper (with a heading
  spring) and holds the velocity in the zero-sideslip flight-path frame
  (:mod:`rotorgym.plant.configuration`).

Outputs ``y`` (7,) in DESIGN.md conventions: ``[x, z, vx, vz, theta, q, Omega]`` (earth
frame) with theta nose up and ``q = d theta/dt``, ``Omega`` the rotor speed. Longitudinal:
``theta = atan2(R_31, R_11)`` of the fuselage attitude and ``q`` minus the world y rate (y
being to the left). Full: the pitch of the z-y-x (yaw, pitch, roll) Euler sequence,
``theta = atan2(R_31, sqrt(R_11^2 + R_21^2))`` (the same angle in the plane, independent of
roll and heading) and its exact rate (:mod:`rotorgym.plant.configuration`). Diagnostics:
see :data:`DIAGNOSTICS`; the lateral ones (appended, :data:`LATERAL_DIAGNOSTICS`) are
computed in the full configuration and zero by the plane constraint in the longitudinal
one, whose compiled outputs stop at :data:`LONGITUDINAL_DIAGNOSTICS` (use
:meth:`Helicopter.diagnostics_dict`).

Wind: the parameters ``wind_x_m_s`` and ``wind_z_m_s`` are the earth-frame air velocity
(the aerodynamics see the vehicle's velocity minus the wind), one value per substep.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

import casadi as ca
import numpy as np

from rotorgym.multibody import (
    AppliedLoad,
    FreeJoint,
    GeneralizedAlpha,
    GeneralizedForce,
    MultibodyModel,
    VerticalPlaneConstraint,
)
from rotorgym.multibody.system import DAESystem
from rotorgym.plant.airframe_aero import AirframeAeroParameters, airframe_aero_function
from rotorgym.plant.configuration import (
    FULL_PARAMETERS,
    LATERAL_DIAGNOSTICS,
    attitude_quaternion,
    check_configuration,
    full_hold,
    lateral_diagnostics,
    pitch_and_rate,
)
from rotorgym.plant.drivetrain import DrivetrainParameters, engine_power_rate, shaft_torque
from rotorgym.plant.inflow import COUPLINGS, INFLOW_MODELS, ground_effect_factor, pitt_peters_function
from rotorgym.plant.lifting_line import main_rotor_stations, rotor_load_coefficients, section_loads
from rotorgym.plant.peters_he import (
    SQRT3,
    SQRT_15_2,
    PetersHeStates,
    azimuth_harmonics,
    peters_he_basis,
    peters_he_function,
    peters_he_load_coefficients,
)
from rotorgym.plant.rotor_structure import RotorStructure
from rotorgym.plant.tail_rotor import TailRotorParameters, tail_rotor_function
from rotorgym.vehicle import Vehicle, load_vehicle
from rotorgym.vehicle.airfoil import SyntheticAirfoilModel
from rotorgym.vehicle.atmosphere import density_symbolic, speed_of_sound_m_s

GRAVITY_M_S2 = 9.80665
PARAMETERS = ("theta0_tr_rad", "power_command_W", "wind_x_m_s", "wind_z_m_s",
              "speed_of_sound_m_s", "hold", "hold_vx_m_s", "hold_vz_m_s", "hold_theta_rad",
              "hold_omega_rad_s")
STATES = ("lambda0", "lambda1s", "lambda1c", "lambda0_tr", "engine_power_fraction")
# Vehicle variation (module docstring): gross-mass change (kg) and forward CG shift (m).
VARIATION_PARAMETERS = ("mass_delta_kg", "cg_x_offset_m")
# Physical range of a variation: +-20 % of the gross mass (the 9-ton class flies from near
# empty to near maximum gross weight in that band) and +-0.5 m of CG travel (about the
# certified longitudinal CG envelope of the class, with margin).
MASS_DELTA_MAX_FRACTION = 0.2
CG_X_OFFSET_MAX_M = 0.5
# Trim-hold gains (assumptions, only active with hold = 1): velocity damper 4/s on the
# vehicle mass, pitch spring-damper with 5 rad/s natural frequency and critical damping
# on the pitch inertia, rotor-speed damper 5/s on the rotor polar inertia. They only have
# to make the held motion settle within a few revolutions.
HOLD_VELOCITY_RATE_1_S = 4.0
HOLD_PITCH_FREQUENCY_RAD_S = 5.0
HOLD_OMEGA_RATE_1_S = 5.0
Y_NAMES = ("x", "z", "vx", "vz", "theta", "q", "Omega")
LONGITUDINAL_DIAGNOSTICS = (
    "load_factor", "hub_force_x_N", "hub_force_z_N", "hub_moment_y_N_m", "thrust_N",
    "flap_rad", "lag_rad", "pitch_rad", "tip_flap_rad", "power_W", "main_rotor_power_W",
    "shaft_torque_N_m", "tail_power_W", "tail_thrust_N", "lambda0", "lambda1s", "lambda1c",
    "lambda0_tr", "ct", "mu", "plane_force_y_N", "plane_moment_roll_N_m", "plane_moment_yaw_N_m",
    "hold_force_x_N", "hold_force_z_N", "hold_moment_N_m", "hold_torque_N_m", "accel_z_m_s2",
    "fuselage_download_N", "airspeed_m_s",
)
DIAGNOSTICS = LONGITUDINAL_DIAGNOSTICS + LATERAL_DIAGNOSTICS


def _rot_y(angle_rad: float) -> np.ndarray:
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


class Helicopter:
    """Comprehensive helicopter model, longitudinal or full (see module docstring).

    Parameters
    ----------
    vehicle : Vehicle, optional
        Vehicle data (default: the shipped UH-60A-class file).
    n_stations : int
        Lifting-line stations per blade (>= 12).
    step_s : float
        Integrator step (s). 4 ms (6.2 deg of azimuth) puts about 12 steps in a period of
        the highest blade mode (4.7/rev); hover and 80 kt trims at 4, 2 and 1 ms agree
        to 0.001 deg of collective, 0.003 deg of cyclic and 0.03 kW (measured;
        ``tests/unit/plant/test_helicopter.py`` checks hover at 4 against 2 ms).
    rho_inf : float
        Generalized-alpha high-frequency spectral radius (structure).
    rho_inf_states : float
        Spectral radius of the first-order integrator of the inflow and engine states;
        0 (default) evaluates their rates with the same lifting-line pass as the loads
        (:class:`~rotorgym.multibody.GeneralizedAlpha`), which halves the cost of a
        residual.
    jacobian_interval : int
        1: full Newton; > 1 (default 50): modified Newton with the Jacobian bank over the
        rotor azimuth (:class:`~rotorgym.multibody.GeneralizedAlpha`, one bin a step, so a
        matrix evaluated one revolution earlier at the same azimuth serves again). In
        trimmed 60 kt flight that needs no new Jacobian after the first revolution and 3.5
        iterations a step, against 5 iterations and a Jacobian every 5 steps with one
        shared matrix; each Jacobian costs some 20 residuals.
    compile : bool, "auto" or "background"
        Compile the window functions (:mod:`rotorgym.codegen`). Default ``"background"``:
        a first run on a machine starts on CasADi's virtual machine (about 20 ms a 0.2 s
        window) while gcc builds the libraries (about a minute for the -O1 Jacobian) and
        switches to them when they exist; later runs load them from the cache.
    inflow : {"pitt_peters", "peters_he"}
        Induced-inflow model (module docstring); Pitt-Peters (default) is the fastest.
    inflow_harmonics : int
        Peters-He truncation ``M`` (1..8): 3, 6, 10, 15 states for ``M`` = 1, 2, 3, 4
        (:class:`~rotorgym.plant.peters_he.PetersHeStates`). Ignored for Pitt-Peters.
    inflow_coupling : {"LinvV", "VLinv"} or None
        Order of ``L^-1`` and ``V``; None: ``"LinvV"`` for Pitt-Peters (the reference form),
        ``"VLinv"`` for Peters-He (He's form).
    ground_effect : bool
        Cheeseman-Bennett ground effect on the inflow (default off).
    ground_elevation_m : float
        Earth ``z`` (m) of the ground plane for the ground effect.
    configuration : {"longitudinal", "full"}
        Fuselage in the vertical plane (default, the reduced model's) or free in six
        degrees of freedom (:mod:`rotorgym.plant.configuration`); stored as
        ``configuration``, with ``full`` (bool) and ``diagnostic_names`` (the compiled
        diagnostics: :data:`LONGITUDINAL_DIAGNOSTICS` or :data:`DIAGNOSTICS`).
    """

    def __init__(self, vehicle: Vehicle | None = None, *, n_stations: int = 12,
                 step_s: float = 4e-3, rho_inf: float = 0.6, rho_inf_states: float = 0.0,
                 jacobian_interval: int = 50, compile: bool | str = "background",
                 inflow: str = "pitt_peters", inflow_harmonics: int = 2, inflow_coupling: str | None = None,
                 ground_effect: bool = False, ground_elevation_m: float = 0.0,
                 configuration: str = "longitudinal") -> None:
        self.configuration = check_configuration(configuration)
        self.full = self.configuration == "full"
        self.diagnostic_names = DIAGNOSTICS if self.full else LONGITUDINAL_DIAGNOSTICS
        self._set_inflow_options(inflow, inflow_harmonics, inflow_coupling, ground_effect, ground_elevation_m)
        self.vehicle = load_vehicle() if vehicle is None else vehicle
        if not isinstance(self.vehicle, Vehicle):
            raise TypeError("vehicle must be a Vehicle")
        v = self.vehicle
        mr = v.main_rotor
        self.stations = main_rotor_stations(mr, n_stations)
        # the lifting line's sections are this vehicle's [airfoil], not the shipped file's
        self.airfoil_model = SyntheticAirfoilModel.from_vehicle(v.airfoil)
        self.drivetrain = DrivetrainParameters.from_vehicle(v)
        self.tail = TailRotorParameters.from_vehicle(v)
        self.airframe = AirframeAeroParameters.from_vehicle(v)
        self.power_ref_W = self.drivetrain.power_limit_W
        m = MultibodyModel(gravity_m_s2=(0.0, 0.0, -GRAVITY_M_S2))
        self.model = m
        mass_blades = mr.blade_count * mr.blade_mass_kg
        self.nominal_mass_kg = float(v.airframe.mass_kg)
        # current variation: what params() and mass_kg use unless told otherwise (varied())
        self.mass_delta_kg, self.cg_x_offset_m = 0.0, 0.0
        m_fus = self.nominal_mass_kg - mass_blades
        hub_pos = np.array([mr.hub_x_m, 0.0, mr.hub_z_m])
        com = -mass_blades * hub_pos / m_fus  # nominal vehicle CG at the body origin
        a = v.airframe
        inertia = np.array([[a.Ixx_kg_m2, 0.0, -a.Ixz_kg_m2], [0.0, a.Iyy_kg_m2, 0.0],
                            [-a.Ixz_kg_m2, 0.0, a.Izz_kg_m2]])
        # remove the blades' point-mass transfer and the fuselage's own offset term
        for mass, r in ((mass_blades, hub_pos), (m_fus, com)):
            inertia -= mass * (np.dot(r, r) * np.eye(3) - np.outer(r, r))
        self.fuselage_nominal = {"mass_kg": m_fus, "com_m": com, "inertia_kg_m2": inertia}
        m_total = self.nominal_mass_kg

        # The variation (module docstring) as parameter expressions; written so that at
        # dm = dx = 0 they evaluate exactly to the nominal numbers (ratios are 1.0, the
        # shift term 0.0), which keeps the nominal vehicle's results unchanged.
        def fuselage_mass(kin: Any) -> Any:
            return m_fus + kin.p("mass_delta_kg")

        def fuselage_com(kin: Any) -> Any:
            dm, dx = kin.p("mass_delta_kg"), kin.p("cg_x_offset_m")
            m_f = m_fus + dm
            # m_f c_f + m_b r_hub = (m + dm) dx e_x, with m_f0 c_f0 = -m_b r_hub
            return ca.DM(com) * (m_fus / m_f) + ca.vertcat((m_total + dm) * dx / m_f, 0.0, 0.0)

        def fuselage_inertia(kin: Any) -> Any:
            return ca.DM(inertia) * ((m_fus + kin.p("mass_delta_kg")) / m_fus)

        self.fuselage = m.add_body("fuselage", m.ground, FreeJoint(), mass_kg=fuselage_mass,
                                   com_m=fuselage_com, inertia_kg_m2=fuselage_inertia)
        if not self.full:
            m.add_constraint(VerticalPlaneConstraint("fuselage_plane", self.fuselage))
        self.rotor = RotorStructure(v, hub="free", model=m, parent=self.fuselage,
                                    hub_position_m=hub_pos, shaft_rotation=_rot_y(mr.shaft_tilt_rad))
        for name in PARAMETERS:
            m.add_parameter(name, 0.0)
        for name in VARIATION_PARAMETERS:  # appended: the other parameters keep their indices
            m.add_parameter(name, 0.0)
        for name in FULL_PARAMETERS if self.full else ():
            m.add_parameter(name, 0.0)
        self._cache: dict[int, dict[str, Any]] = {}
        self._add_states()
        self._add_loads()
        self._add_outputs()
        self.system: DAESystem = m.build()
        self.integrator = GeneralizedAlpha(self.system, step_s=step_s, rho_inf=rho_inf,
                                           newton_tol=1e-9, accept_tol=1e-6, compile=compile,
                                           rho_inf_states=rho_inf_states,
                                           jacobian_interval=jacobian_interval,
                                           periodic_coordinate=m.coordinate_index(self.rotor.azimuth),
                                           periodic_bins=max(1, round(2.0 * math.pi / (mr.omega_nominal_rad_s
                                                                                       * step_s))))
        self._cache.clear()  # symbolic work is done; do not keep the graphs alive
        self.parameter_names = list(m.parameter_names)
        # The collective control is the pitch at 0.75 R (DESIGN.md, vehicle limits); the
        # pitch bearing sets the mid-span of the inboard segment, so subtract the built-in
        # twist between the two.
        seg0 = self.rotor.blades[0].segments[0]
        s_mid0 = mr.hinge_offset_m + 0.5 * (seg0.start_m + seg0.end_m)
        self.collective_reference_twist_rad = (self.rotor.blades[0].twist_rate_rad_m
                                               * (0.75 * mr.radius_m - s_mid0))
        self.output_slices = self._output_slices()

    # ------------------------------------------------------------------ symbolic pieces
    def _set_inflow_options(self, inflow: str, harmonics: int, coupling: str | None, ground_effect: bool,
                            ground_elevation_m: float) -> None:
        """Validate and store the inflow options (class docstring)."""
        if inflow not in INFLOW_MODELS:
            raise ValueError(f"inflow must be one of {INFLOW_MODELS}, got {inflow!r}")
        if coupling is not None and coupling not in COUPLINGS:
            raise ValueError(f"inflow_coupling must be one of {COUPLINGS} or None, got {coupling!r}")
        if not isinstance(ground_effect, (bool, np.bool_)):
            raise ValueError(f"ground_effect must be a bool, got {ground_effect!r}")
        if not math.isfinite(float(ground_elevation_m)):
            raise ValueError(f"ground_elevation_m must be finite, got {ground_elevation_m!r}")
        self.inflow = inflow
        self.inflow_coupling = coupling or ("LinvV" if inflow == "pitt_peters" else "VLinv")
        self.ground_effect = bool(ground_effect)
        self.ground_elevation_m = float(ground_elevation_m)
        self.inflow_states: PetersHeStates | None = None
        names = list(STATES[:3])
        if inflow == "peters_he":
            self.inflow_states = PetersHeStates(harmonics)
            # plant state of each Peters-He state and the factor plant state / alpha: the
            # lowest three carry the Pitt-Peters variables (module docstring)
            lowest = {("c", 0, 1): ("lambda0", SQRT3), ("s", 1, 2): ("lambda1s", SQRT_15_2),
                      ("c", 1, 2): ("lambda1c", SQRT_15_2)}
            self._ph_map = [lowest.get(lab, (f"inflow_{lab[0]}{lab[1]}_{lab[2]}", 1.0))
                            for lab in self.inflow_states.labels]
            names += [n for n, _ in self._ph_map if n not in STATES[:3]]
        self.inflow_state_names: tuple[str, ...] = tuple(names)

    def _inflow_rates(self, lam: Any, alpha: Any, f_n: Any, psis: Any, rho: Any, omega: Any, mu: Any,
                      mu_z: Any, loads: tuple[Any, Any, Any]) -> dict[str, Any]:
        """Rates (1/s) of the inflow states by plant state name (SX).

        ``lam`` (3,) the states ``lambda0, lambda1s, lambda1c``; ``alpha`` (n,) the Peters-He
        states (None for Pitt-Peters); ``f_n`` (n_stations, n_blades) shaft-normal station
        loads (N/m); ``psis`` (n_blades,) azimuths (rad); ``rho`` (kg/m^3); ``omega`` (rad/s);
        ``mu``, ``mu_z`` flow ratios; ``loads`` ``(C_T, C_1s, C_1c)``.
        """
        if self.inflow_states is None:
            dlam = omega * pitt_peters_function(self.inflow_coupling)(lam, mu, mu_z, ca.vertcat(*loads))[0]
            return {name: dlam[i] for i, name in enumerate(STATES[:3])}
        states = self.inflow_states
        tau = peters_he_load_coefficients(f_n, psis, self.stations, rho, omega, states)
        dalpha = omega * peters_he_function(states.harmonics, self.inflow_coupling)(alpha, mu, mu_z, tau)[0]
        return {n: k * dalpha[i] for i, (n, k) in enumerate(self._ph_map)}

    def _aero(self, kin: Any) -> dict[str, Any]:
        """All aerodynamic quantities of one kinematics object, built once and shared by
        loads, state rates and outputs (the SX graph is reused, not duplicated)."""
        key = id(kin)
        if key in self._cache:
            return self._cache[key]
        mr = self.vehicle.main_rotor
        rotor, fus = self.rotor, self.fuselage
        st = self.stations
        n_b = len(rotor.blades)
        omega = kin.coordinate_rate(rotor.azimuth)
        psi0 = kin.coordinate(rotor.azimuth)
        r_hub = kin.rotation(rotor.hub)
        n_shaft = r_hub[:, 2]
        wind = ca.vertcat(kin.p("wind_x_m_s"), 0.0, kin.p("wind_z_m_s"))
        rho = density_symbolic(kin.q[kin.index("fuselage.z")])
        a_sound = kin.p("speed_of_sound_m_s")
        lam = ca.vertcat(*(kin.state(n) for n in STATES[:3]))
        tip_speed = omega * mr.radius_m
        ph = self.inflow_states
        alpha = None if ph is None else ca.vertcat(*(kin.state(n) / k for n, k in self._ph_map))
        k_ground = None
        if self.ground_effect:
            # hub height above the ground plane from the fuselage position and attitude
            v_rel = kin.velocity(rotor.hub) - wind
            v_ax = ca.dot(v_rel, n_shaft)
            mu_g = ca.sqrt(ca.dot(v_rel - v_ax * n_shaft, v_rel - v_ax * n_shaft) + 1e-6) / tip_speed
            height = (kin.position(rotor.hub)[2] - self.ground_elevation_m) / mr.radius_m
            k_ground = ground_effect_factor(height, mu_g, lam[0])
        lam0_blade = lam[0] if k_ground is None else k_ground * lam[0]
        u_t, u_p, u_r, pitch, rots, psis = [], [], [], [], [], []
        for i, blade in enumerate(rotor.blades):
            psi = psi0 + 2.0 * math.pi * i / n_b
            psis.append(psi)
            s_psi, c_psi = ca.sin(psi), ca.cos(psi)
            if ph is not None:
                cos_m, sin_m = azimuth_harmonics(psi, ph.harmonics)
            for r in st.r_m:
                body, point, twist = blade.station(float(r))
                x = r / mr.radius_m
                if ph is None:
                    lam_local = lam0_blade + x * (lam[1] * s_psi + lam[2] * c_psi)
                else:  # the finite-state distribution over radius and azimuth at this station
                    basis = peters_he_basis(ph, float(x), cos_m, sin_m, 1.0 if k_ground is None else k_ground)
                    lam_local = ca.dot(ca.vertcat(*basis), alpha)
                v_air = wind - lam_local * tip_speed * n_shaft
                rot = kin.rotation(body)
                w = ca.mtimes(rot.T, v_air - kin.velocity(body, point))
                u_t.append(-w[1])
                u_p.append(-w[2])
                u_r.append(w[0])
                pitch.append(twist)
                rots.append((body, point, rot))
        frac = np.tile(st.lift_fraction, n_b)
        loads = section_loads(ca.vertcat(*u_t), ca.vertcat(*u_p), ca.vertcat(*u_r),
                              ca.DM(pitch), mr.chord_m, rho, a_sound, airfoil=self.airfoil_model,
                              lift_factor=ca.DM(frac))
        dr = np.tile(st.dr_m, n_b)
        forces, moments, f_shaft = [], [], []
        for k, (_, _, rot) in enumerate(rots):
            f_sec = ca.vertcat(loads.f_r_N_m[k], loads.f_t_N_m[k], loads.f_n_N_m[k])
            f_w = ca.mtimes(rot, f_sec)
            forces.append(f_w * dr[k])
            moments.append(rot[:, 0] * loads.moment_N[k] * dr[k])
            f_shaft.append(ca.dot(f_w, n_shaft))
        f_n = ca.reshape(ca.vertcat(*f_shaft), st.count, n_b)
        ct, c1s, c1c = rotor_load_coefficients(f_n, ca.vertcat(*psis), st, rho, omega)
        # hub velocity relative to the air in shaft axes: advance ratio and mu_z
        v_hub = kin.velocity(rotor.hub) - wind
        v_n = ca.dot(v_hub, n_shaft)
        v_plane = v_hub - v_n * n_shaft
        mu = ca.sqrt(ca.dot(v_plane, v_plane) + 1e-6) / tip_speed
        mu_z = v_n / tip_speed
        dlam = self._inflow_rates(lam, alpha, f_n, ca.vertcat(*psis), rho, omega, mu, mu_z, (ct, c1s, c1c))
        # fuselage-frame quantities
        r_f = kin.rotation(fus)
        v_body = ca.mtimes(r_f.T, kin.velocity(fus) - wind)
        om_body = kin.angular_velocity(fus, "body")
        v_i = lam[0] * tip_speed
        air = airframe_aero_function(self.airframe)(v_body, om_body, rho, v_i)
        v_tr = ca.mtimes(r_f.T, kin.velocity(fus, self.tail.position_m) - wind)
        tr = tail_rotor_function(self.tail)(v_tr, rho, kin.p("theta0_tr_rad"), omega,
                                            kin.state("lambda0_tr"))
        p_e = kin.state("engine_power_fraction") * self.power_ref_W
        torque = shaft_torque(p_e, omega, tr[3], self.drivetrain)
        out = {"forces": forces, "moments": moments, "rots": rots, "ct": ct, "mu": mu, "loads": loads,
               "dlam": dlam, "air": air, "tr": tr, "p_e": p_e, "torque": torque,
               "omega": omega, "r_f": r_f, "rho": rho, "lam": lam}
        self._cache[key] = out
        return out

    def _add_states(self) -> None:
        m = self.model
        for name in STATES[:3]:
            m.add_state(name, lambda kin, name=name: self._aero(kin)["dlam"][name],
                        0.05 if name == "lambda0" else 0.0)
        m.add_state("lambda0_tr", lambda kin: self._aero(kin)["tr"][5], 0.05)
        m.add_state("engine_power_fraction", lambda kin: engine_power_rate(
            kin.state("engine_power_fraction") * self.power_ref_W, kin.p("power_command_W"),
            self.drivetrain) / self.power_ref_W, 0.5)
        # higher Peters-He states after the fixed ones, so STATES keeps its indices
        for name in self.inflow_state_names[3:]:
            m.add_state(name, lambda kin, name=name: self._aero(kin)["dlam"][name], 0.0)

    def _hold(self, kin: Any) -> tuple[Any, Any, Any]:
        """Trim-hold force (world), moment (world; longitudinal: about world y, a scalar)
        and rotor-speed torque."""
        hold = kin.p("hold")
        if self.full:
            a = self.vehicle.airframe
            force, moment, _ = full_hold(kin, self.fuselage, self.mass_kg, (a.Ixx_kg_m2, a.Iyy_kg_m2, a.Izz_kg_m2),
                                         HOLD_VELOCITY_RATE_1_S, HOLD_PITCH_FREQUENCY_RAD_S)
            return force, moment, self._hold_torque(kin)
        v = kin.velocity(self.fuselage)
        target = ca.vertcat(kin.p("hold_vx_m_s"), 0.0, kin.p("hold_vz_m_s"))
        force = -hold * self.mass_kg * HOLD_VELOCITY_RATE_1_S * (v - target)
        theta, q = self._pitch(kin)
        iyy = self.vehicle.airframe.Iyy_kg_m2
        w0 = HOLD_PITCH_FREQUENCY_RAD_S
        nose_up = -hold * iyy * (w0 * w0 * (theta - kin.p("hold_theta_rad")) + 2.0 * w0 * q)
        return force, -nose_up, self._hold_torque(kin)

    def _hold_torque(self, kin: Any) -> Any:
        i_r = self.vehicle.main_rotor.rotor_polar_inertia_kg_m2
        return -kin.p("hold") * i_r * HOLD_OMEGA_RATE_1_S * (kin.coordinate_rate(self.rotor.azimuth)
                                                             - kin.p("hold_omega_rad_s"))

    def _pitch(self, kin: Any) -> tuple[Any, Any]:
        r_f = kin.rotation(self.fuselage)
        if self.full:
            return pitch_and_rate(r_f, kin.angular_velocity(self.fuselage, "world"))
        theta = ca.atan2(r_f[2, 0], r_f[0, 0])
        q = -kin.angular_velocity(self.fuselage, "world")[1]
        return theta, q

    def _add_loads(self) -> None:
        m = self.model
        n_st = self.stations.count
        for b, blade in enumerate(self.rotor.blades):
            for j, r in enumerate(self.stations.r_m):
                body, point, _ = blade.station(float(r))
                k = b * n_st + j
                m.add_force(AppliedLoad(body, lambda kin, k=k: (self._aero(kin)["forces"][k],
                                                                self._aero(kin)["moments"][k]),
                                        point))

        def airframe(kin: Any) -> tuple[Any, Any]:
            d = self._aero(kin)
            r_f = d["r_f"]
            f_body = d["air"][0] + d["tr"][0]
            m_body = d["air"][1] + d["tr"][1]
            f_hold, m_hold, _ = self._hold(kin)
            if not self.full:
                m_hold = ca.vertcat(0.0, m_hold, 0.0)  # about world y
            return ca.mtimes(r_f, f_body) + f_hold, ca.mtimes(r_f, m_body) + m_hold

        m.add_force(AppliedLoad(self.fuselage, airframe, (0.0, 0.0, 0.0)))

        def drive(kin: Any) -> Any:
            out = ca.SX.zeros(kin.n_q)
            out[kin.index(self.rotor.azimuth)] = self._aero(kin)["torque"] + self._hold(kin)[2]
            return out

        m.add_force(GeneralizedForce(drive))

    def _add_outputs(self) -> None:
        m = self.model
        fus, rotor = self.fuselage, self.rotor

        def y(kin: Any) -> Any:
            theta, q = self._pitch(kin)
            return ca.vertcat(kin.coordinate("fuselage.x"), kin.coordinate("fuselage.z"),
                              kin.coordinate_rate("fuselage.x"), kin.coordinate_rate("fuselage.z"),
                              theta, q, kin.coordinate_rate(rotor.azimuth))

        def diagnostics(kin: Any) -> Any:
            d = self._aero(kin)
            r_f = d["r_f"]
            acc = kin.acceleration(fus)
            specific = acc - ca.DM(self.model.gravity_m_s2)
            load_factor = ca.dot(specific, r_f[:, 2]) / GRAVITY_M_S2
            # loads the hub subtree puts on the fuselage, fuselage axes
            f_hub, n_hub = kin.body_wrenches()[id(rotor.hub)]
            r_rel = ca.mtimes(r_f.T, kin.rotation(rotor.hub))
            f_on_fus = -ca.mtimes(r_rel, f_hub)
            n_on_fus = -ca.mtimes(r_rel, n_hub)
            b0 = rotor.blades[0]
            lam_mult = ca.DM.zeros(3) if self.full else kin.multiplier("fuselage_plane")
            f_hold, m_hold_y, torque_hold = self._hold(kin)
            tr, air = d["tr"], d["air"]
            thrust = sum(ca.dot(f, r_rel[:, 2]) for f in [ca.mtimes(r_f.T, ff) for ff in d["forces"]])
            airspeed = ca.sqrt(ca.dot(kin.velocity(fus) - ca.vertcat(kin.p("wind_x_m_s"), 0.0,
                                                                    kin.p("wind_z_m_s")),
                                      kin.velocity(fus) - ca.vertcat(kin.p("wind_x_m_s"), 0.0,
                                                                    kin.p("wind_z_m_s"))) + 1e-12)
            eta = self.drivetrain.transmission_efficiency
            vals = {
                "load_factor": load_factor,
                "hub_force_x_N": f_on_fus[0], "hub_force_z_N": f_on_fus[2],
                "hub_moment_y_N_m": n_on_fus[1], "thrust_N": thrust,
                "flap_rad": kin.coordinate(b0.flap[0]), "lag_rad": kin.coordinate(b0.lag[0]),
                "pitch_rad": kin.coordinate(b0.pitch), "tip_flap_rad": kin.coordinate(b0.flap[-1]),
                "power_W": d["p_e"], "main_rotor_power_W": eta * d["p_e"] - tr[2],
                "shaft_torque_N_m": d["torque"], "tail_power_W": tr[2], "tail_thrust_N": tr[4],
                "lambda0": d["lam"][0], "lambda1s": d["lam"][1], "lambda1c": d["lam"][2],
                "lambda0_tr": kin.state("lambda0_tr"), "ct": d["ct"], "mu": d["mu"],
                "plane_force_y_N": lam_mult[0], "plane_moment_roll_N_m": lam_mult[1],
                "plane_moment_yaw_N_m": lam_mult[2],
                "hold_force_x_N": f_hold[0], "hold_force_z_N": f_hold[2],
                "hold_moment_N_m": -m_hold_y, "hold_torque_N_m": torque_hold,
                "accel_z_m_s2": acc[2],
                "fuselage_download_N": -air[2][2],
                "airspeed_m_s": airspeed,
            }
            if self.full:  # the hold in the flight-path frame and the lateral motion
                a = self.vehicle.airframe
                vals.update(full_hold(kin, fus, self.mass_kg, (a.Ixx_kg_m2, a.Iyy_kg_m2, a.Izz_kg_m2),
                                      HOLD_VELOCITY_RATE_1_S, HOLD_PITCH_FREQUENCY_RAD_S)[2])
                vals.update(lateral_diagnostics(kin, fus, ca.vertcat(kin.p("wind_x_m_s"), 0.0,
                                                                     kin.p("wind_z_m_s"))))
            return ca.vertcat(*(vals[k] for k in self.diagnostic_names))

        m.add_output("y", y)
        m.add_output("diagnostics", diagnostics)

    def _output_slices(self) -> dict[str, slice]:
        out, start = {}, 0
        for name, expr in self.system.outputs.items():
            out[name] = slice(start, start + expr.numel())
            start += expr.numel()
        return out

    # ------------------------------------------------------------------ numeric helpers
    @property
    def mass_kg(self) -> float:
        """Gross mass (kg) of the current variation (nominal + ``mass_delta_kg``)."""
        return self.nominal_mass_kg + self.mass_delta_kg

    def check_variation(self, mass_delta_kg: float, cg_x_offset_m: float) -> tuple[float, float]:
        """Validated ``(mass_delta_kg, cg_x_offset_m)`` as floats.

        Raises
        ------
        ValueError
            Non-finite values, ``|mass_delta_kg|`` above :data:`MASS_DELTA_MAX_FRACTION` of
            the nominal mass or ``|cg_x_offset_m|`` above :data:`CG_X_OFFSET_MAX_M`.
        """
        dm, dx = float(mass_delta_kg), float(cg_x_offset_m)
        lim = MASS_DELTA_MAX_FRACTION * self.nominal_mass_kg
        if not (math.isfinite(dm) and abs(dm) <= lim):
            raise ValueError(f"mass_delta_kg must be within +-{lim:.0f} kg "
                             f"({MASS_DELTA_MAX_FRACTION:.0%} of {self.nominal_mass_kg:.0f} kg), got {mass_delta_kg!r}")
        if not (math.isfinite(dx) and abs(dx) <= CG_X_OFFSET_MAX_M):
            raise ValueError(f"cg_x_offset_m must be within +-{CG_X_OFFSET_MAX_M} m, got {cg_x_offset_m!r}")
        return dm, dx

    @contextmanager
    def varied(self, mass_delta_kg: float = 0.0, cg_x_offset_m: float = 0.0) -> Iterator[Helicopter]:
        """Make a variation the current one inside a ``with`` block (then restore).

        :meth:`params` and :attr:`mass_kg` follow it, so code that only calls those (e.g.
        :func:`rotorgym.plant.trim.trim_level_flight`) flies the varied vehicle::

            with heli.varied(mass_delta_kg=725.7, cg_x_offset_m=0.1):
                trim = trim_level_flight(heli, 0.0)
        """
        dm, dx = self.check_variation(mass_delta_kg, cg_x_offset_m)
        saved = self.mass_delta_kg, self.cg_x_offset_m
        self.mass_delta_kg, self.cg_x_offset_m = dm, dx
        try:
            yield self
        finally:
            self.mass_delta_kg, self.cg_x_offset_m = saved

    def params(self, controls: Any, wind_m_s: Any = (0.0, 0.0), altitude_m: float = 0.0,
               hold: dict[str, float] | None = None, *, mass_delta_kg: float | None = None,
               cg_x_offset_m: float | None = None) -> np.ndarray:
        """Parameter vector (n_p,) for controls ``[theta0, theta0_tr, theta1c, theta1s, P]``
        (rad, rad, rad, rad, W), earth-frame wind (2,) (m/s), the altitude of the speed of
        sound (m), optional trim-hold targets (keys ``vx_m_s, vz_m_s, theta_rad,
        omega_rad_s``; full configuration also ``phi_rad``) and the vehicle variation
        (gross-mass change, kg; forward CG shift, m; ``None``: the current one, see
        :meth:`varied`)."""
        dm = self.mass_delta_kg if mass_delta_kg is None else mass_delta_kg
        dx = self.cg_x_offset_m if cg_x_offset_m is None else cg_x_offset_m
        if mass_delta_kg is not None or cg_x_offset_m is not None:
            dm, dx = self.check_variation(dm, dx)
        u = np.asarray(controls, dtype=float).reshape(-1)
        if u.shape != (5,) or not np.all(np.isfinite(u)):
            raise ValueError(f"controls must be a finite (5,) vector, got {controls!r}")
        w = np.asarray(wind_m_s, dtype=float).reshape(-1)
        if w.shape != (2,) or not np.all(np.isfinite(w)):
            raise ValueError(f"wind_m_s must be a finite (2,) vector, got {wind_m_s!r}")
        vals = {"theta0_rad": u[0] - self.collective_reference_twist_rad, "theta0_tr_rad": u[1], "theta1c_rad": u[2],
                "theta1s_rad": u[3], "power_command_W": u[4], "wind_x_m_s": w[0],
                "wind_z_m_s": w[1], "speed_of_sound_m_s": float(speed_of_sound_m_s(altitude_m))}
        if hold is not None:
            vals["hold"] = 1.0
            for k, val in hold.items():
                vals[f"hold_{k}"] = float(val)
        if dm or dx:  # the defaults are 0: the nominal vehicle costs no extra work
            vals["mass_delta_kg"], vals["cg_x_offset_m"] = dm, dx
        return self.system.params(vals)

    def param_index(self, name: str) -> int:
        return self.parameter_names.index(name)

    def diagnostics_dict(self, rows: Any) -> dict[str, Any]:
        """Diagnostics by name (every :data:`DIAGNOSTICS` entry) from the ``diagnostics``
        output columns (..., n) of this model; the lateral entries a longitudinal model does
        not compute are zeros (the plane constraint holds them there)."""
        d = np.asarray(rows, dtype=float)
        out = {k: d[..., i] for i, k in enumerate(self.diagnostic_names)}
        zero = np.zeros(d.shape[:-1]) if d.ndim > 1 else 0.0
        return {k: out.get(k, zero) for k in DIAGNOSTICS}

    def initial_guess_state(self, vx_m_s: float, theta_rad: float, altitude_m: float,
                            controls: Any, lambda0: float, lambda0_tr: float, roll_rad: float = 0.0) -> Any:
        """Consistent state with the fuselage in steady level motion (attitude: pitch
        ``theta_rad``, and in the full configuration roll ``roll_rad``), the rotor at nominal
        speed with blades undeflected and the given inflow (a start for trim)."""
        s = self.system
        q = s.default_q
        qd = np.zeros(s.n_q)
        idx = self.model.coordinate_index
        q[idx("fuselage.z")] = altitude_m
        if roll_rad and not self.full:
            raise ValueError("roll_rad needs the full configuration")
        q[idx("fuselage.p0")] = math.cos(0.5 * theta_rad)
        q[idx("fuselage.p2")] = -math.sin(0.5 * theta_rad)
        if roll_rad:
            for k, val in enumerate(attitude_quaternion(theta_rad, roll_rad)):
                q[idx(f"fuselage.p{k}")] = val
        qd[idx("fuselage.x")] = vx_m_s
        qd[idx(self.rotor.azimuth)] = self.vehicle.main_rotor.omega_nominal_rad_s
        z = s.default_z
        z[STATES.index("lambda0")] = lambda0
        z[STATES.index("lambda0_tr")] = lambda0_tr
        z[STATES.index("engine_power_fraction")] = float(controls[4]) / self.power_ref_W
        p = self.params(controls, altitude_m=altitude_m)
        return self.integrator.initial_state(q, qd, 0.0, p, z=z)

