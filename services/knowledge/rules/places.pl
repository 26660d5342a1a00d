:- module(kb_places, [
    place_reach_robot/0,
    robot_place/1,
    map_place/1,
    place_of/2,
    place_reach/3,
    routeopen_holds/2,
    doors_to_open/2,
    search_places/2,
    habit_place/3,
    observed/1,
    observed_places_text/1,
    mark_observed/1,
    in_view_within/3,
    mark_unseen_at_places/3,
    track_at_place/5,
    closed_around/2,
    view_point/2,
    uncovered_share/2,
    restart_search/1
]).

/** <module> Places, rooms and doors, and the search for what nobody has seen

Worlds of named places (PyRoboSim) tell the knowledge base where the robot stands (atPlace)
and which room it is in (inRoom); the map gives each place its room and each door the two
rooms it joins. A robot whose arm reaches from its place only (reachesFromPlaceOnly) can act
on a thing exactly when the thing is at the place where it stands.

routeOpen(Target): a route of rooms joined by doors not known to be closed leads from the
robot's room to the target's; it holds wherever rooms are unknown (the MuJoCo rooms). When no
route is open, the way to make it hold is to open a closed door that one can get to now, the
doors that complete a route first, nearest next.

Search (perceived of an object nobody sees): the places where, by a storage or placement
habit, things of its class are kept or left. A closed container that hides its contents is
opened; a surface or an open container that the sensors have not covered yet (observedAtS)
is looked at. Most likely habit first, nearest next; a place already covered is not looked at
again (nor opened again once the robot closed it), so a search ends once every such place was
covered. No reading covers the inside of a closed container that hides it.
*/

:- include(libraries).
:- use_module(carried, [carried_map_entity/1]).
:- use_module(names, [
    class_feature/3, distance_to_robot/2, held/1, instance_of/2, iri_name/2, is_class/1,
    is_individual/1, most_specific_type/2, name_iri/2, number_of/3, position_of/2, released/1,
    robot/1, robot_class/1, set_bool/4, set_number/4, size_of/2, truthy/1, value_of/3,
    visible/1
]).

place_margin_m(0.10).

% ---------------------------------------------------------------------------- where things are

%!  place_reach_robot is semidet.
%   The robot's arm acts on what is at the place where the robot stands.
place_reach_robot :-
    robot_class(C),
    class_feature(C, ap:hasComponent, Arm),
    value_of(Arm, ap:reachesFromPlaceOnly, V), truthy(V), !.

%!  robot_place(-Place) is semidet.
%   The place where the robot stands (atPlace, from its state).
robot_place(P) :- robot(R), rdf(R, ap:atPlace, P), !.
robot_room(Room) :- robot(R), rdf(R, ap:inRoom, Room), !.

%!  map_place(?Place) is nondet.
%   A place of the map things can be at: no room, no door.
map_place(P) :-
    rdf(P, ap:knowledgeSource, literal(map)),
    instance_of(P, ap:'Place'),
    \+ instance_of(P, ap:'Room'), \+ instance_of(P, ap:'Door').

%!  place_of(+Entity, -Place) is semidet.
%   A map place is its own place; a thing is at what it stands on, else at the map place whose
%   footprint (its half-diagonal plus a margin around its centre) holds the thing's x, y, the
%   nearest centre when several do.
place_of(E, E) :- map_place(E), !.
place_of(E, P) :- rdf(E, ap:standsOn, P), !.
place_of(E, P) :- position_of(E, Pos), place_of_point(Pos, P).

%!  place_reach(+Value, +Subject, -Result) is det.
place_reach(Value, Subject, R) :-
    (   Subject == none
    ->  iri_name(Value, VN), format(string(M), "no known position for ~w", [VN]), R = false(M)
    ;   \+ robot_place(_)
    ->  iri_name(Subject, SN),
        format(string(M), "the robot stands at no place from which it could act on ~w", [SN]),
        R = false(M)
    ;   robot_place(Here), ( Here == Subject ; place_of(Subject, Here) )
    ->  R = true
    ;   robot_place(Here), iri_name(Here, HN), iri_name(Subject, SN),
        (   ( map_place(Subject) ; instance_of(Subject, ap:'Door') )
        ->  format(string(M), "the robot stands at ~w, not at ~w", [HN, SN])
        ;   place_of(Subject, There)
        ->  iri_name(There, TN),
            format(string(M), "~w is at ~w; the robot stands at ~w", [SN, TN, HN])
        ;   format(string(M), "~w is at no known place; the robot stands at ~w", [SN, HN])
        ),
        R = false(M)
    ).

