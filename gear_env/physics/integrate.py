"""Fixed-step RK4 over a batch, with sub-steps sized for stiffness.

One integrator serves every model.  Models are picked by an integer id so
that the compiled integrator can be cached on disk (numba cannot cache a
function that takes another function as an argument); the id is switched on
once per batch, into the one member loop (:func:`advance_members`, an inline
kernel, so that it may take the model's functions and call them directly:
inlined where they are inline kernels, as the drop test's are).  The
environments' step kernels call the same member loop on each chunk of their
batch, before their update of that chunk.  Each model provides
``derivatives(state, params, command, out)`` and ``stiffness_rate(state,
params, command)``, the magnitude (1/s) of its fastest decaying eigenvalue.

Over one time step ``dt`` the command is held (zero-order hold, as a digital
controller does) and each batch member takes
``max(ceil(dt / max_substep), ceil(dt·rate / STABLE_RATE_STEP))`` RK4 steps:
the first term bounds the error, the second keeps RK4 inside its stability
region (|λ·h| < 2.78 on the negative real axis) when a small orifice makes the
oleo damping stiff.  Members of a batch take their own number of sub-steps.
"""

import numba
import numpy as np

from gear_env._jit import inline_kernel, kernel, threaded_kernel
from gear_env.physics import actuator, drop, retraction, strut

DROP_TEST = 0
LUMPED_MASS = 1
ACTUATOR = 2
RETRACTION = 3
#: The strut's gas stroked at a constant rate (condition 1 with the thermal gas, MODEL.md 8.2).
GAS_STROKE = 4

# |λ·h| per RK4 sub-step on the stiffest mode: well inside the 2.78 stability
# limit, and where RK4 still damps that mode accurately.
STABLE_RATE_STEP = 1.0

#: The most RK4 sub-steps a member takes in one step.  A step that needs more (a plant made absurdly stiff, a
#: ``max_substep`` near zero, a non-finite stiffness) sets the member's state to NaN, which every caller reports
#: as a non-finite state, instead of running for minutes or overflowing the count and not moving at all.  The
#: models take 2 to 22.
MAX_SUBSTEPS = 100_000

#: Each model's ``(state, parameter)`` row widths: the compiled loops index rows without bounds checks, so a
#: narrower row is refused before it reaches them (:func:`check_rows`).
ROW_WIDTHS = {
    DROP_TEST: (len(drop.DROP_STATE), len(drop.DROP_LAYOUT)),
    LUMPED_MASS: (len(drop.LUMPED_STATE), len(drop.LUMPED_LAYOUT)),
    ACTUATOR: (len(actuator.ACTUATOR_STATE), len(actuator.ACTUATOR_LAYOUT)),
    RETRACTION: (len(retraction.RETRACTION_STATE), len(retraction.RETRACTION_LAYOUT)),
    GAS_STROKE: (len(strut.GAS_STROKE_STATE), len(strut.STRUT_LAYOUT)),
}

#: Batches at least this large are integrated on all cores.
THREADED_MIN_BATCH = 256
#: Work units a threaded step splits a batch into.
PARALLEL_CHUNKS = 64


@inline_kernel
def _rk4_substeps(derivatives, y, p, u, h, n, k1, k2, k3, k4, tmp):
    """``n`` RK4 steps of ``h`` of one member with the model's ``derivatives``."""
    size = y.shape[0]
    for _ in range(n):
        derivatives(y, p, u, k1)
        for j in range(size):
            tmp[j] = y[j] + 0.5 * h * k1[j]
        derivatives(tmp, p, u, k2)
        for j in range(size):
            tmp[j] = y[j] + 0.5 * h * k2[j]
        derivatives(tmp, p, u, k3)
        for j in range(size):
            tmp[j] = y[j] + h * k3[j]
        derivatives(tmp, p, u, k4)
        for j in range(size):
            y[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])


@inline_kernel
def _substeps_for_rate(rate, dt, max_substep):
    """The sub-step rule: ``max(1, ceil(dt / max_substep), ceil(dt·rate / STABLE_RATE_STEP))``; 0 where that is
    above :data:`MAX_SUBSTEPS` or not a number."""
    by_accuracy = np.ceil(dt / max_substep)
    by_stability = np.ceil(dt * rate / STABLE_RATE_STEP)
    count = max(1.0, by_accuracy, by_stability)
    if not count <= MAX_SUBSTEPS:  # NaN too
        return 0
    return int(count)


@inline_kernel
def advance_members(derivatives, stiffness_rate, state, params, command, dt, max_substep, active, start, stop):
    """Advance the active members ``start`` to ``stop - 1`` of a batch by ``dt`` in place with one model's
    functions; return the most sub-steps any of them took (0 if none).  A member whose sub-step rule gives none
    (:data:`MAX_SUBSTEPS`) is set to NaN.

    The member loop of :func:`_advance` over each chunk of a batch, and of the environments' step kernels, which
    run it and their update over the same chunk in one parallel region, so that a step is one compiled call
    rather than two.  The RK4 scratch is allocated once per call, not once per member.
    """
    size = state.shape[1]
    k1 = np.empty(size)
    k2 = np.empty(size)
    k3 = np.empty(size)
    k4 = np.empty(size)
    tmp = np.empty(size)
    most = 0
    for i in range(start, stop):
        if not active[i]:
            continue
        y, p, u = state[i], params[i], command[i]
        n = _substeps_for_rate(stiffness_rate(y, p, u), dt, max_substep)
        if n == 0:
            y[:] = np.nan
            continue
        _rk4_substeps(derivatives, y, p, u, dt / n, n, k1, k2, k3, k4, tmp)
        most = max(most, n)
    return most


