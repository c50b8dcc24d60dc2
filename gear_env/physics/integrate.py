"""Fixed-step RK4 over a batch, with sub-steps sized for stiffness.

One integrator serves every model.  Models are picked by an integer id so
that the compiled integrator can be cached on disk (numba cannot cache a
function that takes another function as an argument).  Each model provides
``derivatives(state, params, command, out)`` and ``stiffness_rate(state,
params, command)``, the magnitude (1/s) of its fastest decaying eigenvalue.

Over one time step ``dt`` the command is held (zero-order hold, as a digital
controller does) and each batch member takes
``max(ceil(dt / max_substep), ceil(dt·rate / STABLE_RATE_STEP))`` RK4 steps:
the first term bounds the error, the second keeps RK4 inside its stability
region (|λ·h| < 2.78 on the negative real axis) when a small orifice makes the
oleo damping stiff.  Members of a batch take their own number of sub-steps.
"""

import numpy as np

from gear_env._jit import kernel
from gear_env.physics import drop

DROP_TEST = 0
LUMPED_MASS = 1

# |λ·h| per RK4 sub-step on the stiffest mode: well inside the 2.78 stability
# limit, and where RK4 still damps that mode accurately.
STABLE_RATE_STEP = 1.0


@kernel
def derivatives(model, state, params, command, out):
    """Dispatch to the model's ``derivatives``."""
    if model == DROP_TEST:
        drop.drop_derivatives(state, params, command, out)
    elif model == LUMPED_MASS:
        drop.lumped_derivatives(state, params, command, out)
    else:
        raise ValueError("unknown model id")


@kernel
def stiffness_rate(model, state, params, command):
    """Dispatch to the model's ``stiffness_rate``."""
    if model == DROP_TEST:
        return drop.drop_stiffness_rate(state, params, command)
    elif model == LUMPED_MASS:
        return drop.lumped_stiffness_rate(state, params, command)
    raise ValueError("unknown model id")


@kernel
def _rk4_substeps(model, y, p, u, h, n, k1, k2, k3, k4, tmp):
    size = y.shape[0]
    for _ in range(n):
        derivatives(model, y, p, u, k1)
        for j in range(size):
            tmp[j] = y[j] + 0.5 * h * k1[j]
        derivatives(model, tmp, p, u, k2)
        for j in range(size):
            tmp[j] = y[j] + 0.5 * h * k2[j]
        derivatives(model, tmp, p, u, k3)
        for j in range(size):
            tmp[j] = y[j] + h * k3[j]
        derivatives(model, tmp, p, u, k4)
        for j in range(size):
            y[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])


@kernel
def substep_count(model, y, p, u, dt, max_substep):
    """Number of RK4 sub-steps one member takes over ``dt``."""
    by_accuracy = np.ceil(dt / max_substep)
    by_stability = np.ceil(dt * stiffness_rate(model, y, p, u) / STABLE_RATE_STEP)
    return int(max(1.0, by_accuracy, by_stability))


@kernel
def advance(model, state, params, command, dt, max_substep):
    """Advance a batch by one time step ``dt`` in place.

    Args:
        model: the model id (:data:`DROP_TEST`, ...).
        state: ``(N, n_state)`` float64, overwritten with the state at ``t + dt``.
        params: ``(N, n_params)`` packed parameters, one row per member.
        command: ``(N, n_input)`` inputs, held over the step.
        dt: the time step (s).
        max_substep: the largest RK4 step (s).

    Returns:
        The largest number of sub-steps any member took.
    """
    size = state.shape[1]
    k1 = np.empty(size)
    k2 = np.empty(size)
    k3 = np.empty(size)
    k4 = np.empty(size)
    tmp = np.empty(size)
    most = 0
    for i in range(state.shape[0]):
        n = substep_count(model, state[i], params[i], command[i], dt, max_substep)
        _rk4_substeps(model, state[i], params[i], command[i], dt / n, n, k1, k2, k3, k4, tmp)
        most = max(most, n)
    return most


@kernel
def trajectory(model, state, params, command, dt, max_substep, n_steps):
    """Integrate ``n_steps`` steps with a constant command; returns ``(n_steps + 1, N, n_state)``."""
    out = np.empty((n_steps + 1,) + state.shape)
    y = state.copy()
    out[0] = y
    for step in range(n_steps):
        advance(model, y, params, command, dt, max_substep)
        out[step + 1] = y
    return out
