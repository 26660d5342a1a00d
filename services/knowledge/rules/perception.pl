:- module(kb_perception, [
    ingest_batch/2,
    ingest_state/1,
    outcome_stamp/1,
    load_map/1,
    instance_json/2,
    move_to_cell_of/2,
    clear_released/1
]).

/** <module> The ABox from perception, the robot's state and the prior map (paper 3, Fig. 7)

A detection of a known class becomes (or updates) an object instance with ID, class, size and
material (from its class), linked to a timestamped perception instance with its pose;
latestDetection points at the newest. Instances are tracked across frames by class and
distance, so the same apple stays one instance; an object not seen where the camera looked
is marked visible=false, never deleted. Each object keeps its newest ten detections, in ten
perception-instance slots reused in turn (`apple_1_det_1` .. `apple_1_det_10`, each with its
own stamp and `detectionNumber`): fresh names per detection would grow the triple store's
resource table without bound.
*/

:- include(libraries).
:- use_module(names, [
    class_feature/3, fresh_individual/3, held/1, iri_name/2, is_class/1, is_individual/1,
    kb_error/3, known_class/2, most_specific_type/2, name_iri/2, number_of/3, position_of/2,
    released/1, reset_name_counters/0, robot/1, robot_xy/2, set_bool/4, set_number/4, set_value/4,
    size_of/2, value_of/3, visible/1
]).
:- use_module(battery, [load_battery/1]).
:- use_module(carried, [
    carried_map_entity/1, merge_missed/2, relocated/1
]).
:- use_module(places, [
    closed_around/2, in_view_within/3, mark_observed/1, mark_unseen_at_places/3,
    track_at_place/5
]).

:- rdf_meta
    assert_number(r, r, +).

track_radius_m(0.20).
hidden_track_radius_m(0.60).
kept_detections(10).
open_fraction(0.8).
unseen_misses(2).

% ---------------------------------------------------------------------------- detections

%!  ingest_batch(+Batch:dict, -Summary:dict) is det.
%   Two passes: first every detection that is plainly of a known instance (one close by, the
%   held one, the one at the same place), then the rest, which may re-anchor an instance that
%   moved (a slip, a push) before a new one is made.
ingest_batch(B, _{created: NC, updated: NU, unknown_labels: Unknown, unseen: NH}) :-
    foldl(ingest_detection(B, first), B.detections, s([], [], [], []), s(C1, U1, K1, Later0)),
    reverse(Later0, Later),
    foldl(ingest_detection(B, second), Later, s(C1, U1, K1, []), s(Created, Updated, Unk, _)),
    append(Created, Updated, Matched),
    mark_observed(B),
    mark_unseen(B, Matched, Unseen0),
    mark_unseen_at_places(B, Matched, Unseen1),
    append(Unseen0, Unseen1, Unseen),
    merge_missed(B.stamp_s, Merged),   % a plate missed where the map put it, seen elsewhere
    forall(member(K, Merged), retractall(object_cell(_, _, _, K))),
    (   Unseen \== []   % something vanished: what frames covered before may hold it now
    ->  rdf_retractall(_, ap:coveredCellsMask, _, perception),
        mark_observed(B)
    ;   true
    ),
    length(Created, NC), length(Updated, NU), length(Unseen, NH),
    sort(Unk, Unknown).

ingest_detection(B, Pass, D, s(C0, U0, K0, L0), s(C, U, K, L)) :-
    name_iri(D.label, Class),
    (   \+ is_class(Class)
    ->  C = C0, U = U0, K = [D.label|K0], L = L0
    ;   D.position_m == null
    ->  C = C0, U = U0, K = K0, L = L0      % no depth support: nothing to place
    ;   D.position_m = [X, Y, Z],
        K = K0,
        (   map_entity_seen(Class, X-Y-Z, I)
        ->  C = C0, U = [I|U0], L = L0,
            ( relocated(I) -> Src = relocated ; Src = map ),
            record_detection(I, B.stamp_s, B.camera, D, X-Y-Z, Src)
        ;   fixed_map_class(Class)
        ->  C = C0, U = U0, L = L0              % none of the map's is there: a misdetection
        ;   track(Pass, B, Class, X-Y-Z, C0, U0, I)
        ->  C = C0, U = [I|U0], L = L0,
            record_perceived(I, B, D, Class, X-Y-Z)
        ;   Pass == first
        ->  C = C0, U = U0, L = [D|L0]         % decided once the plain matches are known
        ;   mislabelled(Class, X-Y-Z, C0, U0, J)
        ->  C = C0, U = [J|U0], L = L0         % that object, seen under another label
        ;   new_object(Class, I), C = [I|C0], U = U0, L = L0,
            record_perceived(I, B, D, Class, X-Y-Z)
        )
    ).

