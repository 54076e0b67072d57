"""Connected components (seed §4.1): area filter, depth splits, interior merge, thresholding."""

import numpy as np

from lfd.perception.components import binarize, depth_edges, label_components


def test_components_are_8_connected_filtered_by_area_and_sorted():
    m = np.zeros((50, 60), np.int32)
    m[5:25, 5:20] = 1                  # 300 px
    m[30:40, 40:50] = 1                # 100 px
    m[25, 20] = 1                      # touches the first block diagonally: 8-connected
    m[45:47, 5:7] = 1                  # 4 px speck
    comps = label_components(m, min_area_px=50)
    assert [c.area for c in comps] == [301, 100]
    assert comps[0].bbox == (5, 5, 16, 21) and comps[0].label == 1
    full = comps[1].full_mask(m.shape)
    assert full.sum() == 100 and full[35, 45]


def test_depth_jump_splits_touching_objects_and_instance_labels_stay_apart():
    m = np.zeros((40, 60), np.int32)
    m[10:30, 10:50] = 1
    depth = np.full((40, 60), 1.0, np.float32)
    depth[:, 30:] = 0.8                # a nearer object right of column 30
    assert len(label_components(m, 20)) == 1
    comps = label_components(m, 20, depth=depth, depth_edge=0.03)
    assert len(comps) == 2 and {c.bbox[0] for c in comps} == {10, 31}
    inst = m.copy()
    inst[:, 30:] *= 2
    assert len(label_components(inst, 20)) == 2
    assert depth_edges(depth, 0.03)[:, 29:31].all() and not depth_edges(depth, 0.03)[:, :29].any()


def test_a_rim_cut_inside_rejoins_but_another_object_does_not():
    """A bowl seen from above: its inside (behind the front rim, within its width, same
    colour) rejoins its outside; a same-coloured object behind, wider, stays apart."""
    h, w = 60, 80
    labels = np.zeros((h, w), np.int32)
    depth = np.zeros((h, w), np.float32)
    rgb = np.zeros((h, w, 3), np.uint8)
    labels[30:45, 20:60], depth[30:45, 20:60], rgb[30:45, 20:60] = 1, 0.80, (230, 200, 40)  # outside
    labels[20:30, 22:58], depth[20:30, 22:58], rgb[20:30, 22:58] = 1, 0.86, (240, 215, 60)  # inside
    comps = label_components(labels, 50, depth, 0.03, 0, rgb, 30.0)
    # one piece spanning both (the cut ate the pixel rows on either side of each jump)
    assert len(comps) == 1 and comps[0].bbox == (21, 21, 38, 23)
    labels[20:30, 5:75], depth[20:30, 5:75], rgb[20:30, 5:75] = 1, 0.86, (240, 215, 60)     # wider
    assert len(label_components(labels, 50, depth, 0.03, 0, rgb, 30.0)) == 2
    labels[20:30, 5:75], labels[20:30, 22:58], rgb[20:30, 22:58] = 0, 1, (40, 80, 220)      # blue
    assert len(label_components(labels, 50, depth, 0.03, 0, rgb, 30.0)) == 2


def test_binarize_follows_the_seed_threshold():
    soft = np.array([[0, 126, 127, 255]], np.uint8)
    assert binarize(soft).tolist() == [[False, False, True, True]]
    assert binarize(soft, invert=True).tolist() == [[True, True, False, False]]   # seed's I < 127


def test_empty_mask_gives_no_components():
    assert label_components(np.zeros((10, 10), np.int32), 1) == []
