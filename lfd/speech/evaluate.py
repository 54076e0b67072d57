"""Spoken commands end to end (speech -> text -> object) on commands synthesized by espeak-ng.

For each registered object, `phrasings` commands: a seeded template of the grammar (prefix, verb,
determiner, suffix) around its name or one of its aliases, a seeded voice, speed and pitch, white
noise at a seeded SNR in [snr_low, snr_high] dB.  Then commands for unregistered objects (must be
rejected) and clips with no command (silence, noise alone: must be refused).
"""

from __future__ import annotations

import numpy as np

from lfd.models.prompt import DETERMINERS, EVAL_UNKNOWN, PREFIXES, SUFFIXES, VERBS


def _command(rng: np.random.Generator, name: str) -> str:
    p, v = PREFIXES[rng.integers(len(PREFIXES))].strip(" ,"), VERBS[rng.integers(len(VERBS))]
    d, s = DETERMINERS[rng.integers(len(DETERMINERS))], SUFFIXES[rng.integers(len(SUFFIXES))].strip()
    return " ".join(w for w in (p, v, d, name, s) if w)


def _voice(rng: np.random.Generator, snr) -> dict:
    """A seeded espeak-ng voice, speed (words a minute), pitch and SNR (dB) in [snr[0], snr[1]]."""
    from lfd.speech.synth import VOICES

    return {"voice": VOICES[rng.integers(len(VOICES))], "speed": int(rng.integers(130, 181)),
            "pitch": int(rng.integers(35, 66)), "snr_db": round(float(rng.uniform(*snr)), 1)}


def spoken_set(clf, seed: int, phrasings: int = 5, unknown: int = 10, snr=(10.0, 20.0)) -> list[dict]:
    """The commands to synthesize: text, truth (object or None), voice, speed, pitch, snr."""
    rng = np.random.default_rng(seed)
    items = []

    def add(text, truth):
        items.append({"text": text, "truth": truth, **_voice(rng, snr)})

    for obj, (names, _) in zip(clf.objects, clf.cfg.phrases()):
        for k in range(phrasings):
            add(_command(rng, names[k % len(names)]), obj)
    for u in rng.choice(len(EVAL_UNKNOWN), unknown, replace=False):
        add(_command(rng, EVAL_UNKNOWN[int(u)]), None)
    return items


def evaluate_speech(clf, seed: int, phrasings: int = 5, unknown: int = 10, progress: bool = True,
                    asr_model=None, agree_with_grammar: bool = False) -> dict:
    """`asr_model`: None for PocketSphinx with the command grammar, else a Whisper model
    (lfd.speech.whisper.resolve_model); `agree_with_grammar`: both (`whisper.AgreeingListener`)."""
    from tqdm import tqdm

    from lfd.speech.listen import spoken_names
    from lfd.speech.synth import add_noise, speak
    from lfd.speech.whisper import make_listener

    ear = make_listener(asr_model, *spoken_names(clf.cfg), agree_with_grammar=agree_with_grammar, clf=clf)
    rng = np.random.default_rng(seed + 1)
    rows = []
    for it in tqdm(spoken_set(clf, seed, phrasings, unknown), desc="spoken commands", disable=not progress):
        x = add_noise(speak(it["text"], it["voice"], it["speed"], it["pitch"]), it["snr_db"], rng)
        t = ear.transcribe(x)
        r = clf.classify([t.text])[0] if t.text else None
        rows.append({**it, "transcript": t.text, "heard": t.reason, "object": r.object if r else None,
                     "confidence": round(r.confidence, 4) if r else None, "decode_s": round(t.decode_s, 2)})
    blank = [np.zeros(16000, np.int16), add_noise(np.full(16000, 1, np.int16), -20, rng)]
    refused = [ear.transcribe(b).text is None for b in blank]
    known = [r for r in rows if r["truth"] is not None]
    unk = [r for r in rows if r["truth"] is None]
    asr = "pocketsphinx" if asr_model is None else f"whisper {asr_model}" + (" + grammar" if agree_with_grammar else "")
    return {"seed": seed, "asr": asr, "asr_model": None if asr_model is None else str(asr_model),
            "agree_with_grammar": bool(agree_with_grammar), "n_known": len(known), "n_unknown": len(unk), "rows": rows,
            "accuracy": float(np.mean([r["object"] == r["truth"] for r in known])),
            "wrong_object": float(np.mean([r["object"] not in (None, r["truth"]) for r in known])),
            "unknown_rejected": float(np.mean([r["object"] is None for r in unk])) if unk else 1.0,
            "blank_refused": f"{sum(refused)}/{len(refused)}",
            "decode_cpu_s": float(np.mean([r["decode_s"] for r in rows]))}


