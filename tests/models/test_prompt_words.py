"""Aliases and descriptions in the prompt classifier's training, and the held-out command files."""

from __future__ import annotations

from pathlib import Path

import pytest

from lfd.errors import LfdUserError
from lfd.models import prompt as P
from lfd.models.prompt_commands import evaluate_commands, load_commands, training_overlap

REPO = Path(__file__).resolve().parents[2]
HELD_OUT = [REPO / "eval" / "prompts" / f"oneshot9_descriptive{s}.yaml" for s in ("", "_fresh", "_fresh2", "_fresh3", "_fresh4")]
WORDS = (P.ObjectWords("screwdriver", ("driver",), ("hand tool for driving screws",)),
         P.ObjectWords("pen", ("biro",)))


def test_aliases_and_descriptions_are_trained_with_their_object_and_split_its_budget():
    cfg = P.PromptConfig(objects=("pen", "screw", "screwdriver"), words=WORDS, templates_per_object=40,
                         templates_per_description=7, templates_per_distractor=1)
    texts, labels = P.training_sentences(cfg)
    of = lambda i: [t for t, y in zip(texts, labels) if y == i]                     # noqa: E731
    assert len(of(0)) == 40 and len(of(1)) == 40 and len(of(2)) == 40 + 7         # two names share 40
    assert any("biro" in t for t in of(0)) and any("hand tool for driving screws" in t for t in of(2))
    assert any(t.endswith(P.DISTRACTOR_DESCRIPTIONS[0]) or P.DISTRACTOR_DESCRIPTIONS[0] in t
               for t, y in zip(texts, labels) if y == -1)
    plain = P.PromptConfig(objects=("pen", "screw"), templates_per_object=40, templates_per_distractor=1)
    assert not any(d in t for t in P.training_sentences(plain)[0] for d in P.DISTRACTOR_DESCRIPTIONS)


def test_held_out_commands_are_never_trained_on():
    cfg = P.PromptConfig(objects=("pen", "screwdriver"), words=WORDS, templates_per_object=0,
                         templates_per_distractor=0)                     # 0: every template
    cmds = load_commands_from_text("known:\n  pen: [grab the biro, the pen]\nunknown: [the hammer]\n")
    assert training_overlap(cfg, cmds) == ["grab the biro", "the hammer", "the pen"]   # all templates
    assert training_overlap(cfg, cmds, cmds.sentences()) == []


def load_commands_from_text(text: str, tmp=Path("/tmp")):
    import tempfile

    with tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False, dir=tmp) as f:
        f.write(text)
    return load_commands(f.name)


@pytest.mark.parametrize("path", HELD_OUT, ids=lambda p: p.stem)
def test_the_held_out_file_has_ten_commands_per_object(path):
    cmds = load_commands(path)
    per = {}
    for _, o in cmds.known:
        per[o] = per.get(o, 0) + 1
    assert len(per) == 9 and min(per.values()) >= 10 and len(cmds.unknown) >= 30


@pytest.mark.parametrize("words, match", [
    ((P.ObjectWords("hammer", ("mallet",)),), "not one of the objects"),
    ((P.ObjectWords("pen", ("spoon",)),), "already names"),
    ((P.ObjectWords("pen", ("writer",)), P.ObjectWords("spoon", ("writer",))), "already names"),
])
def test_bad_words_are_refused(words, match):
    with pytest.raises(ValueError, match=match):
        P.PromptConfig(objects=("pen", "spoon"), words=words)
    with pytest.raises(ValueError, match="empty phrase"):
        P.ObjectWords("pen", ("  ",))


@pytest.mark.parametrize("text", ["[1, 2]", "known: [a]\n", "known: {}\nunknown: []\n", "known:\n  pen: ['']\n"])
def test_bad_command_files_are_one_line_errors(text, tmp_path):
    with pytest.raises(LfdUserError):
        load_commands_from_text(text, tmp_path)


def test_a_description_reaches_its_object_and_not_its_near_miss(minilm):
    """'a tool for driving screws' is the screwdriver, never the screw (trained on a description
    worded differently)."""
    cfg = P.PromptConfig(objects=("pen", "screw", "screwdriver"), words=WORDS, templates_per_object=30,
                         templates_per_description=30, templates_per_distractor=3, epochs=60)
    clf, _ = P.train_prompt_classifier(cfg, progress=False, encoder=minilm)
    cmds = load_commands_from_text("known:\n  screwdriver: [i need the tool that drives screws]\n"
                                   "  pen: [pass me the biro please]\nunknown: []\n")
    m = evaluate_commands(clf, cmds)
    assert m["accuracy"] == 1.0, m["errors"]
