"""posing.optimise.forward_differences is the constraint jacobian SLSQP would make itself
(scipy's approx_derivative, 2-point, its absolute step, within the bounds): the stretch
turn's poses stay those SLSQP finds without it only if the two agree float for float."""

import numpy as np
import pytest
from scipy.optimize._numdiff import approx_derivative

from piano_anim.posing.optimise import _FD_STEP, forward_differences


def _values(x):
    """A smooth map R^3 -> R^2 with different curvature per input."""
    return np.array([np.sin(x[0]) * x[1] ** 2 + np.exp(0.3 * x[2]), np.cos(x[1] * x[2]) - x[0] ** 3])


def _values_at(points):
    return np.array([_values(p) for p in points])


@pytest.mark.parametrize(
    "x",
    [
        [0.2, -0.4, 1.1],  # inside: forward steps
        [1.0, 0.5, -1.0],  # on the upper bound of x0 and x1, the lower of x2
        [1.0 - 1e-9, 0.5 - 1e-9, 0.3],  # a forward step would cross the upper bound: backwards
        [1.3, -0.9, -1.2],  # outside the bounds: clipped first
    ],
)
def test_forward_differences_equal_scipys_jacobian_as_slsqp_takes_it(x):
    lower, upper = np.array([-1.0, -0.5, -1.0]), np.array([1.0, 0.5, 1.0])
    x = np.asarray(x, float)
    clipped = np.clip(x, lower, upper)
    theirs = approx_derivative(_values, clipped, method="2-point", abs_step=_FD_STEP, bounds=(lower, upper))
    ours = forward_differences(_values_at, x, lower, upper)
    assert ours.shape == (2, 3)
    np.testing.assert_array_equal(ours, theirs)
    # and it is a derivative: close to the analytic jacobian
    a, b, c = clipped
    exact = np.array(
        [
            [np.cos(a) * b**2, 2 * np.sin(a) * b, 0.3 * np.exp(0.3 * c)],
            [-3 * a**2, -c * np.sin(b * c), -b * np.sin(b * c)],
        ]
    )
    np.testing.assert_allclose(ours, exact, atol=1e-6)
