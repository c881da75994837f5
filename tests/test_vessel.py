import math

import numpy as np
import pytest

from mooring_gym.thrusters import ActuatorLimits, resolve_actuators
from mooring_gym.vessel import KEMPENAAR_BALLAST, KEMPENAAR_LOADED, resolve_vessel

RHO = 1000.0


@pytest.mark.parametrize("vessel", [KEMPENAAR_LOADED, KEMPENAAR_BALLAST])
def test_symmetric_parts_of_m_and_d_are_positive_definite(vessel):
    for matrix in (vessel.mass_matrix, vessel.damping_matrix):
        assert np.all(np.linalg.eigvalsh(0.5 * (matrix + matrix.T)) > 0.0)


@pytest.mark.parametrize("vessel", [KEMPENAAR_LOADED, KEMPENAAR_BALLAST])
def test_mass_inverse_is_the_inverse(vessel):
    np.testing.assert_allclose(vessel.mass_matrix @ vessel.mass_matrix_inv, np.eye(3), atol=1e-12)


def clarke83(L, B, T, CB, U):
    """Independent recomputation of the data sheet's Clarke (1983) derivatives."""
    S = math.pi * (T / L) ** 2
    yvdot = S * (1 + 0.16 * CB * B / T - 5.1 * (B / L) ** 2)
    yrdot = S * (0.67 * B / L - 0.0033 * (B / T) ** 2)
    nvdot = S * (1.1 * B / L - 0.041 * B / T)
    nrdot = S * (1 / 12 + 0.017 * CB * B / T - 0.33 * B / L)
    yv = S * (1 + 0.4 * CB * B / T)
    yr = S * (-0.5 + 2.2 * B / L - 0.08 * B / T)
    nv = S * (0.5 + 2.4 * T / L)
    nr = S * (0.25 + 0.039 * B / T - 0.56 * B / L)
    h = 0.5 * RHO
    return {
        "Y_vdot": -yvdot * h * L**3,
        "Y_rdot": -yrdot * h * L**4,
        "N_vdot": -nvdot * h * L**4,
        "N_rdot": -nrdot * h * L**5,
        "d22": h * L**2 * U * yv,
        "d23": h * L**3 * U * yr,
        "d32": h * L**3 * U * nv,
        "d33": h * L**4 * U * nr,
    }


def test_loaded_preset_matches_clarke_regressions_and_displacement():
    v = KEMPENAAR_LOADED
    expected = clarke83(v.lpp, v.beam, v.draught, 0.85, 2.0)
    for name, value in expected.items():
        assert getattr(v, name) == pytest.approx(value, rel=0.02), name
    mass = RHO * 0.85 * v.lpp * v.beam * v.draught
    assert v.mass == pytest.approx(mass, rel=0.002)
    assert v.inertia_z == pytest.approx(mass * (0.25 * v.lpp) ** 2, rel=0.002)
    # Söding's surge added mass and the T_surge = L s surge damping.
    volume = mass / RHO
    assert -v.X_udot == pytest.approx(2.7 * RHO * volume ** (5 / 3) / v.lpp**2, rel=0.02)
    assert v.d11 == pytest.approx((v.mass - v.X_udot) / v.lpp, rel=0.01)


def test_time_constants_of_the_data_sheet():
    v = KEMPENAAR_LOADED
    assert v.mass_matrix[0, 0] / v.d11 == pytest.approx(54.0, rel=0.02)
    # The data sheet quotes the uncoupled time constants (m - Y_v̇)/Y_v and (I_z - N_ṙ)/N_r.
    assert v.mass_matrix[1, 1] / v.d22 == pytest.approx(38.0, rel=0.02)
    assert v.mass_matrix[2, 2] / v.d33 == pytest.approx(16.0, rel=0.02)
    # The coupled sway-yaw modes are stable (positive real parts).
    eig = np.linalg.eigvals(v.mass_matrix_inv[1:, 1:] @ v.damping_matrix[1:, 1:])
    assert np.all(np.real(eig) > 0)


def test_invalid_parameters_name_the_field():
    with pytest.raises(ValueError, match="mass"):
        KEMPENAAR_LOADED.replace(mass=-1.0)
    with pytest.raises(ValueError, match="l_azimuth"):
        KEMPENAAR_LOADED.replace(l_azimuth=5.0)
    with pytest.raises(ValueError, match="max_bow_force"):
        ActuatorLimits("x", 1.0, -1.0, 0.1)
    with pytest.raises(ValueError, match="ballast"):
        resolve_vessel("empty")
    with pytest.raises(ValueError, match="realistic"):
        resolve_actuators("huge")
