:- module(kb_names, [
    kb_error/3,
    kb_error/4,
    iri_name/2,
    name_iri/2,
    is_class/1,
    known_class/2,
    is_individual/1,
    class_or_individual/3,
    instance_of/2,
    subclass_of/2,
    class_feature/3,
    class_some/3,
    clear_tbox_caches/0,
    most_specific_some/3,
    literal_value/2,
    value_of/3,
    number_of/3,
    most_specific_type/2,
    set_value/4,
    set_number/4,
    set_string/4,
    set_bool/4,
    truthy/1,
    fresh_individual/3,
    reset_name_counters/0,
    position_of/2,
    size_of/2,
    robot/1,
    robot_class/1,
    robot_xy/2,
    distance_to_robot/2,
    held/1,
    released/1,
    visible/1,
    confirmed/1,
    action_role/1,
    role_property/2
]).

/** <module> Names, class reasoning and the helpers every other rules module shares

Owns the `ap` prefix (registered here, once, for every module), names <-> IRIs, the class
reasoning over the TBox (instance_of/2 through rdfs_subclass_of/2, hasValue and someValuesFrom
restrictions, tabled per class), literal values and the setters the ABox is changed through,
fresh individual names, an entity's position and size, the robot and what it holds, the action
roles, and the kb_error/3,4 exceptions every endpoint turns into an `{"error": ...}` reply.
*/

:- include(libraries).

:- rdf_register_prefix(ap, 'http://artprof.org/ontology#').

% IRIs written as ap:'Local' are expanded at compile time in these arguments, here and in every
% module that imports these predicates.
:- rdf_meta
    class_feature(r, r, o),
    class_some(r, r, r),
    most_specific_some(r, r, r),
    value_of(r, r, -),
    number_of(r, r, -),
    numbers_of(r, t, -),
    set_value(r, r, o, +),
    set_number(r, r, +, +),
    set_string(r, r, +, +),
    set_bool(r, r, +, +),
    instance_of(r, r),
    subclass_of(r, r),
    robot_class(r),
    is_class(r).

abox_graph(map).
abox_graph(perception).
abox_graph(state).
abox_graph(tasks).
abox_graph(user).

%!  kb_error(+Code, +Format, +Args) is det.
%!  kb_error(+Code, +Format, +Args, +Hint) is det.
%   Throw kb_error(Code, Message, Hint), which the endpoint answers as
%   {"error": {"code": Code, "message": Message, "hint": Hint}}. Message is format(Format, Args);
%   Hint is a string or HintFormat-HintArgs.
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

%!  is_class(+IRI) is semidet.
%   IRI is an owl:Class.
is_class(IRI) :- rdf(IRI, rdf:type, owl:'Class'), !.

%!  known_class(+Name, -IRI) is det.
%   The class Name names; throws unknown_name, with the known object classes as the hint, when
%   the ontology has no such class.
known_class(Name, IRI) :-
    name_iri(Name, IRI),
    (   is_class(IRI) -> true
    ;   closest_names(Name, class, Hint),
        kb_error(unknown_name, "~w is not a class the ontology knows", [Name], Hint)
    ).

%!  is_individual(+IRI) is semidet.
%   IRI has an rdf:type that is not one of OWL's own (class, property, ontology, restriction).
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
%   Kind is `class` or `individual`; throws unknown_name when Name is neither.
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

%!  subclass_of(?Class, ?Super) is nondet.
%   rdfs_subclass_of/2: Class is Super or one of its subclasses.
subclass_of(C, D) :- rdfs_subclass_of(C, D).

%!  class_feature(+Class, ?Property, ?Value) is nondet.
%   hasValue restrictions on Class or its superclasses (shape, material, typical sizes, effects).
%   TBox lookups are tabled per class; loading an ontology abolishes the tables.
class_feature(C, P, V) :-
    class_restrictions(C, Rs),
    member(has(P, V), Rs).

%!  class_some(+Class, ?Property, ?Filler) is nondet.
%   someValuesFrom restrictions on Class or its superclasses.
class_some(C, P, F) :-
    class_restrictions(C, Rs),
    member(some(P, F), Rs).