% ---------------------------------------------------------------------------- rooms and doors

%   The rooms from which one acts on or enters Target.
target_rooms(T, Rooms) :- instance_of(T, ap:'Door'), !,
    findall(Rm, rdf(T, ap:connectsRoom, Rm), Rooms), Rooms \== [].
target_rooms(T, [T]) :- instance_of(T, ap:'Room'), !.
target_rooms(T, [Rm]) :- rdf(T, ap:inRoom, Rm), !.
target_rooms(T, [Rm]) :- place_of(T, P), rdf(P, ap:inRoom, Rm), !.

passable(Door, Opened) :-
    (   memberchk(Door, Opened) -> true
    ;   \+ rdf(Door, ap:containerState, ap:'ClosedState')
    ).

%!  reachable_rooms(+From, +Opened, -Rooms) is det.
%   Rooms reachable from From through passable doors (Opened counts as open).
reachable_rooms(From, Opened, Rooms) :- reach_closure([From], Opened, [From], Rooms).

reach_closure([], _, Seen, Seen).
reach_closure([Rm|Queue], Opened, Seen, Rooms) :-
    findall(Next, ( rdf(D, ap:connectsRoom, Rm), passable(D, Opened),
                    rdf(D, ap:connectsRoom, Next), Next \== Rm, \+ memberchk(Next, Seen) ),
            New0),
    sort(New0, New),
    append(Seen, New, Seen1),
    append(Queue, New, Queue1),
    reach_closure(Queue1, Opened, Seen1, Rooms).

route_open(Target, Opened) :-
    (   robot_room(From), target_rooms(Target, Rooms)
    ->  reachable_rooms(From, Opened, Reach),
        member(Rm, Rooms), memberchk(Rm, Reach), !
    ;   true   % no rooms known: nothing stands in the way
    ).

%!  routeopen_holds(+Subject, -Result) is det.
%   routeOpen of Subject: true, or false(Reason) naming the robot's room and the closed doors.
routeopen_holds(Subject, R) :-
    (   Subject == none
    ->  R = true     % decided once it is located
    ;   route_open(Subject, [])
    ->  R = true
    ;   iri_name(Subject, SN),
        ( robot_room(From) -> iri_name(From, FN) ; FN = '?' ),
        findall(DN, ( instance_of(D, ap:'Door'), rdf(D, ap:containerState, ap:'ClosedState'),
                      iri_name(D, DN) ), DNs),
        atomic_list_concat(DNs, ', ', Closed),
        format(string(M), "no open route from ~w to ~w (closed: ~w)", [FN, SN, Closed]),
        R = false(M)
    ).

%!  doors_to_open(+Target, -Doors) is det.
%   Closed doors the robot can get to now (one side reachable), those whose opening completes
%   a route to Target first, then nearest.
doors_to_open(Target, Doors) :-
    (   robot_room(From)
    ->  reachable_rooms(From, [], Reach),
        findall(Key-D,
                ( instance_of(D, ap:'Door'), rdf(D, ap:containerState, ap:'ClosedState'),
                  rdf(D, ap:connectsRoom, Side), memberchk(Side, Reach),
                  ( route_open(Target, [D]) -> Completes = 0 ; Completes = 1 ),
                  ( distance_to_robot(D, Dist) -> true ; Dist = 1.0e6 ),
                  Key = Completes-Dist ),
                Pairs0),
        keysort(Pairs0, Pairs), pairs_values(Pairs, Ds0), list_to_set(Ds0, Doors)
    ;   Doors = []
    ).

% ---------------------------------------------------------------------------- search

