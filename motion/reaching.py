"""Human reaching profile for the transitions between key poses (section 6.1).

Zhu et al. interpolate with a reference curve averaged from their motion capture. We have
none, so we use the minimum-jerk model of point-to-point arm movement (Flash and Hogan,
"The coordination of arm movements: an experimentally confirmed mathematical model",
J. Neurosci. 5(7):1688-1703, 1985): s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5, zero
velocity and acceleration at both ends, bell-shaped speed as measured on human reaches.
"""

import numpy as np

# The peak speed of a minimum-jerk move, in units of its mean speed (the profile's
# derivative 30 tau^2 (1 - tau)^2 at tau = 1/2).
MINIMUM_JERK_PEAK = 1.875


def minimum_jerk(tau):
    """Fraction of the way covered at normalised time ``tau`` in [0, 1]."""
    tau = np.clip(tau, 0.0, 1.0)
    return tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2)


def lift_profile(tau):
    """0 -> 1 -> 0 over [0, 1], peaking mid-way: a minimum-jerk rise and fall (the hand's
    vertical excursion of figure 10, highest in the middle of the transition)."""
    tau = np.clip(tau, 0.0, 1.0)
    return minimum_jerk(1.0 - np.abs(2.0 * tau - 1.0))


def window_samples(starts, ends, segments):
    """Sample times of many transitions at once, vectorised.

    ``starts``, ``ends``: (n,) window bounds; ``segments``: (n,) ints >= 1. Returns
    (times, tau, window) for every sample: the n windows' sample times concatenated
    (both ends included), their normalised times and the window index of each.
    """
    segments = np.asarray(segments, dtype=np.int64)
    counts = segments + 1
    window = np.repeat(np.arange(len(counts)), counts)
    first = np.cumsum(counts) - counts
    local = np.arange(counts.sum()) - first[window]
    tau = local / segments[window]
    times = starts[window] + tau * (ends - starts)[window]
    return times, tau, window
