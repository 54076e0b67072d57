"""Outlier exposure of the prompt classifier: catalogue names and mined vocabulary words never name a
registered object or an evaluation unknown."""

from __future__ import annotations

from lfd.models import prompt as P
from lfd.models.prompt_outliers import catalogue_names, compound_names, mine_outliers, vocabulary


def test_catalogue_names_leave_out_registered_aliases_and_banned_objects():
    names = catalogue_names(["pen", "spoon", "glue stick"], aliases=["ballpoint", "teaspoon"], banned=P.EVAL_UNKNOWN)
    assert len(names) > 500 and "hammer" not in P.EVAL_UNKNOWN
    for gone in ("ballpoint", "wooden spoon", "fountain pen", "hockey stick", "banana", "corkscrew", "backpack"):
        assert gone not in names
    assert {"hammer", "cleaver", "padlock", "scissors"} <= set(names)
    assert not set(names) & set(P.EVAL_UNKNOWN)


def test_mined_outliers_are_the_nearest_words_but_never_a_name_or_a_banned_object(minilm):
    pool = ["pens", "teaspoon", "corkscrew", "keyboard", "pencil", "marker", "volcano", "democracy", "writing"]
    args = (minilm, ["pen", "spoon", "screw"], ["thing for writing in ink"], ["keyboard"])
    assert set(mine_outliers(*args, 9, pool)) == {"marker", "volcano", "democracy"}    # the rest name or describe
    assert mine_outliers(*args, 1, pool) == ("marker",) == mine_outliers(*args, 1, pool)   # nearest to a name first
    assert mine_outliers(minilm, ["pen"], [], [], 0) == ()
    assert len(vocabulary()) > 10_000 and all(w.isalpha() and w.islower() for w in vocabulary()[:100])


def test_mined_words_are_trained_as_distractors():
    cfg = P.PromptConfig(objects=("pen", "spoon"), templates_per_object=5, templates_per_distractor=2)
    texts, labels = P.training_sentences(cfg, mined=("volcano",))
    assert sum("volcano" in t for t, y in zip(texts, labels) if y == -1) == 2
    assert not any("volcano" in t for t, y in zip(texts, labels) if y >= 0)


def test_compounds_pair_each_name_word_with_an_accessory_but_never_a_name():
    names = compound_names(["pen", "glue stick", "usb stick", "usb-c", "pen drive"], banned=["pen holder"])
    assert {"pen cap", "glue gun", "stick bag", "usb cable", "drive case"} <= set(names)
    assert "pen holder" not in names and "pen drive" not in names     # banned, a name
    assert not any(n.startswith("usb-c") for n in names)               # only whole alphabetic words
    assert names == tuple(sorted(names)) and len(names) == len(set(names))
    cfg = P.PromptConfig(objects=("pen", "spoon"), templates_per_object=5, templates_per_distractor=2,
                         compound_per_name=3)
    texts, labels = P.training_sentences(cfg)
    assert sum("spoon rest" in t for t, y in zip(texts, labels) if y == -1) == 3
    assert not any("spoon rest" in t for t, y in zip(texts, labels) if y >= 0)
