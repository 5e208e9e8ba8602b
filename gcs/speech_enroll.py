"""Speaker enrollment: the operator reads prompts, an MLLR transform of the acoustic model's means is
estimated from them, and every recognizer of this user uses it from then on.

    prompts(world) -> [Prompt]                         (sentences of the translator's generator, never a benchmark's)
    enroll(recordings, prompts, world) -> Path         (the transform, written into the user's cache)
    speech.enrolled() -> Path | None                   (the enrolled transform; speech.recognizer() uses it)

The estimation is SphinxTrain's (`bw` counts, `mllr_solve`), with `sphinx_fe` for the features and
`pocketsphinx_mdef_convert` for the text model definition: Debian packages `sphinxtrain`,
`sphinxbase-utils` and `pocketsphinx` (`make system-deps`). `bw` needs the model's mixture
weights, which the pocketsphinx wheel ships only quantized (`sendump`): they are read back here.
"""
from __future__ import annotations

import random
import re
import shutil
import struct
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from skyspec.missions.errors import InputError
from skyspec.missions.world import World

from . import speech

PROMPTS = 20
TOOLS = {"sphinx_fe": "sphinxbase-utils", "pocketsphinx_mdef_convert": "pocketsphinx", "bw": "sphinxtrain",
         "mllr_solve": "sphinxtrain"}
_SPHINXTRAIN = Path("/usr/lib/sphinxtrain")      # where Debian puts bw and mllr_solve
_SEED = 2017                                      # the prompts are the same for every operator


@dataclass(frozen=True)
class Prompt:
    """One sentence to read: as the operator sees it, and as the recognizer's words."""
    text: str
    words: tuple[str, ...]


def prompts(world: World, n: int = PROMPTS) -> list[Prompt]:
    """``n`` sentences of the translator's generator over ``world``'s regions, each said only with words the
    recognizer knows."""
    from skyspec.translator import generator
    forms = {f.token: f for f in speech.region_forms(world)}
    regions = sorted({f.region for f in forms.values()})
    known = set(speech._cmudict()) | set(forms)
    rng = random.Random(_SEED)
    out: list[Prompt] = []
    while len(out) < n:
        tokens = speech.spoken(generator.extended(rng, regions).sentence, world)
        if tokens and len(tokens) <= 30 and all(t in known for t in tokens):
            out.append(Prompt(" ".join(w for t in tokens for w in (forms[t].words if t in forms else [t])),
                              tuple(tokens)))
    return out


def _tool(name: str) -> str:
    path = shutil.which(name) or (str(_SPHINXTRAIN / name) if (_SPHINXTRAIN / name).exists() else None)
    if not path:
        raise InputError(f"speaker enrollment needs {name} (Debian package {TOOLS[name]}; `make system-deps`)",
                         where=name, expected="the SphinxTrain tools installed")
    return path


def read_sendump(path: Path) -> np.ndarray:
    """pocketsphinx's quantized mixture weights -> weights[senone, stream, Gaussian]. Each byte is the weight's
    negative log in base 1.0001, shifted right by ``mixw_shift`` bits (10 unless the header says)."""
    with open(path, "rb") as f:
        def string() -> str | None:
            n = struct.unpack("<I", f.read(4))[0]
            return f.read(n).rstrip(b"\0").decode("ascii") if n else None
        string()                                   # the format's description
        header = {}
        while (line := string()) is not None:
            key, _, value = line.partition(" ")
            header[key] = value
        if int(header.get("cluster_count", 0)) != 0:
            raise InputError(f"{path}: clustered mixture weights are not read here", where=str(path),
                             expected="an unclustered sendump (pocketsphinx's en-us model)")
        streams = int(header["feature_count"])
        gaussians, senones = struct.unpack("<II", f.read(8))
        raw = np.frombuffer(f.read(streams * gaussians * senones), dtype=np.uint8)
    shift = int(header.get("mixw_shift", 10))
    weights = np.power(1.0001, -(raw.reshape(streams, gaussians, senones).astype(np.float64) * (1 << shift)))
    return weights.transpose(2, 0, 1)


def write_mixture_weights(path: Path, weights: np.ndarray) -> None:
    """A SphinxTrain (Sphinx-III) mixture_weights file: header, byte-order mark, dimensions, float32 data (no
    checksum attribute: SphinxTrain then expects none)."""
    head = b"s3\nversion 1.0\n"
    head += b" " * (-(len(head) + len(b"endhdr\n")) % 4) + b"endhdr\n"
    d1, d2, d3 = weights.shape
    with open(path, "wb") as f:
        f.write(head + struct.pack("=i", 0x11223344) + struct.pack("=IIII", d1, d2, d3, d1 * d2 * d3))
        f.write(np.ascontiguousarray(weights, dtype="<f4").tobytes())


def _model(folder: Path) -> Path:
    """The wheel's en-us model with what `bw` reads besides: a text mdef and mixture_weights."""
    from pocketsphinx import get_model_path
    model = folder / "en-us"
    if not (model / "done").exists():
        shutil.copytree(get_model_path("en-us/en-us"), model, dirs_exist_ok=True)
        write_mixture_weights(model / "mixture_weights", read_sendump(model / "sendump"))
        _run([_tool("pocketsphinx_mdef_convert"), "-text", str(model / "mdef"), str(model / "mdef.txt")])
        (model / "done").touch()
    return model