%!  search_places(+ObjectValue, -Items) is det.
%   Items are open(Container) and look(Place), best first: most likely habit, then nearest.
search_places(Value, Items) :-
    (   is_class(Value) -> OC = Value ; most_specific_type(Value, OC) ),
    lost_since(OC, Since),
    findall(Key-Item,
            ( habit_place(OC, PC, L),
              instance_of(K, PC), map_place(K), \+ on_other_place(K),
              search_item(K, Since, Item),
              ( distance_to_robot(K, Dist) -> true ; Dist = 1.0e6 ),
              NegL is -L, Key = NegL-Dist ),
            Pairs0),
    keysort(Pairs0, Pairs),
    pairs_values(Pairs, Items0),
    first_item_per_place(Items0, [], Items).

%!  habit_place(+ObjectClass, -PlaceClass, -Likelihood) is nondet.
%   A storage habit (habitContainerClass) or a placement habit (habitPlaceClass) for
%   ObjectClass: things of it are kept or left at places of PlaceClass (likelihood 0.5 when the
%   habit gives none).
habit_place(OC, PC, L) :-
    (   rdf(H, rdf:type, ap:'StorageHabit'), rdf(H, ap:habitContainerClass, PC)
    ;   rdf(H, rdf:type, ap:'PlacementHabit'), rdf(H, ap:habitPlaceClass, PC)
    ),
    rdf(H, ap:habitObjectClass, HC), rdfs_subclass_of(OC, HC),
    ( number_of(H, ap:habitLikelihood, L) -> true ; L = 0.5 ).

%   When the sensors lost an instance of the class (notSeenSinceS: it was not where they looked;
%   a plate the map put somewhere and the frames there did not show: carried.pl),
%   someone may have put it anywhere since: only a reading after that moment covers a place for
%   this search. Since = 0 when none was lost.
%   A search that came up empty before anything was seen starts over once as well (from the
%   moment it ended: restart_search/1).
lost_since(OC, Since) :-
    findall(T, ( instance_of(I, OC),
                 ( rdf(I, ap:knowledgeSource, literal(perception)) ; carried_map_entity(I) ),
                 \+ visible(I), number_of(I, ap:notSeenSinceS, T) ), Ts0),
    (   robot(R), number_of(R, ap:searchRestartedAtS, T0) -> Ts = [T0|Ts0] ; Ts = Ts0 ),
    ( Ts == [] -> Since = 0 ; max_list(Ts, Since) ).

%!  restart_search(+Class) is semidet.
%   The search for Class covered every place without a sight of one, and none was ever lost:
%   in a world others change, it may have been put where the robot looked before (the box it
%   saw empty). The first time, the search starts over: places count as covered only by
%   readings from now on (searchRestartedAtS on the robot, the cells frames covered are
%   forgotten). Fails when it started over already or an instance was lost (then the "nowhere"
%   failure says where it was last seen).
restart_search(C) :-
    robot(R), \+ rdf(R, ap:searchRestartedAtS, _),
    \+ ( instance_of(I, C), rdf(I, ap:knowledgeSource, literal(perception)),
          number_of(I, ap:notSeenSinceS, _) ),
    findall(S, ( number_of(R, ap:stampS, S) ; map_place(P), number_of(P, ap:observedAtS, S) ),
            Ss),
    max_list([0|Ss], T),    % what the last reading covered counts (the robot stands there)
    set_number(R, ap:searchRestartedAtS, T, state),
    rdf_retractall(_, ap:coveredCellsMask, _, perception).

search_item(K, Since, Item) :-
    \+ ( number_of(K, ap:observedAtS, S), S >= Since ),
    (   shut(K) -> Item = open(K) ; Item = look(K) ).

%   A place standing on another (a plate on a table) is looked at with the one it stands on.
on_other_place(K) :- rdf(K, ap:standsOn, P), map_place(P), !.

hides_contents(K) :-
    most_specific_type(K, KT), class_feature(KT, ap:hidesContentsWhenClosed, true).

%   A closed container whose lid or front hides what is inside: no reading covers its inside.
shut(P) :- hides_contents(P), rdf(P, ap:containerState, ap:'ClosedState').

%!  observed(+Place) is semidet.
%   A reading has covered Place (observedAtS) since the last time the sensors missed anything
%   where it was (before that, what it showed may have changed: someone moved things).
observed(P) :-
    number_of(P, ap:observedAtS, S),
    rdf_global_id(ap:'Object', Thing), lost_since(Thing, Since), S >= Since.

