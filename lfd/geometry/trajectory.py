"""Timing profiles for trajectories: the minimum-jerk progress curve (Flash & Hogan 1985).

    import numpy as np
    from lfd.geometry.trajectory import min_jerk
    s = min_jerk(np.linspace(0.0, 1.0, 30))    # (30,) progress 0 -> 1, zero velocity at both ends
    s_half = min_jerk(0.5)                     # 0.5: scalar in, scalar out
"""

from __future__ import annotations

import numpy as np


def min_jerk(tau: float | np.ndarray) -> float | np.ndarray:
    """Minimum-jerk progress at normalised time tau in [0, 1] (elementwise; zero velocity and
    acceleration at 0 and 1).  The caller builds tau; a Python float in gives a Python float out."""
    return tau**3 * (10 - 15 * tau + 6 * tau * tau)
