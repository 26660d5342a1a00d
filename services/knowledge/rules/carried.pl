:- module(kb_carried, [
    carried_map_entity/1,
    missed_map_entity/1,
    merge_missed/2,
    relocated/1,
    move_off_map/2,
    merge_seen_elsewhere/3,
    missed_text/2
]).

/** <module> Map entities people carry about: where the sensors show them, not the map

The prior map puts a plate on a table; someone may carry it to another one while the robot works
(issue 27). A map entity whose class people move (movedByPeople, an ontology annotation: a
plate) is believed where the map puts it until the sensors say otherwise:

- **missed**: frames that look where it is believed and do not show it mark it visible=false
  with notSeenSinceS, as a perceived object is (perception.pl's mark_unseen). Its place of
  old stays its last known position, but no action is taken there: a condition about reaching it
  fails with why, and the achiever is a search for its class (conditions.pl);
- **found elsewhere**: a detection of its class that no other instance explains makes a perceived
  instance of it, as any detection does; once that instance is confirmed (seen in two frames:
  a one-frame phantom never moves the plate) and the entity is missed, in either order, the
  instance is the entity seen elsewhere (after each batch ingested): the entity takes the
  instance's position (the map's is retracted), keeps its id and the map's size, and is
  `relocatedAtS`; the instance goes, every task's reference to it turned to the entity. Its
  detections from then on move it (the median of the recent ones). A relocated entity is
  addressed by position, not by its map id (the executor's map still has it where it was:
  `source` perception in a resolve reply).

Entities of other classes (tables, boxes, cabinets) never move off the map.
*/

:- include(libraries).
:- use_module(names, [
    class_feature/3, confirmed/1, iri_name/2, most_specific_type/2, number_of/3,
    position_of/2, set_number/4, visible/1
]).

%!  carried_map_entity(+I) is semidet.
%   I is a map entity of a class people carry about (movedByPeople).
carried_map_entity(I) :-
    rdf(I, ap:knowledgeSource, literal(map)),
    most_specific_type(I, C),
    class_feature(C, ap:movedByPeople, true).

%!  missed_map_entity(+I) is semidet.
%   I is a carried map entity the sensors missed where it was believed, not seen since.
missed_map_entity(I) :-
    carried_map_entity(I), \+ visible(I), number_of(I, ap:notSeenSinceS, _).

%!  relocated(+I) is semidet.
%   I is a map entity the sensors found elsewhere than the map puts it.
relocated(I) :- rdf(I, ap:relocatedAtS, _).

%!  merge_missed(+StampS, -Merged) is det.
%   Every missed carried map entity for which a confirmed instance of its class stands elsewhere
%   becomes that instance (merge_seen_elsewhere/3); Merged lists the instances that went.
merge_missed(Stamp, Merged) :-
    findall(I, missed_map_entity(I), Missed0), sort(Missed0, Missed),
    foldl({Stamp}/[I, Ks0, Ks]>>( merge_seen_elsewhere(I, Stamp, K) -> Ks = [K|Ks0] ; Ks = Ks0 ),
          Missed, [], Merged).

%!  move_off_map(+I, +StampS) is det.
%   I is seen elsewhere from StampS on: its position is no longer the map's, and its detections
%   from before (where the map put it) no longer count towards where it is (fusedSince).
move_off_map(I, Stamp) :-
    forall(member(P, [ap:positionXM, ap:positionYM, ap:positionZM]),
           ( rdf_global_id(P, PI), rdf_retractall(I, PI, _, map) )),
    set_number(I, ap:relocatedAtS, Stamp, perception),
    (   number_of(I, ap:detectionCount, N) -> Next is truncate(N) + 1 ; Next = 1 ),
    set_number(I, ap:fusedSince, Next, perception).

%!  merge_seen_elsewhere(+I, +StampS, -K) is semidet.
%   I, missed, is the visible confirmed instance K of its class that perception made (the latest
%   seen, if several): I takes its position and K goes. Fails when there is none.
merge_seen_elsewhere(I, Stamp, K) :-
    carried_map_entity(I), most_specific_type(I, C),
    findall(S-K, ( rdf(K, rdf:type, C), rdf(K, ap:knowledgeSource, literal(perception)),
                   visible(K), confirmed(K), position_of(K, _),
                   ( number_of(K, ap:stampS, S0) -> S = S0 ; S = 0 ) ), Ks),
    Ks \== [], max_member(_-K, Ks),
    position_of(K, X-Y-Z),
    move_off_map(I, Stamp),
    set_number(I, ap:positionXM, X, perception),
    set_number(I, ap:positionYM, Y, perception),
    set_number(I, ap:positionZM, Z, perception),
    ( number_of(K, ap:stampS, KS) -> set_number(I, ap:stampS, KS, perception) ; true ),
    rdf_retractall(I, ap:visible, _, perception),
    rdf_retractall(I, ap:notSeenSinceS, _, perception),
    rdf_retractall(I, ap:missCount, _, perception),
    forget_instance(K, I).

%   Instance K is I: its detections, its triples and the tasks' references to it go to I.
forget_instance(K, I) :-
    forall(rdf(P, ap:perceptionOf, K), rdf_retractall(P, _, _)),
    forall(rdf(S, Pr, K, G), ( rdf_retractall(S, Pr, K, G), rdf_assert(S, Pr, I, G) )),
    rdf_retractall(K, _, _).

%!  missed_text(+I, -Text) is det.
%   Why I is not acted on where it was believed.
missed_text(I, Text) :-
    iri_name(I, IN),
    number_of(I, ap:notSeenSinceS, T),
    format(string(Text), "~w was not where it was believed (missed there at ~1f s): someone may have moved it",
           [IN, T]).