def markdown(m: dict, objects: list[str]) -> str:
    conf = {o: {} for o in objects}
    for r in m["rows"]:
        if r["truth"] is not None:
            got = r["object"] or "rejected"
            conf[r["truth"]][got] = conf[r["truth"]].get(got, 0) + 1
    head = "| said \\ picked | " + " | ".join(objects) + " | rejected |\n" + "|---" * (len(objects) + 2) + "|\n"
    rows = "".join(f"| {o} | " + " | ".join(str(conf[o].get(p, "")) for p in [*objects, "rejected"]) + " |\n"
                   for o in objects)
    lines = "\n".join(f"| {r['text']} | {r['voice']} {r['speed']} wpm p{r['pitch']} | {r['snr_db']} | "
                      f"{r['transcript'] or '(' + r['heard'] + ')'} | {r['object'] or 'rejected'} |" for r in m["rows"])
    grammar = "spectral subtraction, then PocketSphinx 5.1.1 en-us with lfd's command grammar"
    whisper = (f"a local Whisper model (`--asr-model {m.get('asr_model')}`, faster-whisper, prompted with the object "
               f"names; lfd.speech.whisper)")
    how = grammar if m.get("asr_model") is None else \
        (f"both {whisper} and {grammar} (`--agree-with-grammar`: the object stands where both pick it or one "
         f"picks it and the other none, none where they pick two)" if m.get("agree_with_grammar") else whisper)
    return f"""Commands synthesized by espeak-ng (8 voices, 130-180 words a minute, pitch 35-65) with white noise
at 10-20 dB SNR, seed {m["seed"]} (seeds 1-3, 1000, 2000 and 3000 were used before: development and the earlier reports); {how}; the prompt classifier's threshold applies to the
transcripts.

- Registered objects, {m['n_known']} commands: **right object {m['accuracy']:.3f}**, a wrong object picked
  {m['wrong_object']:.3f}, the rest rejected.
- Unregistered objects, {m['n_unknown']} commands: rejected {m['unknown_rejected']:.3f}.
- Silence and noise alone: refused ("no command heard") {m['blank_refused']}.
- Decoding: {m['decode_cpu_s']:.2f} CPU-s a command.

{head}{rows}
| command | voice | SNR dB | transcript | picked |
|---|---|---|---|---|
{lines}
"""


class Spoken:
    """The commands of pick trials, spoken: each trial's prompt (lfd.envs.pick.prompt_for) said by a
    seeded espeak-ng voice with seeded noise, or one recorded `audio` file for every trial; `__call__`
    gives what was said and what the listener heard ("" for nothing)."""

    def __init__(self, prompt_dir, seed: int = 0, audio=None, snr=(10.0, 20.0), asr_model=None,
                 agree_with_grammar: bool = False) -> None:
        from lfd.models.prompt import PromptClassifier
        from lfd.speech.listen import spoken_names
        from lfd.speech.synth import espeak
        from lfd.speech.whisper import make_listener

        if prompt_dir is None:
            from lfd.policies.pick import default_models

            prompt_dir = default_models([])["prompt"]
        clf = PromptClassifier.load(prompt_dir)
        self.ear = make_listener(asr_model, *spoken_names(clf.cfg), agree_with_grammar=agree_with_grammar, clf=clf)
        self.seed, self.snr = seed, snr
        self._recorded = None
        if audio is None:
            espeak()                                   # the tool is there before any trial runs
        else:
            t = self.ear.transcribe_file(audio)
            self._recorded = {"said": f"(recording {audio})", "heard": t.text or "", "why": t.reason}

    def __call__(self, target: str, trial_seed: int) -> dict:
        if self._recorded is not None:
            return dict(self._recorded)
        from lfd.envs.pick import prompt_for
        from lfd.speech.synth import add_noise, speak

        rng = np.random.default_rng([self.seed, trial_seed])
        text, v = prompt_for(target, trial_seed), _voice(rng, self.snr)
        t = self.ear.transcribe(add_noise(speak(text, v["voice"], v["speed"], v["pitch"]), v["snr_db"], rng))
        return {"said": text, **v, "heard": t.text or "", "why": t.reason}
