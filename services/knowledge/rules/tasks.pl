:- module(kb_tasks, [
    instantiate_task/5,
    achieving_task_class/4,
    new_sub_action/3,
    task_actions/2,
    action_json/2,
    choose_action_operator/2
]).

/** <module> Task knowledge (paper 5.1, 5.2): task classes into task and action instances

A task class names its sub-action classes (subAction some C) and constrains its roles
(objectActedOn some Apple, toLocation some Plate). Instantiation creates TakeAnAppleToPlate_001
with PickingUpAnObject_001 and PuttingDownAnObject_001, each given the task's value for every
role its own class restricts. Sub-actions are ordered by causal links: an action whose effect is
another's precondition comes first. Also the JSON of an action instance and the operator it is
carried out by.
*/

:- include(libraries).
:- use_module(names, [
    action_role/1, class_feature/3, class_some/3, fresh_individual/3, instance_of/2, iri_name/2,
    is_class/1, kb_error/3, kb_error/4, most_specific_some/3, most_specific_type/2,
    role_property/2, value_of/3
]).
:- use_module(operators, [operator_json/2]).
:- use_module(capability, [check_task_capable/2, robot_operator/5]).
:- use_module(conditions, [resolve_role_entity/2]).

%!  instantiate_task(+TaskClass, +Object, +Place, -Task, -Actions) is det.
%   Object and Place are IRIs or `none` (then the task class's own restriction is used).
instantiate_task(TaskClass, Object0, Place0, Task, Actions) :-
    (   rdfs_subclass_of(TaskClass, ap:'Action') -> true
    ;   findall(N, (task_class(T), iri_name(T, N)), Ns), atomic_list_concat(Ns, ', ', Known),
        iri_name(TaskClass, TN),
        kb_error(unknown_name, "~w is not a task", [TN], "known tasks: ~w"-[Known])
    ),
    findall(A, class_some(TaskClass, ap:subAction, A), As0),
    (   As0 == [] -> iri_name(TaskClass, TN2),
        kb_error(bad_request, "~w has no sub-actions (subAction some ...)", [TN2])
    ;   true
    ),
    sort(As0, As1),
    order_actions(As1, Ordered),
    role_value(TaskClass, objectActedOn, Object0, Object),
    role_value(TaskClass, toLocation, Place0, Place),
    check_role_fits(TaskClass, objectActedOn, Object),
    check_role_fits(TaskClass, toLocation, Place),
    check_task_capable(Ordered, Object),
    iri_name(TaskClass, TaskBase),
    fresh_individual(TaskBase, 3, Task),
    rdf_assert(Task, rdf:type, TaskClass, tasks),
    rdf_assert(Task, rdf:type, owl:'NamedIndividual', tasks),
    assert_role(Task, objectActedOn, Object),
    assert_role(Task, toLocation, Place),
    maplist(instantiate_action(Task, Object, Place), Ordered, Actions).

task_class(T) :-
    rdf(T, rdf:type, owl:'Class'), \+ rdf_is_bnode(T),
    once(class_some(T, ap:subAction, _)).

%!  achieving_task_class(+Pred, +Object, +Place, -TaskClass) is semidet.
%   A task class whose last sub-action (in causal order) has an effect of predicate Pred and
%   whose roles admit Object and Place (IRIs or none): what brings "Object at Place" about. The
%   one with the fewest sub-actions when several do, the first by name among those.
achieving_task_class(Pred, Object, Place, TaskClass) :-
    findall(N-T,
            ( task_class(T),
              findall(A, class_some(T, ap:subAction, A), As0), sort(As0, As1),
              order_actions(As1, Ordered), last(Ordered, Last),
              class_feature(Last, ap:hasEffect, C),
              value_of(C, ap:conditionPredicate, P0), atom_string(Pred, P0),
              role_admits(T, objectActedOn, Object), role_admits(T, toLocation, Place),
              length(Ordered, N) ),
            Candidates),
    sort(Candidates, [_-TaskClass|_]).

role_admits(_, _, none) :- !.
role_admits(TaskClass, Role, Value) :-
    role_property(Role, P),
    (   most_specific_some(TaskClass, P, Filler)
    ->  ( is_class(Value) -> rdfs_subclass_of(Value, Filler) ; instance_of(Value, Filler) )
    ;   true
    ).

role_value(_, _, Given, Given) :- Given \== none, !.
role_value(Class, Role, none, Value) :-
    role_property(Role, P),
    (   most_specific_some(Class, P, Filler),
        \+ rdf_equal(Filler, ap:'Object'), \+ rdf_equal(Filler, ap:'Place')
    ->  Value = Filler
    ;   Value = none
    ).

%   A given object or place must fit the task's restriction (an Orange is no Apple).
check_role_fits(_, _, none) :- !.
check_role_fits(TaskClass, Role, Value) :-
    role_property(Role, P),
    (   most_specific_some(TaskClass, P, Filler)
    ->  (   ( is_class(Value) -> rdfs_subclass_of(Value, Filler) ; instance_of(Value, Filler) )
        ->  true
        ;   iri_name(Value, VN), iri_name(Filler, FN), iri_name(TaskClass, TN),
            kb_error(bad_request, "~w of ~w must be a ~w, not ~w", [Role, TN, FN, VN])
        )
    ;   true
    ).

assert_role(_, _, none) :- !.
assert_role(S, Role, V) :- role_property(Role, P), rdf_assert(S, P, V, tasks).

%!  new_sub_action(+Task, +ActionClass, -Action) is det.
%   A fresh instance of ActionClass (PickingUpAnObject_002) as a sub-action of Task.
new_sub_action(Task, ActionClass, Action) :-
    iri_name(ActionClass, Base),
    fresh_individual(Base, 3, Action),
    rdf_assert(Action, rdf:type, ActionClass, tasks),
    rdf_assert(Action, rdf:type, owl:'NamedIndividual', tasks),
    rdf_assert(Task, ap:subAction, Action, tasks),
    rdf_assert(Action, ap:taskOf, Task, tasks).

instantiate_action(Task, Object, Place, ActionClass, Action) :-
    new_sub_action(Task, ActionClass, Action),
    (   class_some(ActionClass, ap:objectActedOn, _) -> assert_role(Action, objectActedOn, Object) ; true ),
    (   class_some(ActionClass, ap:toLocation, _) -> assert_role(Action, toLocation, Place) ; true ),
    (   required_role_missing(Action, ActionClass, Role)
    ->  iri_name(ActionClass, AN), iri_name(Task, TN),
        kb_error(bad_request, "~w of ~w needs a ~w; give it in the task request", [AN, TN, Role])
    ;   true
    ).

required_role_missing(Action, ActionClass, Role) :-
    action_role(Role), role_property(Role, P),
    class_some(ActionClass, P, _),
    \+ rdf(Action, P, _), !.

%   Causal order: A before B when an effect of A is a precondition of B.
order_actions(As, Ordered) :-
    findall(A-B, ( member(A, As), member(B, As), A \== B, feeds(A, B) ), Edges),
    topo_sort(As, Edges, Ordered).

feeds(A, B) :-
    class_feature(A, ap:hasEffect, C),
    class_feature(B, ap:hasPrecondition, C), !.

topo_sort([], _, []) :- !.
topo_sort(Nodes, Edges, [N|Rest]) :-
    (   member(N, Nodes), \+ ( member(M-N, Edges), memberchk(M, Nodes) ) -> true
    ;   Nodes = [N|_]   % a cycle: keep the given order
    ),
    selectchk(N, Nodes, Others),
    topo_sort(Others, Edges, Rest).

%!  task_actions(+Task, -Actions) is det.
%   The sub-action instances of a task instance.
task_actions(Task, Actions) :-
    findall(A, rdf(Task, ap:subAction, A), Actions).

%!  action_json(+Action, -Json:dict) is det.
%   An action instance as the endpoints answer it: id, class, its roles' values, and the
%   operator (and executor service) it is carried out by, or null.
action_json(A, Json) :-
    most_specific_type(A, C),
    iri_name(A, Id), iri_name(C, CN),
    role_json(A, objectActedOn, O),
    role_json(A, toLocation, T),
    role_json(A, fromLocation, F),
    (   choose_action_operator(A, Op), operator_json(Op, OJ)
    ->  Operator = OJ.operator, Service = OJ.service_name
    ;   Operator = null, Service = null
    ),
    Json = _{id: Id, class: CN, object_acted_on: O, to_location: T, from_location: F,
             operator: Operator, service_name: Service}.

role_json(A, Role, Name) :-
    role_property(Role, P),
    (   rdf(A, P, V) -> iri_name(V, Name) ; Name = null ).

%!  choose_action_operator(+Action, -Operator) is semidet.
%   The operator for an action instance: by its class and the object it acts on (a class
%   resolves to its best instance first, resolve_role_entity/2).
choose_action_operator(A, Op) :-
    most_specific_type(A, AC),
    (   rdf(A, ap:objectActedOn, O) -> true
    ;   rdf(A, ap:toLocation, O) -> true
    ;   rdf_equal(O, ap:'Object')
    ),
    (   resolve_role_entity(O, E) -> true ; E = O ),
    robot_operator(AC, E, op(Op, _, _, _), _, _).
