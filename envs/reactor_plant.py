"""Ricker's two-phase reactor (simplified Tennessee Eastman, "TE4"), vectorised over many plants.

N. L. Ricker, "Model predictive control of a continuous, nonlinear, two-phase reactor", J. Process
Control 3(2):109-123, 1993, following his simulation code (te_4.f) where it differs from the paper:
valve positions in %, so F3 = Cv3 * X3 * sqrt(P - 100) gives the base purge of 7.05 kmol/h.

Every array has the plants on its first axis, so 1000 plants integrate as fast as one.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

TOTAL_VOLUME = 122.0  # m3, reactor + separator
GAS_CONSTANT = 8.314  # kJ / (kmol K): P in kPa from kmol and m3
TEMPERATURE = 373.0  # K
LIQUID_DENSITY = 8.3  # kmol / m3
LIQUID_CAPACITY = 30.0  # m3 = 100 % level
VALVE_TIME_CONSTANT = 2.77e-3  # h
VALVE_CV = np.array([3.3046, 0.2246, 0.00352, 0.0417])
RATE_CONSTANT = 0.00117
PC_EXPONENT = 0.4
FEED1_COMPOSITION = (0.485, 0.005, 0.51)  # A, B, C
LEVEL_SETPOINT = 44.17670682730923  # % (= 110 / 8.3 / 30 * 100)
LEVEL_CONTROLLER_BIAS = 47.03024823457651
LEVEL_CONTROLLER_GAIN = -1.4
SHUTDOWN_PRESSURE = 3000.0  # kPa
SAMPLE_TIME = 0.1  # h
EULER_STEP = 0.002  # h, Ricker's explicit Euler sub-step (the valves are stiff relative to 0.1 h)

BASE_STATE = np.array(
    [
        44.49999958429348,
        13.53296996509594,
        36.64788062995841,
        110.0,
        60.95327313484253,
        25.02232231706676,
        39.25777017606444,
        47.03024823457651,
    ]
)
BASE_INPUTS = BASE_STATE[4:7].copy()
BASE_OUTPUTS = np.array([201.43, 5.62, 7.05, 100.00, 2700.0, 44.18, 47.00, 14.29, 38.71, 0.2415])
STATE_NAMES = ("N_A", "N_B", "N_C", "N_D", "X1", "X2", "X3", "X4")
MEASUREMENT_NAMES = ("F1", "F2", "F3", "F4", "P", "level", "A", "B", "C", "cost")
MEASUREMENT_UNITS = ("kmol/h", "kmol/h", "kmol/h", "kmol/h", "kPa", "%", "mol %", "mol %", "mol %", "$/kmol")


@dataclass
class PlantParameters:
    """Disturbance parameters, one value per plant (arrays broadcast against the plant axis)."""

    feed1_a: np.ndarray | float = FEED1_COMPOSITION[0]
    feed1_b: np.ndarray | float = FEED1_COMPOSITION[1]
    feed2_max: np.ndarray | float = 100.0  # % ; 0 models loss of feed 2
    rate_constant: np.ndarray | float = RATE_CONSTANT
    pc_exponent: np.ndarray | float = PC_EXPONENT
    extra: dict = field(default_factory=dict)


def soft_saturate(command: np.ndarray) -> np.ndarray:
    """Ricker's smooth valve limits: exp(u - 1) below 1 %, 100 - exp(99 - u) above 99 %."""
    low = np.exp(np.minimum(command, 1.0) - 1.0)
    high = 100.0 - np.exp(99.0 - np.maximum(command, 99.0))
    return np.where(command <= 1.0, low, np.where(command >= 99.0, high, command))


def _algebra(state: np.ndarray) -> dict[str, np.ndarray]:
    """Pressure, level, vapour composition and flows from the state (P, 8). Guarded against the
    edges a valid input can still reach (empty vapour, liquid filling the vessel, P below 100 kPa)."""
    holdups = np.maximum(state[:, :4], 0.0)
    liquid_volume = np.minimum(holdups[:, 3] / LIQUID_DENSITY, TOTAL_VOLUME - 1e-3)
    vapour_volume = TOTAL_VOLUME - liquid_volume
    vapour_moles = np.maximum(holdups[:, :3].sum(1), 1e-9)
    pressure = vapour_moles * GAS_CONSTANT * TEMPERATURE / vapour_volume
    composition = holdups[:, :3] / vapour_moles[:, None]
    head = np.sqrt(np.maximum(pressure - 100.0, 0.0))
    valves = state[:, 4:]
    flows = np.stack(
        [
            VALVE_CV[0] * valves[:, 0],
            VALVE_CV[1] * valves[:, 1],
            VALVE_CV[2] * valves[:, 2] * head,
            np.where(holdups[:, 3] > 0.0, VALVE_CV[3] * valves[:, 3] * head, 0.0),
        ],
        axis=1,
    )
    return {
        "pressure": pressure,
        "level": 100.0 * liquid_volume / LIQUID_CAPACITY,
        "composition": composition,
        "flows": flows,
    }


