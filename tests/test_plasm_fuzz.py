"""A short fuzzing run of the PLaSM parser and evaluator (``make fuzz`` runs
1,000,000 inputs under atheris): every mutated example ends in a value or a
PlasmError, never another exception."""

from kinegraph.plasm.lang.fuzzing import mutations, one_input


def test_mutated_programs_raise_only_plasm_errors():
    failures = []
    for text in mutations(2500, seed=14):
        try:
            one_input(text)
        except Exception as exc:  # noqa: BLE001 - what the fuzzer looks for
            failures.append((text, repr(exc)))
    assert not failures, failures[:3]


def test_random_bytes():
    import random
    rng = random.Random(3)
    for _ in range(300):
        one_input(bytes(rng.randrange(256) for _ in range(rng.randint(0, 80))))
