"""Speech -> command text with PocketSphinx (offline: its en-us model and dictionary ship in the wheel).

    ear = Listener(["pen", "glue stick"])            # names or aliases, as spoken
    t = ear.transcribe_file("cmd.wav")
    t.text            # 'please hand me the glue stick'; None when nothing in the grammar was said
    t.reason          # 'heard', 'no speech' (silence, a flat hiss) or 'not a command' (off the grammar)

The audio is resampled to 16 kHz, its stationary noise taken off by spectral subtraction, framed
by half a second of silence on both sides (the decoder's cepstral mean needs some non-speech to
settle on before the first word: without it the short clip of a command is often not decoded at
all) and dithered with faint noise (synthetic or gated audio has frames of exact digital silence,
which the features handle badly).
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lfd.speech.audio import RATE, denoise, heard, read_wav
from lfd.speech.grammar import command_grammar

PAD_S = 0.5
DITHER = 30.0         # int16 units (about -60 dBFS): no frame of digital silence reaches the features


@dataclass(frozen=True)
class Transcript:
    text: str | None
    reason: str           # heard | no speech | not a command
    seconds: float        # of audio
    decode_s: float


class Ear:
    """A recognizer: `transcribe(x)` of 16 kHz mono int16 audio, and `transcribe_file` of a WAV
    file (any rate and width: `audio.read_wav` resamples)."""

    def transcribe(self, x: np.ndarray) -> Transcript:
        raise NotImplementedError

    def transcribe_file(self, path: str | Path) -> Transcript:
        return self.transcribe(read_wav(path))


class Listener(Ear):
    """A decoder with the command grammar of `objects` (+ `others`, heard to be rejected), or a JSGF
    grammar of one's own (`jsgf`, its text); `clean`: spectral subtraction of stationary noise
    first (audio.denoise)."""

    def __init__(self, objects: list[str] = (), others: list[str] = (), clean: bool = True,
                 jsgf: str | None = None) -> None:
        from pocketsphinx import Decoder

        from lfd.speech.grammar import jsgf_words
        from lfd.speech.lexicon import lexicon

        self.grammar, words = (jsgf, jsgf_words(jsgf)) if jsgf else command_grammar(list(objects), list(others))
        self.derived = lexicon(words)
        self.clean = clean
        self._dec = Decoder(logfn=os.devnull)
        for w, phones in self.derived.items():
            self._dec.add_word(w, phones, False)
        self._dec.add_jsgf_string("lfd", self.grammar)
        self._dec.activate_search("lfd")

    def transcribe(self, x: np.ndarray) -> Transcript:
        """x: 16 kHz mono int16."""
        seconds = len(x) / RATE
        if not heard(x):
            return Transcript(None, "no speech", seconds, 0.0)
        if self.clean:
            x = denoise(x)
        rng = np.random.default_rng(0)
        pad = np.zeros(int(PAD_S * RATE))
        y = np.concatenate([pad, x.astype(np.float64), pad])
        y = np.clip(np.round(y + rng.normal(0, DITHER, len(y))), -32768, 32767).astype(np.int16)
        t0 = time.process_time()
        self._dec.start_utt()
        self._dec.process_raw(y.tobytes(), full_utt=True)
        self._dec.end_utt()
        hyp = self._dec.hyp()
        text = " ".join(hyp.hypstr.split()) if hyp is not None else ""
        return Transcript(text or None, "heard" if text else "not a command", seconds, time.process_time() - t0)


def spoken_names(cfg) -> tuple[list[str], list[str]]:
    """(registered names and aliases, the distractor names) of a prompt classifier's config."""
    from lfd.models.prompt import DISTRACTORS

    names = [n for names, _ in cfg.phrases() for n in names]
    return names, [d for d in DISTRACTORS if d not in names]
