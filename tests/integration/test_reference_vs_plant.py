"""Cross-check of the reduced model against the comprehensive plant in trim."""

import math

import numpy as np
import pytest

from rotorgym.plant.helicopter import Helicopter
from rotorgym.plant.trim_cache import cached_trim
from rotorgym.reduced import ReducedModel
from rotorgym.reduced.model import preset_options
from rotorgym.reduced.trim import KT_TO_M_S, trim_sweep


@pytest.mark.slow
def test_wake_airframe_reference_trims_through_the_pitch_up_like_the_plant():
    """Through the speeds where the rotor wake leaves the stabilator (40 / 50 / 60 kt, sea
    level), the reference model with the plant's airframe (``airframe="wake"``) trims at the
    plant's pitch attitude within 1 deg, and both show the pitch-up: the attitude peaks at
    50 kt by more than 1 deg and the longitudinal cyclic moves back aft after it. The two
    models share the airframe but not the rotor (blade-element theory in uniform inflow
    against the elastic lifting line in Pitt-Peters inflow), so the agreement tests the
    airframe's coupling to the rest of each model."""
    speeds_kt = (40.0, 50.0, 60.0)
    heli = Helicopter()
    plant = [cached_trim(heli, kt * KT_TO_M_S, 0.0) for kt in speeds_kt]
    reduced = trim_sweep(ReducedModel(airframe="wake"), np.array(speeds_kt) * KT_TO_M_S, altitude_m=0.0)
    for p_trim, r_trim in zip(plant, reduced):
        assert r_trim.y[4] == pytest.approx(p_trim.y[4], abs=math.radians(1.0))
    for trims in (plant, reduced):
        pitch = [t.y[4] for t in trims]
        cyclic = [t.u[3] for t in trims]
        assert pitch[1] > max(pitch[0], pitch[2]) + math.radians(1.0)
        assert cyclic[2] > cyclic[1]


@pytest.mark.slow
def test_cyclic_blade_torsion_brings_the_trim_cyclic_to_the_plants():
    """The 1/rev elastic twist (``blade_torsion="collective_and_cyclic"``) tilts the reference
    rotor's disk forward for a given cyclic, as the plant's soft blade does: at 60 / 80 / 100 kt
    (sea level) the plant-matched reference model trims within 0.3 deg of the plant's
    longitudinal cyclic, where without it the difference is 0.4-0.9 deg (measured when the
    option was added), and the option at least halves it at each speed."""
    speeds_kt = (60.0, 80.0, 100.0)
    heli = Helicopter()
    plant = [cached_trim(heli, kt * KT_TO_M_S, 0.0) for kt in speeds_kt]
    speeds = np.array(speeds_kt) * KT_TO_M_S
    with_cyclic = trim_sweep(ReducedModel(**preset_options("plant_matched")), speeds, altitude_m=0.0)
    without = trim_sweep(ReducedModel(**preset_options("plant_matched", blade_torsion="collective")), speeds,
                         altitude_m=0.0)
    for p_trim, c_trim, m_trim in zip(plant, with_cyclic, without):
        gap, gap_without = abs(c_trim.u[3] - p_trim.u[3]), abs(m_trim.u[3] - p_trim.u[3])
        assert gap < math.radians(0.3)
        assert gap < 0.5 * gap_without