record_perceived(I, B, D, Class, P) :-
    record_detection(I, B.stamp_s, B.camera, D, P, perception),
    (   B.get(observed_places, []) \== []     % a place-level sensor: one reading confirms
    ->  set_bool(I, ap:seenByPlaceSensor, true, perception)
    ;   true
    ),
    move_to_cell(Class, I, P),
    clear_released(I).

%   The instance this detection is of: a visible one nearby, the held one, (for a place-level
%   sensor) the one believed at the same place, or a hidden one nearby. Candidates come from a
%   grid over the floor, so tracking costs the same with 10 or 10,000 objects in the ABox.
track(first, _, Class, P, C0, U0, I) :-
    nearby(Class, P, C0, U0, Near),
    track_radius_m(R),
    include({R}/[Dd-J]>>(Dd =< R, visible(J)), Near, Close),
    Close \== [], !,
    min_member(_-I, Close).
track(first, _, Class, _, C0, U0, I) :-
    robot(Rb), rdf(Rb, ap:holdsObject, I), rdf(I, rdf:type, Class),
    \+ memberchk(I, C0), \+ memberchk(I, U0), !.
track(first, B, Class, P, C0, U0, I) :-
    B.get(observed_places, []) \== [],
    track_at_place(Class, P, C0, U0, I), !.
%   Second pass: what the robot is lifting. Its fingers sense an object the knowledge base has
%   not been told it holds (a pick still running: its outcome comes when the arm is back in the
%   carry pose), so a detection near the robot is the instance of the class that lay near the
%   robot, not a new object: the lift moves it farther between frames than tracking follows.
track(second, _, Class, X-Y-Z, C0, U0, I) :-
    lifting_unknown,
    robot_xy(RX, RY),
    release_radius_m(R),
    sqrt((X - RX)**2 + (Y - RY)**2) =< R,
    findall(D-J, ( rdf(J, rdf:type, Class), rdf(J, ap:knowledgeSource, literal(perception)),
                   \+ memberchk(J, C0), \+ memberchk(J, U0), \+ released(J),
                   position_of(J, JX-JY-JZ),
                   sqrt((JX - RX)**2 + (JY - RY)**2) =< R,
                   dist3(X-Y-Z, JX-JY-JZ, D) ), Lifted),
    Lifted \== [], !,
    min_member(_-I, Lifted).
%   Second pass: what the robot just let go of, if the detection is near where it let go.
track(second, _, Class, X-Y-_, C0, U0, I) :-
    release_radius_m(R),
    findall(T-J, ( rdf(J, rdf:type, Class), number_of(J, ap:releasedAtS, T),
                   \+ memberchk(J, C0), \+ memberchk(J, U0),
                   number_of(J, ap:releasedXM, RX), number_of(J, ap:releasedYM, RY),
                   sqrt((X - RX)**2 + (Y - RY)**2) =< R ), Released),
    Released \== [], !,
    max_member(_-I, Released).
%   Second pass: an instance of the class nearby that this reading should have shown where it
%   was believed (hidden, or in view of this frame) moved here: the same object, re-anchored.
track(second, B, Class, P, C0, U0, I) :-
    nearby(Class, P, C0, U0, Near),
    hidden_track_radius_m(R),
    include({R, B}/[Dd-J]>>(Dd =< R, \+ held(J), ( \+ visible(J) ; believed_in_view(B, J) )),
            Near, Close),
    Close \== [],
    min_member(_-I, Close).

