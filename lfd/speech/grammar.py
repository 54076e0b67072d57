"""The JSGF grammar of spoken commands: the prompt classifier's templates around an object phrase.

    [prefix] [verb] [determiner] OBJECT [suffix]        e.g. "could you please hand me the glue stick"

OBJECT is a registered object's name or alias, or one of the classifier's distractor objects: a
command that names an unregistered object is heard as that object and then rejected by the
classifier, instead of being forced onto the nearest registered name.
"""

from __future__ import annotations

import re


def _alt(phrases) -> str:
    return " | ".join(sorted(set(phrases)))


def tokens(phrase: str) -> list[str]:
    """A phrase as the grammar's words: lower case, punctuation other than ' and - dropped."""
    return re.sub(r"[^a-z' \-]", " ", phrase.lower()).split()


def command_grammar(objects: list[str], others: list[str] = ()) -> tuple[str, set[str]]:
    """(JSGF text, the set of its words).  `objects`: names and aliases (spaces, not '_')."""
    from lfd.models.prompt import DETERMINERS, PREFIXES, SUFFIXES, VERBS

    parts = {"prefix": [p.strip(" ,") for p in PREFIXES if p.strip()], "verb": VERBS,
             "det": DETERMINERS, "suffix": [s.strip() for s in SUFFIXES if s.strip()],
             "object": [*objects, *[o for o in others if o not in objects]]}
    rules = {k: [" ".join(tokens(p)) for p in v] for k, v in parts.items()}
    text = ("#JSGF V1.0;\ngrammar lfd;\n"
            "public <command> = [<prefix>] [<verb>] [<det>] <object> [<suffix>];\n"
            + "".join(f"<{k}> = {_alt(v)};\n" for k, v in rules.items()))
    return text, {w for v in rules.values() for p in v for w in p.split()}
