"""Spoken commands: WAV reading, derived pronunciations, the grammar, PocketSphinx decoding, offline."""

from __future__ import annotations

import shutil
import wave

import numpy as np
import pytest

from lfd.cli.main import main
from lfd.errors import LfdUserError
from lfd.speech import audio, lexicon
from lfd.speech.grammar import command_grammar
from lfd.speech.synth import write_wav

needs_espeak = pytest.mark.skipif(shutil.which("espeak-ng") is None, reason="espeak-ng not installed (apt)")


def test_missing_words_get_derived_pronunciations():
    assert lexicon.pronounce("corrector") == lexicon.dictionary()["correct"] + " ER"
    assert lexicon.pronounce("gluestick") == "G L UW S T IH K"                # glue + stick, not glues + tick
    assert lexicon.pronounce("turnscrew") == "T ER N S K R UW"                # turn + screw, not turns + crew
    assert lexicon.pronounce("tipp-ex") == "T IH P EH K S"
    assert lexicon.pronounce("xkcd") == "EH K S K EY S IY D IY"               # spelled: no vowel
    with pytest.raises(LfdUserError, match=r"no pronunciation for \['qzqzqzq'\]"):
        lexicon.lexicon({"pen", "qzqzqzq"})


def test_spectral_subtraction_takes_off_stationary_noise_and_keeps_the_tone():
    from lfd.speech.audio import RATE, denoise

    rng = np.random.default_rng(0)
    t = np.arange(2 * RATE) / RATE
    tone = np.where((t > 0.5) & (t < 1.5), 3000 * np.sin(2 * np.pi * 440 * t), 0.0)
    noise = rng.normal(0, 600, len(t))
    y = denoise(np.round(tone + noise).astype(np.int16)).astype(np.float64)
    assert len(y) == len(t)
    quiet, loud = (t < 0.4) | (t > 1.6), (t > 0.6) & (t < 1.4)
    assert np.std(y[quiet]) < 0.6 * np.std(noise[quiet])                      # the noise alone: down 4.4 dB+
    assert abs(np.std(y[loud]) / np.std(tone[loud]) - 1) < 0.15               # the tone: kept


def test_the_grammar_has_the_templates_and_every_name():
    text, words = command_grammar(["glue stick", "usb stick"], ["hammer"])
    assert "public <command> = [<prefix>] <verb> [<det>] <object> [<suffix>] | [<det>] <object> [<suffix>];" in text
    assert "glue stick | hammer | usb stick" in text and {"pick", "up", "usb", "please"} <= words


@pytest.mark.parametrize("width", [1, 2, 3, 4])
def test_pcm_of_any_width_and_rate_reads_as_16_khz(width, tmp_path):
    t = np.arange(22050) / 22050
    x = (0.5 * np.sin(2 * np.pi * 440 * t) * (2 ** (8 * width - 1) - 1)).astype(np.int64)
    raw = (x + 128).astype(np.uint8).tobytes() if width == 1 else \
        b"".join(int(v).to_bytes(width, "little", signed=True) for v in x[:2000]) if width == 3 else \
        x.astype({2: "<i2", 4: "<i4"}[width]).tobytes()
    path = tmp_path / "a.wav"
    with wave.open(str(path), "wb") as w:
        w.setnchannels(1), w.setsampwidth(width), w.setframerate(22050), w.writeframes(raw)
    y = audio.read_wav(path)
    n = 2000 if width == 3 else 22050
    assert abs(len(y) - n * 16000 / 22050) <= 1 and abs(np.abs(y).max() - 16383) < 400


def test_bad_audio_is_a_one_line_error(tmp_path):
    (tmp_path / "text.wav").write_text("not audio")
    with pytest.raises(LfdUserError, match="not a PCM WAV"):
        audio.read_wav(tmp_path / "text.wav")
    write_wav(tmp_path / "empty.wav", np.zeros(0, np.int16))
    with pytest.raises(LfdUserError, match="no audio samples"):
        audio.read_wav(tmp_path / "empty.wav")


@pytest.mark.parametrize("clip", ["silence", "hiss"])
def test_silence_and_a_hiss_are_no_command_heard(clip, tmp_path, capsys):
    x = np.zeros(16000, np.int16) if clip == "silence" else \
        np.random.default_rng(0).normal(0, 2000, 16000).astype(np.int16)
    write_wav(tmp_path / "c.wav", x)
    assert main(["listen", str(tmp_path / "c.wav")]) == 2
    err = capsys.readouterr().err.strip()
    assert "no command heard (no speech)" in err and len(err.splitlines()) == 1


@needs_espeak
def test_a_spoken_command_reaches_its_object_with_sockets_blocked(tmp_path, capsys, no_network):
    import json

    from lfd.speech.synth import add_noise, speak

    x = add_noise(speak("pick up the screwdriver", "en-us", 150, 50), 15, np.random.default_rng(0))
    write_wav(tmp_path / "cmd.wav", x)
    assert main(["listen", str(tmp_path / "cmd.wav"), "--out", str(tmp_path / "heard.json")]) == 0
    assert no_network == []
    got = json.loads((tmp_path / "heard.json").read_text())
    assert got["object"] == "screwdriver" and "screwdriver" in got["transcript"], got


@needs_espeak
def test_a_recorded_command_is_every_pick_trials_prompt_and_silence_picks_nothing(tmp_path):
    """`lfd eval pick --command-audio`: the transcript becomes the env's prompt; nothing heard is an
    empty prompt, which the pick policy rejects instead of guessing an object."""
    from lfd.envs import make
    from lfd.policies.pick import PickPolicy
    from lfd.speech.evaluate import Spoken
    from lfd.speech.synth import speak

    write_wav(tmp_path / "cmd.wav", speak("please pick up the pen", "en-gb", 150, 50))
    write_wav(tmp_path / "quiet.wav", np.zeros(16000, np.int16))
    said = Spoken(None, 0, tmp_path / "cmd.wav")
    assert said("pen", 3)["heard"] == said("screwdriver", 4)["heard"] == "please pick up the pen"
    quiet = Spoken(None, 0, tmp_path / "quiet.wav")("pen", 3)
    assert quiet["heard"] == "" and quiet["why"] == "no speech"
    env = make("pick")
    env.reset(seed=1, options={"target": "pen", "prompt": ""})
    assert env.unwrapped.task_description == ""
    env.close()
    seen = PickPolicy.perceive(object.__new__(PickPolicy), np.zeros((8, 8, 3), np.uint8), " ")
    assert seen.status == "rejected_prompt" and seen.object is None