%   A detection nothing tracks whose centre lies inside a visible perceived object of another
%   class (its box, grown by mislabel_margin_m/1) is that object under a wrong label (a cup taken
%   for a plate from one angle), not a new object inside it: the object counts as seen and keeps
%   its class and pose. Things that rest on or beside one another have centres outside each
%   other's boxes (an apple on a plate sits above the plate's).
mislabelled(Class, X-Y-Z, C0, U0, J) :-
    mislabel_margin_m(M),
    cell_of(X-Y-Z, CX, CY),
    findall(D-J0, ( between(-1, 1, DX), between(-1, 1, DY),
                    NX is CX + DX, NY is CY + DY,
                    object_cell(Other, NX, NY, J0), Other \== Class,
                    \+ memberchk(J0, C0), \+ memberchk(J0, U0),
                    rdf(J0, ap:knowledgeSource, literal(perception)),
                    visible(J0), \+ held(J0),
                    position_of(J0, JX-JY-JZ), size_of(J0, L-_-H),
                    D is sqrt((X - JX)**2 + (Y - JY)**2),
                    D =< L / 2 + M, abs(Z - JZ) =< H / 2 + M ), Inside),
    Inside \== [],
    min_member(_-J, Inside).

mislabel_margin_m(0.02).

%   The gripper senses an object between its fingers and the knowledge base knows of none held.
lifting_unknown :-
    robot(Rb),
    rdf(Rb, ap:gripperHolding, literal(type(_, true))),
    \+ rdf(Rb, ap:holdsObject, _).

believed_in_view(B, J) :-
    is_list(B.get(world_T_camera, null)), is_list(B.get(intrinsics, null)),
    position_of(J, Pos), in_view(B, Pos).

%   The tracking grid: object_cell(Class, CellX, CellY, Instance). An index kept in step with
%   the instances' positions where they change (move_to_cell/3), not a table: it is updated as
%   objects move, and a table over position_of/2 would need invalidating at every detection.
:- dynamic object_cell/4.

cell_size_m(0.6).

cell_of(X-Y-_, CX, CY) :-
    cell_size_m(S), CX is floor(X / S), CY is floor(Y / S).

nearby(Class, P, C0, U0, Near) :-
    cell_of(P, CX, CY),
    findall(D-J, ( between(-1, 1, DX), between(-1, 1, DY),
                   NX is CX + DX, NY is CY + DY,
                   object_cell(Class, NX, NY, J),
                   \+ memberchk(J, C0), \+ memberchk(J, U0),
                   position_of(J, Q), dist3(P, Q, D) ), Near).

move_to_cell(Class, I, P) :-
    retractall(object_cell(_, _, _, I)),
    cell_of(P, CX, CY),
    assertz(object_cell(Class, CX, CY, I)).

%!  move_to_cell_of(+Instance, +Point) is det.
%   Keep the tracking grid in step with an instance that was moved (believed put down at a
%   place).
move_to_cell_of(I, P) :-
    (   most_specific_type(I, Class) -> move_to_cell(Class, I, P) ; true ).

dist3(X1-Y1-Z1, X2-Y2-Z2, D) :- D is sqrt((X1-X2)**2 + (Y1-Y2)**2 + (Z1-Z2)**2).

new_object(Class, I) :-
    iri_name(Class, CN), snake_case(CN, Base),
    fresh_individual(Base, 0, I),
    rdf_assert(I, rdf:type, Class, perception),
    rdf_assert(I, rdf:type, owl:'NamedIndividual', perception),
    rdf_assert(I, ap:knowledgeSource, literal(perception), perception),
    (   class_feature(Class, ap:shapeOfObject, S) -> rdf_assert(I, ap:shapeOfObject, S, perception) ; true ),
    (   class_feature(Class, ap:materialOfObject, M) -> rdf_assert(I, ap:materialOfObject, M, perception) ; true ).

snake_case(Name, Snake) :-
    atom_codes(Name, Cs),
    phrase(snake(Cs, true), Out),
    atom_codes(Snake, Out).

snake([], _) --> [].
snake([C|Cs], First) -->
    (   { code_type(C, upper(L)) }
    ->  ( { First == true } -> [L] ; "_", [L] )
    ;   [C]
    ),
    snake(Cs, false).

%   A detection of something the prior map already holds (the plate, the box) is that map
%   entity seen: its perception instance is recorded, its pose stays the map's.
map_entity_seen(Class, P, I) :-
    map_match_radius_m(R),
    findall(Dist-J, ( rdf(J, rdf:type, Class, map), position_of(J, Q), dist3(P, Q, Dist),
                      Dist =< R ), Near),
    Near \== [],
    min_member(_-I, Near).

