"""Test commands spoken by espeak-ng (a system tool: `apt install espeak-ng`), with noise at a set SNR.

    wav = speak("pick up the pen", voice="en-gb+f3", speed=150, pitch=60)   # 16 kHz int16
    noisy = add_noise(wav, snr_db=15, rng=np.random.default_rng(0))
"""

from __future__ import annotations

import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from lfd.errors import LfdUserError
from lfd.speech.audio import frame_db, read_wav

VOICES = ("en-us", "en-gb", "en-gb-scotland", "en-gb-x-rp", "en-029", "en-us+f3", "en-gb+f2", "en-us+m3")


def espeak() -> str:
    exe = shutil.which("espeak-ng")
    if exe is None:
        raise LfdUserError("espeak-ng not found: install it (`apt install espeak-ng`) to synthesize test commands")
    return exe


def speak(text: str, voice: str = "en-us", speed: int = 160, pitch: int = 50) -> np.ndarray:
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "say.wav"
        subprocess.run([espeak(), "-v", voice, "-s", str(speed), "-p", str(pitch), "-w", str(out), text],
                       check=True, capture_output=True, timeout=60)
        return read_wav(out)


def add_noise(x: np.ndarray, snr_db: float, rng: np.random.Generator) -> np.ndarray:
    """White noise at `snr_db` below the speech's power (the loudest half of its 25 ms frames)."""
    e = frame_db(x)
    speech_db = 10 * np.log10(np.mean(10 ** (e[e >= np.median(e)] / 10)))
    sigma = 32768.0 * 10 ** ((speech_db - snr_db) / 20)
    y = x.astype(np.float64) + rng.normal(0, sigma, len(x))
    return np.clip(np.round(y), -32768, 32767).astype(np.int16)


def write_wav(path: str | Path, x: np.ndarray, rate: int = 16000) -> None:
    import wave

    with wave.open(str(path), "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(rate)
        w.writeframes(x.astype("<i2").tobytes())
