/*  Names, class reasoning and small helpers shared by every other rule file.  */

abox_graph(map).
abox_graph(perception).
abox_graph(state).
abox_graph(tasks).
abox_graph(user).

kb_error(Code, Format, Args) :-
    format(string(Message), Format, Args),
    throw(kb_error(Code, Message, "")).
kb_error(Code, Format, Args, Hint0) :-
    format(string(Message), Format, Args),
    (   Hint0 = HF-HA -> format(string(Hint), HF, HA) ; Hint = Hint0 ),
    throw(kb_error(Code, Message, Hint)).

%!  iri_name(?IRI, ?Name) is det.
%   Local name for IRIs in the artprof namespace, the full IRI otherwise.
iri_name(IRI, Name) :-
    atom(IRI), !,
    (   rdf_global_id(ap:Local, IRI) -> Name = Local ; Name = IRI ).

%!  name_iri(+Name, -IRI) is det.
%   Accepts `Apple`, `ap:Apple`, any registered `prefix:Local`, or a full IRI.
name_iri(Name, IRI) :-
    (   string(Name) -> atom_string(A, Name) ; A = Name ),
    (   sub_atom(A, _, _, _, '://') -> IRI = A
    ;   sub_atom(A, B, 1, _, ':'),
        sub_atom(A, 0, B, _, Prefix),
        rdf_current_prefix(Prefix, _)
    ->  B1 is B + 1, sub_atom(A, B1, _, 0, Local),
        rdf_global_id(Prefix:Local, IRI)
    ;   rdf_global_id(ap:A, IRI)
    ).

is_class(IRI) :- rdf(IRI, rdf:type, owl:'Class'), !.

known_class(Name, IRI) :-
    name_iri(Name, IRI),
    (   is_class(IRI) -> true
    ;   closest_names(Name, class, Hint),
        kb_error(unknown_name, "~w is not a class the ontology knows", [Name], Hint)
    ).

is_individual(IRI) :-
    rdf(IRI, rdf:type, T),
    \+ rdf_equal(T, owl:'Class'), \+ rdf_equal(T, owl:'ObjectProperty'), \+ rdf_equal(T, owl:'DatatypeProperty'),
    \+ rdf_equal(T, owl:'AnnotationProperty'), \+ rdf_equal(T, owl:'Ontology'), \+ rdf_equal(T, owl:'Restriction'), !.

known_individual(Name, IRI) :-
    name_iri(Name, IRI),
    (   is_individual(IRI) -> true
    ;   closest_names(Name, individual, Hint),
        kb_error(unknown_name, "~w is not an individual the knowledge base knows", [Name], Hint)
    ).

%!  class_or_individual(+Name, -IRI, -Kind) is det.
class_or_individual(Name, IRI, Kind) :-
    name_iri(Name, IRI),
    (   is_class(IRI) -> Kind = class
    ;   is_individual(IRI) -> Kind = individual
    ;   closest_names(Name, any, Hint),
        kb_error(unknown_name, "~w is neither a class nor an individual the knowledge base knows",
                 [Name], Hint)
    ).

%   A hint listing the names that exist (of objects, for classes).
closest_names(_, class, Hint) :- !,
    findall(N, (rdfs_subclass_of(C, ap:'Object'), \+ rdf_equal(C, ap:'Object'), iri_name(C, N)), Ns0),
    sort(Ns0, Ns), atomic_list_concat(Ns, ', ', Known),
    format(string(Hint), "known object classes: ~w", [Known]).
closest_names(Name, any, Hint) :- !,
    closest_names(Name, class, H1),
    closest_names(Name, individual, H2),
    format(string(Hint), "~w; ~w", [H1, H2]).
closest_names(_, _, Hint) :-
    findall(N, (abox_graph(G), rdf(I, rdf:type, _, G), iri_name(I, N)), Ns0),
    sort(Ns0, Ns), atomic_list_concat(Ns, ', ', Known),
    format(string(Hint), "known individuals: ~w", [Known]).

%!  instance_of(?Individual, ?Class) is nondet.
%   ABox individuals of Class or any subclass (Fruit gives apples and bananas).
instance_of(I, C) :-
    (   nonvar(C)
    ->  rdfs_subclass_of(T, C),          % indexed: the class's subclasses, then their members
        rdf(I, rdf:type, T, G)
    ;   rdf(I, rdf:type, T, G),
        rdfs_subclass_of(T, C)
    ),
    abox_graph(G).