first_item_per_place([], _, []).
first_item_per_place([I|Is], Seen, Out) :-
    arg(1, I, K),
    (   memberchk(K, Seen) -> Out = Out1 ; Out = [I|Out1] ),
    first_item_per_place(Is, [K|Seen], Out1).

%!  observed_places_text(-Text) is det.
%   Places covered so far, in the order they were covered (for a search's failure message);
%   "none" when there are none.
observed_places_text(Text) :-
    findall(S-PN, ( map_place(P), number_of(P, ap:observedAtS, S), iri_name(P, PN) ), Ps0),
    keysort(Ps0, Ps), pairs_values(Ps, Names),
    (   Names == [] -> Text = "none" ; atomic_list_concat(Names, ', ', Text) ).

%!  mark_observed(+Batch:dict) is det.
%   The places this reading covered: those the sensor names (observed_places) and, for a camera
%   frame with its pose, every map place it covers (observe_in_frame/3).
mark_observed(B) :-
    Stamp = B.stamp_s,
    forall(( member(PN, B.get(observed_places, [])), name_iri(PN, P), is_individual(P),
             \+ shut(P) ),
           observed_at(P, Stamp)),
    (   is_list(B.get(world_T_camera, null)), is_list(B.get(intrinsics, null))
    ->  forall(map_place(P), observe_in_frame(B, P, Stamp))
    ;   true
    ).

%!  observe_in_frame(+Batch, +Place, +Stamp) is det.
%   A container whose inside is not hidden by a closed lid or front is covered when its centre
%   is in view within the camera's detection range. A surface (a table, a plate: a place with a size that is no container) is
%   covered cell by cell: its top, less surface_inset_m at the edges, is split into cells of at
%   most surface_cell_m a side; a frame covers a cell when its four corners and its centre are
%   in view and within the camera's detection range (a flat convex cell whose corners are in the
%   image lies wholly in it; the robot's arm can still hide part of it between those points). The cells covered so far are kept (coveredCellsMask); the surface counts as
%   observed, at this frame's stamp, once every cell was covered and this frame covered one.
observe_in_frame(B, P, Stamp) :-
    (   shut(P)
    ->  true
    ;   surface_cells(P, Cells)
    ->  length(Cells, N), Full is (1 << N) - 1,
        camera_range_m(Range),
        foldl(cell_in_frame(B, Range), Cells, 0-0, _-Now),
        ( number_of(P, ap:coveredCellsMask, M0) -> Before is integer(M0) ; Before = 0 ),
        Mask is Before \/ Now,
        ( Mask =\= Before -> set_number(P, ap:coveredCellsMask, Mask, perception) ; true ),
        ( Now =\= 0, Mask =:= Full -> observed_at(P, Stamp) ; true )
    ;   inside_position(P, Pos), camera_range_m(Range), in_view_within(B, Pos, Range)
    ->  observed_at(P, Stamp)
    ;   true
    ).

%!  in_view_within(+Batch, +Point, +Range) is semidet.
%   Point projects into the frame's image, in front of the camera and at most Range away, and
%   not where the robot's own body hid the view (the batch's occluded_px, from the robot's
%   self-filter: what lies behind its arm was not seen).
in_view_within(B, X-Y-Z, Range) :-
    projects_to(B, X-Y-Z, Range, U, V),
    \+ ( member([X0, Y0, X1, Y1], B.get(occluded_px, [])),
         U >= X0, U < X1, V >= Y0, V < Y1 ).

projects_to(B, X-Y-Z, Range, U, V) :-
    B.world_T_camera = [R00, R01, R02, TX, R10, R11, R12, TY, R20, R21, R22, TZ | _],
    B.intrinsics = [FX, FY, CX, CY],
    DX is X - TX, DY is Y - TY, DZ is Z - TZ,
    CXc is R00*DX + R10*DY + R20*DZ,
    CYc is R01*DX + R11*DY + R21*DZ,
    CZc is R02*DX + R12*DY + R22*DZ,
    CZc > 0.05, sqrt(DX*DX + DY*DY + DZ*DZ) =< Range,
    U is FX * CXc / CZc + CX,
    V is FY * CYc / CZc + CY,
    U >= 0, U < B.width_px, V >= 0, V < B.height_px.

