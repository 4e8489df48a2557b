"""The declared study options: checked with the field and its range named, defaults within
their own ranges, and the docs' table equal to the declarations."""

from __future__ import annotations

from pathlib import Path

import pytest

from railwear.errors import InputError
from railwear.study.options import (
    EVALUATOR_NAMES,
    OPTIMISATION_OPTIONS,
    SAMPLING_OPTIONS,
    SECTION_OPTIONS,
    SURROGATE_OPTIONS,
    VALIDATION_OPTIONS,
    VARIABLE_OPTIONS,
    Option,
    check_option,
    options_markdown,
    read_options,
)
from railwear.study.studyfile import SECTIONS

DOCS = Path(__file__).resolve().parents[2] / "docs" / "study.md"


@pytest.mark.parametrize("opt", SURROGATE_OPTIONS + OPTIMISATION_OPTIONS,
                         ids=lambda o: o.name)
def test_defaults_satisfy_their_own_declaration(opt):
    if opt.default is not None:
        assert check_option("s", opt, opt.default) == opt.default


def test_values_are_checked_with_the_field_named():
    n = Option("n_start", "int", 2, 1, 50)
    assert check_option("surrogate", n, 7.0) == 7
    with pytest.raises(InputError, match=r"surrogate\.n_start: expected an integer"):
        check_option("surrogate", n, 2.5)
    with pytest.raises(InputError, match=r"surrogate\.n_start.*\[1, 50\]"):
        check_option("surrogate", n, 51)
    with pytest.raises(InputError, match=r"s\.flag: expected true or false"):
        check_option("s", Option("flag", "bool", False), 1)
    with pytest.raises(InputError, match=r"s\.how"):
        check_option("s", Option("how", "choice", "a", choices=("a", "b")), "c")


def test_read_options_fills_defaults_and_overrides():
    got = read_options("optimisation", {"pop_size": 20}, OPTIMISATION_OPTIONS, {"seed": 7})
    assert got["pop_size"] == 20 and got["seed"] == 7 and got["n_gen"] == 20
    assert set(got) == {o.name for o in OPTIMISATION_OPTIONS}


def test_the_study_file_sections_are_the_declarations():
    assert SECTIONS["surrogate"] == tuple(o.name for o in SURROGATE_OPTIONS)
    assert set(SECTIONS["optimisation"]) == ({"line_variable", "variable"}
                                             | {o.name for o in OPTIMISATION_OPTIONS})


def test_the_docs_table_is_the_declarations():
    assert options_markdown() in DOCS.read_text()
    rows = options_markdown().splitlines()[2:]
    assert len(rows) == sum(len(v) for v in SECTION_OPTIONS.values())


@pytest.mark.parametrize("section", sorted(SECTION_OPTIONS))
def test_every_declared_default_satisfies_its_declaration(section):
    for opt in SECTION_OPTIONS[section]:
        if opt.default is not None:
            assert check_option(section, opt, opt.default) == opt.default
        else:
            assert opt.default_text, f"{section}.{opt.name}: say what its absence means"


def test_the_evaluator_choices_are_the_evaluators():
    from railwear.study.evaluators import EVALUATORS

    assert EVALUATOR_NAMES == tuple(EVALUATORS)


def test_kinds_refuse_the_wrong_type_with_the_field_named():
    for kind, bad in (("str", 5), ("list", "a"), ("table", [1])):
        with pytest.raises(InputError, match=r"s\.x: expected an? "):
            check_option("s", Option("x", kind, None), bad)
    with pytest.raises(InputError, match=r"variables\.gauge_m\.levels.*\[2, 10000\]"):
        read_options("variables", {"levels": 1}, VARIABLE_OPTIONS, where="variables.gauge_m")
    with pytest.raises(InputError, match=r"sampling\.nn: unknown key; valid keys of "
                                         r"\[sampling\] are plan, n, seed, points"):
        read_options("sampling", {"nn": 3}, SAMPLING_OPTIONS, strict=True)


def test_a_mutable_default_is_never_shared():
    a = read_options("validation", {}, VALIDATION_OPTIONS)
    a["reference"]["x"] = 1.0
    assert read_options("validation", {}, VALIDATION_OPTIONS)["reference"] == {}


def test_study_file_refuses_wrong_types_from_the_declarations():
    from railwear.study.studyfile import loads_study

    from .test_studyfile import MINIMAL

    with pytest.raises(InputError, match=r"study\.name: expected a string, got 5"):
        loads_study(MINIMAL.replace('name = "t"', "name = 5"))
    with pytest.raises(InputError, match=r"variables\.gauge_m\.label: expected a string"):
        loads_study(MINIMAL.replace("[variables.gauge_m]", "[variables.gauge_m]\nlabel = 1"))
    with pytest.raises(InputError, match=r"constraints\[0\]\.label: expected a string"):
        loads_study(MINIMAL + '[[constraints]]\nresponse = "wear_number_N"\nmax = 100.0\n'
                    "label = 2\n")
