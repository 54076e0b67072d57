"""Held-out command files for the prompt classifier: commands that describe an object or call it by
another name, and commands for unregistered objects (issue #23).

    # eval/prompts/oneshot9_descriptive.yaml
    known:                         # object -> commands that mean it
      screwdriver: [the tool for turning screws, give me the driver]
    unknown:                       # commands for objects that are not registered: must be rejected
      - the tool for hammering nails

    >>> from lfd.models.prompt_commands import load_commands, evaluate_commands
    >>> cmds = load_commands("eval/prompts/oneshot9_descriptive.yaml")          # doctest: +SKIP
    >>> evaluate_commands(clf, cmds)["accuracy"]                                # doctest: +SKIP
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from lfd.errors import LfdUserError


@dataclass(frozen=True)
class Commands:
    known: tuple[tuple[str, str], ...]      # (command, object)
    unknown: tuple[str, ...]
    source: str

    def sentences(self) -> frozenset[str]:
        """Every command of the file (known and unknown)."""
        return frozenset(c for c, _ in self.known) | frozenset(self.unknown)



def load_commands(path: str | Path) -> Commands:
    from lfd.config.base import read_yaml

    data = read_yaml(path)
    if not isinstance(data, dict) or not isinstance(data.get("known", {}), dict) \
            or not isinstance(data.get("unknown", []), list):
        raise LfdUserError(f"{path}: expected `known: {{object: [commands]}}` and `unknown: [commands]`")
    known = tuple((" ".join(str(c).lower().split()), str(obj)) for obj, cmds in data.get("known", {}).items()
                  for c in (cmds or []))
    unknown = tuple(" ".join(str(c).lower().split()) for c in data.get("unknown", []))
    if not known and not unknown or any(not c for c, _ in known) or any(not c for c in unknown):
        raise LfdUserError(f"{path}: no commands, or an empty one; give at least one non-empty command")
    return Commands(known, unknown, str(path))


def evaluate_commands(clf, cmds: Commands) -> dict:
    """At the classifier's threshold: right object, wrong object accepted, rejected; unknown rejected.

    Commands for objects the classifier does not have are refused (the file and the model disagree).
    """
    missing = sorted({o for _, o in cmds.known} - set(clf.objects))
    if missing:
        raise LfdUserError(f"{cmds.source}: objects {missing} are not in the prompt model {clf.objects}; "
                           "use the command file made for this model's objects")
    known = clf.classify([c for c, _ in cmds.known]) if cmds.known else []
    unknown = clf.classify(list(cmds.unknown)) if cmds.unknown else []
    confusion = {o: {} for o in clf.objects}
    wrong, errors = 0, []
    for r, (_, truth) in zip(known, cmds.known):
        got = r.object or "rejected"
        confusion[truth][got] = confusion[truth].get(got, 0) + 1
        if r.object != truth:
            errors.append(f"{r.prompt} -> {got} ({r.best} {r.confidence:.2f}; is {truth})")
            wrong += r.object is not None
    n = max(len(known), 1)
    right = sum(r.object == t for r, (_, t) in zip(known, cmds.known))
    leaked = [f"{r.prompt} -> {r.object} {r.confidence:.2f}" for r in unknown if r.object is not None]
    return {"source": cmds.source, "threshold": clf.cfg.threshold, "n_known": len(known), "n_unknown": len(unknown),
            "accuracy": right / n, "wrong_accepted": wrong / n, "rejected": sum(r.object is None for r in known) / n,
            "unknown_rejected": 1 - len(leaked) / max(len(unknown), 1), "confusion": confusion,
            "errors": errors, "accepted_unknown": leaked}



def training_overlap(cfg, cmds: Commands, exclude: frozenset[str] = frozenset()) -> list[str]:
    """Commands of the file that are also training sentences of `cfg` (none when training excluded them)."""
    from lfd.models.prompt import training_sentences

    return sorted(cmds.sentences() & set(training_sentences(cfg, exclude)[0]))