%   A class's restrictions read the TBox only, which changes only when an ontology is loaded:
%   tabled (one answer, the list in findall order), abolished by clear_tbox_caches/0.
:- table class_restrictions/2.

class_restrictions(C, Rs) :-
    findall(R, class_restriction(C, R), Rs).

class_restriction(C, has(P, V)) :-
    rdfs_subclass_of(C, R), rdf_is_bnode(R),
    rdf(R, owl:onProperty, P), rdf(R, owl:hasValue, V0),
    literal_value(V0, V).
class_restriction(C, some(P, F)) :-
    rdfs_subclass_of(C, R), rdf_is_bnode(R),
    rdf(R, owl:onProperty, P), rdf(R, owl:someValuesFrom, F).

%!  clear_tbox_caches is det.
%   Forget what was tabled about the TBox (class restrictions here, operator choices for
%   classes in kb_operators): every table in the rules reads the TBox only, so after an
%   ontology loads all of them go.
clear_tbox_caches :-
    abolish_all_tables.

%!  most_specific_some(+Class, +Property, -Filler) is semidet.
%   The most specific filler of a someValuesFrom restriction (TakeAnAppleToPlate: Apple).
most_specific_some(C, P, F) :-
    findall(F0, class_some(C, P, F0), Fs0),
    sort(Fs0, Fs),
    member(F, Fs),
    \+ ( member(G, Fs), G \== F, rdfs_subclass_of(G, F) ), !.

%!  literal_value(+Object, -Value) is det.
%   The Prolog value of an RDF object: a typed literal's lexical form as a number where it
%   reads as one, else as it is; a plain or language-tagged literal's text; a resource itself.
literal_value(literal(type(_, V0)), V) :- !,
    (   atom(V0), atom_number(V0, N) -> V = N ; V = V0 ).
literal_value(literal(lang(_, V)), V) :- !.
literal_value(literal(V), V) :- !.
literal_value(V, V).

%!  value_of(+Subject, +Property, -Value) is semidet.
%   Datatype value of a property on an individual (the first one), through literal_value/2.
value_of(S, P, V) :- rdf(S, P, O), !, literal_value(O, V).

%!  number_of(+Subject, +Property, -Number) is semidet.
%   As value_of/3, as a number.
number_of(S, P, V) :-
    value_of(S, P, V0),
    (   number(V0) -> V = V0 ; atom_number(V0, V) ).

%!  most_specific_type(+Individual, -Class) is semidet.
%   The most specific rdf:type of an individual (owl:NamedIndividual aside).
most_specific_type(I, T) :-
    findall(T0, (rdf(I, rdf:type, T0), \+ rdf_equal(T0, owl:'NamedIndividual')), Ts0),
    sort(Ts0, Ts),
    member(T, Ts),
    \+ ( member(U, Ts), U \== T, rdfs_subclass_of(U, T) ), !.

%!  set_value(+Subject, +Property, +Object, +Graph) is det.
%   Replace every Subject Property triple of Graph by the one with Object.
set_value(S, P, O, G) :-
    rdf_retractall(S, P, _, G),
    rdf_assert(S, P, O, G).

%!  set_number(+Subject, +Property, +Number, +Graph) is det.
%   set_value/4 with an xsd:double literal.
set_number(S, P, N, G) :-
    V is float(N),
    set_value(S, P, literal(type(xsd:double, V)), G).

%!  set_string(+Subject, +Property, +String, +Graph) is det.
%   set_value/4 with a plain literal.
set_string(S, P, Str, G) :-
    atom_string(A, Str),
    set_value(S, P, literal(A), G).

%!  set_bool(+Subject, +Property, +Bool, +Graph) is det.
%   set_value/4 with an xsd:boolean literal (Bool is true or false).
set_bool(S, P, B, G) :-
    set_value(S, P, literal(type(xsd:boolean, B)), G).

%!  truthy(+Value) is semidet.
%   Value is a literal value that means true.
truthy(true).
truthy('true').

