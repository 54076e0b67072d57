"""Prompt classifier: templates, held-out paraphrases, rejection of unknown objects, offline encoders."""

from __future__ import annotations

import dataclasses
import json

import pytest
import torch

from lfd.errors import LfdUserError
from lfd.models import prompt as P

OBJECTS = ("pen", "spoon", "glue_stick")


@pytest.fixture(scope="module")
def small_classifier(minilm):
    """A reduced recipe of the real training (~1 300 sentences to encode instead of ~7 500)."""
    cfg = P.PromptConfig(objects=OBJECTS, templates_per_object=80, templates_per_distractor=8, epochs=80, seed=0)
    return P.train_prompt_classifier(cfg, progress=False, encoder=minilm)


def test_hundreds_of_templates_and_held_out_sets_are_disjoint():
    train = set(P.train_templates())
    assert len(train) >= 300
    assert not train & set(P.EVAL_TEMPLATES)            # paraphrases are never training sentences
    assert not set(P.DISTRACTORS) & set(P.EVAL_UNKNOWN)  # unknown test objects are never distractors
    assert all("{x}" in t for t in train | set(P.EVAL_TEMPLATES))


def test_names_are_spoken_with_spaces_and_distractors_skip_registered_objects():
    cfg = P.PromptConfig(objects=("glue_stick", "hammer"), templates_per_object=5, templates_per_distractor=1)
    texts, labels = P.training_sentences(cfg)
    assert any("glue stick" in t for t in texts)
    hammer_texts = [t for t, y in zip(texts, labels) if "hammer" in t]
    assert hammer_texts and all(y == 1 for t, y in zip(texts, labels) if "hammer" in t)


@pytest.mark.parametrize("text", ["", "   ", "\n\t"])
def test_empty_prompt_is_a_user_error(text):
    with pytest.raises(LfdUserError, match="prompt 3: empty prompt"):
        P.check_prompt(text, "prompt 3")


def test_config_rejects_bad_objects():
    with pytest.raises(ValueError, match="at least two"):
        P.PromptConfig(objects=("pen",))
    with pytest.raises(ValueError, match="distinct"):
        P.PromptConfig(objects=("glue_stick", "glue stick"))


def test_minilm_is_384_d_and_offline(no_network):
    from lfd.models.text_encoders import load_text_encoder

    enc = load_text_encoder("minilm")                     # loaded here, with the network off
    x = enc.encode(["take the pen", "take the pen", "grab the spoon"])
    assert x.shape == (3, 384)
    torch.testing.assert_close(x.norm(dim=1), torch.ones(3))
    assert torch.equal(x[0], x[1]) and not torch.allclose(x[0], x[2])
    assert no_network == []


def test_held_out_paraphrases_and_unknown_objects(small_classifier, minilm, no_network):
    clf, stats = small_classifier
    assert stats["known"] == 3 * 80
    unknown = P.EVAL_UNKNOWN[::3]                                   # every third: 17 objects
    m = P.evaluate_prompts(clf, unknown_objects=unknown)
    assert m["n_known"] == 3 * len(P.EVAL_TEMPLATES) and m["n_unknown"] == 17 * len(P.EVAL_TEMPLATES)
    assert m["accuracy"] >= 0.95                   # the acceptance bar holds on this reduced recipe too
    # Rejection comes from the distractors (full recipe: 0.95, eval/results/prompt_oneshot9.md): the same
    # sentences with the distractor term switched off leave a plain softmax, confident on any noun.
    texts, labels = P.training_sentences(clf.cfg)
    cfg0 = dataclasses.replace(clf.cfg, outlier_weight=0.0)
    head0, _ = P.fit_head(minilm.encode(texts), torch.from_numpy(labels), cfg0, progress=False)
    m0 = P.evaluate_prompts(P.PromptClassifier(minilm, head0, cfg0), unknown_objects=unknown)
    assert m["unknown_rejected"] > 2 * m0["unknown_rejected"] and m["unknown_rejected"] > 0.5
    r = clf.classify(["could you pass the glue stick to me", "take the pen"])
    assert [x.object for x in r] == ["glue_stick", "pen"]
    with pytest.raises(LfdUserError, match="prompt 2: empty prompt"):
        clf.classify(["take the pen", " "])
    assert no_network == []


