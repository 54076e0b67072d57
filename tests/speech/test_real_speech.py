"""Real recordings through the listener: people saying short commands, from PocketSphinx's own test
data (Debian's `pocketsphinx-testdata`, BSD-2-Clause, CMU; outside the repo like the other real data;
`scripts/setup.sh --test` installs it).  The synthesized commands of `lfd eval speech` come from one
synthesizer; these check that the listener's front end (resampling, spectral subtraction, padding,
dither) keeps real speech decodable, with each recording's own grammar."""

import wave
from pathlib import Path

import numpy as np
import pytest

from lfd.speech.audio import read_wav
from lfd.speech.listen import Listener

DATA = Path("/usr/share/pocketsphinx/test/data")
pytestmark = pytest.mark.skipif(not (DATA / "goforward.raw").is_file(),
                                reason="real recordings: apt install pocketsphinx-testdata (scripts/setup.sh --test)")


def _recordings() -> list[tuple[str, np.ndarray, str]]:
    """(grammar file, 16 kHz int16 samples, what was said): the robot command and the five card calls."""
    out = [("goforward.gram", np.frombuffer((DATA / "goforward.raw").read_bytes(), "<i2"), "go forward ten meters")]
    for line in (DATA / "cards" / "cards.transcription").read_text().splitlines():
        words, fid = line.replace("<s>", "").replace("</s>", "").rsplit("(", 1)
        with wave.open(str(DATA / "cards" / f"{fid.strip(') ')}.wav")) as w:
            assert w.getframerate() == 16000
            x = np.frombuffer(w.readframes(w.getnframes()), "<i2")
        out.append(("cards/cards.gram", x, " ".join(words.split())))
    return out


def test_real_spoken_commands_are_heard_word_for_word():
    recs = _recordings()
    heard = [Listener(jsgf=(DATA / g).read_text()).transcribe(x).text for g, x, _ in recs]
    assert heard == [said for *_, said in recs]             # 6 of 6 measured; without the front end 5 of 6


def test_a_real_command_recorded_at_44_1_khz_in_stereo_is_heard(tmp_path):
    from scipy.signal import resample_poly

    x = np.frombuffer((DATA / "goforward.raw").read_bytes(), "<i2").astype(np.float64)
    y = np.round(resample_poly(x, 441, 160)).astype(np.int16)
    path = tmp_path / "go.wav"
    with wave.open(str(path), "wb") as w:
        w.setnchannels(2), w.setsampwidth(2), w.setframerate(44100), w.writeframes(np.repeat(y, 2).astype("<i2").tobytes())
    t = Listener(jsgf=(DATA / "goforward.gram").read_text()).transcribe(read_wav(path))
    assert t.text == "go forward ten meters" and t.reason == "heard"
