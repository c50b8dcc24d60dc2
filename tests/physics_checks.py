"""Checks the physics models' tests share."""

import numpy as np
import pytest


def check_batch_equals_rows(derivatives, stiffness_rate, state, params, command):
    """A model's kernels on a batch give each row's own result (to 1e-14); returns ``(derivatives, rates)``."""
    batch = np.empty_like(state)
    derivatives(state, params, command, batch)
    rates = stiffness_rate(state, params, command)
    for i in range(len(state)):
        row = np.empty(state.shape[1])
        derivatives(state[i], params[i], command[i], row)
        np.testing.assert_allclose(batch[i], row, rtol=1e-14)
        assert rates[i] == pytest.approx(stiffness_rate(state[i], params[i], command[i]), rel=1e-14)
    return batch, rates
