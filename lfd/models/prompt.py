"""Text prompt -> object class: a frozen sentence encoder, then the paper's two dense layers (seed 003 §3.2).

    from lfd.models.prompt import PromptConfig, train_prompt_classifier, PromptClassifier
    clf, stats = train_prompt_classifier(PromptConfig(objects=("pen", "spoon", "glue_stick")))
    clf.classify(["please take the pen", "grab the hammer"])  # [pen 0.97, None (rejected) 0.31]
    clf.save("outputs/prompt"); clf = PromptClassifier.load("outputs/prompt")

Head: d -> 256 -> n (ReLU between; d = 384 for MiniLM, 512 for CLIP ViT-B/32 as in the paper).
Training sentences: every object name (underscores read as spaces) in every template of
`train_templates()` (3 000+ compositions of prefix, verb, determiner and suffix, plus bare names).
Rejection: the paper thresholds the classifier's confidence; a softmax head trained on the n objects
alone is confident on any noun, so the head is also shown the same templates filled with
DISTRACTORS (objects that are not registered) with a uniform target ("outlier exposure",
Hendrycks et al. 2019).  A prompt whose top probability is below `threshold` is rejected.
Evaluation uses EVAL_TEMPLATES (paraphrases with other wording, none of them a training template)
and EVAL_UNKNOWN objects (none of them a distractor).
"""

from __future__ import annotations

import itertools
import json
import re
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import torch
from torch import nn

from lfd.errors import LfdUserError
from lfd.models.prompt_outliers import DISTRACTOR_DESCRIPTIONS, catalogue_names, compound_names, mine_outliers

PREFIXES = ("", "please ", "can you ", "could you please ", "robot, ", "hey robot, ", "now ", "i want you to ",
            "go and ", "would you ")
VERBS = ("take", "grab", "pick up", "get", "bring me", "give me", "hand me", "pass me", "fetch", "lift",
         "collect", "pick")
DETERMINERS = ("the", "a", "that", "this", "my")
SUFFIXES = ("", " please", " for me", " from the table", " now", " quickly")
BARE = ("{x}", "the {x}", "{x} please", "{x}?", "a {x}", "{x} now", "that {x}", "my {x}")

EVAL_TEMPLATES = (
    "i need the {x}", "where is the {x}", "would you mind picking up the {x}", "the {x}, please",
    "could i have the {x}", "can i get that {x} over here", "find the {x} and give it to me",
    "pick the {x} up", "grasp the {x}", "reach for the {x}", "go get my {x}", "the {x} is what i need",
    "show me the {x}", "i'm looking for the {x}", "give the {x} to me", "let me have the {x}",
    "hand over the {x}", "bring the {x} over here", "time to grab the {x}", "move the {x} to my hand",
    "i would like the {x}", "robot, i need that {x} right away", "fetch me the {x} please, thanks",
    "could you pass the {x} to me", "get hold of the {x}",
)
DISTRACTORS = (
    "hammer", "wrench", "cup", "mug", "bottle", "phone", "book", "plate", "bowl", "fork", "knife", "apple",
    "orange", "ball", "box", "bag", "hat", "shoe", "sock", "towel", "sponge", "brush", "comb", "mirror",
    "lamp", "candle", "clock", "watch", "ring", "key", "wallet", "coin", "card", "ticket", "envelope",
    "notebook", "folder", "ruler", "calculator", "laptop", "mouse", "cable", "charger", "battery",
    "remote", "camera", "headphones", "speaker", "tablet", "pliers", "saw", "drill", "tape measure",
    "nail", "bolt", "washer", "file", "chisel", "clamp", "glove", "helmet", "jar", "lid", "can",
    "tomato", "potato", "carrot", "onion", "bread", "cheese", "egg", "lemon", "pear", "grape",
    "teddy bear", "doll", "toy car", "puzzle", "dice", "chess piece", "marble", "balloon", "kite",
    "umbrella", "scarf", "belt", "tie", "button", "needle", "thread", "scissors", "paperclip",
    "pushpin", "magnet", "flashlight", "candle holder", "vase", "flower", "leaf", "rock", "shell",
    "feather", "rope", "chain", "hook", "spring", "gear", "pulley", "wheel", "tube", "pipe", "hose",
    "bucket", "broom", "dustpan", "toothbrush", "soap", "shampoo", "lotion", "perfume", "lipstick",
    "sunglasses", "glasses", "earring", "bracelet", "necklace", "pillow", "blanket", "cushion",
)
EVAL_UNKNOWN = (
    "stapler", "banana", "keyboard", "spatula", "ladle", "whisk", "teapot", "kettle", "frying pan",
    "screen", "monitor", "router", "printer", "guitar", "violin", "drum", "flute", "trumpet",
    "baseball", "football", "tennis racket", "skateboard", "bicycle", "backpack", "suitcase",
    "pineapple", "watermelon", "cucumber", "mushroom", "sandwich", "pizza", "cookie", "donut",
    "chocolate bar", "candy", "bottle opener", "corkscrew", "thermometer", "compass", "binoculars",
    "telescope", "microscope", "syringe", "bandage", "pill box", "crayon", "paintbrush", "easel",
    "trophy", "medal",
)