%!  inside_position(+Place, -Pos) is semidet.
%   Where a place's inside is now: its map position, moved by its open offset (a drawer's
%   slide out of its cabinet) while it is open.
inside_position(P, X-Y-Z) :-
    position_of(P, X0-Y0-Z0),
    (   rdf(P, ap:containerState, ap:'OpenState'),
        number_of(P, ap:openOffsetXM, DX), number_of(P, ap:openOffsetYM, DY),
        number_of(P, ap:openOffsetZM, DZ)
    ->  X is X0 + DX, Y is Y0 + DY, Z is Z0 + DZ
    ;   X = X0, Y = Y0, Z = Z0
    ).

surface_cell_m(0.3).
surface_inset_m(0.03).

cell_in_frame(B, Range, Corners, K-M0, K1-M) :-
    K1 is K + 1,
    cell_centre(Corners, Centre),
    (   forall(member(C, [Centre|Corners]), in_view_within(B, C, Range))
    ->  M is M0 \/ (1 << K)
    ;   M = M0
    ).

cell_centre(Corners, X-Y-Z) :-
    foldl([CX-CY-CZ, SX0-SY0-SZ0, SX-SY-SZ]>>(SX is SX0 + CX, SY is SY0 + CY, SZ is SZ0 + CZ),
          Corners, 0-0-0, TX-TY-TZ),
    length(Corners, N), X is TX / N, Y is TY / N, Z is TZ / N.

%!  surface_cells(+Place, -Cells) is semidet.
%   The cells of a surface's top, each as its four corners X-Y-Z (world frame).
surface_cells(P, Cells) :-
    \+ instance_of(P, ap:'Container'),
    size_of(P, L, W, H), L > 0, W > 0,
    position_of(P, X-Y-Z),
    ( number_of(P, ap:yawRad, Yaw) -> true ; Yaw = 0.0 ),
    surface_inset_m(In), surface_cell_m(Cell),
    HX is max(L / 2 - In, 0.01), HY is max(W / 2 - In, 0.01),
    NX is max(1, ceiling(2 * HX / Cell)), NY is max(1, ceiling(2 * HY / Cell)),
    Top is Z + H / 2, Co is cos(Yaw), Si is sin(Yaw),
    findall([A, Bc, Cc, Dc],
            ( between(1, NX, I), between(1, NY, J),
              X0 is -HX + 2 * HX * (I - 1) / NX, X1 is -HX + 2 * HX * I / NX,
              Y0 is -HY + 2 * HY * (J - 1) / NY, Y1 is -HY + 2 * HY * J / NY,
              maplist(local_to_world(X-Y-Top, Co, Si), [X0-Y0, X1-Y0, X1-Y1, X0-Y1],
                      [A, Bc, Cc, Dc]) ),
            Cells).

size_of(P, L, W, H) :- size_of(P, L-W-H).

%!  uncovered_share(+Place, -Share) is semidet.
%   A surface that frames covered only part of: the share of its cells not covered yet.
uncovered_share(P, F) :-
    number_of(P, ap:coveredCellsMask, M0), M is integer(M0), M =\= 0,
    surface_cells(P, Cells), length(Cells, N),
    aggregate_all(count, ( between(0, N, K), K < N, M /\ (1 << K) =:= 0 ), Left),
    Left > 0, F is Left / N.

%!  view_point(+Place, -XY) is semidet.
%   Where on a surface a look is to see (NavigateToRequest.view_xy_m): the centre of the part
%   earlier frames left uncovered, else the surface's centre. No view point for a container.
view_point(P, XY) :- uncovered_centre(P, XY), !.
view_point(P, X-Y) :- surface_cells(P, _), position_of(P, X-Y-_).

%!  uncovered_centre(+Place, -XY) is semidet.
%   A surface that frames covered only part of (coveredCellsMask, some cells but not all): the
%   centre of the cells not covered yet, X-Y in the world frame. The next look at it goes to the
%   side nearest this point (NavigateToRequest.view_xy_m) instead of where the last one stood.
uncovered_centre(P, X-Y) :-
    number_of(P, ap:coveredCellsMask, M0), M is integer(M0), M =\= 0,
    surface_cells(P, Cells),
    findall(CX-CY, ( nth0(K, Cells, Corners), M /\ (1 << K) =:= 0,
                     cell_centre(Corners, CX-CY-_) ), Left),
    Left \== [],
    foldl([AX-AY, SX0-SY0, SX-SY]>>(SX is SX0 + AX, SY is SY0 + AY), Left, 0-0, TX-TY),
    length(Left, N), X is TX / N, Y is TY / N.