@pytest.mark.parametrize("said, read", [
    ("give me the screw, not the screwdriver", "give me the screw"),
    ("the pen but not the red one, please", "the pen, please"),
    ("hand me the spoon instead of the fork", "hand me the spoon"),
    ("pass me the pen rather than the marker.", "pass me the pen."),
    ("i do not want the pen", "i do not want the pen"),          # no clause of what is not wanted
    ("not the screwdriver", "not the screwdriver"),                # nothing would be left
])
def test_what_is_not_wanted_is_not_read(said, read):
    assert P.without_negations(said) == read


def test_the_classifier_reads_what_is_asked_for(small_classifier):
    clf, _ = small_classifier
    torch.testing.assert_close(clf.probabilities(["take the spoon, not the pen"]), clf.probabilities(["take the spoon"]))


def test_model_folder_round_trip(small_classifier, tmp_path):
    clf, _ = small_classifier
    clf.save(tmp_path / "m", {"accuracy": 1.0})
    meta = json.loads((tmp_path / "m" / "config.json").read_text())
    assert meta["config"]["objects"] == list(OBJECTS) and meta["dim"] == 384
    again = P.PromptClassifier.load(tmp_path / "m")
    prompts = ["i need the spoon", "pen"]
    torch.testing.assert_close(again.probabilities(prompts), clf.probabilities(prompts))
    with pytest.raises(LfdUserError, match="not a prompt-classifier folder"):
        P.PromptClassifier.load(tmp_path)


def write_random_clip(folder):
    """A Hugging Face CLIP text checkpoint with random weights (no real CLIP can be downloaded here):
    config.json, model.safetensors and a byte-level tokenizer without merges, as save_pretrained writes."""
    from tokenizers.pre_tokenizers import ByteLevel
    from transformers import CLIPTextConfig, CLIPTextModelWithProjection, CLIPTokenizer

    chars = sorted(ByteLevel.alphabet())
    vocab = {t: i for i, t in enumerate(chars + [c + "</w>" for c in chars] + ["<|startoftext|>", "<|endoftext|>"])}
    tok = CLIPTokenizer(vocab=vocab, merges=[])
    eos = vocab["<|endoftext|>"]
    cfg = CLIPTextConfig(vocab_size=len(vocab), hidden_size=32, intermediate_size=64, num_hidden_layers=1,
                         num_attention_heads=2, max_position_embeddings=77, projection_dim=512,
                         bos_token_id=vocab["<|startoftext|>"], eos_token_id=eos, pad_token_id=eos)
    torch.manual_seed(0)
    CLIPTextModelWithProjection(cfg).save_pretrained(folder)
    tok.save_pretrained(folder)
    return folder


def test_clip_text_encoder_loads_local_weights(tmp_path, no_network):
    from lfd.models.text_encoders import load_text_encoder

    folder = write_random_clip(tmp_path / "clip")
    enc = load_text_encoder("clip", str(folder))
    x = enc.encode(["take the pen", "grab the spoon please"])
    assert enc.dim == 512 and x.shape == (2, 512)              # seed 003's 512-d CLIP embedding
    torch.testing.assert_close(x.norm(dim=1), torch.ones(2))
    head = P.PromptHead(enc.dim, 3)
    assert head(x).shape == (2, 3)                             # 512 -> 256 -> n, the paper's head
    with pytest.raises(LfdUserError, match="needs local weights"):
        load_text_encoder("clip", "")
    with pytest.raises(LfdUserError, match="not found"):
        load_text_encoder("clip", str(tmp_path / "none"))
    assert no_network == []
