"""Signal speeds against VALIDATION.md section 1 (computed values)."""

import math

import pytest

from chipsim.solvers.timestep import acoustic_dt, p_wave_speed


def test_p_wave_speed_steel_and_rubber():
    assert p_wave_speed(210e9, 0.3, 7840) == pytest.approx(6005, rel=1e-3)
    assert p_wave_speed(3.05e6, 0.49, 3265) == pytest.approx(126.4, rel=1e-3)


def test_p_wave_faster_than_bulk_speed():
    E, nu, rho = 210e9, 0.3, 7840
    bulk = math.sqrt(E / (3 * (1 - 2 * nu)) / rho)
    # c_P / c_bulk = sqrt(3 (1 - nu) / (1 + nu)) = 1.271 for nu = 0.3 (VALIDATION.md: '27 %')
    assert p_wave_speed(E, nu, rho) / bulk == pytest.approx(math.sqrt(3 * 0.7 / 1.3), rel=1e-9)
    assert p_wave_speed(E, nu, rho) / bulk == pytest.approx(1.27, abs=0.005)


def test_acoustic_dt():
    assert acoustic_dt(1e-3, 6000.0, 0.0, 0.25) == pytest.approx(0.25e-3 / 6000.0)
    assert acoustic_dt(1e-3, 0.0, 0.0, 0.25) == math.inf
