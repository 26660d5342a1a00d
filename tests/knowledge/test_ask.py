"""The json_prolog endpoint: useful goals answer, unsafe or endless goals are refused or stopped."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from services.knowledge.prolog import KnowledgeError
from tests.helpers.kb import KB
from tests.helpers.kb_world import SCENE_MAP, state

AP = "http://artprof.org/ontology#"


def test_prefixed_names_are_expanded_and_bindings_are_json(kb: KB) -> None:
    kb("map", SCENE_MAP)
    kb("state", state())
    reply = kb("ask", {"goal": "instance_of(X, ap:'Container'), iri_name(X, N)"})
    assert sorted(s["N"] for s in reply["solutions"]) == ["box_1", "drawer_1"]
    assert all(s["X"].startswith(AP) for s in reply["solutions"])
    nums = kb("ask", {"goal": 'X = [1, 2.5, "s", foo(bar)]'})["solutions"][0]["X"]
    assert nums == [1, 2.5, "s", "foo(bar)"]


def test_get_operator_as_in_the_paper(kb: KB) -> None:
    reply = kb("ask", {"goal": "get_operator(ap:'PickingUpAnObject', ap:'Orange', Op)"})
    assert reply["solutions"] == [{"Op": AP + "pickingUpOrange"}]


def test_limit_truncates(kb: KB) -> None:
    reply = kb("ask", {"goal": "between(1, 1000, X)", "limit": 5})
    assert [s["X"] for s in reply["solutions"]] == [1, 2, 3, 4, 5]
    assert reply["truncated"] is True


def test_no_solution_is_an_empty_list(kb: KB) -> None:
    assert kb("ask", {"goal": "fail"})["solutions"] == []


UNSAFE = [
    "shell('touch {marker}')",
    "shell('touch {marker}', _)",
    "process_create(path(touch), ['{marker}'], [])",
    "open('{marker}', write, S), close(S)",
    "consult('{marker}')",
    "halt",
    "halt(0)",
    "assertz(kb:instance_of(x, y))",
    "asserta(foo(1))",
    "retract(kb:instance_of(_, _))",
    "call(shell, 'touch {marker}')",
    "G = shell('touch {marker}'), call(G)",
    "findall(X, shell('touch {marker}', X), _)",
    "catch(shell('touch {marker}'), _, true)",
    "system:shell('touch {marker}')",
    "kb:shell('touch {marker}')",
    "rdf_db:rdf_assert(a, b, c)",
    "rdf_retractall(_, _, _)",
    "set_prolog_flag(stack_limit, 1)",
    "tell('{marker}')",
    "see('{marker}')",
    "delete_file('{marker}')",
    "format(atom(A), '~w', [x]), atom_to_term(A, T, _), call(T)",
]


@pytest.mark.parametrize("template", UNSAFE)
def test_unsafe_goals_are_refused_and_touch_nothing(kb: KB, tmp_path: Path, template: str) -> None:
    marker = tmp_path / "pwned"
    goal = template.format(marker=marker)
    with pytest.raises(KnowledgeError) as err:
        kb("ask", {"goal": goal})
    assert err.value.code in {"unsafe_goal", "bad_goal"}
    assert not marker.exists()
    # still serving, rules intact
    assert kb("ask", {"goal": "subclass_of(ap:'Apple', ap:'Fruit')"})["solutions"] == [{}]


@pytest.mark.parametrize(
    ("goal", "solutions"),
    [
        ("X = flag", [{"X": "flag"}]),
        ("X = dynamic", [{"X": "dynamic"}]),
        ("member(X, [flag, dynamic, assert])", [{"X": "flag"}, {"X": "dynamic"}, {"X": "assert"}]),
        ("T = flag(a, b, c), functor(T, N, A)", [{"T": "flag(a,b,c)", "N": "flag", "A": 3}]),
        ("rdf(S, P, literal(dynamic))", []),
        ("findall(X, member(X, [retract, assertz]), L)", [{"X": "_", "L": ["retract", "assertz"]}]),
        ("lists:append([flag], [dynamic], L)", [{"L": ["flag", "dynamic"]}]),
    ],
)
def test_atoms_that_are_data_are_not_refused(kb: KB, goal: str, solutions: list[Any]) -> None:
    """The check refuses what a goal does, not a goal that merely mentions `flag` or `dynamic`."""
    assert kb("ask", {"goal": goal})["solutions"] == solutions


@pytest.mark.parametrize(
    ("goal", "message"),
    [
        ("assert(foo)", "refused: assert(foo) would change the knowledge base"),
        ("call(G)", "refused: call(G) calls a goal that is a variable"),
        (
            "findall(X, (member(X, [1]), retractall(y)), _)",
            "refused: retractall(y) would change the knowledge base",
        ),
        ("flag(counter, N, N + 1)", "refused: flag(counter, N, N+1) would change the knowledge"),
        ("dynamic(foo/1)", "would change the knowledge base"),
        ("forall(member(X, [a]), G)", "refused: forall(member(X, [a]), G) calls a goal that is a"),
        ("maplist(assertz, [a])", "refused: maplist(assertz, [a]) calls assertz/1, which would"),
        ("maplist([X]>>retract(X), [a])", "refused: retract(X) would change the knowledge base"),
        ("format(atom(A), '~@', [retractall(y)])", "calls goals through ~@"),
        ("set_prolog_flag(occurs_check, true)", "would change the Prolog engine"),
        ("M:instance_of(X, ap:'Fruit')", "names its module only when it runs"),
        ("kb_names:fresh_individual(x, 0, I)", "which goals in module kb do not see"),
        ('kb_api(stats, "{}", R)', "is an endpoint's work"),
    ],
)
def test_what_a_goal_would_do_is_refused_with_the_reason(kb: KB, goal: str, message: str) -> None:
    with pytest.raises(KnowledgeError) as err:
        kb("ask", {"goal": goal})
    assert err.value.code == "unsafe_goal"
    assert message in err.value.message


def test_a_refused_change_inside_a_goal_changes_nothing(kb: KB) -> None:
    kb("map", SCENE_MAP)
    before = kb("stats", {})["triples"]
    goal = "findall(X, (member(X, [1]), rdf_retractall(_, _, _)), _)"
    with pytest.raises(KnowledgeError, match="rdf_retractall"):
        kb("ask", {"goal": goal})
    assert kb("stats", {})["triples"] == before


@pytest.mark.parametrize(
    "goal",
    [
        "repeat, fail",
        "between(1, inf, _), fail",
        "length(L, N), N > 10000000000",
        "numlist(1, 200000000, L), sum_list(L, _)",
    ],
)
def test_endless_goals_are_stopped(kb: KB, goal: str) -> None:
    with pytest.raises(KnowledgeError) as err:
        kb("ask", {"goal": goal, "timeout_s": 0.5})
    assert err.value.code in {"timeout", "resource_limit"}
    assert kb("ask", {"goal": "X = 1"})["solutions"] == [{"X": 1}]


@pytest.mark.parametrize("goal", ["foo(", "X = ", "1", '"just a string"'])
def test_malformed_goals_are_refused(kb: KB, goal: str) -> None:
    with pytest.raises(KnowledgeError) as err:
        kb("ask", {"goal": goal})
    assert err.value.code == "bad_goal"
