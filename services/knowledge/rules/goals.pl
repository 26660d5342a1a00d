:- module(kb_goals, [
    goal_check/2,
    goal_task/4
]).

/** <module> Goals: conditions over the knowledge base's vocabulary, and the tasks that make them hold

A goal is a list of conditions, each a dict {relation, subject, place, every}:

  | `X on P` (`in` the same) | X (an individual, or some instance of a class) stands on P or in it |
  | `every C on P`           | every known instance of C is there, and nowhere is left to look for more |
  | `X closed`, `X open`     | the container or door X (every instance, for a class) is in that state |

What the knowledge base believes decides: an object stands on a place when an outcome put it
there (standsOn) or, seen, when it lies within the place's footprint (place_of/2); a part of P
(a drawer of a cabinet) is P. "Every instance that exists" is the known ones (visible or held)
and, until the search of every place where such things lie or are kept (search_places/2) is
done, the ones not found yet.

The task that makes a condition hold comes from action knowledge too: for `on`, the task class
whose last sub-action has an `at` effect (PuttingSomethingSomewhere) instantiated with the
object and the place (for a class, marked seeksOneElsewhere: only an instance not on the place
yet will do, and when none is known the task searches for one), preceded by opening what must
be open to carry the object there when opening needs a free hand (the closed destination, a
closed door that completes the route to it); for `open` and `closed`, a primitive action with an operator whose effect
is that state (achiever/4), under an AchievingAGoal task individual. A condition that names
something unknown, or a thing the robot cannot lift, is refused when the goal is checked.
*/

:- include(libraries).
:- use_module(names, [
    class_or_individual/3, class_some/3, distance_to_robot/2, fresh_individual/3, held/1,
    instance_of/2, iri_name/2, is_class/1, kb_error/3, kb_error/4, role_property/2, set_bool/4,
    value_of/3, visible/1
]).
:- use_module(places, [doors_to_open/2, place_of/2, routeopen_holds/2, search_places/2]).
:- use_module(conditions, [achiever/4, precondition/2, resolve_role_entity/2]).
:- use_module(tasks, [achieving_task_class/4, instantiate_task/5, new_sub_action/3]).
:- use_module(capability, [check_task_capable/2]).

%!  goal_check(+Conditions:list, -Statuses:list) is det.
%   Each condition's status: st(Text, Holds, Reason, Pending, LeftToSearch). Throws unknown_name or
%   bad_request for a condition that names something unknown or cannot be done by this robot.
goal_check(Conds, Statuses) :-
    maplist(goal_condition, Conds, Goals),
    mark_goal_places(Goals),
    maplist(goal_status, Goals, Statuses).

%   The places the goal wants things on, with what (goalPlaceFor, in the tasks graph): a set-down
%   that frees the hand keeps the held object off another object's goal place
%   (set_down_place/2). The goal checked last decides.
mark_goal_places(Goals) :-
    rdf_retractall(_, ap:goalPlaceFor, _, tasks),
    forall(( member(g(on, S, _, P, _, _), Goals), \+ is_class(P) ),
           rdf_assert(P, ap:goalPlaceFor, S, tasks)).

%   g(Relation, Subject, Kind, Place, Every, Text): names checked, relation normalised.
goal_condition(D, g(Rel, S, Kind, P, Every, Text)) :-
    atom_string(Rel0, D.relation),
    (   memberchk(Rel0-Rel, [on-on, in-on, open-open, closed-closed]) -> true
    ;   kb_error(bad_request, "goal relation ~w is not one of on, in, open, closed", [Rel0])
    ),
    class_or_individual(D.subject, S, Kind),
    (   D.get(every, false) == true -> Every = true ; Every = false ),
    (   Every == true, Kind \== class
    ->  kb_error(bad_request, "every ~w: `every` takes a class, ~w is an individual",
                 [D.subject, D.subject])
    ;   true
    ),
    (   Rel == on
    ->  (   D.get(place, null) == null
        ->  kb_error(bad_request, "goal ~w ~w needs a place", [D.subject, Rel0])
        ;   class_or_individual(D.place, P, _)
        ),
        check_carriable(S, P)
    ;   P = none,
        check_openable(S, Kind, D.subject)
    ),
    condition_text(D, Text).