local_to_world(X-Y-Z, Co, Si, LX-LY, WX-WY-Z) :-
    WX is X + Co * LX - Si * LY,
    WY is Y + Si * LX + Co * LY.

%!  camera_range_m(-Range) is det.
%   How far the robot's camera sees things of the size it detects (its detectionRangeM).
camera_range_m(R) :-
    robot_class(C), class_feature(C, ap:hasComponent, Cam),
    number_of(Cam, ap:detectionRangeM, R), !.
camera_range_m(4.0).

%   Covering a place covers what stands on it (the plate on the table). A reading older than
%   the place's last (a frame taken on the way, ingested after a newer one) leaves it.
observed_at(P, Stamp) :-
    observed_since(P, Stamp),
    forall(( rdf(Q, ap:standsOn, P), map_place(Q) ), observed_since(Q, Stamp)).

observed_since(P, Stamp) :-
    (   number_of(P, ap:observedAtS, S0), S0 >= Stamp
    ->  true
    ;   set_number(P, ap:observedAtS, Stamp, perception)
    ).

%!  mark_unseen_at_places(+Batch:dict, +Matched, -Unseen) is det.
%   A place-level sensor covers everything at the places it names: a perceived instance
%   believed there and not seen in this reading (not in Matched) is not visible any more.
mark_unseen_at_places(B, Matched, Unseen) :-
    findall(I, ( member(PN, B.get(observed_places, [])), name_iri(PN, P),
                 rdf(I, ap:knowledgeSource, literal(perception), perception), visible(I),
                 \+ memberchk(I, Matched), \+ held(I), \+ released(I), place_of(I, P) ),
            Is0),
    sort(Is0, Unseen),
    forall(member(I, Unseen),
           (   set_bool(I, ap:visible, false, perception),
               set_number(I, ap:notSeenSinceS, B.stamp_s, perception)
           )).

%!  track_at_place(+Class, +Point, +Created, +Updated, -Instance) is semidet.
%   A detection from a place-level sensor is of the instance of its class believed at the
%   same place (the robot put it down there, or saw it there before), if one is not matched
%   yet (in Created or Updated).
track_at_place(Class, X-Y-Z, C0, U0, I) :-
    place_of_point(X-Y-Z, P),
    rdf(I, rdf:type, Class), rdf(I, ap:knowledgeSource, literal(perception)),
    \+ memberchk(I, C0), \+ memberchk(I, U0), \+ held(I),
    place_of(I, P), !.

place_of_point(X-Y-_, P) :-
    place_margin_m(M),
    findall(D-Q, ( map_place(Q), position_of(Q, QX-QY-_),
                   D is sqrt((X - QX)**2 + (Y - QY)**2),
                   ( size_of(Q, L-W-_) -> Half is sqrt(L*L + W*W) / 2 ; Half = 0.0 ),
                   D =< Half + M ),
            Ds),
    Ds \== [], min_member(_-P, Ds).

%!  closed_around(+Object, -Container) is semidet.
%   A closed container of the map whose footprint holds the object's believed position (someone
%   shut it since the object was seen there, or the robot did).
closed_around(O, K) :-
    \+ map_place(O), position_of(O, X-Y-Z),
    map_place(K), rdf(K, ap:containerState, ap:'ClosedState'),
    position_of(K, KX-KY-KZ),
    DX is X - KX, DY is Y - KY,
    (   size_of(K, L-W-H)
    ->  Z =< KZ + H / 2 + 0.02,     % not on its lid
        ( number_of(K, ap:yawRad, Yaw) -> true ; Yaw = 0.0 ),
        LX is cos(Yaw) * DX + sin(Yaw) * DY, LY is -sin(Yaw) * DX + cos(Yaw) * DY,
        abs(LX) =< L / 2, abs(LY) =< W / 2
    ;   sqrt(DX * DX + DY * DY) =< 0.10   % a map place without a size: at its centre
    ), !.
