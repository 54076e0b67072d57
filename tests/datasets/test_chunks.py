"""The build observes an episode's containers in chunks, in parallel processes: the chunks,
merged, must give what one pass over the frames in order gives."""

from __future__ import annotations

import shutil

import cv2
import numpy as np
import pytest

from lfd.datasets.containers import observe_containers
from lfd.datasets.extract import ExtractOptions, container_chunks, containers_result
from lfd.datasets.sources import open_source

OPTS = ExtractOptions(hands=False)


def test_chunks_merge_to_one_pass(small_demos, tmp_path):
    """Frames 0 and 1 without depth: a later chunk must find the table plane on frame 2, as one
    pass does, before its own frames."""
    demo = tmp_path / "demo"
    shutil.copytree(small_demos[0], demo)
    for i in (0, 1):
        path = demo / "depth" / f"{i:06d}.png"
        cv2.imwrite(str(path), np.zeros_like(cv2.imread(str(path), cv2.IMREAD_UNCHANGED)))
    src = open_source(demo)
    assert container_chunks(src) == 2   # the build splits this demo
    one = containers_result(src, OPTS, [observe_containers(src, OPTS)])
    assert one.quality["invalid_reasons"].get("no valid depth (all zero or NaN)", 0) >= 2
    assert one.quality["source_valid_share"] > 0.8
    for n in (2, 3, 7):
        many = containers_result(src, OPTS, [observe_containers(src, OPTS, k, n) for k in range(n)])
        np.testing.assert_array_equal(many.arrays["state"], one.arrays["state"])
        np.testing.assert_array_equal(many.arrays["action"], one.arrays["action"])
        assert many.quality == one.quality


def test_chunks_refuse_a_plane_refitted_over_time(small_demos):
    from lfd.perception.config import PerceptionConfig
    from lfd.perception.frames import iter_frame_makers
    from lfd.perception.pipeline import ContainerPerception, observe_chunk

    src = open_source(small_demos[0])
    cfg = PerceptionConfig()
    cfg.segmenter.depth.refit_every = 10
    perc = ContainerPerception(src.calibration, cfg)
    assert not perc.frame_independent
    with pytest.raises(ValueError, match="not frame independent"):
        observe_chunk(perc, iter_frame_makers(src.path, src.calibration), 30, 60)
