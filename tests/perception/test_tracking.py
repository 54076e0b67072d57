"""Identities by Hungarian assignment on 3D distance; roles from motion and tilt."""

import numpy as np

from lfd.perception.tracking import Tracker, assign_roles, motion_score


def test_identities_survive_order_swaps_gaps_and_newcomers():
    tr = Tracker(max_jump=0.1, max_missing=5)
    a, b = np.array([0.4, 0.0, 0.8]), np.array([0.6, 0.0, 0.8])
    ids0 = tr.assign(0, [a, b])
    ids1 = tr.assign(1, [b + [0.01, 0, 0], a])               # reported in the other order
    assert ids1 == ids0[::-1]
    ids2 = tr.assign(3, [a + [0, 0.15, 0]])                   # 2 frames unseen: gate 2 x 0.1 m
    assert ids2 == [ids0[0]]
    ids3 = tr.assign(4, [np.array([0.0, 0.5, 0.8])])          # far from everything: a new track
    assert ids3 == [2] and len(tr.tracks) == 3


def test_source_is_the_container_that_moves_and_tilts():
    n = 30
    still = np.tile([0.4, 0.0, 0.8], (n, 1))
    up = np.tile([0, 0, 1.0], (n, 1))
    t = np.linspace(0, 1, n)
    lifted = np.c_[0.6 + 0 * t, 0 * t, 0.8 + 0.15 * t]
    tilted = np.c_[np.sin(2 * t), 0 * t, np.cos(2 * t)]
    ok = np.ones(n, bool)
    scores = [motion_score(still, up, ok, 0.1), motion_score(lifted, tilted, ok, 0.1)]
    assert scores[0] == 0.0 and scores[1] > 0.15
    assert assign_roles(scores) == ["target", "source"]
    assert assign_roles([0.3, 0.0, 0.1]) == ["source", "target", "other"]
