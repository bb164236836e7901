"""Fuzzing the parser and the evaluator: any input must end in a value or a
:class:`~kinegraph.plasm.lang.errors.PlasmError`, never another exception, a crash
or a hang (small sandbox limits bound every run).

``make fuzz`` runs :func:`main` under atheris (coverage-guided, 1,000,000 inputs,
seeded with the examples and toolboxes); the test suite runs :func:`mutations`
through :func:`one_input` for a few thousand inputs.
"""

from __future__ import annotations

import contextlib
import random
import sys
from pathlib import Path

from kinegraph.plasm.lang import LIB, Limits, PlasmError
from kinegraph.plasm.lang import Session as _Session

LIMITS = Limits(max_steps=20_000, timeout=2.0, max_depth=60, max_items=5_000, max_cells=20_000,
                max_source=20_000, max_dim=4)
# pieces that mutations splice in: the language's tokens and some library names
TOKENS = ["DEF ", " = ", ";", ":", "~", "<", ">", "[", "]", "(", ")", ",", "..", "#", "##", "**",
          "+", "-", "*", "/", "&", "^", "==", "<=", "::IsReal", "::IsSeq", " WHERE x = 1 END",
          "%c%", "'s'", "0", "1", "-18", "2.5", "1e9", "PI", "ID", "K", "AA", "CUBOID:<1,1,1>",
          "T:1:2", "R:<1,2>:0.5", "STRUCT", "CIRCLE:1:8", "QUOTE:<1,1>", " TOP ", "IF", "TREE",
          "Q:1", "MAP", "S1", "LEN", "CAT", "TRANS", "DISTL", "INSR", "AND", "OR", "x"]


def seeds() -> list[str]:
    """The examples and toolboxes: the corpus mutations start from."""
    root = Path(__file__).resolve().parents[3] / "examples"
    texts = [p.read_text(encoding="utf-8") for p in sorted(LIB.glob("*.psm"))]
    texts += [p.read_text(encoding="utf-8") for p in sorted(root.glob("*.psm"))] if root.is_dir() else []
    texts += ["DEF f (a, b::IsReal; c::IsSeq) = a + b; f:<1, 2, <3>>", "<0, 3, 13>",
              "(AA:LIST ~ AA:/ ~ DISTR):<0..4, 4>", "CUBOID:<1,2,3> TOP CUBOID:<1,1,1>"]
    return texts


def one_input(data: bytes | str) -> None:
    """Parse and evaluate ``data``; raises only when something other than a PlasmError
    escapes (that is the bug a fuzzer reports)."""
    source = data.decode("utf-8", "replace") if isinstance(data, bytes) else data
    session = _Session(LIMITS)
    with contextlib.suppress(PlasmError):
        session.run_unguarded(source, "<fuzz>")


def mutate(text: str, rng: random.Random) -> str:
    """One random edit: delete, duplicate, swap or insert a token or a slice."""
    if not text:
        return rng.choice(TOKENS)
    k = rng.randrange(len(text))
    j = min(len(text), k + rng.randint(1, 12))
    choice = rng.randrange(5)
    if choice == 0:
        return text[:k] + text[j:]
    if choice == 1:
        return text[:k] + text[k:j] * rng.randint(2, 4) + text[k:]
    if choice == 2:
        return text[:k] + rng.choice(TOKENS) + text[j:]
    if choice == 3:
        return text[:k] + rng.choice(TOKENS) + text[k:]
    m = rng.randrange(len(text))
    return text[:k] + text[m:m + (j - k)] + text[j:]


def mutations(count: int, seed: int = 0):
    """``count`` mutated programs (1-3 edits of a seed, some of them cut short)."""
    rng = random.Random(seed)
    corpus = seeds()
    for _ in range(count):
        text = rng.choice(corpus)
        if len(text) > 600:
            start = rng.randrange(len(text) - 300)
            text = text[start:start + rng.randint(50, 600)]
        for _ in range(rng.randint(1, 3)):
            text = mutate(text, rng)
        yield text


def main(argv=None) -> None:
    """The atheris entry point: ``python -m kinegraph.plasm.lang.fuzzing -runs=1000000``."""
    import atheris  # the `fuzz` extra, needed only here, not at start-up

    argv = list(sys.argv if argv is None else argv)
    corpus = Path("build/plasm-fuzz-corpus")
    corpus.mkdir(parents=True, exist_ok=True)
    for k, text in enumerate(seeds()):
        (corpus / f"seed{k}.psm").write_text(text, encoding="utf-8")
    atheris.instrument_all()  # coverage of the parser, evaluator and library guides it
    atheris.Setup(argv + [str(corpus)], one_input)
    atheris.Fuzz()


if __name__ == "__main__":
    main()
