"""`lfd listen`: a spoken command (WAV) -> its text -> the object it asks for, offline.

    lfd listen cmd.wav                                         # the embedded prompt model's objects
    lfd listen cmd.wav --prompt-model outputs/prompt/oneshot9_words --out heard.json
    lfd listen cmd.wav --asr-model whisper                     # Whisper tiny.en (`lfd models fetch whisper`)

Speech recognition is PocketSphinx (its en-us model ships in the wheel) with a grammar made from the
prompt model's command templates and object names and aliases (plus its distractor objects, so that
an unregistered object is heard as itself and rejected); words missing from the CMU dictionary get
derived pronunciations.  `--asr-model` uses a local Whisper model instead (faster-whisper;
lfd.speech.whisper): open vocabulary, prompted with the object names; `--agree-with-grammar` runs
both and acts on an object only where they do not pick two.  The transcript goes to the prompt
classifier, whose rejection threshold applies as to typed prompts.  Exit status: 0 an object, 1 heard but no registered object,
2 bad input or no command heard (silence, a hiss, speech that is not a command).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from lfd.cli.args import add_asr_arguments, in_file, out_file


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("listen", help="spoken command (WAV) -> text -> the object it asks for",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("audio", type=in_file, help="the command as a PCM .wav file (any rate; channels averaged)")
    p.add_argument("--prompt-model", type=Path, default=None,
                   help="model folder from `lfd train prompt` (default: the embedded one)")
    add_asr_arguments(p)
    p.add_argument("--out", type=out_file(".json"), default=None, help="also write the result as JSON here")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from lfd.errors import LfdUserError
    from lfd.fileio import atomic_write
    from lfd.models.prompt import PromptClassifier
    from lfd.speech.audio import read_wav
    from lfd.speech.listen import spoken_names
    from lfd.speech.whisper import check_asr, make_listener

    x = read_wav(args.audio)                           # bad audio fails before any model loads
    check_asr(args.asr_model, args.agree_with_grammar)
    model = args.prompt_model
    if model is None:
        from lfd.policies.pick import default_models

        model = default_models([])["prompt"]
    clf = PromptClassifier.load(model)
    t = make_listener(args.asr_model, *spoken_names(clf.cfg), agree_with_grammar=args.agree_with_grammar,
                      clf=clf).transcribe(x)
    result = {"audio": str(args.audio), "transcript": t.text, "heard": t.reason, "seconds": round(t.seconds, 2)}
    if t.text is not None:
        r = clf.classify([t.text])[0]
        result.update(object=r.object, confidence=round(r.confidence, 4), best=r.best)
    if args.out is not None:
        atomic_write(args.out, json.dumps(result, indent=2) + "\n")
    if t.text is None:
        raise LfdUserError(f"{args.audio}: no command heard ({t.reason}); say e.g. \"pick up the pen\" and record again")
    if result["object"] is None:
        print(f"heard \"{t.text}\": no registered object (best guess {r.best} at {r.confidence:.2f})")
        return 1
    print(f"heard \"{t.text}\" -> {r.object} ({r.confidence:.2f})")
    return 0
