"""`lfd eval speech`: spoken commands end to end (speech -> text -> object), synthesized offline.

    lfd eval speech --prompt-model outputs/prompt/oneshot9_words --seed 1000 --out eval/results/speech
    lfd eval speech --asr-model whisper --out eval/results/speech_whisper     # Whisper tiny.en instead

Needs espeak-ng (`apt install espeak-ng`) to speak the test commands; see lfd.speech.evaluate for
how they are made.  Writes OUT.md (the command at the top, the confusion per object, every command
and what was heard) and OUT.json.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from lfd.cli.args import SEED, add_asr_arguments, integer, out_dir


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("speech", help="spoken commands (espeak-ng, with noise) -> text -> object",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--prompt-model", type=Path, default=None, help="from `lfd train prompt` (default: the embedded one)")
    p.add_argument("--seed", type=SEED, default=1000, help="commands, voices and noise (default 1000)")
    p.add_argument("--phrasings", type=integer(1, 100), default=5, help="commands per object (default 5)")
    p.add_argument("--unknown", type=integer(0, 50), default=10, help="commands for unregistered objects (default 10)")
    add_asr_arguments(p, "hear the commands with")
    p.add_argument("--out", type=out_dir, default=Path("eval/results/speech"), help="report stem (default eval/results/speech)")
    p.add_argument("--no-progress", action="store_true")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import shlex

    from lfd.eval.report import write_report
    from lfd.models.prompt import PromptClassifier
    from lfd.speech.evaluate import evaluate_speech, markdown
    from lfd.speech.synth import espeak

    espeak()                                           # missing tool: one line before any work
    from lfd.speech.whisper import check_asr

    check_asr(args.asr_model, args.agree_with_grammar)
    model = args.prompt_model
    if model is None:
        from lfd.policies.pick import default_models

        model = default_models([])["prompt"]
    clf = PromptClassifier.load(model)
    m = evaluate_speech(clf, args.seed, args.phrasings, args.unknown, progress=not args.no_progress,
                        asr_model=args.asr_model, agree_with_grammar=args.agree_with_grammar)
    asr = [] if args.asr_model is None else ["--asr-model", str(args.asr_model)]
    asr += ["--agree-with-grammar"] if args.agree_with_grammar else []
    cmd = shlex.join(["lfd", "eval", "speech", "--prompt-model", str(model), *asr, "--seed", str(args.seed),
                      "--phrasings", str(args.phrasings), "--unknown", str(args.unknown), "--out", str(args.out)])
    md, _ = write_report(args.out, "Spoken commands end to end", cmd, markdown(m, clf.objects), m)
    print(f"right object {m['accuracy']:.3f} of {m['n_known']}, wrong object {m['wrong_object']:.3f}; unknown "
          f"rejected {m['unknown_rejected']:.3f}; blanks refused {m['blank_refused']} -> {md}")
    return 0