condition_text(D, Text) :-
    ( D.get(every, false) == true -> E = "every " ; E = "" ),
    (   D.get(place, null) == null
    ->  format(string(Text), "~w~w ~w", [E, D.subject, D.relation])
    ;   format(string(Text), "~w~w ~w ~w", [E, D.subject, D.relation, D.place])
    ).

%   A task takes the object to the place, and this robot can lift it (refused before anything
%   moves otherwise).
check_carriable(S, P) :-
    (   achieving_task_class(at, S, P, TC)
    ->  task_sub_actions(TC, As),
        check_task_capable(As, S)
    ;   iri_name(S, SN), iri_name(P, PN),
        kb_error(bad_request, "no task the ontology knows takes ~w to ~w", [SN, PN])
    ).

task_sub_actions(TC, As) :-
    findall(A, class_some(TC, ap:subAction, A), As0), sort(As0, As).

%   Something that opens and closes: a container or a door with a state (for a class, one of
%   its instances has one).
check_openable(S, Kind, _) :-
    (   Kind == individual -> rdf(S, ap:containerState, _)
    ;   instance_of(I, S), rdf(I, ap:containerState, _)
    ), !.
check_openable(_, _, Name) :-
    findall(N, ( rdf(I, ap:containerState, _), iri_name(I, N) ), Ns0), sort(Ns0, Ns),
    atomic_list_concat(Ns, ', ', Known),
    kb_error(bad_request, "~w is nothing that opens or closes", [Name],
             "things that open and close: ~w"-[Known]).

% ---------------------------------------------------------------------------- status

goal_status(g(on, S, individual, P, _, T), st(T, Holds, Reason, Pending, [])) :- !,
    (   on_place(S, P) -> Holds = true, Reason = "", Pending = []
    ;   Holds = false, Pending = [S], where_text(S, W),
        iri_name(S, SN), iri_name(P, PN),
        format(string(Reason), "~w is not on ~w (~w)", [SN, PN, W])
    ).
goal_status(g(on, C, class, P, false, T), st(T, Holds, Reason, Pending, [])) :- !,
    known_instances(C, Is),
    (   member(I, Is), on_place(I, P) -> Holds = true, Reason = "", Pending = []
    ;   Holds = false, Pending = Is, iri_name(C, CN), iri_name(P, PN),
        format(string(Reason), "no ~w is on ~w", [CN, PN])
    ).
goal_status(g(on, C, class, P, true, T), st(T, Holds, Reason, Pending, Left)) :- !,
    known_instances(C, Is),
    exclude({P}/[I]>>on_place(I, P), Is, Pending),
    search_places(C, Items),
    maplist(item_place, Items, Left),
    (   Pending == [], Left == [] -> Holds = true, Reason = ""
    ;   Holds = false, iri_name(C, CN), iri_name(P, PN),
        maplist(iri_name, Pending, PNs), atomic_list_concat(PNs, ', ', PT),
        maplist(iri_name, Left, LNs), atomic_list_concat(LNs, ', ', LT),
        (   Pending \== []
        ->  format(string(Reason), "not on ~w yet: ~w", [PN, PT])
        ;   format(string(Reason), "every known ~w is on ~w; left to search for more: ~w",
                   [CN, PN, LT])
        )
    ).
goal_status(g(Rel, S, Kind, _, _, T), st(T, Holds, Reason, Pending, [])) :-
    state_of(Rel, State),
    (   Kind == individual -> Is = [S]
    ;   findall(I, ( instance_of(I, S), rdf(I, ap:containerState, _) ), Is0), sort(Is0, Is)
    ),
    exclude({State}/[I]>>rdf(I, ap:containerState, State), Is, Pending),
    (   Pending == [] -> Holds = true, Reason = ""
    ;   Holds = false, maplist(iri_name, Pending, Ns), atomic_list_concat(Ns, ', ', NT),
        format(string(Reason), "not ~w: ~w", [Rel, NT])
    ).

state_of(open, S) :- rdf_global_id(ap:'OpenState', S).
state_of(closed, S) :- rdf_global_id(ap:'ClosedState', S).

item_place(Item, K) :- arg(1, Item, K).

%   The instances of a class the robot knows of now: visible ones, the held one, and the ones an
%   outcome put somewhere (inside a closed box nobody sees them).
known_instances(C, Is) :-
    findall(I, ( instance_of(I, C), \+ rdf(I, ap:knowledgeSource, literal(map)),
                 ( visible(I) ; held(I) ; rdf(I, ap:standsOn, _) ) ), Is0),
    sort(Is0, Is).