subclass_of(C, D) :- rdfs_subclass_of(C, D).

%!  class_feature(+Class, ?Property, ?Value) is nondet.
%   hasValue restrictions on Class or its superclasses (shape, material, typical sizes, effects).
%   TBox lookups are cached per class; loading an ontology clears the cache.
class_feature(C, P, V) :-
    class_restrictions(C, Rs),
    member(has(P, V), Rs).

%!  class_some(+Class, ?Property, ?Filler) is nondet.
%   someValuesFrom restrictions on Class or its superclasses.
class_some(C, P, F) :-
    class_restrictions(C, Rs),
    member(some(P, F), Rs).

:- dynamic restriction_cache/2.

class_restrictions(C, Rs) :-
    (   restriction_cache(C, Rs0) -> Rs = Rs0
    ;   findall(R, class_restriction(C, R), Rs),
        assertz(restriction_cache(C, Rs))
    ).

class_restriction(C, has(P, V)) :-
    rdfs_subclass_of(C, R), rdf_is_bnode(R),
    rdf(R, owl:onProperty, P), rdf(R, owl:hasValue, V0),
    literal_value(V0, V).
class_restriction(C, some(P, F)) :-
    rdfs_subclass_of(C, R), rdf_is_bnode(R),
    rdf(R, owl:onProperty, P), rdf(R, owl:someValuesFrom, F).

clear_tbox_caches :-
    retractall(restriction_cache(_, _)),
    retractall(operator_cache(_, _, _, _)).

%   The most specific filler of a someValuesFrom restriction (TakeAnAppleToPlate: Apple).
most_specific_some(C, P, F) :-
    findall(F0, class_some(C, P, F0), Fs0),
    sort(Fs0, Fs),
    member(F, Fs),
    \+ ( member(G, Fs), G \== F, rdfs_subclass_of(G, F) ), !.

literal_value(literal(type(_, V0)), V) :- !,
    (   atom(V0), atom_number(V0, N) -> V = N ; V = V0 ).
literal_value(literal(lang(_, V)), V) :- !.
literal_value(literal(V), V) :- !.
literal_value(V, V).

%   Datatype value of a property on an individual (first one).
value_of(S, P, V) :- rdf(S, P, O), !, literal_value(O, V).

number_of(S, P, V) :-
    value_of(S, P, V0),
    (   number(V0) -> V = V0 ; atom_number(V0, V) ).

%   The most specific rdf:type of an individual.
most_specific_type(I, T) :-
    findall(T0, (rdf(I, rdf:type, T0), \+ rdf_equal(T0, owl:'NamedIndividual')), Ts0),
    sort(Ts0, Ts),
    member(T, Ts),
    \+ ( member(U, Ts), U \== T, rdfs_subclass_of(U, T) ), !.

set_value(S, P, O, G) :-
    rdf_retractall(S, P, _, G),
    rdf_assert(S, P, O, G).

set_number(S, P, N, G) :-
    V is float(N),
    set_value(S, P, literal(type(xsd:double, V)), G).

set_string(S, P, Str, G) :-
    atom_string(A, Str),
    set_value(S, P, literal(A), G).

set_bool(S, P, B, G) :-
    set_value(S, P, literal(type(xsd:boolean, B)), G).

truthy(true).
truthy('true').

%   A fresh individual name: ap:<Base>_<NNN> for tasks, ap:<base>_<N> for objects.
%   A counter per base name keeps this O(1); it restarts with each new world (map load).
:- dynamic name_counter/2.

fresh_individual(Base, Width, IRI) :-
    (   name_counter(Base, N0) -> true ; N0 = 1 ),
    between(N0, inf, N),
    (   Width > 0 -> format(atom(Local), "~w_~|~`0t~d~*+", [Base, N, Width])
    ;   format(atom(Local), "~w_~d", [Base, N])
    ),
    rdf_global_id(ap:Local, IRI),
    \+ rdf(IRI, _, _), !,
    N1 is N + 1,
    retractall(name_counter(Base, _)),
    assertz(name_counter(Base, N1)).

position_of(I, X-Y-Z) :-
    number_of(I, ap:positionXM, X),
    number_of(I, ap:positionYM, Y),
    number_of(I, ap:positionZM, Z).

size_of(I, L-W-H) :-
    number_of(I, ap:lengthM, L),
    number_of(I, ap:widthM, W),
    number_of(I, ap:heightM, H).
