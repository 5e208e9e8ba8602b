"""Tokenizer: byte-level BPE built with `tokenizers` (digits split one by one, so numbers are
copied and compared digit-wise), plus the structural tokens of the answer grammar. Any other
Hugging Face tokenizer gets the same structural tokens added, so the decoder works on both."""
from __future__ import annotations

import re
from dataclasses import dataclass

BOS, EOS, PAD = "<s>", "</s>", "<pad>"
THINK, END_THINK, ANSWER, END_ANSWER, STL = "<think>", "</think>", "<answer>", "</answer>", "<stl>"
# Answer grammar tokens: they never occur in operator text, so atoms can only come from copying.
OPS = {"@F[": "F[", "@G[": "G[", "@U[": "U[", "@:": ":", "@]": "]", "@(": "(", "@)": ")",
       "@&": "&", "@|": "|", "@~": "~", "@-": "-", "@>=": " >= ", "@<=": " <= "}
VARS = {f"@{v}": v for v in ("x", "y", "z", "vx", "vy", "vz")}
STRUCTURAL = [THINK, END_THINK, ANSWER, END_ANSWER, STL] + list(OPS) + list(VARS)
DIGITS = "0123456789"
_COPYABLE = re.compile(r"^[\w\-'./#]+$")


def build_tokenizer(corpus: list[str], vocab_size: int = 1400):
    """Train the byte-level BPE on ``corpus`` and wrap it as a transformers fast tokenizer."""
    from tokenizers import Tokenizer, decoders, models, pre_tokenizers, trainers
    from transformers import PreTrainedTokenizerFast

    tok = Tokenizer(models.BPE())
    tok.pre_tokenizer = pre_tokenizers.Sequence([
        pre_tokenizers.ByteLevel(add_prefix_space=True, use_regex=True),
        pre_tokenizers.Digits(individual_digits=True)])
    tok.decoder = decoders.ByteLevel()
    trainer = trainers.BpeTrainer(vocab_size=vocab_size, min_frequency=2,
                                  special_tokens=[PAD, BOS, EOS] + STRUCTURAL,
                                  initial_alphabet=pre_tokenizers.ByteLevel.alphabet())
    tok.train_from_iterator(corpus, trainer)
    return PreTrainedTokenizerFast(tokenizer_object=tok, bos_token=BOS, eos_token=EOS, pad_token=PAD,
                                   additional_special_tokens=STRUCTURAL)


# The words a trace is made of besides the sentence's own (names, numbers): what the decoder lets
# the model write in its reasoning, so that a trace cannot name a region the sentence never did.
TRACE_WORDS = ("hold for : start by from to reach avoid keep stay in before either or not and = - + ; ( ) "
               "z vx vy vz >= <= 0 1 2 3 4 5 6 7 8 9").split()


@dataclass
class Vocab:
    """Ids the decoder needs, for whichever tokenizer the model came with."""
    tok: object

    def __post_init__(self):
        t = self.tok
        missing = [s for s in STRUCTURAL if t.convert_tokens_to_ids(s) in (None, t.unk_token_id)]
        if missing:
            t.add_tokens(missing, special_tokens=True)
        self.id = {s: t.convert_tokens_to_ids(s) for s in STRUCTURAL}
        self.digit = {}
        for d in DIGITS:
            ids = t.encode(d, add_special_tokens=False)
            self.digit[d] = ids[-1]
        self.text_of = {i: s for s, i in self.id.items()}
        self.bos = t.bos_token_id
        self.eos = t.eos_token_id if t.eos_token_id is not None else self.id[END_ANSWER]
        self.structural_ids = set(self.id.values())
        self.trace_ids = {i for w in TRACE_WORDS for text in (" " + w, w)
                          for i in self.tok.encode(text, add_special_tokens=False)}
        self._piece: dict[int, str] = {}

    def __len__(self) -> int:
        return len(self.tok)

    def piece(self, i: int) -> str:
        """Surface text of one token ('Ġred' -> ' red')."""
        s = self._piece.get(i)
        if s is None:
            s = self.text_of.get(i) or self.tok.decode([i])
            self._piece[i] = s
        return s

    def encode(self, text: str) -> tuple[list[int], list[tuple[int, int]]]:
        enc = self.tok(text, add_special_tokens=False, return_offsets_mapping=True)
        return enc["input_ids"], [tuple(o) for o in enc["offset_mapping"]]

    def prompt(self, text: str) -> tuple[list[int], list[int], list[tuple[int, int]]]:
        """(prompt ids, sentence ids, sentence offsets); the sentence starts at index len(prefix)."""
        ids, offs = self.encode(text)
        prefix = [self.bos] if self.bos is not None else []
        return prefix + ids + [self.id[STL]], ids, offs

    def copyable(self, i: int) -> bool:
        """May be part of a copied atom: name characters, or the lone space before digits ('area 2')."""
        p = self.piece(i)
        return i not in self.structural_ids and (p == " " or bool(_COPYABLE.match(p.strip())))

    def word_start(self, i: int) -> bool:
        p = self.piece(i)
        return p.startswith(" ") and len(p) > 1 and (p[1].isalnum() or p[1] == "_")

    def render(self, ids: list[int]) -> str:
        """Token ids as text in the dataset notation (structural tokens mapped to their symbols)."""
        out, run = [], []
        for i in ids:
            if i in self.text_of:
                if run:
                    out.append(self.tok.decode(run))
                    run = []
                s = self.text_of[i]
                out.append(OPS.get(s) or VARS.get(s) or s)
            else:
                run.append(i)
        if run:
            out.append(self.tok.decode(run))
        return "".join(out)