def _run(argv: list[str]) -> str:
    """Run a SphinxTrain tool; its log (stderr and stdout)."""
    try:        # bw waits and retries for a feature file it cannot read: bounded here
        done = subprocess.run(argv, capture_output=True, text=True, check=False, timeout=600)
    except subprocess.TimeoutExpired:
        raise InputError(f"{Path(argv[0]).name} did not finish in 600 s", where=Path(argv[0]).name,
                         expected="recordings of the prompts, read aloud") from None
    if done.returncode != 0:
        tail = (done.stderr or done.stdout).strip().splitlines()[-3:]
        raise InputError(f"{Path(argv[0]).name} failed: {' / '.join(tail)}", where=Path(argv[0]).name,
                         expected="recordings of the prompts, read aloud")
    return done.stderr + done.stdout


def unaligned(bw_log: str) -> list[str]:
    """The utterances bw counted nothing from: a word it could not say, or a recording its prompt does not
    align with. bw skips them with a warning and exits 0, so the transform would silently come from fewer."""
    out = []
    for line in bw_log.splitlines():
        fields = line.split()
        if fields[:1] != ["utt>"] or "utt" not in fields[3:]:
            continue
        # "utt> 1 p01 1114 0 504 26 10 9 2.8e-102 -1.7e+02 -1.9e+05 utt ...": a counted one has its likelihoods
        # before "utt"; "utt> 3 p03 950 0 348 utt ..." (no transcription) or "... 380 69 utt" (no alignment) not
        if not any(re.fullmatch(r"-?\d\.\d+e[+-]\d+", f) for f in fields[3:fields.index("utt", 3)]):
            out.append(fields[2])
    return out


def _dictionary(rec: speech.Recognizer, said: list[Prompt], path: Path) -> Path:
    """The recognizer's dictionary and a pronunciation of every other word the prompts say (the generator names
    places the world lacks: 'teal old pylon'): bw skips an utterance with a word it cannot look up."""
    lines = (rec.folder / "words.dict").read_text(encoding="utf-8").splitlines()
    known = {line.split()[0] for line in lines if line.strip()}
    extra = sorted({w for p in said for w in p.words if w not in known})
    lines += [f"{w} {speech.pronounce(w).phones[0] if w not in speech._LETTERS else speech._LETTERS[w]}" for w in extra]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def enroll(recordings: list[Path], said: list[Prompt], world: World, out: Path | None = None) -> Path:
    """Estimate the MLLR transform from the recordings of ``said`` (one each, in order) and write it to ``out``
    (the user's cache by default). A recording that is no audio or silent is refused, as everywhere; so is one
    that bw cannot align with its prompt."""
    if len(recordings) != len(said):
        raise InputError(f"{len(recordings)} recordings for {len(said)} prompts", where="recordings",
                         expected="one recording per prompt")
    import soundfile
    out = out or speech.enrolled_path()
    rec = speech.Recognizer(world)        # its dictionary has the world's region names as the prompts say them
    model = _model(speech._cache_dir() / "acoustic")
    with tempfile.TemporaryDirectory() as tmp:
        tmp_path = Path(tmp)
        names = [f"p{i:02d}" for i in range(len(said))]
        for name, path in zip(names, recordings):
            soundfile.write(tmp_path / f"{name}.wav", speech.load_audio(path), speech.SAMPLE_RATE, subtype="PCM_16")
        (tmp_path / "ctl").write_text("\n".join(names) + "\n")
        (tmp_path / "lsn").write_text("".join(f"<s> {' '.join(p.words)} </s> ({n})\n" for n, p in zip(names, said)))
        _run([_tool("sphinx_fe"), "-argfile", str(model / "feat.params"), "-samprate", str(speech.SAMPLE_RATE),
              "-c", str(tmp_path / "ctl"), "-di", tmp, "-do", tmp, "-ei", "wav", "-eo", "mfc", "-mswav", "yes",
              "-dither", "yes", "-seed", "1"])      # espeak's digital silence: without dither bw aligned 10 of 20
        (tmp_path / "acc").mkdir()
        dictionary = _dictionary(rec, said, tmp_path / "words.dict")
        log = _run([_tool("bw"), "-moddeffn", str(model / "mdef.txt"), "-ts2cbfn", ".ptm.",
                    "-mixwfn", str(model / "mixture_weights"), "-meanfn", str(model / "means"),
                    "-varfn", str(model / "variances"), "-tmatfn", str(model / "transition_matrices"),
                    "-feat", "1s_c_d_dd", "-svspec", "0-12/13-25/26-38", "-cmn", "batch", "-agc", "none",
                    "-dictfn", str(dictionary), "-fdictfn", str(model / "noisedict"),
                    "-ctlfn", str(tmp_path / "ctl"), "-lsnfn", str(tmp_path / "lsn"), "-cepdir", tmp,
                    "-cepext", "mfc", "-accumdir", str(tmp_path / "acc")])
        if missed := unaligned(log):
            raise InputError(f"bw could not align {len(missed)} recording(s) with their prompts",
                             where=", ".join(f"{n}.wav" for n in missed),
                             expected="each prompt read aloud as written (skyspec speech prompts), one per file")
        out.parent.mkdir(parents=True, exist_ok=True)
        _run([_tool("mllr_solve"), "-meanfn", str(model / "means"), "-varfn", str(model / "variances"),
              "-outmllrfn", str(out), "-accumdir", str(tmp_path / "acc")])
    return out