@inline_kernel
def _advance_model(derivatives, stiffness_rate, state, params, command, dt, max_substep, active):
    """:func:`_advance` with one model's functions, inlined into the member loop."""
    members = state.shape[0]
    chunks = min(members, PARALLEL_CHUNKS)
    most = np.zeros(chunks, dtype=np.int64)
    for chunk in numba.prange(chunks):
        start, stop = chunk * members // chunks, (chunk + 1) * members // chunks
        most[chunk] = advance_members(
            derivatives, stiffness_rate, state, params, command, dt, max_substep, active, start, stop
        )
    return most.max()


def _advance(model, state, params, command, dt, max_substep, active):
    """Advance the ``active`` members of a batch by one time step ``dt`` in place.

    Args:
        model: the model id (:data:`DROP_TEST`, ...).
        state: ``(N, n_state)`` float64, overwritten with the state at ``t + dt``.
        params: ``(N, n_params)`` packed parameters, one row per member.
        command: ``(N, n_input)`` inputs, held over the step.
        dt: the time step (s).
        max_substep: the largest RK4 step (s).
        active: ``(N,)`` bool, the members to advance (the others keep their state).  In place of a
            gather and scatter of the active rows, which on a vector environment's autoreset step copied
            the whole batch's parameters; always an array, so that each compilation of this function
            (every model's loop) is made once, not once more for an omitted mask.

    Returns:
        The largest number of sub-steps any member took.
    """
    # The model is chosen once per batch and its derivative and stiffness bound are called directly in the
    # member loop (inlined where they are inline kernels): through a model switch, each derivative call's
    # four array arguments cost their reference counts and a call, 116 ns a drop derivative against 65.
    if model == DROP_TEST:
        return _advance_model(
            drop.drop_derivatives, drop.drop_stiffness_rate, state, params, command, dt, max_substep, active
        )
    if model == LUMPED_MASS:
        return _advance_model(
            drop.lumped_derivatives, drop.lumped_stiffness_rate, state, params, command, dt, max_substep, active
        )
    if model == ACTUATOR:
        return _advance_model(
            actuator.actuator_derivatives,
            actuator.actuator_stiffness_rate,
            state,
            params,
            command,
            dt,
            max_substep,
            active,
        )
    if model == RETRACTION:
        return _advance_model(
            retraction.retraction_derivatives,
            retraction.retraction_stiffness_rate,
            state,
            params,
            command,
            dt,
            max_substep,
            active,
        )
    if model == GAS_STROKE:
        return _advance_model(
            strut.gas_stroke_derivatives,
            strut.gas_stroke_stiffness_rate,
            state,
            params,
            command,
            dt,
            max_substep,
            active,
        )
    raise ValueError("unknown model id")


# One source, two compilations: serial for small batches (no thread start-up
# cost, the single environments), threaded over the batch for large ones.
advance_serial = kernel(_advance)
advance_threaded = threaded_kernel(_advance)


def check_rows(model, state, params):
    """Refuse, with a ``ValueError``, a model id the integrator does not know or rows of the wrong width."""
    if model not in ROW_WIDTHS:
        raise ValueError(f"model must be one of the integrator's ids {sorted(ROW_WIDTHS)}, got {model!r}")
    widths = ROW_WIDTHS[model]
    if state.shape[-1] != widths[0] or params.shape[-1] != widths[1]:
        raise ValueError(
            f"model {model} integrates state rows of {widths[0]} and parameter rows of {widths[1]}, "
            f"got {state.shape[-1]} and {params.shape[-1]}"
        )


def advance(model, state, params, command, dt, max_substep, active=None):
    """Advance a batch (the ``active`` members, all by default) by one time step in place (see
    :func:`_advance`); threads for large batches."""
    check_rows(model, state, params)
    compiled = advance_threaded if state.shape[0] >= THREADED_MIN_BATCH else advance_serial
    if active is None:
        active = np.ones(state.shape[0], dtype=np.bool_)
    return compiled(model, state, params, command, dt, max_substep, active)


def trajectory(model, state, params, command, dt, max_substep, n_steps):
    """Integrate ``n_steps`` steps with a constant command; returns ``(n_steps + 1, N, n_state)``."""
    check_rows(model, state, params)
    if state.shape[0] < THREADED_MIN_BATCH:
        return _trajectory_serial(model, state, params, command, dt, max_substep, n_steps)
    out = np.empty((n_steps + 1,) + state.shape)
    out[0] = state
    every = np.ones(state.shape[0], dtype=np.bool_)
    for step in range(n_steps):
        out[step + 1] = out[step]
        advance_threaded(model, out[step + 1], params, command, dt, max_substep, every)
    return out


@kernel
def _trajectory_serial(model, state, params, command, dt, max_substep, n_steps):
    # Compiled loop: a small batch would otherwise pay Python's call overhead every step.
    out = np.empty((n_steps + 1,) + state.shape)
    out[0] = state
    every = np.ones(state.shape[0], dtype=np.bool_)
    for step in range(n_steps):
        out[step + 1] = out[step]
        advance_serial(model, out[step + 1], params, command, dt, max_substep, every)
    return out