def phrase(name: str) -> str:
    """Object name as spoken: 'glue_stick' -> 'glue stick'."""
    return name.replace("_", " ").strip()


def train_templates() -> list[str]:
    """All compositions prefix + verb + determiner + {x} + suffix, then the bare-name forms."""
    out = [f"{p}{v} {d} {{x}}{s}" for p, v, d, s in itertools.product(PREFIXES, VERBS, DETERMINERS, SUFFIXES)]
    return out + list(BARE)


def check_prompt(text: str, where: str = "prompt") -> str:
    """Normalise a prompt (lower case, single spaces); an empty one is a user error naming `where`."""
    clean = " ".join(str(text).lower().split())
    if not clean:
        raise LfdUserError(f"{where}: empty prompt; say which object to pick, e.g. \"take the pen\"")
    return clean


# "the screw, not the screwdriver", "the pen but not the red one", "the pen instead of the pencil":
# the clause that names what is NOT wanted, up to the next punctuation.
_NOT_WANTED = re.compile(r"(?:\s*,\s*|\s+but\s+)not\s+(?:the|a|an|my|your|that|this|those|these|any)\b[^,.;!?]*"
                         r"|\s+(?:instead of|rather than)\s+(?:the|a|an|my|your|that|this)\b[^,.;!?]*")


def without_negations(prompt: str) -> str:
    """The prompt less its clauses naming what is not wanted ("give me the screw, not the
    screwdriver" -> "give me the screw"): the classifier reads what is asked for only.  A prompt
    that would be left empty stays as it is."""
    out = " ".join(_NOT_WANTED.sub("", prompt).split()).strip(" ,")
    return out or prompt


DESCRIBED = ("the {x}", "a {x}", "{x}", "i need the {x}", "something that is a {x}")


def words_of(phrases: tuple[str, ...], where: str) -> tuple[str, ...]:
    """Aliases or descriptions: lower case, single spaces, non-empty."""
    out = tuple(" ".join(str(p).lower().split()) for p in phrases)
    if any(not p for p in out):
        raise ValueError(f"{where}: an empty phrase; give words or leave the entry out")
    return out


@dataclass(frozen=True)
class ObjectWords:
    """Other ways people call a registered object: `aliases` are names ("biro", "ballpoint pen"),
    `descriptions` noun phrases of what it is or is for ("tool for driving screws").  The prompt
    classifier trains on both as well as on the object's own name (issue #23)."""
    name: str
    aliases: tuple[str, ...] = ()
    descriptions: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "aliases", words_of(self.aliases, f"words of {self.name}: aliases"))
        object.__setattr__(self, "descriptions", words_of(self.descriptions, f"words of {self.name}: descriptions"))