map_match_radius_m(0.5).

%!  fixed_map_class(+Class) is semidet.
%   The prior map holds the things of Class and people do not carry them about (a box, a
%   cabinet, a table: not movedByPeople). A detection of it that is none of the map's
%   (map_entity_seen/3 failed) is a misdetection, another piece of furniture taken for one from
%   an odd angle: it makes no instance. Such a phantom would stand where it is not and pass
%   for what is seen inside it (mislabelled/5: a plate on a table taken for a cabinet, missed).
fixed_map_class(Class) :-
    once(rdf(_, rdf:type, Class, map)),
    \+ class_feature(Class, ap:movedByPeople, true).

record_detection(I, Stamp, Camera, D, X-Y-Z, Source) :-
    (   number_of(I, ap:detectionCount, N0) -> true ; N0 = 0 ),
    N is truncate(N0) + 1,
    iri_name(I, IN),
    kept_detections(K),
    Slot is (N - 1) mod K + 1,
    format(atom(PL), "~w_det_~d", [IN, Slot]),
    rdf_global_id(ap:PL, P),
    rdf_retractall(P, _, _, perception),
    rdf_assert(P, rdf:type, ap:'PerceptionInstance', perception),
    assert_number(P, ap:detectionNumber, N),
    rdf_assert(P, ap:perceptionOf, I, perception),
    assert_number(P, ap:stampS, Stamp),
    assert_number(P, ap:positionXM, X), assert_number(P, ap:positionYM, Y), assert_number(P, ap:positionZM, Z),
    assert_number(P, ap:confidence, D.score),
    atom_string(CamA, Camera), rdf_assert(P, ap:cameraName, literal(CamA), perception),
    set_value(I, ap:latestDetection, P, perception),
    set_number(I, ap:detectionCount, N, perception),
    % the detection keeps what was measured; only a perception instance takes it as its own
    % (a map entity's pose and size stay the map's; one seen off the map takes the pose)
    (   memberchk(Source, [perception, relocated]), \+ fuses(I, X-Y-Z)
    ->  set_number(I, ap:fusedSince, N, perception)
    ;   true
    ),
    Size = [ap:lengthM, ap:widthM, ap:heightM],
    (   D.size_m = [L, W, H]
    ->  assert_number(P, ap:lengthM, L), assert_number(P, ap:widthM, W), assert_number(P, ap:heightM, H),
        (   Source == perception
        ->  recent_median(I, IN, N, Size, [L, W, H], [ML, MW, MH]),
            set_number(I, ap:lengthM, ML, perception),
            set_number(I, ap:widthM, MW, perception),
            set_number(I, ap:heightM, MH, perception)
        ;   true
        )
    ;   true
    ),
    (   memberchk(Source, [perception, relocated])
    ->  set_number(I, ap:stampS, Stamp, perception),
        recent_median(I, IN, N, [ap:positionXM, ap:positionYM, ap:positionZM], [X, Y, Z],
                      [MX, MY, MZ]),
        set_number(I, ap:positionXM, MX, perception),
        set_number(I, ap:positionYM, MY, perception),
        set_number(I, ap:positionZM, MZ, perception)
    ;   true
    ),
    rdf_retractall(I, ap:visible, _, perception),
    rdf_retractall(I, ap:missCount, _, perception),
    rdf_retractall(I, ap:notSeenSinceS, _, perception).

assert_number(S, P, V) :- F is float(V), rdf_assert(S, P, literal(type(xsd:double, F)), perception).

%   recent_median(+Instance, +InstanceName, +N, +Properties, +Latest, -Medians): per property,
%   the median over detections N-4..N of the instance (those still kept, since its fusedSince,
%   that have the properties), Latest being detection N's values; for its position and size. A stereo camera's depth now and then puts one frame's object
%   centimetres off (a noisy cap fitted to the wrong sphere); the median of five takes no single
%   frame's word for where a resting object is, and follows one pushed along two frames late
%   (0.2 s at 10 Hz). What moves otherwise (lifted, held, let go, re-anchored, or a jump beyond
%   the track radius) takes the latest detection at once and starts the window again (fuses/2).
fuses(I, X-Y-Z) :-
    visible(I), \+ held(I), \+ released(I), \+ lifting_unknown,
    position_of(I, PX-PY-PZ),
    track_radius_m(R),
    dist3(X-Y-Z, PX-PY-PZ, D), D =< R.