%   E stands on P or in it: the place an outcome put it (standsOn) or, seen, where it lies;
%   P may be a class (any plate), and a part of P (a drawer of a cabinet) is P.
on_place(E, P) :-
    \+ held(E),
    (   visible(E) -> place_of(E, Q) ; rdf(E, ap:standsOn, Q) ),
    within(Q, P), !.

within(Q, P) :- is_class(P), !, instance_of(Q, P).
within(P, P) :- !.
within(Q, P) :- rdf(Q, ap:partOf, P).

where_text(S, "the robot holds it") :- held(S), !.
where_text(S, W) :- \+ visible(S), !, W = "not seen where it was".
where_text(S, W) :- place_of(S, Q), !, iri_name(Q, QN), format(string(W), "it is on ~w", [QN]).
where_text(_, "it is on no known place").

% ---------------------------------------------------------------------------- achieving

%!  goal_task(+Conditions, +Index, -Task, -Actions) is semidet.
%   The task that makes condition Index (0-based) hold, and its actions; fails when no action
%   the robot knows brings it about.
goal_task(Conds, Index, Task, Actions) :-
    nth0(Index, Conds, D), !,
    goal_condition(D, G),
    goal_status(G, St),
    achieve_goal(G, St, Task, Actions).
goal_task(Conds, Index, _, _) :-
    length(Conds, N), Last is N - 1,
    kb_error(bad_request, "achieve ~w: the goal has ~w conditions (0 to ~w)", [Index, N, Last]).

achieve_goal(g(on, S, Kind, P, Every, _), st(_, _, _, Pending, _), Task, Actions) :- !,
    (   Kind == individual -> Obj = S
    ;   Every == true, Pending \== [] -> nearest(Pending, Obj)
    ;   Obj = S          % a class: the task resolves it to an instance not on P yet, or searches
    ),
    achieving_task_class(at, Obj, P, TC),
    instantiate_task(TC, Obj, P, Task, Carry),
    (   is_class(Obj) -> set_bool(Task, ap:seeksOneElsewhere, true, tasks) ; true ),
    free_hand_openings(P, Openings),
    maplist(goal_action(Task), Openings, First),
    append(First, Carry, Actions).
achieve_goal(g(Rel, _, _, _, _, _), st(_, _, _, Pending, _), Task, [Action]) :-
    Pending \== [],
    nearest(Pending, Target),
    achiever(Rel, Target, AC, Role),
    rdf_global_id(ap:'AchievingAGoal', GC),
    fresh_individual('AchievingAGoal', 3, Task),
    rdf_assert(Task, rdf:type, GC, tasks),
    rdf_assert(Task, rdf:type, owl:'NamedIndividual', tasks),
    goal_action(Task, AC-Role-Target, Action), !.

goal_action(Task, AC-Role-Target, Action) :-
    new_sub_action(Task, AC, Action),
    role_property(Role, RP),
    rdf_assert(Action, RP, Target, tasks).

%   What must be opened before the object is picked up, because opening needs a free hand
%   (an opening action with a gripperEmpty precondition: robot knowledge) and the object will be
%   carried there: the destination itself when it is closed, and a closed door that completes
%   the route to it. Each as AC-Role-Target, doors first.
free_hand_openings(P, Openings) :-
    (   resolve_role_entity(P, Dest)
    ->  findall(O, ( closed_on_the_way(Dest, K), needs_free_hand_to_open(K, O) ), Openings)
    ;   Openings = []
    ).

closed_on_the_way(Dest, Door) :-
    \+ routeopen_holds(Dest, true),
    doors_to_open(Dest, [Door|_]).
closed_on_the_way(Dest, Dest) :-
    rdf(Dest, ap:containerState, ap:'ClosedState').

needs_free_hand_to_open(K, AC-Role-K) :-
    achiever(open, K, AC, Role),
    precondition(AC, C), value_of(C, ap:conditionPredicate, P0), atom_string(Pred, P0),
    Pred == gripperEmpty, !.

nearest(Is, Nearest) :-
    map_list_to_pairs([I, D]>>( distance_to_robot(I, D0) -> D = D0 ; D = 1.0e6 ), Is, Pairs),
    keysort(Pairs, [_-Nearest|_]).