@dataclass(frozen=True)
class PromptConfig:
    objects: tuple[str, ...] = ()
    words: tuple[ObjectWords, ...] = ()  # aliases and descriptions of some of the objects
    templates_per_description: int = 60 # training sentences per description (sampled templates)
    encoder: str = "minilm"             # registry lfd.models.text_encoders.TEXT_ENCODERS
    encoder_weights: str = ""           # clip: a local Hugging Face folder (required); minilm: optional
    hidden: int = 256                   # the paper's 512 -> 256 -> n
    epochs: int = 60
    batch: int = 128
    lr: float = 1e-3
    weight_decay: float = 1e-4
    threshold: float = 0.5              # top probability below it: rejected ("no known object")
    templates_per_object: int = 0       # 0 = all templates; else a seeded sample
    templates_per_distractor: int = 30  # outlier-exposure sentences per distractor object
    outlier_weight: float = 1.0
    catalogue_per_name: int = 0         # outlier sentences per ImageNet/COCO object name (0: none)
    mined_outliers: int = 0             # vocabulary words nearest the names, as more distractors (0: none)
    compound_per_name: int = 0          # outlier sentences per compound of a name's word ("glue gun"; 0: none)
    seed: int = 0

    def __post_init__(self) -> None:
        if len(self.objects) < 2:
            raise ValueError(f"objects={list(self.objects)}: register at least two objects")
        names = [phrase(o) for o in self.objects]
        if any(not n for n in names) or len(set(names)) != len(names):
            raise ValueError(f"objects={list(self.objects)}: names must be non-empty and distinct")
        if not 0.0 < self.threshold < 1.0:
            raise ValueError(f"threshold={self.threshold}: must be in (0, 1)")
        if self.hidden < 1 or self.epochs < 1 or self.batch < 1:
            raise ValueError("hidden, epochs and batch must be >= 1")
        self._check_words(names)

    def _check_words(self, names: list[str]) -> None:
        owner = {}
        for w in self.words:
            if w.name not in self.objects:
                raise ValueError(f"words for '{w.name}': not one of the objects {list(self.objects)}")
            for a in w.aliases:
                if a in names and a != phrase(w.name) or owner.get(a, w.name) != w.name:
                    raise ValueError(f"alias '{a}' of '{w.name}' already names '{owner.get(a, a)}'; "
                                     "an alias must name one object only")
                owner[a] = w.name

    def phrases(self) -> list[tuple[list[str], list[str]]]:
        """Per object: (its names: own name + aliases, its descriptions)."""
        by = {w.name: w for w in self.words}
        return [([phrase(o), *(by[o].aliases if o in by else ())], list(by[o].descriptions if o in by else ()))
                for o in self.objects]


class PromptHead(nn.Module):
    def __init__(self, dim: int, n: int, hidden: int = 256) -> None:
        super().__init__()
        self.net = nn.Sequential(nn.Linear(dim, hidden), nn.ReLU(), nn.Linear(hidden, n))

    def forward(self, x: torch.Tensor) -> torch.Tensor:   # (B, d) -> (B, n) logits
        return self.net(x)


@dataclass(frozen=True)
class PromptResult:
    prompt: str
    object: str | None          # None: rejected (top probability below the threshold)
    confidence: float
    best: str                   # the most probable object even when rejected

    def __repr__(self) -> str:
        return f"{self.object or 'None (rejected)'} {self.confidence:.2f}"


class PromptClassifier:
    """Encoder + head + object names + threshold; `classify` maps prompts to objects or rejects them."""

    def __init__(self, encoder, head: PromptHead, cfg: PromptConfig) -> None:
        self.encoder, self.head, self.cfg = encoder, head.eval(), cfg
        self.objects = list(cfg.objects)

    @torch.no_grad()
    def probabilities(self, prompts: list[str]) -> torch.Tensor:
        """(N, n) softmax over the registered objects."""
        clean = [without_negations(check_prompt(p, f"prompt {i + 1}")) for i, p in enumerate(prompts)]
        return torch.softmax(self.head(self.encoder.encode(clean)), -1)

    def classify(self, prompts: list[str], threshold: float | None = None) -> list[PromptResult]:
        thr = self.cfg.threshold if threshold is None else threshold
        probs = self.probabilities(prompts)
        conf, idx = probs.max(-1)
        return [PromptResult(p, self.objects[i] if c >= thr else None, float(c), self.objects[i])
                for p, c, i in zip(prompts, conf.tolist(), idx.tolist())]

    def save(self, out_dir: str | Path, metrics: dict | None = None) -> Path:
        from safetensors.torch import save_file

        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        save_file({k: v.contiguous() for k, v in self.head.state_dict().items()}, str(out / "weights.safetensors"))
        meta = {"format": "lfd-prompt/1", "dim": self.encoder.dim, "config": asdict(self.cfg), "metrics": metrics or {}}
        (out / "config.json").write_text(json.dumps(meta, indent=2))
        return out

    @classmethod
    def load(cls, model_dir: str | Path, encoder_weights: str | None = None) -> "PromptClassifier":
        from safetensors.torch import load_file

        from lfd.config import from_dict
        from lfd.models.text_encoders import load_text_encoder

        d = Path(model_dir)
        if not (d / "config.json").is_file() or not (d / "weights.safetensors").is_file():
            raise LfdUserError(f"{d}: not a prompt-classifier folder (needs config.json and weights.safetensors); "
                               "train one with `lfd train prompt --objects ... --out DIR`")
        meta = json.loads((d / "config.json").read_text())
        cfg = from_dict(PromptConfig, meta["config"], where=str(d / "config.json"))
        if encoder_weights is not None:
            cfg = PromptConfig(**{**asdict(cfg), "encoder_weights": encoder_weights})
        enc = load_text_encoder(cfg.encoder, cfg.encoder_weights)
        if enc.dim != meta["dim"]:
            raise LfdUserError(f"{d}: head expects {meta['dim']}-d embeddings, encoder gives {enc.dim}; "
                               "use the encoder weights it was trained with")
        head = PromptHead(enc.dim, len(cfg.objects), cfg.hidden)
        head.load_state_dict(load_file(str(d / "weights.safetensors")))
        return cls(enc, head, cfg)


