:- module(kb_reach, [
    workspace_holds/3,
    free_spot/3
]).

/** <module> The arm's workspace: the one model of reach the knowledge base and the executor share

An arm may carry a workspace table for top-down grasps (ontology/youbot_workspace.ttl,
generated from the arm's kinematics by `python -m services.executor.workspace --write`):
WorkspaceSection individuals (sectionOf the arm), each a height (heightM) and the interval of
horizontal distances from the arm's yaw axis (minReachM..maxReachM) at which a grasp or a
put-down at that height is reachable; yawAxisForwardM places that axis on the base's forward
axis and maxBearingRad bounds the bearing. Between two sections the narrower interval holds,
as in services/executor/workspace.py, so withinReach holds exactly when the executor accepts
the pick-up or the put-down.

The point judged: an object's perceived centre; for a place the robot puts things on, the
point of its surface the executor sets down at (a table: the point of its top nearest the
base, 10 cm in from the edges; a plate: its centre), placeHalfHeightM above the surface.
Containers (boxes, drawers) and arms without a table keep the reach radius (reachRadiusM).
*/

:- use_module(library(semweb/rdf_db)).
:- use_module(library(lists)).
:- use_module(library(apply)).
:- use_module(library(yall)).               % lambdas compiled; globals declared {X}/
:- use_module(names, [
    class_feature/3, held/1, instance_of/2, iri_name/2, number_of/3, position_of/2, robot/1,
    robot_class/1, robot_xy/2, size_of/2
]).

%!  robot_arm_workspace(-Arm) is semidet.
%   The robot's arm, when it carries a workspace table.
robot_arm_workspace(Arm) :-
    robot_class(C),
    class_feature(C, ap:hasComponent, Arm),
    rdf(_, ap:sectionOf, Arm), !.

%!  workspace_sections(+Arm, -Sections) is det.
%   Sections as sorted Z-Min-Max terms.
workspace_sections(Arm, Sections) :-
    findall(Z-Lo-Hi,
            ( rdf(S, ap:sectionOf, Arm), number_of(S, ap:heightM, Z),
              number_of(S, ap:minReachM, Lo), number_of(S, ap:maxReachM, Hi) ),
            Unsorted),
    msort(Unsorted, Sections).

%!  workspace_interval(+Arm, +Z, -Lo, -Hi) is semidet.
%   The distance interval at height Z: the narrower of the sections at or below and at or above.
workspace_interval(Arm, Z, Lo, Hi) :-
    workspace_sections(Arm, Sections),
    number_of(Arm, ap:workspaceStepM, Step),
    include({Z}/[Z0-_-_]>>(Z0 =< Z), Sections, Below), last(Below, ZB-LoB-HiB),
    include({Z}/[Z1-_-_]>>(Z1 >= Z), Sections, [ZA-LoA-HiA|_]),
    ZA - ZB =< Step + 1.0e-9,
    Lo is max(LoB, LoA), Hi is min(HiB, HiA),
    Hi >= Lo.

%!  workspace_reach(+Arm, +Point, -Verdict) is det.
%   Point = X-Y-Z (world); Verdict = inside(Slack) or outside(Why) for the robot's current pose.
workspace_reach(Arm, X-Y-Z, Verdict) :-
    robot(R), number_of(R, ap:positionXM, BX), number_of(R, ap:positionYM, BY),
    ( number_of(R, ap:yawRad, Yaw) -> true ; Yaw = 0.0 ),
    number_of(Arm, ap:yawAxisForwardM, AX),
    DX is X - BX, DY is Y - BY,
    LX is cos(Yaw) * DX + sin(Yaw) * DY - AX,
    LY is -sin(Yaw) * DX + cos(Yaw) * DY,
    Dist is sqrt(LX * LX + LY * LY),
    Bearing is atan2(LY, LX),
    (   number_of(Arm, ap:maxBearingRad, MaxB), Dist > 1.0e-6, abs(Bearing) > MaxB
    ->  Verdict = outside(behind(Dist))
    ;   \+ workspace_interval(Arm, Z, _, _)
    ->  Verdict = outside(height(Z))
    ;   workspace_interval(Arm, Z, Lo, Hi),
        Slack is min(Dist - Lo, Hi - Dist),
        (   Slack >= 0 -> Verdict = inside(Slack)
        ;   Dist < Lo -> Verdict = outside(near(Dist, Lo))
        ;   Verdict = outside(far(Dist, Hi))
        )
    ).

%!  reach_point(+Arm, +Role, +Subject, -Point) is semidet.
%   The world point the executor judges a pick-up (objectActedOn) or put-down (toLocation) at.
reach_point(_, objectActedOn, S, X-Y-Z) :- !,
    \+ instance_of(S, ap:'Container'),
    position_of(S, X-Y-Z).