%   A counter per base name keeps fresh_individual/3 O(1); it restarts with each new world
%   (reset_name_counters/0 at a map load). It is no cache of a computation that could be tabled:
%   it changes with every name handed out, and a name is only taken when the triple store
%   holds nothing about it yet.
:- dynamic name_counter/2.

%!  fresh_individual(+Base, +Width, -IRI) is det.
%   A fresh individual name: ap:<Base>_<NNN> (Width digits, for tasks) or ap:<base>_<N>
%   (Width 0, for objects), the first of the counter's that the triple store does not know.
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

%!  reset_name_counters is det.
%   A new world: fresh_individual/3 counts from 1 again.
reset_name_counters :-
    retractall(name_counter(_, _)).

%!  position_of(+Entity, -Position) is semidet.
%   Position = X-Y-Z in metres (positionXM, positionYM, positionZM).
position_of(I, X-Y-Z) :-
    numbers_of(I, [ap:positionXM, ap:positionYM, ap:positionZM], [X, Y, Z]).

%!  size_of(+Entity, -Size) is semidet.
%   Size = L-W-H in metres (lengthM, widthM, heightM).
size_of(I, L-W-H) :-
    numbers_of(I, [ap:lengthM, ap:widthM, ap:heightM], [L, W, H]).

%   numbers_of(+Subject, +Properties, -Numbers): number_of/3 of each property.
numbers_of(I, Properties, Numbers) :-
    maplist(number_of(I), Properties, Numbers).

% ---------------------------------------------------------------------------- the robot

%!  robot(-Robot) is det.
%   The robot: the individual whose knowledgeSource is `robot` (the map's), else ap:robot_1.
robot(R) :- rdf(R, ap:knowledgeSource, literal(robot)), !.
robot(R) :- rdf_global_id(ap:robot_1, R).

%!  robot_class(-Class) is det.
%   The robot's class (ap:'YouBot' when the map names none).
robot_class(C) :- robot(R), rdf(R, rdf:type, C), \+ rdf_equal(C, owl:'NamedIndividual'), !.
robot_class(ap:'YouBot').

%!  robot_xy(-X, -Y) is semidet.
%   The robot base's position on the floor; fails before any state was received.
robot_xy(X, Y) :-
    robot(R), number_of(R, ap:positionXM, X), number_of(R, ap:positionYM, Y).

%!  distance_to_robot(+Entity, -Distance) is semidet.
%   Horizontal distance from the robot's base to Entity's position, in metres.
distance_to_robot(E, D) :-
    position_of(E, X-Y-_), robot_xy(RX, RY),
    D is sqrt((X - RX)**2 + (Y - RY)**2).

%!  held(?Object) is nondet.
%   The robot holds Object (holdsObject).
held(I) :- robot(R), rdf(R, ap:holdsObject, I).

%!  released(+Object) is semidet.
%   The robot let go of Object and perception has not placed it since (releasedAtS).
released(I) :- number_of(I, ap:releasedAtS, _).

%!  visible(+Entity) is semidet.
%   Entity is not marked visible=false (perception marks objects it looked for and missed).
visible(I) :- \+ rdf(I, ap:visible, literal(type(_, false))).

%!  confirmed(+Instance) is semidet.
%   A perceived instance is acted on only once it is confirmed: seen in at least two frames, or
%   by a place-level sensor (whose one reading names what is at the place). A one-frame phantom
%   is never a target.
confirmed(I) :- number_of(I, ap:detectionCount, N), N >= 2, !.
confirmed(I) :- value_of(I, ap:seenByPlaceSensor, V), truthy(V), !.

% ---------------------------------------------------------------------------- action roles

%!  action_role(?Role) is nondet.
%   The roles an action instance binds: objectActedOn, toLocation, fromLocation, performedBy.
action_role(objectActedOn).
action_role(toLocation).
action_role(fromLocation).
action_role(performedBy).

%!  role_property(+Role, -Property) is det.
%   The property that binds Role (ap:Role).
role_property(Role, P) :- rdf_global_id(ap:Role, P).