def derivatives(state: np.ndarray, inputs: np.ndarray, params: PlantParameters) -> np.ndarray:
    """d(state)/dt in units per hour. :param state: (P, 8). :param inputs: (P, 3) valve commands in %."""
    algebra = _algebra(state)
    pressure, composition, flows = algebra["pressure"], algebra["composition"], algebra["flows"]
    partial_a = composition[:, 0] * pressure
    partial_c = composition[:, 2] * pressure
    rate = params.rate_constant * partial_a**1.2 * partial_c**params.pc_exponent
    feed1_c = 1.0 - params.feed1_a - params.feed1_b
    d_holdups = np.stack(
        [
            params.feed1_a * flows[:, 0] + flows[:, 1] - composition[:, 0] * flows[:, 2] - rate,
            params.feed1_b * flows[:, 0] - composition[:, 1] * flows[:, 2],
            feed1_c * flows[:, 0] - composition[:, 2] * flows[:, 2] - rate,
            rate - flows[:, 3],
        ],
        axis=1,
    )
    level_command = LEVEL_CONTROLLER_BIAS + LEVEL_CONTROLLER_GAIN * (LEVEL_SETPOINT - algebra["level"])
    targets = soft_saturate(np.concatenate([inputs, level_command[:, None]], axis=1))
    targets[:, 1] = np.minimum(targets[:, 1], params.feed2_max)
    d_valves = (targets - state[:, 4:]) / VALVE_TIME_CONSTANT
    return np.concatenate([d_holdups, d_valves], axis=1)


def integrate(state: np.ndarray, inputs: np.ndarray, params: PlantParameters, duration: float = SAMPLE_TIME) -> np.ndarray:
    """Advance (P, 8) states over ``duration`` hours with inputs held, by explicit Euler sub-steps of 0.002 h."""
    n_steps = max(1, round(duration / EULER_STEP))
    step = duration / n_steps
    for _ in range(n_steps):
        state = state + step * derivatives(state, inputs, params)
    return state


def vapour_composition(state: np.ndarray) -> np.ndarray:
    """(P, 3) mole fractions of A, B, C in the vapour (what the purge analyser samples)."""
    return _algebra(state)["composition"]


def measurements(state: np.ndarray, analysed_composition: np.ndarray) -> np.ndarray:
    """The 10 measurements (P, 10): F1..F4, P, level, mol % A, B, C in the purge (from the analyser's
    delayed sample), and the operating cost in $/kmol of product."""
    algebra = _algebra(state)
    flows = algebra["flows"]
    cost = (
        flows[:, 2] * (2.206 * analysed_composition[:, 0] + 6.177 * analysed_composition[:, 2]) / np.maximum(flows[:, 3], 1e-6)
    )
    return np.concatenate(
        [flows, algebra["pressure"][:, None], algebra["level"][:, None], 100.0 * analysed_composition, cost[:, None]], axis=1
    )


def valve_positions_from_measurements(obs: np.ndarray) -> np.ndarray:
    """Feed-1, feed-2 and purge valve positions (n, 3) implied by measured flows and pressure."""
    head = np.sqrt(np.maximum(obs[:, 4] - 100.0, 1e-9))
    return np.stack([obs[:, 0] / VALVE_CV[0], obs[:, 1] / VALVE_CV[1], obs[:, 2] / (VALVE_CV[2] * head)], axis=1)


def steady_state(a_fraction: float, product_rate: float, pressure: float) -> np.ndarray:
    """Ricker's te_4_ss: the state (8,) with the given purge A fraction, F4 (kmol/h) and P (kPa).

    :raises ValueError: when no feasible steady state exists (negative B fraction or flows).
    """
    partial_a = pressure * a_fraction
    partial_c = (product_rate / (RATE_CONSTANT * partial_a**1.2)) ** (1.0 / PC_EXPONENT)
    c_fraction = partial_c / pressure
    b_fraction = 1.0 - a_fraction - c_fraction
    ya1, yb1, yc1 = FEED1_COMPOSITION
    # Unknowns F1, F2, F3: A, B and C balances.
    matrix = np.array([[ya1, 1.0, -a_fraction], [yb1, 0.0, -b_fraction], [yc1, 0.0, -c_fraction]])
    f1, f2, f3 = np.linalg.solve(matrix, np.array([product_rate, 0.0, product_rate]))
    if b_fraction < 0 or min(f1, f2, f3) < 0:
        raise ValueError(f"No feasible steady state at yA = {a_fraction}, F4 = {product_rate}, P = {pressure}.")
    head = np.sqrt(pressure - 100.0)
    liquid_moles = 110.0
    vapour_moles = pressure * (TOTAL_VOLUME - liquid_moles / LIQUID_DENSITY) / (GAS_CONSTANT * TEMPERATURE)
    return np.array(
        [
            vapour_moles * a_fraction,
            vapour_moles * b_fraction,
            vapour_moles * c_fraction,
            liquid_moles,
            f1 / VALVE_CV[0],
            f2 / VALVE_CV[1],
            f3 / (VALVE_CV[2] * head),
            product_rate / (VALVE_CV[3] * head),
        ]
    )