reach_point(Arm, toLocation, S, X-Y-Z) :-
    \+ instance_of(S, ap:'Container'),
    position_of(S, CX-CY-CZ),
    ( size_of(S, L-W-H) -> true ; L = 0.0, W = 0.0, H = 0.0 ),
    number_of(Arm, ap:placeHalfHeightM, Half),
    Z is CZ + H / 2 + Half,
    (   instance_of(S, ap:'Table')
    ->  nearest_top_point(S, CX-CY, L-W, X-Y)
    ;   X = CX, Y = CY
    ).

%   The point of a table top nearest the robot's base, 10 cm in from the edges.
nearest_top_point(S, CX-CY, L-W, X-Y) :-
    ( number_of(S, ap:yawRad, Yaw) -> true ; Yaw = 0.0 ),
    robot_xy(BX, BY),
    C is cos(Yaw), Sn is sin(Yaw),
    LX0 is C * (BX - CX) + Sn * (BY - CY),
    LY0 is -Sn * (BX - CX) + C * (BY - CY),
    HX is L / 2, HY is W / 2,
    LX is min(max(LX0, -HX + 0.1), HX - 0.1),
    LY is min(max(LY0, -HY + 0.1), HY - 0.1),
    X is CX + C * LX - Sn * LY,
    Y is CY + Sn * LX + C * LY.

%!  workspace_holds(+Role, +Subject, -Result) is semidet.
%   withinReach by the arm's workspace; fails when the arm has none or the subject is judged by
%   the reach radius (containers).
workspace_holds(Role, Subject, R) :-
    robot_arm_workspace(Arm),
    reach_point(Arm, Role, Subject, Point),
    workspace_reach(Arm, Point, Verdict),
    iri_name(Subject, SN),
    (   Verdict = inside(_) -> R = true
    ;   Verdict = outside(behind(D))
    ->  format(string(M), "~w is behind the arm (~2f m from its axis, beyond the yaw limit)",
               [SN, D]), R = false(M)
    ;   Verdict = outside(height(Z))
    ->  format(string(M), "~w is at a height the arm cannot grasp at (~2f m)", [SN, Z]),
        R = false(M)
    ;   Verdict = outside(near(D, Lo))
    ->  format(string(M), "~w is too close to the arm (~2f m from its axis, the workspace starts at ~2f m)",
               [SN, D, Lo]), R = false(M)
    ;   Verdict = outside(far(D, Hi)),
        format(string(M), "~w is ~2f m from the arm's axis, beyond the arm's reach of ~2f m at that height",
               [SN, D, Hi]), R = false(M)
    ).

% ---------------------------------------------------------------------------- free spots

%!  free_spot(+Object, +Place, -XY) is semidet.
%   Where on a small place (a plate: no side longer than 0.3 m, no container) to set Object down
%   when other things already stand on it: the candidate point nearest the place's centre, then
%   nearest the robot, that keeps 2 cm between Object and each of them (what the robot believes
%   of where things are, and of where its hand holds what it sets down, is good to about a
%   centimetre each) and whose contact point lies 1 cm inside the place's edge. Fails when
%   nothing else stands there, or no point is free (the put-down then goes to the place's own
%   point, and the executor says whether it fits).
free_spot(O, P, X-Y) :-
    \+ instance_of(P, ap:'Container'),
    size_of(P, L-W-_), max(L, W) =< 0.3,
    position_of(P, CX-CY-_),
    findall(QX-QY-QR, ( rdf(Q, ap:standsOn, P), Q \== O, \+ held(Q),
                        position_of(Q, QX-QY-_), footprint_radius(Q, QR) ), Others),
    Others \== [],
    footprint_radius(O, R0),
    Rmax is min(L, W) / 2 - 0.01,
    ( robot_xy(BX, BY) -> true ; BX = CX, BY = CY ),
    findall(D-RD-(PX-PY),
            ( candidate_point(CX-CY, Rmax, D, PX-PY),
              forall(member(QX-QY-QR, Others),
                     sqrt((PX - QX)**2 + (PY - QY)**2) - QR - R0 >= 0.02),
              RD is sqrt((PX - BX)**2 + (PY - BY)**2) ),
            Cands),
    msort(Cands, [_-_-(X-Y)|_]).

%   The centre, then rings 1 cm apart out to Rmax, 16 points each.
candidate_point(C, _, 0.0, C).
candidate_point(CX-CY, Rmax, D, X-Y) :-
    between(1, 30, I), D is I * 0.01, D =< Rmax,
    between(0, 15, K), A is K * pi / 8,
    X is CX + D * cos(A), Y is CY + D * sin(A).

footprint_radius(O, R) :- size_of(O, L-W-_), R is max(L, W) / 2, R > 0, !.
footprint_radius(_, 0.04).