def _sample(templates: list[str], k: int, rng: np.random.Generator) -> list[str]:
    if not k or k >= len(templates):
        return templates
    return [templates[i] for i in rng.choice(len(templates), k, replace=False)]


def _compounds(cfg: PromptConfig) -> tuple[str, ...]:
    """The compound outliers a config trains on (none when `compound_per_name` is 0)."""
    if not cfg.compound_per_name:
        return ()
    return compound_names(sorted({n for names, _ in cfg.phrases() for n in names}), banned=EVAL_UNKNOWN)


def training_sentences(cfg: PromptConfig, exclude: frozenset[str] = frozenset(),
                       mined: tuple[str, ...] = ()) -> tuple[list[str], np.ndarray]:
    """Sentences and labels (object index, or -1 for a distractor); none of `exclude` (held-out commands).
    `mined`: more distractor words (`mine_outliers`), trained on as DISTRACTORS are."""
    rng = np.random.default_rng(cfg.seed)
    templates = train_templates()
    texts, labels = [], []

    def add(fill: str, label: int, k: int, extra: tuple[str, ...] = ()) -> None:
        for t in _sample(templates + list(extra), k, rng):
            texts.append(t.format(x=fill))
            labels.append(label)

    for i, (names, descriptions) in enumerate(cfg.phrases()):
        share = -(-cfg.templates_per_object // len(names))       # the object's budget, split over its names
        for name in names:
            add(name, i, share)
        for d in descriptions:
            add(d, i, cfg.templates_per_description, DESCRIBED)
    registered = {n for names, _ in cfg.phrases() for n in names}
    for noun in (d for d in (*DISTRACTORS, *mined) if d not in registered):
        add(noun, -1, cfg.templates_per_distractor)
    if cfg.catalogue_per_name:             # no name sharing a word with a registered name or alias
        for noun in catalogue_names(sorted(registered), banned=EVAL_UNKNOWN):
            if noun not in DISTRACTORS:
                add(noun, -1, cfg.catalogue_per_name)
    for noun in _compounds(cfg):           # things named after an object that are not it
        add(noun, -1, cfg.compound_per_name)
    if cfg.words:                          # descriptive commands: unregistered things described too
        for d in DISTRACTOR_DESCRIPTIONS:
            add(d, -1, cfg.templates_per_distractor, DESCRIBED)
    keep = [k for k, t in enumerate(texts) if t not in exclude]
    return [texts[k] for k in keep], np.array(labels, np.int64)[keep]


def fit_head(x: torch.Tensor, y: torch.Tensor, cfg: PromptConfig, progress: bool = True) -> tuple[PromptHead, list]:
    """Cross-entropy on known objects + outlier_weight x cross-entropy to the uniform target on distractors."""
    from tqdm import tqdm

    torch.manual_seed(cfg.seed)
    head = PromptHead(x.shape[1], len(cfg.objects), cfg.hidden)
    opt = torch.optim.AdamW(head.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay)
    gen = torch.Generator().manual_seed(cfg.seed)
    history = []
    for _ in tqdm(range(cfg.epochs), desc="prompt head", disable=not progress, leave=False):
        perm, total = torch.randperm(len(x), generator=gen), 0.0
        for i in range(0, len(x), cfg.batch):
            b = perm[i:i + cfg.batch]
            logp = torch.log_softmax(head(x[b]), -1)                                    # (B, n)
            known = y[b] >= 0
            loss = -logp[known, y[b][known]].sum() - cfg.outlier_weight * logp[~known].mean(-1).sum()
            loss = loss / len(b)
            opt.zero_grad(set_to_none=True)
            loss.backward()
            opt.step()
            total += loss.item() * len(b)
        history.append(total / len(x))
    return head.eval(), history


def train_prompt_classifier(cfg: PromptConfig, progress: bool = True, encoder=None,
                            exclude: frozenset[str] = frozenset()) -> tuple[PromptClassifier, dict]:
    """Encode the training sentences once (the encoder stays frozen), then fit the head.

    `encoder`: an already loaded TextEncoder for cfg.encoder (saves reloading it); default: load it.
    `exclude`: sentences never trained on (the held-out commands it will be evaluated on).
    """
    from lfd.models.text_encoders import load_text_encoder

    enc = encoder or load_text_encoder(cfg.encoder, cfg.encoder_weights)
    mined = mine_outliers(enc, [n for names, _ in cfg.phrases() for n in names],
                          [d for _, ds in cfg.phrases() for d in ds], list(EVAL_UNKNOWN), cfg.mined_outliers)
    texts, labels = training_sentences(cfg, exclude, mined)
    x = enc.encode(texts)                                                              # (N, d)
    head, history = fit_head(x, torch.from_numpy(labels), cfg, progress)
    stats = {"sentences": len(texts), "known": int((labels >= 0).sum()), "distractor": int((labels < 0).sum()),
             "held_out_removed": len(training_sentences(cfg, mined=mined)[0]) - len(texts) if exclude else 0,
             "templates": len(train_templates()), "final_loss": history[-1], "mined_outliers": list(mined),
             "compounds": len(_compounds(cfg))}
    return PromptClassifier(enc, head, cfg), stats


def evaluate_prompts(clf: PromptClassifier, thresholds: tuple[float, ...] = (0.3, 0.4, 0.5, 0.6, 0.7),
                     unknown_objects: tuple[str, ...] = EVAL_UNKNOWN) -> dict:
    """Held-out paraphrases of the registered objects and of EVAL_UNKNOWN objects.

    accuracy: a known-object paraphrase is accepted and mapped to its object; rejection: an unknown
    object's prompt falls under the threshold.  Reported at cfg.threshold and a sweep.
    """
    registered = {phrase(o) for o in clf.objects}
    known = [(t.format(x=phrase(o)), i) for i, o in enumerate(clf.objects) for t in EVAL_TEMPLATES]
    unknown = [t.format(x=u) for u in unknown_objects if u not in registered for t in EVAL_TEMPLATES]
    pk = clf.probabilities([k[0] for k in known])
    pu = clf.probabilities(unknown)
    truth = torch.tensor([k[1] for k in known])
    ck, ik = pk.max(-1)
    cu = pu.max(-1).values

    def at(thr: float) -> dict:
        return {"threshold": thr, "accuracy": float(((ik == truth) & (ck >= thr)).float().mean()),
                "top1_accuracy": float((ik == truth).float().mean()),
                "unknown_rejected": float((cu < thr).float().mean())}

    wrong = [known[j][0] + " -> " + clf.objects[int(ik[j])] for j in torch.nonzero((ik != truth) | (ck < clf.cfg.threshold)).flatten().tolist()]
    leaked = [unknown[j] + f" -> {clf.objects[int(pu[j].argmax())]}" for j in torch.nonzero(cu >= clf.cfg.threshold).flatten().tolist()]
    return {**at(clf.cfg.threshold), "sweep": [at(t) for t in thresholds], "n_known": len(known),
            "n_unknown": len(unknown), "eval_templates": len(EVAL_TEMPLATES), "unknown_objects": len(unknown_objects),
            "errors_known": wrong[:30], "accepted_unknown": leaked[:30]}
