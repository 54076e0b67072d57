"""One-shot synthetic training data (seed 003 §3.1, Figure 2): registered objects -> augmented set.

    lfd augment render-defaults --group oneshot9 --out inputs/oneshot9
    lfd augment generate --objects inputs/oneshot9/objects.yaml --n 3000 --seed 0 --out sets/oneshot9

    from lfd.augment.config import AugmentConfig
    from lfd.augment.generate import generate
    generate("inputs/oneshot9/objects.yaml", "sets/oneshot9", AugmentConfig(n_train=3000, n_test=300), seed=0)

Modules: `registration` (the YAML of objects, images and grasps; checks every input), `subtract`
(SSIM -> Otsu -> clean-up -> largest component -> rim trim), `transform` (similarity transforms
shared by pixels and grasp points), `compose` (placement without overlapping masks, jitter),
`generate` (per-index seeds, worker processes, atomic output), `writers` (label formats),
`preview` (contact sheet).

Augmented set (format "lfd.augment", version 1), all pixels continuous with the origin at the
image's top-left corner (pixel (i, j) covers [i, i+1) x [j, j+1)); A in radians, the direction
thumb -> index, `atan2(dy, dx)` with y down (lfd.perception.grasp):

    data.yaml                         ultralytics card: train images/train, val + test images/test, nc, names
    images/{train,test}/NNNNNN.jpg    640x480 (the background's size); NNNNNN = image index
    labels/{train,test}/NNNNNN.txt    YOLO: one line per object `class cx cy w h`, normalised to [0, 1]
    grasps/{train,test}.csv           image,object,class,X,Y,M,A,thumb_x,thumb_y,index_x,index_y,
                                      box_x0,box_y0,box_x1,box_y1   (image px; box end exclusive)
    crops/{train,test}/<object>/NNNNNN.jpg   what a detector would cut: a square of the box's long side
                                      plus crop_margin (0.15) on each side, centred on the box, zero-padded
                                      outside the image, resized to crop_size (128) px.  NNNNNN = the
                                      image index (an object appears at most once per image)
    crops/{train,test}/<object>/labels.csv   file,image,X,Y,M,A,crop_x0,crop_y0,crop_side:
                                      X, Y, M in crop px, A in rad (a square crop keeps angles);
                                      image px = (crop_x0, crop_y0) + crop px * crop_side / crop_size
    objects/objects.yaml + images     a copy of the registration; objects/cutouts/<object>.png (RGBA)
    manifest.json                     format, version, seed, config, image size, workspace, classes,
                                      objects (mask area, box, grasp, sha256 of its image), counts per
                                      split (images, objects per class, objects skipped for lack of room)

Same seed and config give byte-identical files whatever the number of workers; the manifest holds
no time, path or host.  Class ids follow the registration's object order.
"""
