"""Pronunciations for the grammar's words: PocketSphinx's CMU dictionary, derived where it lacks one.

    pronounce("corrector")      # 'K ER EH K T ER'   (correct + -or)
    pronounce("gluestick")      # 'G L UW S T IH K'  (glue + stick)
    pronounce("usb")            # in the dictionary; an unknown 2-4 letter word without a vowel is spelled

Derivations, tried in order, each from dictionary words only (nothing typed per word): hyphenated
parts; a known stem + a common suffix (-or, -er, -s, -ing, ...); two known words run together; the
letters' names for a short acronym.  A word none of these covers is a user error that names it.
"""

from __future__ import annotations

import functools
import re
from pathlib import Path

from lfd.errors import LfdUserError

SUFFIXES = (("ors", "ER Z"), ("ers", "ER Z"), ("or", "ER"), ("er", "ER"), ("ing", "IH NG"), ("ed", "D"),
            ("es", "IH Z"), ("s", "Z"), ("ly", "L IY"), ("able", "AH B AH L"), ("ness", "N AH S"))
LETTERS = dict(zip("abcdefghijklmnopqrstuvwxyz", (
    "EY", "B IY", "S IY", "D IY", "IY", "EH F", "JH IY", "EY CH", "AY", "JH EY", "K EY", "EH L", "EH M", "EH N",
    "OW", "P IY", "K Y UW", "AA R", "EH S", "T IY", "Y UW", "V IY", "D AH B AH L Y UW", "EH K S", "W AY", "Z IY")))
WORD = re.compile(r"^[a-z][a-z'\-]*$")


def dictionary_path() -> Path:
    from pocketsphinx import get_model_path

    return Path(get_model_path()) / "en-us" / "cmudict-en-us.dict"


@functools.lru_cache(maxsize=1)
def dictionary() -> dict[str, str]:
    """word -> its first pronunciation (ARPAbet phones, stress-free as PocketSphinx's dictionary)."""
    out = {}
    for line in dictionary_path().read_text(encoding="utf-8", errors="replace").splitlines():
        word, _, phones = line.partition(" ")
        if phones and "(" not in word:
            out.setdefault(word, phones.strip())
    return out


def pronounce(word: str, d: dict[str, str] | None = None) -> str | None:
    """The word's phones, from the dictionary or derived; None when no derivation applies."""
    d = dictionary() if d is None else d
    if word in d:
        return d[word]
    if "-" in word:
        parts = [pronounce(p, d) for p in word.split("-") if p]
        return " ".join(parts) if parts and all(parts) else None
    for suffix, phones in SUFFIXES:
        stem = word[:-len(suffix)]
        if word.endswith(suffix) and len(stem) >= 3:
            for s in (stem, stem + "e"):
                if s in d:
                    return f"{d[s]} {phones}"
    for i in range(2, len(word) - 1):                      # the longest known second word: the head of
        if word[:i] in d and word[i:] in d:                # an English compound (glue|stick, not glues|tick)
            return f"{d[word[:i]]} {d[word[i:]]}"
    if len(word) <= 4 and not re.search(r"[aeiouy]", word):
        return " ".join(LETTERS[c] for c in word)
    return None


def lexicon(words: set[str]) -> dict[str, str]:
    """Pronunciations of the words the dictionary lacks (derived); refuses words it cannot derive."""
    d = dictionary()
    bad = sorted(w for w in words if not WORD.match(w))
    if bad:
        raise LfdUserError(f"words {bad}: a spoken command's words are letters, ' and -; rename the object or alias")
    derived = {w: pronounce(w, d) for w in sorted(words) if w not in d}
    missing = [w for w, p in derived.items() if p is None]
    if missing:
        raise LfdUserError(f"no pronunciation for {missing}: not in the CMU dictionary and not derivable from its "
                           "words; give the object an alias made of common words")
    return derived