recent_median(I, IN, N, Props, Latest, Medians) :-
    kept_detections(K),
    recent_detections(R),
    (   number_of(I, ap:fusedSince, S0) -> Since is truncate(S0) ; Since = 1 ),
    First is max(Since, N - min(K, R) + 1),
    findall(Vs,
            ( between(First, N, J),
              (   J =:= N
              ->  Vs = Latest
              ;   Slot is (J - 1) mod K + 1,
                  format(atom(PL), "~w_det_~d", [IN, Slot]),
                  rdf_global_id(ap:PL, P),
                  number_of(P, ap:detectionNumber, J0), J0 =:= J,
                  maplist(number_of(P), Props, Vs)
              ) ),
            Rows),
    columns_median(Props, 1, Rows, Medians).

columns_median([], _, _, []).
columns_median([_|Ps], C, Rows, [M|Ms]) :-
    findall(V, ( member(Row, Rows), nth1(C, Row, V) ), Vs),
    median(Vs, M),
    C1 is C + 1,
    columns_median(Ps, C1, Rows, Ms).

recent_detections(5).

median(Vs, M) :-
    msort(Vs, S), length(S, L),
    (   L mod 2 =:= 1
    ->  Mid is L // 2, nth0(Mid, S, M)
    ;   Hi is L // 2, Lo is Hi - 1, nth0(Lo, S, A), nth0(Hi, S, B), M is (A + B) / 2
    ).

%   Visible instances the camera looked at but did not see are marked, not deleted; so is a
%   map entity people carry about (a plate: carried.pl).
mark_unseen(B, Matched, Unseen) :-
    (   is_list(B.get(world_T_camera, null)), is_list(B.get(intrinsics, null))
    ->  findall(I, ( ( rdf(I, ap:knowledgeSource, literal(perception), perception)
                     ; carried_map_entity(I) ),
                     visible(I),
                     \+ memberchk(I, Matched), \+ held(I), \+ released(I),
                     position_of(I, P), in_view(B, P), wholly_in_view(B, I, P),
                     \+ shut_in(I) ), Cands),
        foldl(miss(B), Cands, [], Unseen)
    ;   Unseen = []
    ).

miss(B, I, Acc, Out) :-
    Stamp = B.stamp_s,
    (   number_of(I, ap:missCount, M0) -> true ; M0 = 0 ),
    M is truncate(M0) + 1,
    misses_allowed(B, I, Limit),
    (   M >= Limit
    ->  set_bool(I, ap:visible, false, perception),
        set_number(I, ap:notSeenSinceS, Stamp, perception),
        rdf_retractall(I, ap:missCount, _, perception),
        Out = [I|Acc]
    ;   set_number(I, ap:missCount, M, perception),
        Out = Acc
    ).

%   How many frames in a row must miss I: two (a detector misses a small thing in one frame now
%   and then), one for a plate the map puts within close_miss_range_m/1 of the camera (big, at
%   close range: the robot drove there to set something on it, and is not to set it on the bare
%   table).
misses_allowed(B, I, Limit) :-
    (   carried_map_entity(I), camera_xyz(B, C), position_of(I, P), dist3(C, P, D),
        close_miss_range_m(R), D =< R
    ->  Limit = 1
    ;   unseen_misses(Limit)
    ).

camera_xyz(B, X-Y-Z) :-
    B.world_T_camera = [_, _, _, X, _, _, _, Y, _, _, _, Z|_].

close_miss_range_m(2.0).

%   In a closed container whose lid or front hides what is inside: a frame that does not show
%   it has not missed it (the lid closed over it; it is still there).
shut_in(I) :-
    closed_around(I, K), most_specific_type(K, KT),
    class_feature(KT, ap:hidesContentsWhenClosed, true).

%   Whether a world point projects inside the frame, in front of the camera (<= 4 m).
in_view(B, Pos) :- in_view_within(B, Pos, 4.0).

