import pytest

from onedemo.names import code_identifier, original_name, pddl_name

AWKWARD = [
    "yellow",
    "gripper",
    "red cube",
    'say "hi"',
    "it's",
    "Grün",
    "立方体",
    "and",
    "not",
    "object",
    "2nd",
    "_x",
    "o-x",
    "o",
    "o-2d-x",
    "x)(y",
    "; drop",
    "a\nb",
    "Yellow",
]


@pytest.mark.parametrize("name", AWKWARD)
def test_pddl_names_are_legal_and_reversible(name: str) -> None:
    encoded = pddl_name(name, reserved=frozenset({"gripper", "cube"}))
    assert encoded[0].isalpha() and encoded[0].isascii()
    assert all(c.isascii() and (c.isalnum() or c in "-_") for c in encoded)
    assert encoded == encoded.lower()
    assert original_name(encoded) == name


def test_pddl_names_are_injective() -> None:
    encoded = [pddl_name(n, reserved=frozenset({"gripper"})) for n in AWKWARD]
    assert len(set(encoded)) == len(AWKWARD)


def test_an_object_named_like_its_class_is_renamed() -> None:
    assert pddl_name("gripper", reserved=frozenset({"gripper"})) == "o-gripper"
    assert original_name("o-gripper") == "gripper"


def test_code_identifiers_are_python_identifiers_and_not_keywords() -> None:
    for text in ["def", "import os", "2x", "Grün", "", "class"]:
        ident = code_identifier(text)
        assert ident.isidentifier()
        assert ident not in {"def", "class", "import"}
