:- module(kb_battery, [
    battery_suffices/2,
    charger_for/1,
    load_battery/1
]).

/** <module> The robot's battery: what it has, what an action costs, when to charge

The executor publishes the battery's charge in its state (batteryLevelPct on the robot, state
graph) and gives in its map what its actions cost (BatteryModel: batteryUsePctPerM for driving,
a BatteryUse per executor action with its usePct; map graph). A map entity marked as a charger
is a Charger.

batterySuffices, a precondition of the actions that use power, holds when the charge left after
the action would still take the robot to its nearest charger with the robot class's reserve
(batteryReservePct) to spare; an action that ends at a charger needs only its own use. A drive's
use is its length along the doors between rooms (routes.pl; the straight line within a room or
where rooms are unknown) times the robot class's pathDetourFactor (paths go round furniture)
times the use per metre; the way back to a charger is measured the same way; every action adds its own use per call and
readingsPerAction readings (the detects that the planner's checks trigger). Without a charge in
the state, or without a battery model, it holds. For the charging action it holds once the
battery is full, so a charge the world already shows is skipped.
*/

:- use_module(library(semweb/rdf_db)).
:- use_module(library(semweb/rdfs)).
:- use_module(library(lists)).
:- use_module(library(apply)).
:- use_module(names, [
    class_feature/3, instance_of/2, iri_name/2, most_specific_type/2, number_of/3, position_of/2,
    robot/1, robot_class/1, robot_xy/2, set_number/4
]).
:- use_module(operators, [action_operator/3]).
:- use_module(places, [place_of/2]).
:- use_module(routes, [route_length_m/3]).

%!  load_battery(+Model) is det.
%   The map's battery model (a dict, or null) onto the robot, in the map graph.
load_battery(null) :- !.
load_battery(M) :-
    robot(R),
    set_number(R, ap:batteryUsePctPerM, M.get(use_pct_per_m, 0.0), map),
    dict_pairs(M.get(use_pct_per_action, _{}), _, Pairs),
    forall(member(K-V, Pairs),
           (   rdf_bnode(B),
               atom_string(K, KS),
               rdf_assert(R, ap:batteryUse, B, map),
               rdf_assert(B, ap:executorAction, literal(KS), map),
               set_number(B, ap:usePct, V, map)
           )).

%!  battery_suffices(+Action, -Result) is det.
%   Result is true or false(Reason).
battery_suffices(A, R) :-
    robot(Rb),
    (   \+ number_of(Rb, ap:batteryLevelPct, _) -> R = true
    ;   \+ rdf(Rb, ap:batteryUsePctPerM, _) -> R = true
    ;   number_of(Rb, ap:batteryLevelPct, Level),
        (   charging(A)
        ->  (   Level >= 99.5 -> R = true
            ;   format(string(M), "the battery is at ~1f %, not full", [Level]), R = false(M)
            )
        ;   need(A, Need, Text),
            (   Level >= Need -> R = true
            ;   format(string(M), "the battery (~1f %) would not last: ~w", [Level, Text]),
                R = false(M)
            )
        )
    ).

charging(A) :-
    most_specific_type(A, AC),
    class_feature(AC, ap:hasEffect, C),
    rdf(C, ap:conditionPredicate, literal(batterySuffices)), !.

%   Need: the charge the action needs, with what it is made of.
need(A, Need, Text) :-
    service_action(A, Service),
    end_xy(A, Service, EX-EY, EndsAtCharger),
    robot_xy(X, Y), robot_room_or_none(R0), end_room(A, Service, R1),
    route_length_m(X-Y-R0, EX-EY-R1, DriveM),
    per_m(PerM), detour(F),
    Drive is PerM * F * DriveM,
    action_use(Service, Own),
    readings(NR), action_use(detect, Detect),
    Use is Drive + Own + NR * Detect,
    (   EndsAtCharger == true
    ->  Need = Use, format(string(Text), "~1f % for this action, which ends at a charger", [Use])
    ;   nearest_charger(EX-EY-R1, K, DK)
    ->  reserve(Res),
        Back is PerM * F * DK,
        Need is Use + Back + Res,
        iri_name(K, KN),
        format(string(Text), "~1f % for this action, ~1f % from there to the charger ~w, ~1f % reserve",
               [Use, Back, KN, Res])
    ;   reserve(Res),
        Need is Use + Res,
        format(string(Text), "~1f % for this action, ~1f % reserve (no charger in the map)",
               [Use, Res])
    ).