%!  wholly_in_view(+Batch, +I, +Pos) is semidet.
%   A map entity people carry about (a plate) is missed only by a frame that shows all of its
%   top: four points of its rim (half its length along x, half its width along y, on its
%   top) as well as its centre project into the image, none behind the robot's own body. One
%   close frame is enough to miss it (misses_allowed/3); in one CI run of scene 4 with a
%   battery the plate was missed on its own table right after the pick, most likely in a frame
%   where the arm lifting the apple hid all but its centre (inferred: the frame was not kept).
%   A perceived object is small: its centre stands for it.
wholly_in_view(B, I, X-Y-Z) :-
    (   carried_map_entity(I), footprint_m(I, L-W-H)
    ->  HX is L / 2, HY is W / 2, ZT is Z + H / 2,
        forall(member(DX-DY, [HX-0, -HX-0, 0-HY, 0-(-HY)]),
               ( PX is X + DX, PY is Y + DY, in_view(B, PX-PY-ZT) ))
    ;   true
    ).

%   Its size from the map, else its class's typical one.
footprint_m(I, L-W-H) :- size_of(I, L-W-H), !.
footprint_m(I, L-W-H) :-
    most_specific_type(I, C),
    class_feature(C, ap:typicalLengthCm, Lc), class_feature(C, ap:typicalWidthCm, Wc),
    class_feature(C, ap:typicalHeightCm, Hc),
    L is Lc / 100, W is Wc / 100, H is Hc / 100.

% ---------------------------------------------------------------------------- robot state

%!  ingest_state(+State:dict) is det.
%   The robot's state (executor/state): base pose, gripper sensing, place and room, container
%   articulations (open from open_fraction/1 of the joint range).
ingest_state(S) :-
    robot(R),
    (   sent_before_outcome(R, S.stamp_s)
    ->  true        % older than what the last outcome asserted: it would undo it
    ;   (   number_of(R, ap:stampS, Last), S.stamp_s < Last
        ->  rdf_retractall(R, ap:outcomeStampS, _, state)   % the clock went back: a new world
        ;   true
        ),
        ingest_fresh_state(R, S)
    ).

%!  outcome_stamp(+StampS) is det.
%   An action's outcome was applied; it ended at StampS on the executor's clock (0: unknown).
outcome_stamp(T) :-
    (   number(T), T > 0
    ->  robot(R), set_number(R, ap:outcomeStampS, T, state)
    ;   true
    ).

%   A state stamped before the last outcome's end, on a clock that did not go back since. The
%   executor publishes each action's end state before it replies, but state and outcome reach
%   the knowledge base on different channels, each on a thread of its own, and after a stalled
%   link the queued states of the action arrive after its outcome.
sent_before_outcome(R, T) :-
    number_of(R, ap:outcomeStampS, End), T < End,
    \+ ( number_of(R, ap:stampS, Last), T < Last ).

%   The last state received: a new map (which starts a new world of beliefs) keeps the robot's
%   own pose and battery from it (robot_own_state/2), as the executor streams its state only at
%   its rate (PyRoboSim 10 Hz) and the first precondition check may come before the next one.
%   What the state says of the world (containers, what is held) waits for the next state.
:- dynamic last_state/1.

ingest_fresh_state(R, S) :-
    retractall(last_state(_)), assertz(last_state(S)),
    robot_own_state(R, S),
    (   S.get(gripper_holding) == true -> B = true ; B = false ),
    set_bool(R, ap:gripperHolding, B, state),
    rdf_retractall(R, ap:atPlace, _, state),
    rdf_retractall(R, ap:inRoom, _, state),
    (   S.get(location, "") \== "", name_iri(S.location, LI), is_individual(LI)
    ->  rdf_assert(R, ap:atPlace, LI, state)
    ;   true
    ),
    (   S.get(room, "") \== "", name_iri(S.room, RI), is_individual(RI)
    ->  rdf_assert(R, ap:inRoom, RI, state)
    ;   true
    ),
    % the gripper's own sensing wins: empty fingers hold nothing, whatever was believed (a state
    % older than the last outcome never gets here: ingest_state/1)
    (   B == false -> release_held(R, S)
    ;   \+ rdf(R, ap:holdsObject, _), regrasped(S.stamp_s, O)
    ->  rdf_assert(R, ap:holdsObject, O, state), clear_released(O)
    ;   true
    ),
    open_fraction(Open),
    dict_pairs(S.get(articulations, _{}), _, Arts),
    forall(( member(K-F, Arts), name_iri(K, KI), is_individual(KI) ),
           (   set_number(KI, ap:openFraction, F, state),
               (   F >= Open -> set_value(KI, ap:containerState, ap:'OpenState', state)
               ;   set_value(KI, ap:containerState, ap:'ClosedState', state)
               )
           )).

