:- module(kb_routes, [
    route_length_m/3
]).

/** <module> How far a drive is: through the doors between rooms

A drive from one room to another passes doors (Door: connectsRoom, a position). Its length is
estimated as the shortest chain of straight lines from the start through the doors' positions
to the end, each line within one room (a line from a door to the next one runs in the room the
two join). Closed doors count as passable: the robot opens them on the way (routeOpen). Where
the rooms of either end are unknown (the MuJoCo rooms) or no chain of doors joins them, the
length is the straight line. A planner's path goes round furniture as well, which the robot
class's pathDetourFactor covers (battery.pl).
*/

:- use_module(library(semweb/rdf_db)).
:- use_module(library(lists)).
:- use_module(library(apply)).
:- use_module(library(yall)).
:- use_module(names, [instance_of/2, position_of/2]).

%!  route_length_m(+From, +To, -Length) is det.
%   From and To are X-Y-Room (Room: an individual, or none).
route_length_m(X0-Y0-R0, X1-Y1-R1, L) :-
    Straight is sqrt((X1 - X0)**2 + (Y1 - Y0)**2),
    (   R0 \== none, R1 \== none, R0 \== R1,
        door_route(X0-Y0-R0, X1-Y1-R1, L0)
    ->  L = L0
    ;   L = Straight
    ).

door_route(X0-Y0-R0, X1-Y1-R1, L) :-
    findall(D-(DX-DY), ( instance_of(D, ap:'Door'), position_of(D, DX-DY-_) ), Doors),
    findall(Dist-D, ( member(D-(DX-DY), Doors), rdf(D, ap:connectsRoom, R0),
                      Dist is sqrt((DX - X0)**2 + (DY - Y0)**2) ), Start),
    dijkstra(Start, Doors, [], Settled),
    findall(T, ( member(D-Dist, Settled), rdf(D, ap:connectsRoom, R1),
                 memberchk(D-(DX-DY), Doors),
                 T is Dist + sqrt((X1 - DX)**2 + (Y1 - DY)**2) ), Ends),
    Ends \== [], min_list(Ends, L).

%   Settled: Door-Distance for every door reachable through doors that share a room.
dijkstra(Frontier0, Doors, Settled0, Settled) :-
    exclude({Settled0}/[_-D]>>memberchk(D-_, Settled0), Frontier0, Frontier),
    (   Frontier == []
    ->  Settled = Settled0
    ;   keysort(Frontier, [Dist-D|Rest]),
        memberchk(D-(DX-DY), Doors),
        findall(Dist2-E,
                ( rdf(D, ap:connectsRoom, Rm), rdf(E, ap:connectsRoom, Rm), E \== D,
                  \+ memberchk(E-_, Settled0), memberchk(E-(EX-EY), Doors),
                  Dist2 is Dist + sqrt((EX - DX)**2 + (EY - DY)**2) ),
                Next),
        append(Rest, Next, Frontier1),
        dijkstra(Frontier1, Doors, [D-Dist|Settled0], Settled)
    ).
