"""The JSGF grammar of spoken commands: the prompt classifier's templates around an object phrase.

    [prefix] verb [determiner] OBJECT [suffix]          e.g. "could you please hand me the glue stick"
    [determiner] OBJECT [suffix]                        e.g. "the glue stick please"

A prefix is always followed by a verb: "could you please the glue stick" is not English, and the
optional verb let the decoder swallow a spoken verb into the object ("can you pick this pen" heard
as "can you the teaspoon"). On the development commands (seeds 1-3, 1000: 180 registered, 40
unregistered) the verb rule took the right object from 0.672 to 0.700 and a wrong object from 0.039
to 0.022, unregistered objects rejected 0.850 either way; on fresh seed 3000 (90 + 20 commands,
scored once each way) 0.589 -> 0.622 right, 0.056 wrong both, 0.800 -> 0.850 rejected.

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
            "public <command> = [<prefix>] <verb> [<det>] <object> [<suffix>] | [<det>] <object> [<suffix>];\n"
            + "".join(f"<{k}> = {_alt(v)};\n" for k, v in rules.items()))
    return text, {w for v in rules.values() for p in v for w in p.split()}


def jsgf_words(text: str) -> set[str]:
    """The spoken words of a JSGF grammar's rules (names in <>, comments, operators and weights out)."""
    body = re.sub(r"/\*.*?\*/|//[^\n]*|#JSGF[^;]*;|grammar [^;]*;|<[^>]*>|/[^/]*/|public", " ", text, flags=re.S)
    return set(tokens(body.replace("=", " ")))
