:- module(kb_vanished, [
    vanished_text/2
]).

/** <module> What became of an object the robot saw and sees no more

An instance perception made, marked not visible once the sensors looked where it was and did not
see it (notSeenSinceS), is the one a search for its class lost. When the search ends without
finding one, the failure says where the lost one was last seen, when, and every place the
sensors covered since (observedAtS at or after the moment it was missed): the "nowhere" failure
of a world where someone took it away.
*/

:- use_module(library(semweb/rdf_db)).
:- use_module(library(lists)).
:- use_module(library(pairs)).
:- use_module(names, [instance_of/2, iri_name/2, number_of/3, position_of/2, visible/1]).
:- use_module(places, [map_place/1, place_of/2]).

%!  vanished_text(+Class, -Text) is semidet.
%   Of the instances of Class no longer seen, the one lost last: where and when it was last seen
%   and the places looked at since. Fails when no instance of Class was ever lost.
vanished_text(C, Text) :-
    findall(T-I, ( instance_of(I, C), rdf(I, ap:knowledgeSource, literal(perception)),
                   \+ visible(I), number_of(I, ap:notSeenSinceS, T) ),
            Lost),
    Lost \== [], max_member(Missed-I, Lost),
    iri_name(I, IN),
    where_text(I, Where),
    ( number_of(I, ap:stampS, Seen) -> true ; Seen = Missed ),
    findall(S-QN, ( map_place(Q), number_of(Q, ap:observedAtS, S), S >= Missed,
                    iri_name(Q, QN) ), Qs0),
    keysort(Qs0, Qs), pairs_values(Qs, Names0), list_to_set(Names0, Names),
    (   Names == [] -> Since = "none" ; atomic_list_concat(Names, ', ', Since) ),
    format(string(Text),
           "~w is nowhere the robot looked: last seen ~w at ~1f s, missed there at ~1f s; looked at since: ~w",
           [IN, Where, Seen, Missed, Since]).

where_text(I, W) :-
    (   place_of(I, P) -> iri_name(P, PN), format(string(W), "on ~w", [PN])
    ;   position_of(I, X-Y-_) -> format(string(W), "at (~2f, ~2f)", [X, Y])
    ;   W = "somewhere"
    ).
