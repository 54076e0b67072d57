"""Keep hand identities across video frames: each detection goes to a fixed slot (hand id).

    >>> import numpy as np
    >>> from lfd.perception.hand_identity import SlotAssigner
    >>> a = SlotAssigner(n_slots=2)
    >>> a.assign(np.array([[100.0, 100.0]]), np.array([50.0]), ["Right"])   # first hand -> slot 0
    [0]
    >>> a.assign(np.array([[400.0, 90.0], [104.0, 102.0]]), np.array([50.0, 50.0]), ["Left", "Right"])
    [1, 0]

The assignment minimises a total cost over all one-to-one maps of detections to slots (there are at
most a few hands, so all maps are enumerated; ties go to the lower slot id, so it is deterministic).
Cost of a detection for a slot that saw a hand within `max_gap_frames`:
`|wrist - last wrist| / (hand size * (1 + frames missed))` (a lost hand may have moved further),
plus `handedness_cost` if MediaPipe's label differs from the slot's last label.  A slot that is
empty, or lost for longer, costs `new_cost` (+ the label term, so a returning hand of the same
side gets its old id back).  Hand size is the wrist to middle-finger-knuckle distance in pixels.
"""

from __future__ import annotations

import itertools

import numpy as np


class SlotAssigner:
    def __init__(self, n_slots: int, max_gap_frames: int = 15, new_cost: float = 1.5,
                 handedness_cost: float = 1.0) -> None:
        self.n_slots, self.max_gap = n_slots, max_gap_frames
        self.new_cost, self.handedness_cost = new_cost, handedness_cost
        self.wrist = np.full((n_slots, 2), np.nan)    # last seen wrist (px)
        self.size = np.full(n_slots, np.nan)          # last seen hand size (px)
        self.label: list[str | None] = [None] * n_slots
        self.missed = np.full(n_slots, np.inf)        # frames since the slot last had a hand

    def _cost(self, slot: int, wrist: np.ndarray, size: float, label: str) -> float:
        label_cost = self.handedness_cost if self.label[slot] not in (None, label) else 0.0
        if not self.missed[slot] <= self.max_gap:
            return self.new_cost + label_cost
        reach = max(size, self.size[slot]) * (1.0 + self.missed[slot])
        return float(np.linalg.norm(wrist - self.wrist[slot])) / reach + label_cost

    def assign(self, wrists: np.ndarray, sizes: np.ndarray, labels: list[str]) -> list[int]:
        """(k, 2) wrists px, (k,) hand sizes px, k labels -> slot id per detection; updates state."""
        k = len(labels)
        if k > self.n_slots:
            raise ValueError(f"{k} detections for {self.n_slots} slots")
        cost = np.array([[self._cost(s, wrists[d], float(sizes[d]), labels[d]) for s in range(self.n_slots)]
                         for d in range(k)]).reshape(k, self.n_slots)
        best = min(itertools.permutations(range(self.n_slots), k),
                   key=lambda p: sum(cost[d, s] for d, s in enumerate(p)))
        self.missed += 1
        for d, s in enumerate(best):
            self.wrist[s], self.size[s], self.label[s], self.missed[s] = wrists[d], sizes[d], labels[d], 0
        return list(best)
