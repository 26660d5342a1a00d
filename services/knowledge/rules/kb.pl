/*  artprof knowledge base: the rules the services ask, over semweb triples.

    One module, `kb`, made of the files included below. Python calls a single entry point,
    kb_api(+Name, +RequestJson, -ReplyJson), from one Prolog thread; every reply is JSON, errors
    included ({"error": {"code": ..., "message": ..., "hint": ...}}).

    Graphs: tbox (the OWL files), map (the scene's prior semantic map), perception (perceived
    instances and their perception instances), state (the robot's own state), tasks (task and
    action instances), user (facts told through the tell endpoint).
*/

:- module(kb, [
    kb_api/3,
    kb_load_ontology/2,
    instance_of/2,
    subclass_of/2,
    class_feature/3,
    get_operator/3,
    choose_operator/4,
    similarity/4,
    task_actions/2,
    precondition/2,
    effect/2,
    condition_holds/4,
    pre_action_sequences/2,
    iri_name/2
]).

:- use_module(library(semweb/rdf_db)).
:- use_module(library(semweb/rdfs)).
:- use_module(library(semweb/turtle)).
:- use_module(library(http/json)).
:- use_module(library(sandbox)).
:- use_module(library(time)).
:- use_module(library(lists)).
:- use_module(library(apply)).
:- use_module(library(pairs)).
:- use_module(library(aggregate)).
:- use_module(library(solution_sequences)).

:- rdf_register_prefix(ap, 'http://artprof.org/ontology#').

% IRIs written as ap:'Local' in these files are expanded at compile time in these arguments.
:- rdf_meta
    class_feature(r, r, o),
    class_some(r, r, r),
    most_specific_some(r, r, r),
    value_of(r, r, -),
    number_of(r, r, -),
    set_value(r, r, o, +),
    set_number(r, r, +, +),
    set_string(r, r, +, +),
    set_bool(r, r, +, +),
    assert_number(r, r, +),
    instance_of(r, r),
    subclass_of(r, r),
    robot_class(r),
    tell_object(+, r, o),
    is_class(r),
    get_operator(r, r, r).

:- include(names).
:- include(similarity).
:- include(operators).
:- include(tasks).
:- include(conditions).
:- include(reach).
:- include(perception).
:- include(places).
:- include(ask).
:- include(api).
