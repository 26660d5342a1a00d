:- module(kb_capability, [
    operator_refusal/3,
    robot_operator/5,
    check_task_capable/2
]).

/** <module> What this robot can grasp: its arms, their payload, its gripper

The robot's description is knowledge (paper Figure 2): its class's components (hasComponent
hasValue restrictions), arms with a payload (payloadKg) and a gripper with its widest opening
(gripperMaxOpeningM) and strongest push (gripperMaxForceN). An operator's grasp strategy
(graspArms, graspForceN) and the object's class's mass (typicalMassKg: perception does not
weigh) and width (typical of its class, see object_width_m/2) decide
whether this robot can carry the operator out. A task whose pick-up this robot cannot do is
refused when it is asked for, before anything moves (check_task_capable/2).
*/

:- use_module(library(semweb/rdf_db)).
:- use_module(library(lists)).
:- use_module(library(pairs)).
:- use_module(names, [
    class_feature/3, class_some/3, iri_name/2, is_class/1, kb_error/3, most_specific_type/2,
    number_of/3, robot_class/1
]).
:- use_module(operators, [choose_operator/4]).

:- rdf_meta
    operator_refusal(r, r, -).

%!  robot_arms(-Arms:list) is det.
%   The arms of the robot's class.
robot_arms(Arms) :-
    robot_class(C),
    findall(A, ( class_feature(C, ap:hasComponent, A), rdf(A, rdf:type, ap:'Arm') ), As),
    sort(As, Arms).

robot_gripper(G) :-
    robot_class(C),
    class_feature(C, ap:hasComponent, G), rdf(G, rdf:type, ap:'Gripper'), !.

%   The payload of the N strongest arms; `none` when an arm states none.
payload(Arms, N, P) :-
    findall(K, ( member(A, Arms), number_of(A, ap:payloadKg, K) ), Ks),
    length(Arms, NA), length(Ks, NK),
    (   NK < NA -> P = none
    ;   msort(Ks, Asc), reverse(Asc, Desc), length(Use, N), append(Use, _, Desc),
        sum_list(Use, P)
    ).

object_class(O, C) :- ( is_class(O) -> C = O ; most_specific_type(O, C) ).

object_mass_kg(O, M) :- object_class(O, C), class_feature(C, ap:typicalMassKg, M).

%   The narrower horizontal extent of the object's class, m (its typical size). Not perception's
%   measure of the instance: a refusal comes before the robot has moved closer to look, and a
%   far, see-through object is measured centimetres too wide (the water bottle 13 cm from the
%   Table 4 scene's start); a truly wider instance is found by the gripper.
object_width_m(O, W) :-
    object_class(O, C),
    class_feature(C, ap:typicalLengthCm, Lc), class_feature(C, ap:typicalWidthCm, Wc),
    W is min(Lc, Wc) / 100.

%!  operator_refusal(+Operator, +Object, -Reason:string) is semidet.
%   Why this robot cannot carry out Operator's grasp on Object (a class or an individual),
%   judged in this order: the object's mass against the payload of the arms used, the arms
%   the grasp needs, a one-hand grasp's width against the gripper's opening, the force; fails
%   when it can, or when Operator has no grasp strategy.
operator_refusal(Op, O, Reason) :-
    rdf(Op, ap:graspApproach, _),
    robot_class(C), iri_name(C, CN), iri_name(Op, OpN), object_class(O, OC), iri_name(OC, ON),
    ( number_of(Op, ap:graspArms, N0) -> N is integer(N0) ; N = 1 ),
    robot_arms(Arms), length(Arms, NA),
    Use is min(N, NA),
    (   object_mass_kg(O, M), payload(Arms, Use, P), P \== none, M > P + 1.0e-9
    ->  ( Use =:= 1 -> What = "arm lifts" ; What = "arms lift" ),
        format(string(Reason), "a ~w weighs ~2f kg; the ~w's ~w at most ~2f kg",
               [ON, M, CN, What, P])
    ;   N > NA
    ->  format(string(Reason), "~w holds with ~w arms; a ~w has ~w", [OpN, N, CN, NA])
    ;   N =:= 1, robot_gripper(G), number_of(G, ap:gripperMaxOpeningM, GW),
        object_width_m(O, W), W > GW + 1.0e-9
    ->  format(string(Reason), "a ~w is ~1f cm wide; the ~w's gripper opens ~1f cm",
               [ON, W * 100, CN, GW * 100])
    ;   robot_gripper(G), number_of(G, ap:gripperMaxForceN, GF),
        number_of(Op, ap:graspForceN, F), F > GF + 1.0e-9
    ->  format(string(Reason), "~w pushes with ~1f N a pad; the ~w's gripper ~1f N",
               [OpN, F, CN, GF])
    ).

%!  robot_operator(+Action, +Object, -Choice, -Candidates, -Refusal) is semidet.
%   The operator this robot uses for Action on Object: choose_operator/4's choice when the robot
%   can carry it out, else the most similar candidate it can (a one-armed robot takes a banana
%   with a one-hand operator when the most similar, the football's, needs two arms), else the
%   choice itself with Refusal its reason; Refusal is `none` when the robot can. Choice is
%   op(Operator, OpObject, Similarity, Exact), Candidates as choose_operator/4's.
robot_operator(A, O, Choice, Cands, Refusal) :-
    choose_operator(A, O, Choice0, Cands),
    Choice0 = op(Op0, _, _, _),
    (   \+ operator_refusal(Op0, O, _)
    ->  Choice = Choice0, Refusal = none
    ;   member(Sim-(Op-OpObj), Cands), Op \== Op0, \+ operator_refusal(Op, O, _)
    ->  Choice = op(Op, OpObj, Sim, false), Refusal = none
    ;   operator_refusal(Op0, O, Refusal), Choice = Choice0
    ), !.

%!  check_task_capable(+ActionClasses:list, +Object) is det.
%   Raise not_capable when no operator an action of the task could use on Object is one this
%   robot can carry out (robot_operator/5; Object `none`: nothing to judge yet).
check_task_capable(_, none) :- !.
check_task_capable(ACs, O) :-
    forall(( member(AC, ACs), class_some(AC, ap:objectActedOn, _),
             robot_operator(AC, O, _, _, Reason), Reason \== none ),
           ( robot_class(C), iri_name(C, CN), iri_name(AC, AN),
             kb_error(not_capable, "~w cannot do ~w: ~w", [CN, AN, Reason]) )).
