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

/** <module> artprof knowledge base: the rules the services ask, over semweb triples

Python calls a single entry point, kb_api(+Name, +RequestJson, -ReplyJson), from one Prolog
thread; every reply is JSON, errors included ({"error": {"code": ..., "message": ..., "hint":
...}}). This module loads the rules modules and exports the public API; it holds no clauses of
its own, and it is the module the ask endpoint's goals run in: they see what it imports here
(the API, a few read-only helpers, the triple store and the libraries) and nothing else.

The rules modules, each in its own file, lowest first (each uses only those above it):

  | names.pl       | kb_names      | names <-> IRIs, class reasoning, literals, setters, the robot |
  | similarity.pl  | kb_similarity | the operation similarity model (paper 4.3) |
  | operators.pl   | kb_operators  | get_operator/3 (4.2) and operator choice by similarity |
  | reach.pl       | kb_reach      | the arm's workspace (withinReach) |
  | places.pl      | kb_places     | places, rooms, doors, the search, what a frame covers |
  | routes.pl      | kb_routes     | how far a drive is, through the doors between rooms |
  | battery.pl     | kb_battery    | the battery: its charge, what actions cost, charging |
  | perception.pl  | kb_perception | detections -> instances, the robot's state, the map |
  | vanished.pl    | kb_vanished   | an object seen and lost: where, when, looked at since |
  | conditions.pl  | kb_conditions | preconditions, effects, regression, outcomes |
  | tasks.pl       | kb_tasks      | task instantiation (5.1, 5.2) |
  | goals.pl       | kb_goals      | goal conditions: whether they hold, the task for each |
  | ask.pl         | kb_ask        | the json_prolog endpoint and its goal check |
  | api.pl         | kb_api        | the endpoints, kb_api/3 |

Graphs: tbox (the OWL files), map (the scene's prior semantic map), perception (perceived
instances and their perception instances), state (the robot's own state), tasks (task and
action instances), user (facts told through the tell endpoint).
*/

% What goals of the ask endpoint may call besides the API: the triple store and the libraries.
:- include(libraries).
:- use_module(library(aggregate)).
:- use_module(library(solution_sequences)).

:- use_module(api, [kb_api/3, kb_load_ontology/2]).
:- use_module(names, [
    instance_of/2, subclass_of/2, class_feature/3, iri_name/2,
    % read-only helpers for ask goals (not exported)
    literal_value/2, value_of/3, number_of/3, name_iri/2, is_class/1, is_individual/1,
    most_specific_type/2, position_of/2, size_of/2, visible/1
]).
:- use_module(similarity, [similarity/4]).
:- use_module(operators, [get_operator/3, choose_operator/4]).
:- use_module(tasks, [task_actions/2]).
:- use_module(conditions, [precondition/2, effect/2, condition_holds/4, pre_action_sequences/2]).
