:- module(kb_operators, [
    get_operator/3,
    action_operator/3,
    has_operator/1,
    choose_operator/4,
    operator_json/2
]).

/** <module> Manipulation operators (paper 4.2) and their choice by similarity (4.3)

An operator is an Algorithm individual naming the action it performs (operatorAction), the
object class it is for (objectActedOn), the executor's Zenoh key and request type (serviceName,
serviceReq) and its grasp parameters. get_operator/3 is the paper's lookup; choose_operator/4
falls back to a superclass's operator and then to the most similar object's.
*/

:- use_module(library(semweb/rdf_db)).
:- use_module(library(semweb/rdfs)).
:- use_module(library(lists)).
:- use_module(library(pairs)).
:- use_module(names, [iri_name/2, is_class/1, most_specific_type/2, number_of/3, value_of/3]).
:- use_module(similarity, [similarity/4]).

:- rdf_meta
    get_operator(r, r, r).

%!  get_operator(?Action, ?Object, ?Operator) is nondet.
%   As in the paper: an Algorithm individual naming the action and the object class.
get_operator(Action, Object, Operator) :-
    rdf(Operator, rdf:type, ap:'Algorithm'),
    rdf(Operator, ap:operatorAction, Action),
    rdf(Operator, ap:objectActedOn, Object).

%!  action_operator(?Action, -Operator, -OpObject) is nondet.
%   Operators whose action is Action or one of its superclasses, with the object class each is
%   for.
action_operator(Action, Operator, OpObject) :-
    rdfs_subclass_of(Action, A),
    get_operator(A, OpObject, Operator).

%!  has_operator(+Action) is semidet.
%   Some operator performs Action or one of its superclasses.
has_operator(Action) :- action_operator(Action, _, _), !.

%!  choose_operator(+Action, +Object, -Choice, -Candidates) is semidet.
%   Object is a class or an individual. Choice = op(Operator, OpObject, Similarity, Exact).
%   1. get_operator/3 on the object's own class (exact);
%   2. an operator for a superclass of it (the most specific one: puttingDownObject for Object);
%   3. otherwise the operator whose object is most similar (paper 4.3).
%   Candidates lists every operator of the action with its similarity, best first.
%   For classes the choice depends on the TBox only: tabled (class_operator_choice/4), the
%   tables abolished when an ontology loads (clear_tbox_caches/0). For an individual it
%   depends on its measured size, so it is computed each time.
choose_operator(Action, Object, Choice, Candidates) :-
    is_class(Object), !,
    class_operator_choice(Action, Object, Choice0, Candidates0),   % one table per action, class
    Choice = Choice0, Candidates = Candidates0.
choose_operator(Action, Object, Choice, Candidates) :-
    choose_operator_(Action, Object, Choice, Candidates).

:- table class_operator_choice/4.

class_operator_choice(Action, Class, Choice, Candidates) :-
    choose_operator_(Action, Class, Choice, Candidates).

choose_operator_(Action, Object, Choice, Candidates) :-
    (   is_class(Object) -> Class = Object ; most_specific_type(Object, Class) ),
    findall(Sim-(Op-OpObj),
            ( action_operator(Action, Op, OpObj),
              ( is_class(OpObj) -> similarity(Object, OpObj, Sim, _) ; Sim = 0.0 ) ),
            Pairs0),
    Pairs0 \== [],
    keysort(Pairs0, Asc), reverse(Asc, Candidates),
    (   member(Sim-(Op-Class), Candidates)
    ->  Choice = op(Op, Class, Sim, true)
    ;   findall(OpObj-Op, ( member(_-(Op-OpObj), Candidates),
                             OpObj \== Class, rdfs_subclass_of(Class, OpObj) ), Supers),
        Supers \== [],
        member(OpObj-Op, Supers),
        \+ ( member(O2-_, Supers), O2 \== OpObj, rdfs_subclass_of(O2, OpObj) )
    ->  member(Sim-(Op-OpObj), Candidates), !,
        Choice = op(Op, OpObj, Sim, true)
    ;   Candidates = [Sim-(Op-OpObj)|_],
        Choice = op(Op, OpObj, Sim, false)
    ), !.

%!  operator_json(+Operator, -Json:dict) is det.
%   The operator as the endpoints answer it: its name, the executor service and request type
%   it is run through, and its parameters: the grasp strategy (approach, arms, opening_m,
%   grasp_force_n, grasp_height_offset_m) where the operator has one.
operator_json(Op, Json) :-
    iri_name(Op, Name),
    ( value_of(Op, ap:serviceName, SN) -> true ; SN = '' ),
    ( value_of(Op, ap:serviceReq, SQ) -> true ; SQ = '' ),
    ( value_of(Op, ap:serviceRes, SR) -> true ; SR = '' ),
    ( value_of(Op, ap:serviceSrv, SS) -> true ; SS = '' ),
    findall(K-V, operator_parameter(Op, K, V), KVs),
    dict_pairs(Params, _, KVs),
    Json = _{operator: Name, service_name: SN, service_req: SQ, service_res: SR,
             service_srv: SS, parameters: Params}.

operator_parameter(Op, opening_m, V) :- number_of(Op, ap:graspOpeningM, V).
operator_parameter(Op, grasp_force_n, V) :- number_of(Op, ap:graspForceN, V).
operator_parameter(Op, approach, V) :- value_of(Op, ap:graspApproach, V0), atom_string(V0, V).
operator_parameter(Op, arms, V) :- number_of(Op, ap:graspArms, V0), V is integer(V0).
operator_parameter(Op, grasp_height_offset_m, V) :- number_of(Op, ap:graspHeightOffsetM, V).
