"""`lfd eval pick`: one-shot pick-and-place on the simulated Panda, prompt -> object in the bin.

    lfd eval pick --objects pen spoon --trials 20 --seed 0 --prompt-model outputs/pick/prompt \\
        --detector outputs/detector/oneshot9 --cvrzs outputs/pick/cvrzs --rerun-dir outputs/pick/rrd
    lfd eval pick --default-models --trials 1     # the models embedded in lfd (the pen's grasp regressor)

Per object: the success rate and, per failure, its reason (prompt rejected, not detected, wrong
object, refused, unreachable, grasp missed, slipped), with seed 003 Table 3 beside it; written to
--out (default eval/results/pick).md/.json, the command at the top of the markdown.  The camera is
calibrated first (lfd.sim.calibration.calibrate) and its errors against the sim's truth reported.
eval/pick_recipe.md has the whole chain from `lfd augment` to this table.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from lfd.cli.args import MAX_TRIALS, SEED, add_asr_arguments, in_file, integer, out_dir, out_stem


def register(sub: argparse._SubParsersAction) -> None:
    from lfd.sim.objects import ONESHOT9

    p = sub.add_parser("pick", help="pick-and-place on the simulated Panda: prompt -> detector -> CVR-ZS -> bin",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--objects", nargs="+", default=None, choices=list(ONESHOT9), metavar="NAME",
                   help="objects to ask for (default: all nine; with --default-models: the embedded ones)")
    p.add_argument("--trials", type=integer(1, MAX_TRIALS, "~1 trial/s at best; split the run by --seed"), default=20, help="trials per object (seed 003: 20)")
    p.add_argument("--seed", type=SEED, default=0, help="scene seed; trial seeds derive from it")
    p.add_argument("--n-objects", type=integer(1, 9, "the mat holds the nine objects at most"), default=4, help="objects on the mat per trial (target included)")
    p.add_argument("--prompt-model", type=Path, help="folder from `lfd train prompt`")
    p.add_argument("--detector", type=Path, help="folder from `lfd train detector`")
    p.add_argument("--cvrzs", type=Path, help="root of per-object folders from `lfd train cvrzs`")
    p.add_argument("--default-models", action="store_true",
                   help="use the models embedded in lfd (lfd/assets/pick; grasp regressor for the pen)")
    p.add_argument("--speech", action="store_true",
                   help="speak each trial's command (espeak-ng, seeded voice and 10-20 dB noise) and give the "
                        "policy what `lfd listen` heard")
    p.add_argument("--command-audio", type=in_file, default=None,
                   help="a recorded command (WAV) for every trial: its transcript is the prompt")
    add_asr_arguments(p, "with --speech/--command-audio: hear the commands with")
    p.add_argument("--rerun-dir", type=out_dir, default=None, help="save each trial as DIR/pick_<object>_<seed>.rrd")
    p.add_argument("--out", type=out_stem, default="eval/results/pick", help="results stem: OUT.md, OUT.json")
    p.add_argument("--no-progress", action="store_true")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from lfd.errors import LfdUserError
    from lfd.eval.pick import evaluate_pick, write_results
    from lfd.policies.pick import default_models, embedded_objects
    from lfd.sim.objects import ONESHOT9

    if args.default_models:
        args.objects = args.objects or embedded_objects()
        m = default_models(objects=args.objects)
        dirs = (m["prompt"], m["detector"], m["cvrzs"])
    elif None in (args.prompt_model, args.detector, args.cvrzs):
        raise LfdUserError("pass --prompt-model, --detector and --cvrzs (model folders), or --default-models")
    else:
        dirs = (args.prompt_model, args.detector, args.cvrzs)
    args.objects = args.objects or list(ONESHOT9)
    if args.speech and args.command_audio is not None:
        raise LfdUserError("--speech synthesizes each trial's command, --command-audio gives one recording: pass one")
    if (args.asr_model is not None or args.agree_with_grammar) and not (args.speech or args.command_audio is not None):
        raise LfdUserError("--asr-model recognizes spoken commands: add --speech or --command-audio FILE")
    hear = None
    if args.speech or args.command_audio is not None:
        from lfd.speech.evaluate import Spoken

        hear = Spoken(dirs[0], args.seed, args.command_audio, asr_model=args.asr_model,
                      agree_with_grammar=args.agree_with_grammar)
    from lfd.cli.main import command_line

    command = command_line(args)
    result = evaluate_pick(args.objects, args.trials, args.seed, prompt_dir=dirs[0], detector_dir=dirs[1],
                           cvrzs_root=dirs[2], rerun_dir=args.rerun_dir, n_objects=args.n_objects,
                           progress=not args.no_progress, hear=hear,
                           on_trial=lambda r: write_results(r, args.out, command))   # a cut run keeps its trials
    md, js = write_results(result, args.out, command)
    for name, s in result["summary"].items():
        fails = ", ".join(f"{k} {v}" for k, v in s["failures"].items() if v)
        print(f"{name:14s} success {s['success_rate']:.2f} ({s['trials']} trials){'; ' + fails if fails else ''}")
    print(f"wrote {md} and {js}")
    return 0
