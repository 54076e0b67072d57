"""WAV in, 16 kHz mono int16 out (the rate of PocketSphinx's en-us model), and a speech-activity check.

    x = read_wav("cmd.wav")        # any PCM WAV: 8/16/24/32-bit, any rate, channels averaged
    heard(x)                       # False for silence or a flat hiss: "no command heard"
"""

from __future__ import annotations

import wave
from pathlib import Path

import numpy as np

from lfd.errors import LfdUserError

RATE = 16000            # PocketSphinx en-us acoustic model
MAX_SECONDS = 30.0      # a spoken command; longer audio is refused (decode time grows with it)
FRAME = 400             # 25 ms at 16 kHz, for the activity check


def read_wav(path: str | Path) -> np.ndarray:
    p = Path(path)
    if not p.is_file():
        raise LfdUserError(f"{p}: audio file not found; pass a .wav recording of the command")
    try:
        with wave.open(str(p)) as w:
            rate, n, ch, width = w.getframerate(), w.getnframes(), w.getnchannels(), w.getsampwidth()
            if n / max(rate, 1) > MAX_SECONDS:
                raise LfdUserError(f"{p}: {n / rate:.0f} s of audio; a command is at most {MAX_SECONDS:.0f} s, cut it")
            raw = w.readframes(n)
    except (wave.Error, EOFError):
        raise LfdUserError(f"{p}: not a PCM WAV file; convert it, e.g. `ffmpeg -i IN -ac 1 -ar 16000 OUT.wav`") from None
    if not raw or width not in (1, 2, 3, 4):
        raise LfdUserError(f"{p}: no audio samples (or {8 * width}-bit samples); record the command again")
    return to_rate(_samples(raw, width).reshape(-1, ch).mean(1), rate)


def _samples(raw: bytes, width: int) -> np.ndarray:
    """PCM bytes -> float64 in int16 units."""
    if width == 1:
        return (np.frombuffer(raw, np.uint8).astype(np.float64) - 128) * 256
    if width == 3:
        b = np.frombuffer(raw, np.uint8).reshape(-1, 3).astype(np.int32)
        v = b[:, 0] | b[:, 1] << 8 | b[:, 2] << 16
        return np.where(v >= 1 << 23, v - (1 << 24), v) / 256.0
    return np.frombuffer(raw, {2: np.int16, 4: np.int32}[width]).astype(np.float64) / (1 if width == 2 else 65536)


def to_rate(x: np.ndarray, rate: int) -> np.ndarray:
    """Polyphase resampling to RATE, as int16."""
    from scipy.signal import resample_poly

    if rate != RATE:
        g = np.gcd(int(rate), RATE)
        x = resample_poly(x, RATE // g, int(rate) // g)
    return np.clip(np.round(x), -32768, 32767).astype(np.int16)


def frame_db(x: np.ndarray) -> np.ndarray:
    """Energy of 25 ms frames, dB relative to full scale."""
    n = len(x) // FRAME
    if n == 0:
        return np.full(1, -120.0)
    f = x[:n * FRAME].astype(np.float64).reshape(n, FRAME) / 32768.0
    return 10 * np.log10(np.mean(f * f, axis=1) + 1e-12)


def heard(x: np.ndarray, min_db: float = -50.0, min_range_db: float = 6.0) -> bool:
    """Something was said: the loudest frames are above `min_db` dBFS and stand `min_range_db` above
    the quietest (a constant hiss or silence has no such range)."""
    e = frame_db(x)
    loud, quiet = np.percentile(e, 95), np.percentile(e, 10)
    return bool(loud > min_db and loud - quiet > min_range_db)


def denoise(x: np.ndarray, alpha: float = 2.0, floor: float = 0.05, quiet: float = 0.1) -> np.ndarray:
    """Spectral subtraction (Berouti et al. 1979): the noise power spectrum is the mean over the
    `quiet` fraction of 32 ms frames with the least energy; `alpha` times it is taken off each frame's
    power, at least `floor` of the frame's own power kept.  int16 in, int16 out, same length."""
    from scipy.signal import istft, stft

    if len(x) < 2048:
        return x
    _, _, z = stft(x.astype(np.float64), RATE, nperseg=512)
    power = np.abs(z) ** 2                                                   # (freq, frames)
    k = max(1, int(quiet * power.shape[1]))
    noise = power[:, np.argsort(power.sum(0))[:k]].mean(1, keepdims=True)
    gain = np.sqrt(np.maximum(1 - alpha * noise / np.maximum(power, 1e-12), floor))
    _, y = istft(z * gain, RATE, nperseg=512)
    return np.clip(np.round(y[:len(x)]), -32768, 32767).astype(np.int16)