%   The executor action an operator of the action's class calls (`navigate_to`, `pick_up`).
service_action(A, S) :-
    most_specific_type(A, AC),
    action_operator(AC, Op, _),
    rdf(Op, ap:serviceName, literal(SN0)), !,
    atom_string(SN0, SN), split_string(SN, "/", "", Parts), last(Parts, S0),
    atom_string(S, S0).
service_action(_, none).

%   Where the robot is once the action is done: a drive's target, else where it stands.
end_xy(A, navigate_to, X-Y, AtCharger) :-
    (   rdf(A, ap:toLocation, T) ; rdf(A, ap:objectActedOn, T) ),
    resolved_position(T, E, X-Y), !,
    (   instance_of(E, ap:'Charger') -> AtCharger = true ; AtCharger = false ).
end_xy(_, _, X-Y, AtCharger) :-
    robot_xy(X, Y),
    (   robot_at_charger -> AtCharger = true ; AtCharger = false ).

resolved_position(T, T, X-Y) :- position_of(T, X-Y-_), !.
resolved_position(T, E, X-Y) :-
    rdf(E, rdf:type, T), position_of(E, X-Y-_), !.

robot_at_charger :-
    robot(R), rdf(R, ap:atPlace, P), instance_of(P, ap:'Charger'), !.

%!  charger_for(-Charger) is semidet.
%   The charger nearest the robot.
charger_for(K) :-
    robot_xy(X, Y), robot_room_or_none(R),
    nearest_charger(X-Y-R, K, _).

%   The charger with the shortest route from X-Y in Room, and that route's length.
nearest_charger(From, K, D) :-
    findall(D0-K0, ( instance_of(K0, ap:'Charger'), position_of(K0, KX-KY-_),
                     entity_room(K0, KR), route_length_m(From, KX-KY-KR, D0) ), Ds),
    Ds \== [], min_member(D-K, Ds).

robot_room_or_none(Rm) :- robot(R), rdf(R, ap:inRoom, Rm0), !, Rm = Rm0.
robot_room_or_none(none).

%   The room of a place (inRoom) or of what lies at one; none when unknown.
entity_room(E, Rm) :- rdf(E, ap:inRoom, Rm0), !, Rm = Rm0.
entity_room(E, Rm) :- place_of(E, P), rdf(P, ap:inRoom, Rm0), !, Rm = Rm0.
entity_room(_, none).

%   The room the robot is in once the action is done.
end_room(A, navigate_to, Rm) :-
    (   rdf(A, ap:toLocation, T) ; rdf(A, ap:objectActedOn, T) ),
    resolved_position(T, E, _), !,
    entity_room(E, Rm).
end_room(_, _, Rm) :- robot_room_or_none(Rm).

per_m(V) :- robot(R), number_of(R, ap:batteryUsePctPerM, V), !.
per_m(0.0).

action_use(Service, V) :-
    robot(R), atom_string(Service, SS),
    rdf(R, ap:batteryUse, B), rdf(B, ap:executorAction, literal(SA)), atom_string(SA, SS),
    number_of(B, ap:usePct, V), !.
action_use(_, 0.0).

%   A number the robot's class or a superclass of it carries (its nearest), else Default.
robot_number(P, Default, V) :-
    robot_class(C),
    (   rdfs_subclass_of(C, S), number_of(S, P, V0) -> V = V0 ; V = Default ).

reserve(V) :- robot_number(ap:batteryReservePct, 10.0, V).
detour(V) :- robot_number(ap:pathDetourFactor, 1.5, V).
readings(V) :- robot_number(ap:readingsPerAction, 2, V).