robot_own_state(R, S) :-
    set_number(R, ap:positionXM, S.base_x_m, state),
    set_number(R, ap:positionYM, S.base_y_m, state),
    set_number(R, ap:positionZM, 0.0, state),
    set_number(R, ap:yawRad, S.base_yaw_rad, state),
    set_number(R, ap:stampS, S.stamp_s, state),
    (   number(S.get(battery_pct, null)) -> set_number(R, ap:batteryLevelPct, S.battery_pct, state)
    ;   rdf_retractall(R, ap:batteryLevelPct, _)
    ),
    robot_status(S, Local),
    rdf_global_id(ap:Local, Status),
    set_value(R, ap:robotStatus, Status, state).

%   Paper Figure 2's status of the robot, from what its state says.
robot_status(S, St) :-
    (   S.get(current_action, "") == "charge" -> St = 'ChargingStatus'
    ;   number(S.get(battery_pct, null)), S.battery_pct =< 0.0 -> St = 'ShutdownStatus'
    ;   S.get(busy, false) == true -> St = 'WorkingStatus'
    ;   St = 'IdleStatus'
    ).

%   Let go of what the robot held: it is where the hand was, which the knowledge base does not
%   know better than "near the robot, just now". The next detection of its class near there that
%   nothing else explains is it (track/7, second pass), and a put-down's outcome is about it.
release_held(R, S) :-
    forall(rdf(R, ap:holdsObject, O),
           (   set_number(O, ap:releasedAtS, S.stamp_s, perception),
               set_number(O, ap:releasedXM, S.base_x_m, perception),
               set_number(O, ap:releasedYM, S.base_y_m, perception),
               rdf_retractall(O, ap:visible, _, perception),
               rdf_retractall(O, ap:missCount, _, perception)
           )),
    rdf_retractall(R, ap:holdsObject, _).

%   The gripper senses an object again, the knowledge base believes it holds none, and it let
%   go of one within the last regrasp_window_s and has not seen it since: its fingers only lost
%   touch for a moment (a put-down that could not lower the object), so it still holds that one.
regrasped(T, O) :-
    regrasp_window_s(Win),
    findall(T0-O0, ( number_of(O0, ap:releasedAtS, T0), T - T0 =< Win ), Ts),
    Ts \== [], max_member(_-O, Ts).

regrasp_window_s(5.0).

%!  clear_released(+Instance) is det.
%   Instance is no longer "just let go of" (perception or a put-down placed it).
clear_released(I) :-
    rdf_retractall(I, ap:releasedAtS, _, perception),
    rdf_retractall(I, ap:releasedXM, _, perception),
    rdf_retractall(I, ap:releasedYM, _, perception).

release_radius_m(1.2).

% ---------------------------------------------------------------------------- semantic map

%!  load_map(+Map:dict) is det.
%   Replaces the prior map and starts a new world: earlier perceptions, state and tasks go.
load_map(M) :-
    forall(member(G, [map, perception, state, tasks]), rdf_unload_graph(G)),
    retractall(object_cell(_, _, _, _)),
    reset_name_counters,
    name_iri(M.get(robot, robot_1), R),
    name_iri(M.get(robot_class, 'YouBot'), RC),
    (   is_class(RC) -> true ; kb_error(unknown_name, "robot class ~w is unknown", [RC]) ),
    rdf_assert(R, rdf:type, RC, map),
    rdf_assert(R, rdf:type, owl:'NamedIndividual', map),
    rdf_assert(R, ap:knowledgeSource, literal(robot), map),
    atom_string(SceneA, M.scene),
    rdf_assert(R, ap:mapScene, literal(SceneA), map),
    maplist(check_entity_class, M.entities),
    maplist(load_entity, M.entities),
    load_battery(M.get(battery, null)),
    (   last_state(S) -> robot_own_state(R, S) ; true ).

