:- module(kb_conditions, [
    precondition/2,
    effect/2,
    condition_holds/4,
    resolve_role_entity/2,
    role_subject/4,
    action_conditions/2,
    effects_hold/1,
    status_json/2,
    pre_action_sequences/2,
    learn_unreachable/2,
    learn_full/2,
    learn_nothing_there/2,
    failed_from_here/2,
    apply_outcome/4,
    achiever/4
]).

/** <module> Preconditions, effects and the pre-action sequences that could make preconditions hold

An action class names its conditions (hasPrecondition / hasEffect value C); a condition names
its predicate and the action role it is about. The predicates are evaluated here against the
ABox: perceived, withinReach, gripperEmpty, holding, closed, open, at.

Regression (getPreActionsList of Algorithm 1): an unmet condition is achieved by an action
class with an operator whose effect has the same predicate, bound to the same subject; that
action's own unmet preconditions are regressed first (bounded depth). `perceived` of an object
nobody sees is achieved by a search (places.pl): opening a closed container that hides its
contents, or looking at a place not yet covered, where by a storage or placement habit things
of the object's class are kept or left; by expected cost over likelihood (search_key/3). `accessible`
(a place that takes objects) is achieved by opening it, `routeOpen` by opening a door, and an
empty gripper by setting the held object down at the nearest place that takes it.
*/

:- include(libraries).
:- use_module(library(aggregate)).
:- use_module(names, [
    class_feature/3, distance_to_robot/2, fresh_individual/3, instance_of/2, iri_name/2,
    is_class/1, most_specific_some/3, most_specific_type/2, number_of/3, position_of/2,
    robot/1, robot_class/1, robot_xy/2, role_property/2, set_number/4, set_string/4,
    set_value/4, size_of/2, value_of/3, visible/1, truthy/1, held/1, set_bool/4, confirmed/1
]).
:- use_module(operators, [has_operator/1]).
:- use_module(reach, [workspace_holds/3]).
:- use_module(places, [
    closed_around/2, doors_to_open/2, habit_place/3, map_place/1, observed/1,
    observed_places_text/1, place_of/2, place_reach/3, place_reach_robot/0, robot_place/1, routeopen_holds/2,
    search_places/2, uncovered_share/2, restart_search/1
]).
:- use_module(perception, [clear_released/1, move_to_cell_of/2]).
:- use_module(vanished, [vanished_text/2]).
:- use_module(carried, [missed_map_entity/1, missed_text/2]).
:- use_module(battery, [battery_suffices/2, charger_for/1]).

regression_depth(3).

%!  precondition(?ActionClass, ?Condition) is nondet.
%   A hasPrecondition value of ActionClass or a superclass.
precondition(ActionClass, C) :- class_feature(ActionClass, ap:hasPrecondition, C).

%!  effect(?ActionClass, ?Condition) is nondet.
%   A hasEffect value of ActionClass or a superclass.
effect(ActionClass, C) :- class_feature(ActionClass, ap:hasEffect, C).

condition_spec(C, Pred, Role, Role2) :-
    value_of(C, ap:conditionPredicate, P0), atom_string(Pred, P0),
    value_of(C, ap:conditionRole, R0), atom_string(Role, R0),
    (   value_of(C, ap:conditionSecondRole, S0) -> atom_string(Role2, S0) ; Role2 = none ).

% ---------------------------------------------------------------------------- the robot

reach_m(Reach) :-
    robot_class(C),
    class_feature(C, ap:hasComponent, Arm),
    number_of(Arm, ap:reachRadiusM, Reach), !.
reach_m(0.75).

% ---------------------------------------------------------------------------- entities

%!  resolve_role_entity(+Value, -Entity) is semidet.
%   An individual stands for itself; a class stands for its best instance: the one the robot
%   holds, else a visible perceived one (newest first), else one from the map.
resolve_role_entity(V, E) :- resolve_role_entity(V, none, E).

%!  resolve_role_entity(+Value, +Avoid, -Entity) is semidet.
%   As resolve_role_entity/2, preferring a perceived instance that is not at place Avoid (the
%   task's destination: putting an apple into the trash means one that is not in it yet). With
%   Avoid = only_elsewhere(Place), only an instance not at Place will do (a goal's "every apple
%   on the plate" looks for another apple, it does not take one from the plate).
resolve_role_entity(V, _, V) :- \+ is_class(V), !.
resolve_role_entity(C, _, E) :-
    robot(R), rdf(R, ap:holdsObject, E), instance_of(E, C), !.
resolve_role_entity(C, Avoid, E) :-     % just let go of, not seen since (a put-down's outcome)
    findall(T-I, ( instance_of(I, C), number_of(I, ap:releasedAtS, T),
                   \+ ( Avoid = only_elsewhere(P), place_of(I, P) ) ), Released),
    Released \== [], !,
    max_member(_-E, Released).
resolve_role_entity(C, Avoid, E) :-
    findall(S-I, ( instance_of(I, C), rdf(I, ap:knowledgeSource, literal(perception)),
                   visible(I), confirmed(I),
                   ( number_of(I, ap:stampS, S0) -> S = S0 ; S = 0 ) ), Seen),
    Seen \== [],
    (   Avoid = only_elsewhere(P)
    ->  exclude({P}/[_-I]>>place_of(I, P), Seen, Elsewhere), Elsewhere \== [],
        max_member(_-E, Elsewhere)
    ;   Avoid \== none,
        exclude({Avoid}/[_-I]>>place_of(I, Avoid), Seen, Elsewhere), Elsewhere \== []
    ->  max_member(_-E, Elsewhere)
    ;   max_member(_-E, Seen)
    ), !.
resolve_role_entity(C, Avoid, E) :-
    Avoid \= only_elsewhere(_),
    instance_of(E, C), rdf(E, ap:knowledgeSource, literal(map)), !.


%   A visible instance of C seen in one frame only, the latest first: the robot goes to where it
%   was seen, so that the frames there confirm it or miss it.
unconfirmed_sighting(C, I) :-
    findall(S-J, ( instance_of(J, C), rdf(J, ap:knowledgeSource, literal(perception)),
                   visible(J), \+ confirmed(J), \+ held(J),
                   ( number_of(J, ap:stampS, S0) -> S = S0 ; S = 0 ) ), Js),
    Js \== [], max_member(_-I, Js).

%!  role_subject(+Action, +Role, -Value, -Subject) is det.
%   Value is what Action's Role names (for performedBy, the robot; none when unbound), Subject
%   the individual it resolves to now (or none). An object the action's task takes somewhere
%   resolves to an instance not at that place yet, when there is one.
role_subject(Action, Role, Value, Subject) :-
    role_property(Role, P),
    (   rdf(Action, P, Value) -> true
    ;   Role == performedBy -> robot(Value)
    ;   Value = none
    ),
    (   Role == objectActedOn, task_destination(Action, Avoid) -> true ; Avoid = none ),
    (   Value \== none, place_role_bound(Action, Role, Value, S) -> Subject = S
    ;   Value \== none, resolve_role_entity(Value, Avoid, S) -> Subject = S,
        bind_place_role(Action, Role, Value, S)
    ;   Subject = none
    ).

%   A place role (toLocation, fromLocation) that names a class stays bound to the instance it
%   first resolved to for as long as that instance is still one the class could resolve to (a
%   map entity, or a perceived one still visible): the robot drives to the plate it chose and
%   sets the object down there, instead of turning to whichever plate perception reported last
%   (a cup taken for a plate for one frame across the room). The binding (ap:boundToLocation,
%   ap:boundFromLocation) lives with the action in the tasks graph.
place_role_bound(Action, Role, Class, E) :-
    place_binding_property(Role, BP), is_class(Class),
    rdf(Action, BP, E),
    instance_of(E, Class),
    (   rdf(E, ap:knowledgeSource, literal(map)) -> true
    ;   rdf(E, ap:knowledgeSource, literal(perception)), visible(E)
    ), !.

bind_place_role(Action, Role, Class, E) :-
    (   place_binding_property(Role, BP), is_class(Class), E \== Class
    ->  rdf_retractall(Action, BP, _),
        rdf_assert(Action, BP, E, tasks)
    ;   true
    ).

place_binding_property(toLocation, P) :- rdf_global_id(ap:boundToLocation, P).
place_binding_property(fromLocation, P) :- rdf_global_id(ap:boundFromLocation, P).

%   Where the task an action belongs to takes its object (a map place), if anywhere; wrapped in
%   only_elsewhere/1 when the task seeks an instance not there yet (seeksOneElsewhere).
task_destination(Action, Avoid) :-
    rdf(Action, ap:taskOf, T), rdf(T, ap:toLocation, P0),
    resolve_role_entity(P0, Place), !,
    (   rdf(T, ap:seeksOneElsewhere, literal(type(_, true))) -> Avoid = only_elsewhere(Place)
    ;   Avoid = Place
    ).

% ---------------------------------------------------------------------------- evaluation

%!  condition_holds(+Pred, +Value, +Subject, -Result) is det.
%   Value is what the role names (class or individual), Subject the individual it resolved to
%   (or none). Result = true or false(Reason).
condition_holds(Pred, Value, Subject, R) :-
    condition_holds(none, Pred, Value, Subject, R).

%!  condition_holds(+Condition, +Pred, +Value, +Subject, -Result) is det.
%   As condition_holds/4. withinReach is judged by the arm's workspace (reach.pl) where the arm
%   has one, else by a reach radius, which a condition may carry itself (reachRadiusM).
condition_holds(_, withinReach, _, Subject, R) :-       % a plate someone carried off
    Subject \== none, missed_map_entity(Subject), !,
    missed_text(Subject, M), R = false(M).
condition_holds(_, withinReach, Value, Subject, R) :- place_reach_robot, !,
    place_reach(Value, Subject, R).
condition_holds(C, withinReach, Value, Subject, R) :- !,
    (   Subject == none
    ->  iri_name(Value, VN), format(string(M), "no known position for ~w", [VN]), R = false(M)
    ;   \+ robot_xy(_, _)
    ->  R = false("the robot's pose is unknown (no state received)")
    ;   \+ position_of(Subject, _)
    ->  iri_name(Subject, SN), format(string(M), "~w has no known position", [SN]), R = false(M)
    ;   unreachable_from_here(Subject)
    ->  iri_name(Subject, SN),
        format(string(M), "the arm could not reach ~w from where the robot stands", [SN]),
        R = false(M)
    ;   C \== none, value_of(C, ap:conditionRole, R0), atom_string(Role, R0),
        workspace_holds(Role, Subject, R1)
    ->  R = R1
    ;   distance_to_robot(Subject, D), condition_reach_m(C, Reach0),
        slid_out_m(Subject, Out), Reach is Reach0 + Out,
        (   D =< Reach -> R = true
        ;   iri_name(Subject, SN),
            format(string(M), "~w is ~2f m from the base, beyond the arm's reach of ~2f m",
                   [SN, D, Reach]),
            R = false(M)
        )
    ).
condition_holds(_, Pred, Value, Subject, R) :-
    condition_holds_(Pred, Value, Subject, R).

%   How far a drawer partly out of its cabinet sticks out now (its sensed open fraction of its
%   slide's travel, short of open: a pull that stopped midway): the robot works it from that
%   much farther back (the executor's stand-off backs off as far); 0 for anything else, an open
%   drawer included.
slid_out_m(E, Out) :-
    (   rdf(E, ap:containerState, ap:'ClosedState'),
        number_of(E, ap:openFraction, F),
        number_of(E, ap:openOffsetXM, DX), number_of(E, ap:openOffsetYM, DY)
    ->  Out is max(F, 0.0) * sqrt(DX * DX + DY * DY)
    ;   Out = 0.0
    ).

condition_reach_m(C, Reach) :- C \== none, number_of(C, ap:reachRadiusM, Reach), !.
condition_reach_m(_, Reach) :- reach_m(Reach).

condition_holds_(perceived, Value, Subject, R) :- !,
    (   Subject \== none, ( rdf(Subject, ap:knowledgeSource, literal(map)) ; visible(Subject) )
    ->  R = true
    ;   iri_name(Value, VN), observed_places_text(Looked),
        (   is_class(Value), unconfirmed_sighting(Value, I)
        ->  iri_name(I, IN),
            format(string(M), "no confirmed instance of ~w: ~w was seen in one frame only", [VN, IN])
        ;   is_class(Value), vanished_text(Value, Lost)
        ->  format(string(M), "no visible instance of ~w: ~w", [VN, Lost])
        ;   format(string(M), "no visible instance of ~w (places looked at: ~w)", [VN, Looked])
        ),
        R = false(M)
    ).
condition_holds_(routeOpen, _, Subject, R) :- !,
    routeopen_holds(Subject, R).
condition_holds_(accessible, Value, Subject, R) :- !,
    (   Subject \== none, rdf(Subject, ap:containerState, ap:'ClosedState')
    ->  iri_name(Value, VN), format(string(M), "~w is closed", [VN]), R = false(M)
    ;   Subject \== none, closed_around(Subject, K)
    ->  iri_name(Subject, SN), iri_name(K, KN),
        format(string(M), "~w lies in ~w, which is closed", [SN, KN]), R = false(M)
    ;   R = true
    ).

condition_holds_(observed, Value, Subject, R) :- !,
    (   Subject \== none, observed(Subject) -> R = true
    ;   iri_name(Value, VN), format(string(M), "~w has not been looked at", [VN]), R = false(M)
    ).
condition_holds_(gripperEmpty, _, _, R) :- !,
    robot(Rb),
    (   rdf(Rb, ap:holdsObject, O) -> iri_name(O, ON),
        format(string(M), "the gripper holds ~w", [ON]), R = false(M)
    ;   rdf(Rb, ap:gripperHolding, literal(type(_, true)))
    ->  R = false("the gripper senses an object between its fingers")
    ;   R = true
    ).
condition_holds_(holding, Value, _, R) :- !,
    robot(Rb),
    (   rdf(Rb, ap:holdsObject, O), ( O == Value ; is_class(Value), instance_of(O, Value) ),
        \+ rdf(Rb, ap:gripperHolding, literal(type(_, false)))
    ->  R = true
    ;   iri_name(Value, VN), format(string(M), "the gripper does not hold ~w", [VN]), R = false(M)
    ).
condition_holds_(closed, Value, Subject, R) :- !,
    (   Subject \== none, rdf(Subject, ap:containerState, ap:'ClosedState') -> R = true
    ;   iri_name(Value, VN), format(string(M), "~w is not closed", [VN]), R = false(M)
    ).
condition_holds_(open, Value, Subject, R) :- !,
    (   Subject \== none, rdf(Subject, ap:containerState, ap:'OpenState') -> R = true
    ;   iri_name(Value, VN), format(string(M), "~w is not open", [VN]), R = false(M)
    ).
condition_holds_(batterySuffices, _, _, true) :- !.   % of a step not planned yet: judged
                                                     % when it is checked (condition_status/3)
condition_holds_(Pred, _, _, false(M)) :-
    format(string(M), "no rule evaluates the condition predicate ~w", [Pred]).

%   `at` is binary: object at place.
condition_holds2(at, _, Subject, _, Place, R) :- !,
    (   Subject \== none, Place \== none, rdf(Subject, ap:standsOn, Place) -> R = true
    ;   R = false("the object is not at the place")
    ).

%!  action_conditions(+Action, -Statuses) is det.
%   Status = st(Cond, Pred, Role, Subject, Holds, Reason), preconditions in ontology order.
action_conditions(Action, Statuses) :-
    most_specific_type(Action, AC),
    findall(C, precondition(AC, C), Cs0), sort(Cs0, Cs),
    maplist(condition_status(Action), Cs, Statuses).

condition_status(Action, C, st(C, Pred, Role, Subject, Holds, Reason)) :-
    condition_spec(C, Pred, Role, Role2),
    role_subject(Action, Role, Value, Subject),
    (   Pred == batterySuffices -> battery_suffices(Action, R)     % about this action's use
    ;   Role2 == none -> condition_holds(C, Pred, Value, Subject, R)
    ;   role_subject(Action, Role2, _, Subject2),
        condition_holds2(Pred, Value, Subject, none, Subject2, R)
    ),
    (   R == true -> Holds = true, Reason = "" ; R = false(Reason), Holds = false ).

%!  effects_hold(+Action) is semidet.
%   The action has effects and every one of them holds already: as a pre-action it has nothing
%   left to do (an alternative tried after the world changed under it).
effects_hold(Action) :-
    most_specific_type(Action, AC),
    findall(C, effect(AC, C), Cs0), sort(Cs0, Cs),
    Cs \== [],
    forall(member(C, Cs), condition_status(Action, C, st(_, _, _, _, true, _))).

%!  status_json(+Status, -Json:dict) is det.
%   A condition status of action_conditions/2 as the endpoints answer it.
status_json(st(C, Pred, Role, Subject, Holds, Reason), J) :-
    iri_name(C, CN),
    ( Subject == none -> SN = null ; iri_name(Subject, SN) ),
    J = _{condition: CN, predicate: Pred, role: Role, subject: SN, holds: Holds, reason: Reason}.

% ---------------------------------------------------------------------------- regression

%!  pre_action_sequences(+Action, -Result) is det.
%   Result = alts(Unmet, Sequences, Scores, Explanation); Sequences are lists of new action
%   instances, best first; Scores says for each what ranked it (sequence_score/3).
pre_action_sequences(Action, alts(Unmet, Seqs, Scores, Expl)) :-
    action_conditions(Action, Statuses),
    include([st(_, _, _, _, false, _)]>>true, Statuses, Unmet),
    (   Unmet == []
    ->  Seqs = [], Scores = [], Expl = "all preconditions hold"
    ;   regression_depth(D),
        plan_unmet(Action, Unmet, D, Ranked0),
        (   Ranked0 == [], searched_class(Action, Unmet, C), restart_search(C)
        ->  plan_unmet(Action, Unmet, D, Ranked)
        ;   Ranked = Ranked0
        ),
        (   Ranked == []
        ->  Seqs = [], Scores = [], unmet_reasons(Unmet, Rs),
            format(string(Expl), "no action sequence can make the preconditions hold: ~w", [Rs])
        ;   pairs_values(Ranked, StepSeqs),
            maplist(sequence_score(Action), Ranked, Scores),
            maplist(instantiate_steps(Action), StepSeqs, Seqs), Expl = ""
        )
    ).

%   The class an unmet perceived condition searches for.
searched_class(Action, Unmet, C) :-
    member(st(_, perceived, Role, none, false, _), Unmet),
    role_subject(Action, Role, Value, _), is_class(Value), !, C = Value.

%!  sequence_score(+Action, +Ranked, -Score) is det.
%   What placed a step sequence where it stands in the ranking: the unmet condition it makes
%   hold (conditions in ontology order), the storage-habit likelihood of the container it
%   opens (for a search), and the distance from the robot to the entity it ends acting on.
sequence_score(Action, goal(Pred, Role)-Steps,
               _{addresses: PredS, role: Role, habit_likelihood: L, distance_m: Dist,
                 steps: N, cost_s: Cost}) :-
    atom_string(Pred, PredS),
    length(Steps, N),
    last(Steps, step(_, Binding)),
    (   is_list(Binding) -> last(Binding, _-Target) ; Binding = _-Target ),
    (   Pred == perceived, role_subject(Action, Role, Value, _),
        habit_likelihood(Value, Target, L0)
    ->  L = L0
    ;   L = null
    ),
    (   distance_to_robot(Target, D0) -> Dist = D0 ; Dist = null ),
    sequence_cost_s(Steps, Cost).

search_steps(open(K), D, Steps) :- achieve(open, K, K, D, Steps).
search_steps(look(P), D, Steps) :- achieve(observed, P, P, D, Steps).

%!  search_key(+Value, +Steps, -Key) is det.
%   The rank of one step of a search (lowest first): what it is expected to cost over how likely
%   it is to find the thing, the order that finds it soonest on average when each place is
%   tried once (Smith's rule). The cost is the drive from where the robot stands to the place
%   at its driving speed and the expected duration of each action (sequence_cost_s/2); the
%   likelihood is the most likely habit that puts things like Value there.
search_key(Value, Steps, Key) :-
    sequence_cost_s(Steps, Cost),
    last(Steps, step(_, Binding)),
    (   is_list(Binding) -> last(Binding, _-Target) ; Binding = _-Target ),
    (   habit_likelihood(Value, Target, L), L > 0 -> Key is Cost / L ; Key is Cost * 1.0e6 ).

%!  sequence_cost_s(+Steps, -Seconds) is det.
%   What a sequence of steps at one place is expected to take: the drive there (the distance
%   from the robot at its class's drivingSpeedMPerS) and each step's expectedDurationS (its
%   class's or the nearest superclass's, 0 when none says).
sequence_cost_s(Steps, Cost) :-
    last(Steps, step(_, Binding)),
    (   is_list(Binding) -> last(Binding, _-Target) ; Binding = _-Target ),
    (   distance_to_robot(Target, Dist) -> true ; Dist = 0.0 ),
    driving_speed(V),
    foldl([step(AC, _), C0, C]>>(expected_duration_s(AC, S), C is C0 + S), Steps, 0.0, Work),
    Cost is Dist / V + Work.

expected_duration_s(AC, S) :-
    (   rdfs_subclass_of(AC, Sup), number_of(Sup, ap:expectedDurationS, S0) -> S = S0 ; S = 0.0 ).

driving_speed(V) :-
    (   robot_class(RC), rdfs_subclass_of(RC, Sup), number_of(Sup, ap:drivingSpeedMPerS, V0),
        V0 > 0
    ->  V = V0
    ;   V = 0.5
    ).

%   How likely place K holds a thing like Value: the most likely storage or placement habit
%   that puts such things at places of K's class, its likelihood shared among the map's places
%   of that class (the habit says a table holds it, not which), and, for a surface that frames
%   covered in part, only the part not covered yet (what was seen there did not show it).
habit_likelihood(Value, K, L) :-
    (   is_class(Value) -> OC = Value ; most_specific_type(Value, OC) ),
    aggregate_all(max(L0), ( habit_place(OC, PC, LH), instance_of(K, PC),
                             aggregate_all(count, ( instance_of(Q, PC), map_place(Q) ), N),
                             L0 is LH / max(N, 1) ),
                  L1),
    (   uncovered_share(K, F) -> L is L1 * F ; L = L1 ).

unmet_reasons(Unmet, Text) :-
    findall(R, member(st(_, _, _, _, _, R), Unmet), Rs),
    atomic_list_concat(Rs, '; ', Text).

%   Conditions about something nobody has located yet (subject none) wait for the ones that
%   can locate it; the first regressable unmet condition decides the alternatives.
%   Ranked is a list of goal(Pred, Role)-Steps, best first, each step sequence once.
plan_unmet(Action, Unmet, D, Ranked) :-
    findall(goal(Pred, Role)-Seq,
            ( member(st(_, Pred, Role, Subject, false, _), Unmet),
              \+ ( Subject == none, Pred \== perceived ),
              role_subject(Action, Role, Value, _),
              achieve(Pred, Value, Subject, D, Seq) ),
            Ranked0),
    first_of_each_sequence(Ranked0, [], Ranked).

first_of_each_sequence([], _, []).
first_of_each_sequence([G-S|Rest], Seen, Out) :-
    (   memberchk(S, Seen)
    ->  Out = Out1
    ;   Out = [G-S|Out1]
    ),
    first_of_each_sequence(Rest, [S|Seen], Out1).

%!  achieve(+Pred, +Value, +Subject, +Depth, -Steps) is nondet.
%   Steps is a list of step(ActionClass, Role-Entity) that brings about Pred of Subject.
achieve(_, _, _, D, _) :- D =< 0, !, fail.
achieve(perceived, Value, _, D, Steps) :-        % seen once: go and look again first
    is_class(Value), unconfirmed_sighting(Value, I),
    (   closed_around(I, K)                         % shut in since: open it to look again
    ->  achieve(open, K, K, D, Steps)
    ;   achieve(withinReach, I, I, D, Steps)
    ),
    Steps \== [].
achieve(perceived, Value, _, D, Steps) :- !,     % a search step is the achiever itself
    search_places(Value, Items),
    findall(Key-S, ( member(Item, Items), search_steps(Item, D, S), search_key(Value, S, Key) ),
            Pairs0),
    keysort(Pairs0, Pairs),
    member(_-Steps, Pairs).
achieve(accessible, _, Subject, D, Steps) :- !,
    Subject \== none,
    ( closed_around(Subject, K) -> Target = K ; Target = Subject ),
    achieve(open, Target, Target, D, Steps).
achieve(routeOpen, _, Subject, D, Steps) :- !,
    Subject \== none,
    doors_to_open(Subject, Doors),
    member(Door, Doors),
    achieve(open, Door, Door, D, Steps).
achieve(withinReach, _, Subject, D, Steps) :-      % missed where the map put it: search
    Subject \== none, missed_map_entity(Subject), !,
    most_specific_type(Subject, C),
    achieve(perceived, C, none, D, Steps).
achieve(gripperEmpty, _, _, D, Steps) :-
    robot(R), rdf(R, ap:holdsObject, O),
    set_down_place(O, P), !,
    Binding = [objectActedOn-O, toLocation-P],
    rdf_global_id(ap:'PuttingDownAnObject', AC),
    D1 is D - 1,
    findall(C, precondition(AC, C), Cs0), regression_order(Cs0, Cs),
    regress_all(Cs, AC, Binding, D1, Pre),
    append(Pre, [step(AC, Binding)], Steps).
achieve(batterySuffices, _, _, D, Steps) :- !,      % charge at the nearest charger
    charger_for(K),
    robot(Rb), achiever(batterySuffices, Rb, AC, _), !,
    Binding = [toLocation-K],
    D1 is D - 1,
    findall(C, precondition(AC, C), Cs0), regression_order(Cs0, Cs),
    regress_all(Cs, AC, Binding, D1, Pre),
    append(Pre, [step(AC, Binding)], Steps).
achieve(Pred, Value, Subject, D, Steps) :-
    ( Subject == none -> Target = Value ; Target = Subject ),
    achiever(Pred, Target, AC, Role),
    D1 is D - 1,
    findall(C, precondition(AC, C), Cs0), regression_order(Cs0, Cs),
    regress_all(Cs, AC, Role-Target, D1, Pre),
    append(Pre, [step(AC, Role-Target)], Steps).

%   The order pre-actions are planned in: freeing the gripper first (it is done where the robot
%   stands, before the robot drives off to what needs both hands), then ontology order.
regression_order(Cs0, Cs) :-
    sort(Cs0, Sorted),
    partition([C]>>condition_spec(C, gripperEmpty, _, _), Sorted, Hands, Others),
    append(Hands, Others, Cs).

%   Every precondition of AC under the binding: holds now, or regressed.
regress_all([], _, _, _, []).
regress_all([C|Cs], AC, Binding, D, Steps) :-
    condition_spec(C, Pred, Role, _),
    hypothetical_subject(Role, Binding, Value, Subject),
    condition_holds(C, Pred, Value, Subject, R),
    (   R == true -> First = []
    ;   Subject == none, Pred \== perceived -> First = []   % decided once it is located
    ;   achieve(Pred, Value, Subject, D, First)
    ),
    regress_all(Cs, AC, Binding, D, Rest),
    append(First, Rest, Steps).

hypothetical_subject(Role, Bindings, E, S) :- is_list(Bindings), !,
    (   memberchk(Role-E, Bindings) -> ( resolve_role_entity(E, S) -> true ; S = none )
    ;   Role == performedBy -> robot(E), S = E
    ;   E = none, S = none
    ).
hypothetical_subject(Role, Role-E, E, S) :- !, ( resolve_role_entity(E, S) -> true ; S = none ).
hypothetical_subject(performedBy, _, R, R) :- !, robot(R).
hypothetical_subject(_, _, none, none).

%   An action class that has an operator and whose effect brings Pred about for Target.
achiever(Pred, Target, AC, Role) :-
    rdfs_subclass_of(AC, ap:'PrimitiveAction'),
    is_class(AC), \+ rdf_is_bnode(AC),
    has_operator(AC),
    effect(AC, C),
    condition_spec(C, Pred, Role, _),
    fits_role(AC, Role, Target).

fits_role(AC, Role, Target) :-
    role_property(Role, P),
    (   most_specific_some(AC, P, Filler)
    ->  ( is_class(Target) -> rdfs_subclass_of(Target, Filler) ; instance_of(Target, Filler) )
    ;   true
    ).

%!  set_down_place(+Object, -Place) is semidet.
%   Where to set a held object down to free the gripper: the nearest map place (no room, no
%   door) that takes objects, the one the robot stands at first; never one a put-down found full
%   (fullAtS), nor the place a goal wants another object on (goalPlaceFor: the object set down
%   there would be in the way).
set_down_place(O, P) :-
    robot_place(P), map_place(P), \+ rdf(P, ap:containerState, ap:'ClosedState'),
    free_to_set_down(O, P), !.
set_down_place(O, P) :-
    findall(D-Q, ( map_place(Q), \+ rdf(Q, ap:containerState, ap:'ClosedState'),
                   \+ instance_of(Q, ap:'Container'), free_to_set_down(O, Q),
                   distance_to_robot(Q, D) ), Ds),
    Ds \== [], min_member(_-P, Ds).

free_to_set_down(O, P) :-
    \+ rdf(P, ap:fullAtS, _),
    \+ ( rdf(P, ap:goalPlaceFor, S), S \== O, \+ instance_of(O, S) ).

%!  learn_full(+Action, +Given) is det.
%   A put-down failed with not_placed: no free spot was found on its place. The place counts as
%   full (fullAtS, the robot's clock) until something is taken from it.
learn_full(Action, Given) :-
    (   outcome_subject(Action, Given, toLocation, P), P \== none
    ->  robot(R), ( number_of(R, ap:stampS, T) -> true ; T = 0 ),
        set_number(P, ap:fullAtS, T, state)
    ;   true
    ).

instantiate_steps(For, Steps, Actions) :-
    maplist(instantiate_step(For), Steps, Actions).

instantiate_step(For, step(AC, Binding), Action) :-
    iri_name(AC, Base),
    fresh_individual(Base, 3, Action),
    rdf_assert(Action, rdf:type, AC, tasks),
    rdf_assert(Action, rdf:type, owl:'NamedIndividual', tasks),
    (   is_list(Binding) -> Bindings = Binding ; Bindings = [Binding] ),
    forall(member(Role-Target, Bindings),
           ( role_property(Role, P), rdf_assert(Action, P, Target, tasks) )),
    rdf_assert(Action, ap:alternativeFor, For, tasks),
    (   rdf(For, ap:taskOf, T) -> rdf_assert(Action, ap:taskOf, T, tasks) ; true ).

% ---------------------------------------------------------------------------- outcomes

%!  learn_unreachable(+Action) is det.
%   The reach radius is a model; the executor knows better. When it reports `not_reachable`,
%   the subject is out of reach from this base pose (within 5 cm) until the robot moves.
%!  learn_nothing_there(+Action, +Given) is det.
%   A pick whose fingers closed on nothing (`nothing_grasped`) felt that the object is not where
%   it was believed: a reading of the hand, like a frame that misses it. The object is believed
%   there no more (not visible, missed now), so the preconditions fail at once and the search
%   starts again (someone may have moved it) instead of the same grasp being tried again; a
%   frame that shows it where it was brings it back.
learn_nothing_there(Action, Given) :-
    (   outcome_subject(Action, Given, objectActedOn, O), O \== none,
        rdf(O, ap:knowledgeSource, literal(perception)), \+ held(O)
    ->  robot(R), ( number_of(R, ap:stampS, T) -> true ; T = 0 ),
        set_bool(O, ap:visible, false, perception),
        set_number(O, ap:notSeenSinceS, T, perception),
        rdf_retractall(_, ap:coveredCellsMask, _, perception)
    ;   true
    ).

learn_unreachable(Action, Given) :-
    robot_xy(X, Y),
    forall(( member(Role, [objectActedOn, toLocation]),
             outcome_subject(Action, Given, Role, S), S \== none ),
           (   set_number(S, ap:unreachableFromXM, X, state),
               set_number(S, ap:unreachableFromYM, Y, state)
           )), !.
learn_unreachable(_, _).

%!  failed_from_here(+Action, +Code) is semidet.
%   Whether a failure with the executor's `Code` says the action cannot be done from where the
%   robot stands: `not_reachable` always; `timeout` (a motion blocked on the way) for opening a
%   container, which the robot does from the container's front: a retry from the same spot
%   meets the same obstacle, a drive to the front first does not.
failed_from_here(_, "not_reachable") :- !.
failed_from_here(Action, "timeout") :- instance_of(Action, ap:'OpeningAContainer').

unreachable_from_here(S) :-
    number_of(S, ap:unreachableFromXM, UX), number_of(S, ap:unreachableFromYM, UY),
    robot_xy(X, Y),
    sqrt((X - UX)**2 + (Y - UY)**2) =< 0.05.

%!  apply_outcome(+Action, +Success, +Given, -Asserted) is det.
%   A succeeded action's effects enter the ABox (what the robot holds, where things stand,
%   container states); a failed one changes nothing but its status. Given is a list of
%   Role-Entity: what the action was performed on, as its caller resolved it before performing
%   it. A role left out is resolved now, which may differ: an object the closing hand hides
%   from the camera is no longer a visible instance of its class by the time the pick reports.
apply_outcome(Action, Success, Given, Asserted) :-
    (   Success == true
    ->  most_specific_type(Action, AC),
        findall(C, effect(AC, C), Cs0), sort(Cs0, Cs),
        bind_outcome_subjects(Action, Given, Binding),
        foldl(assert_effect(Binding), Cs, [], Asserted0),
        reverse(Asserted0, Asserted),
        set_string(Action, ap:actionStatus, "succeeded", tasks)
    ;   Asserted = [],
        set_string(Action, ap:actionStatus, "failed", tasks)
    ).

bind_outcome_subjects(Action, Given, b(Obj, Place)) :-
    outcome_subject(Action, Given, objectActedOn, Obj),
    outcome_subject(Action, Given, toLocation, Place).

%   The entity an outcome is about in Role: the one the caller names, else the role's subject now.
outcome_subject(_, Given, Role, E) :- memberchk(Role-E, Given), !.
outcome_subject(Action, _, Role, E) :-
    (   role_subject(Action, Role, _, S), S \== none -> E = S ; E = none ).

assert_effect(b(Obj, Place), C, Acc, [CN|Acc]) :-
    condition_spec(C, Pred, _, _),
    robot(R),
    effect_assertion(Pred, R, Obj, Place), !,
    iri_name(C, CN).
assert_effect(_, _, Acc, Acc).

effect_assertion(holding, R, Obj, _) :- Obj \== none,
    (   place_of(Obj, From) -> rdf_retractall(From, ap:fullAtS, _) ; true ),   % room made there
    rdf_retractall(R, ap:holdsObject, _),
    rdf_assert(R, ap:holdsObject, Obj, state),
    rdf_retractall(Obj, ap:standsOn, _).
effect_assertion(gripperEmpty, R, _, _) :-
    rdf_retractall(R, ap:holdsObject, _).
effect_assertion(at, R, Obj, Place) :- Obj \== none, Place \== none,
    rdf_retractall(R, ap:holdsObject, _),
    rdf_retractall(Obj, ap:standsOn, _),
    rdf_assert(Obj, ap:standsOn, Place, state),
    believe_at(Obj, Place).

effect_assertion(open, _, Obj, _) :- Obj \== none,
    set_value(Obj, ap:containerState, ap:'OpenState', state).
effect_assertion(closed, _, Obj, _) :- Obj \== none,
    set_value(Obj, ap:containerState, ap:'ClosedState', state).
effect_assertion(withinReach, _, _, _).

%   Put down at a place, the object is believed there (at the place's centre, resting on it)
%   until perception says exactly where: the next detection of it anchors to this instance.
believe_at(Obj, Place) :-
    (   position_of(Place, X-Y-Z), rdf(Obj, ap:knowledgeSource, literal(perception))
    ->  ( size_of(Obj, _-_-H) -> Up is H / 2 ; Up = 0.0 ),
        Z1 is Z + Up,
        set_number(Obj, ap:positionXM, X, perception),
        set_number(Obj, ap:positionYM, Y, perception),
        set_number(Obj, ap:positionZM, Z1, perception),
        move_to_cell_of(Obj, X-Y-Z1),
        clear_released(Obj),
        % it moved: the next detection starts the median window again, or the window's
        % detections from before the pick would pull it back to where it was picked
        (   number_of(Obj, ap:detectionCount, N)
        ->  Next is truncate(N) + 1, set_number(Obj, ap:fusedSince, Next, perception)
        ;   true
        )
    ;   true
    ).