check_entity_class(E) :- known_class(E.class, _).

load_entity(E) :-
    name_iri(E.id, I), name_iri(E.class, C),
    rdf_assert(I, rdf:type, C, map),
    rdf_assert(I, rdf:type, owl:'NamedIndividual', map),
    rdf_assert(I, ap:knowledgeSource, literal(map), map),
    E.position_m = [X, Y, Z],
    set_number(I, ap:positionXM, X, map),
    set_number(I, ap:positionYM, Y, map),
    set_number(I, ap:positionZM, Z, map),
    set_number(I, ap:yawRad, E.get(yaw_rad, 0.0), map),
    (   E.get(open_offset_m, null) = [OX, OY, OZ], abs(OX) + abs(OY) + abs(OZ) > 0
    ->  set_number(I, ap:openOffsetXM, OX, map), set_number(I, ap:openOffsetYM, OY, map),
        set_number(I, ap:openOffsetZM, OZ, map)
    ;   true
    ),
    (   E.get(size_m, null) = [L, W, H]
    ->  set_number(I, ap:lengthM, L, map), set_number(I, ap:widthM, W, map),
        set_number(I, ap:heightM, H, map)
    ;   true
    ),
    (   class_feature(C, ap:shapeOfObject, S) -> rdf_assert(I, ap:shapeOfObject, S, map) ; true ),
    (   class_feature(C, ap:materialOfObject, Mt) -> rdf_assert(I, ap:materialOfObject, Mt, map) ; true ),
    (   E.get(part_of, null) \== null -> name_iri(E.part_of, P), rdf_assert(I, ap:partOf, P, map) ; true ),
    (   E.get(on, null) \== null -> name_iri(E.on, O), rdf_assert(I, ap:standsOn, O, state) ; true ),
    (   E.get(room, null) \== null -> name_iri(E.room, Rm), rdf_assert(I, ap:inRoom, Rm, map) ; true ),
    (   E.get(charger, false) == true -> rdf_assert(I, rdf:type, ap:'Charger', map) ; true ),
    forall(member(Rn, E.get(connects, [])),
           ( name_iri(Rn, Rc), rdf_assert(I, ap:connectsRoom, Rc, map) )),
    (   E.get(state, null) == "open" -> set_value(I, ap:containerState, ap:'OpenState', state)
    ;   E.get(state, null) == "closed" -> set_value(I, ap:containerState, ap:'ClosedState', state)
    ;   true
    ).

% ---------------------------------------------------------------------------- instance json

%!  instance_json(+Instance, -Json:dict) is det.
%   An instance as the instances endpoint answers it: id, class, source, pose, size, shape and
%   material, visibility, latest detection, container state and what it is part of.
instance_json(I, J) :-
    iri_name(I, Id),
    most_specific_type(I, C), iri_name(C, CN),
    ( value_of(I, ap:knowledgeSource, Src0) -> atom_string(Src0, Src) ; Src = "user" ),
    ( position_of(I, X-Y-Z) -> Pos = [X, Y, Z] ; Pos = null ),
    ( size_of(I, L-W-H) -> Size = [L, W, H] ; Size = null ),
    ( class_feature(C, ap:shapeOfObject, Sh) -> iri_name(Sh, ShN) ; ShN = null ),
    ( class_feature(C, ap:materialOfObject, Mt) -> iri_name(Mt, MtN) ; MtN = null ),
    ( visible(I) -> Vis = true ; Vis = false ),
    ( Src == "perception", number_of(I, ap:stampS, St) -> true ; St = null ),
    ( rdf(I, ap:latestDetection, LD) -> iri_name(LD, LDN) ; LDN = null ),
    ( rdf(I, ap:containerState, ap:'OpenState') -> State = "open"
    ; rdf(I, ap:containerState, ap:'ClosedState') -> State = "closed"
    ; State = null ),
    ( rdf(I, ap:partOf, PO) -> iri_name(PO, PON) ; PON = null ),
    J = _{id: Id, class: CN, source: Src, position_m: Pos, size_m: Size, shape: ShN,
          material: MtN, visible: Vis, stamp_s: St, latest_detection: LDN, state: State,
          part_of: PON}.
