:- module(kb_api, [
    kb_api/3,
    kb_load_ontology/2
]).

/** <module> The endpoints: kb_api/3, the one entry point Python calls

Requests and replies are JSON text; any error becomes {"error": {...}} so the caller can answer
the query with a typed Error and go on serving. One api/3 clause per endpoint (ask, instances,
operator, similarity, task, goal, preconditions, alternatives, resolve, outcome, tell, map, ingest,
state, stats, load_ontology), and the checks of what `tell` may assert.
*/

:- include(libraries).
:- use_module(library(semweb/turtle)).           % rdf_load/2 of Turtle files
:- use_module(library(http/json)).
:- use_module(names, [
    action_role/1, class_or_individual/3, clear_tbox_caches/0, held/1, instance_of/2, iri_name/2,
    is_class/1, is_individual/1, kb_error/3, kb_error/4, known_class/2, most_specific_type/2,
    name_iri/2, position_of/2, role_property/2, size_of/2, value_of/3, visible/1
]).
:- use_module(similarity, [similarity/4]).
:- use_module(operators, [action_operator/3, operator_json/2]).
:- use_module(capability, [robot_operator/5]).
:- use_module(reach, [free_spot/3]).
:- use_module(places, [view_point/2]).
:- use_module(carried, [relocated/1]).
:- use_module(tasks, [action_json/2, choose_action_operator/2, instantiate_task/5]).
:- use_module(conditions, [
    action_conditions/2, apply_outcome/4, effect/2, effects_hold/1, failed_from_here/2,
    learn_full/2, learn_nothing_there/2,
    learn_unreachable/2,
    pre_action_sequences/2, role_subject/4, status_json/2
]).
:- use_module(perception, [
    ingest_batch/2, ingest_state/1, instance_json/2, load_map/1, outcome_stamp/1
]).

:- use_module(goals, [goal_check/2, goal_task/4]).
:- use_module(ask, [ask/4, error_text/2]).

:- rdf_meta
    tell_object(+, r, o).

%!  kb_api(+Name, +RequestJson, -ReplyJson) is det.
%   Answer the endpoint Name: RequestJson is the request as JSON text (a string), ReplyJson the
%   reply as a JSON string; a refused request's reply is {"error": {"code": Code, "message":
%   Message, "hint": Hint}} and nothing else.
kb_api(Name, In, Out) :-
    catch(( atom_json_dict(In, Req, [value_string_as(string)]),
            (   api(Name, Req, Reply0) -> Reply = Reply0
            ;   kb_error(internal, "~w found no answer", [Name])
            ) ),
          E, error_reply(E, Reply)),
    with_output_to(string(Out), json_write_dict(current_output, Reply, [width(0)])).

error_reply(kb_error(Code, Message, Hint), _{error: _{code: Code, message: Message, hint: Hint}}) :- !.
error_reply(error(syntax_error(json(What)), _), _{error: _{code: bad_request, message: M, hint: ""}}) :- !,
    format(string(M), "request is not valid JSON: ~w", [What]).
error_reply(E, _{error: _{code: internal, message: M, hint: ""}}) :-
    error_text(E, M).

% ---------------------------------------------------------------------------- endpoints

api(ask, R, Reply) :-
    ask(R.goal, R.get(limit, 100), R.get(timeout_s, 2.0), Reply).

api(instances, R, _{class: CN, instances: Js}) :-
    known_class(R.class, C), iri_name(C, CN),
    (   R.get(include_hidden, false) == true -> Hidden = true ; Hidden = false ),
    findall(I, ( instance_of(I, C), ( Hidden == true ; visible(I) ) ), Is0),
    sort(Is0, Is),
    maplist(instance_json, Is, Js).

api(operator, R, Reply) :-
    known_class(R.action, A),
    class_or_individual(R.object, O, _),
    iri_name(A, AN), iri_name(O, ON),
    (   robot_operator(A, O, op(Op, _, Sim, Exact), Cands, Why)
    ->  operator_json(Op, OJ),
        findall(_{operator: CO, object_class: COC, similarity: CS},
                ( member(CS-(Op1-Obj1), Cands), iri_name(Op1, CO), iri_name(Obj1, COC) ), CJs),
        ( Why == none -> Refusal = null ; Refusal = Why ),
        Reply = OJ.put(_{action: AN, object: ON, exact: Exact, similarity: Sim, candidates: CJs,
                         refusal: Refusal})
    ;   findall(N, ( action_operator(X, _, _), iri_name(X, N) ), Ns0), sort(Ns0, Ns),
        atomic_list_concat(Ns, ', ', Known),
        kb_error(unknown_name, "no manipulation operator performs ~w", [AN],
                 "actions with operators: ~w"-[Known])
    ).

api(similarity, R, _{a: AN, b: BN, similarity: Sim, scores: Scores}) :-
    class_or_individual(R.a, A, _), class_or_individual(R.b, B, _),
    iri_name(A, AN), iri_name(B, BN),
    similarity(A, B, Sim, Pairs),
    dict_pairs(Scores, _, Pairs).

api(task, R, Reply) :-
    known_class(R.get(task, "PuttingSomethingSomewhere"), T),
    goal_task_conditions(T, Goals), Goals \== [], !,
    iri_name(T, TN),
    (   ( R.get(object, null) \== null ; R.get(place, null) \== null )
    ->  kb_error(bad_request, "~w is a goal (~w): it takes no object or place", [TN, Goals])
    ;   true
    ),
    Reply = _{task: "", task_class: TN, object_acted_on: null, to_location: null, actions: [],
              goals: Goals}.
api(task, R, Reply) :-
    known_class(R.get(task, "PuttingSomethingSomewhere"), T),
    optional_entity(R.get(object, null), Obj),
    optional_entity(R.get(place, null), Place),
    instantiate_task(T, Obj, Place, Task, Actions),
    task_reply(Task, Actions, Reply).

api(goal, R, _{conditions: Js, holds: Holds, task: TJ}) :-
    goal_check(R.conditions, Sts),
    maplist(goal_status_json, Sts, Js),
    (   memberchk(st(_, false, _, _, _), Sts) -> Holds = false ; Holds = true ),
    (   R.get(achieve, null) \== null
    ->  (   goal_task(R.conditions, R.achieve, Task, Actions)
        ->  task_reply(Task, Actions, TJ)
        ;   TJ = null
        )
    ;   TJ = null
    ).

api(preconditions, R, _{action: AN, holds: Holds, conditions: Js, achieved: Achieved}) :-
    known_action_instance(R.action, A), iri_name(A, AN),
    action_conditions(A, Sts),
    maplist(status_json, Sts, Js),
    (   memberchk(st(_, _, _, _, false, _), Sts) -> Holds = false ; Holds = true ),
    (   effects_hold(A) -> Achieved = true ; Achieved = false ).

api(alternatives, R, _{action: AN, unmet: UJs, sequences: SJs, scores: Scores,
                       explanation: Expl}) :-
    known_action_instance(R.action, A), iri_name(A, AN),
    pre_action_sequences(A, alts(Unmet, Seqs, Scores, Expl)),
    maplist(status_json, Unmet, UJs),
    maplist([Seq, SJ]>>maplist(action_json, Seq, SJ), Seqs, SJs).

api(resolve, R, _{action: AN, class: CN, roles: Roles, operator: Op}) :-
    known_action_instance(R.action, A), iri_name(A, AN),
    most_specific_type(A, C), iri_name(C, CN),
    findall(Role-J, ( action_role(Role), Role \== performedBy, role_property(Role, P),
                      rdf(A, P, V), role_subject(A, Role, V, E), binding_json(V, E, J0),
                      with_spot(A, Role, E, J0, J) ),
            Pairs),
    dict_pairs(Roles, _, Pairs),
    (   choose_action_operator(A, O), operator_json(O, OJ) -> Op = OJ ; Op = null ).

api(outcome, R, _{action: AN, asserted: As, failure_kind: FK, to_confirm: Cf}) :-
    known_action_instance(R.action, A), iri_name(A, AN),
    (   R.success == true -> S = true ; S = false ),
    dict_pairs(R.get(roles, _{}), _, Named),
    maplist(outcome_role_entity(A), Named, Given),
    apply_outcome(A, S, Given, As),
    (   S == false, failed_from_here(A, R.get(code, "")) -> learn_unreachable(A, Given) ; true ),
    (   S == false, R.get(code, "") == "not_placed" -> learn_full(A, Given) ; true ),
    (   S == false, R.get(code, "") == "nothing_grasped" -> learn_nothing_there(A, Given) ; true ),
    (   S == false -> failure_kind(R.get(code, ""), FK) ; FK = "" ),
    (   S == true -> sensed_effects(A, Cf) ; Cf = [] ),
    outcome_stamp(R.get(stamp_s, 0)).

api(tell, R, _{asserted: N}) :-
    maplist(tell_triple_check, R.triples, Ts),
    forall(member(t(S, P, O), Ts), rdf_assert(S, P, O, user)),
    length(Ts, N).

api(map, R, _{scene: R.scene, entities: N}) :-
    load_map(R), length(R.entities, N).

api(ingest, R, Summary) :-
    ingest_batch(R, Summary).

api(state, R, _{ok: true}) :-
    ingest_state(R).

api(stats, _, _{triples: Total, graphs: Graphs}) :-
    rdf_statistics(triples(Total)),
    findall(G-N, ( member(G, [tbox, map, perception, state, tasks, user]),
                   rdf_statistics(triples_by_graph(G, N)) ), Pairs),
    dict_pairs(Graphs, _, Pairs).

api(load_ontology, R, _{path: R.path, triples: N}) :-
    kb_load_ontology(R.path, N).

% ---------------------------------------------------------------------------- helpers

%   The effects of the action that only a reading afterwards shows (confirmedBySensing).
sensed_effects(A, Names) :-
    most_specific_type(A, AC),
    findall(N, ( effect(AC, C), rdf(C, ap:confirmedBySensing, literal(type(_, true))),
                 iri_name(C, N) ), Ns),
    sort(Ns, Names).

%   What a failure code says, by the ontology's failure kinds (ap:FailureKind individuals with
%   their ap:failureCode values): ChanceFailure, ExplainedFailure, or UnexplainedFailure for a
%   code no kind lists.
failure_kind(Code, Kind) :-
    atom_string(CA, Code),
    (   rdf(K, rdf:type, ap:'FailureKind'), rdf(K, ap:failureCode, literal(CA))
    ->  iri_name(K, KA), atom_string(KA, Kind)
    ;   Kind = "UnexplainedFailure"
    ).

%   A task class given as the state it leaves the world in: its goalCondition values (and its
%   superclasses'), as written (docs/goals.md); [] for a task of sub-actions.
goal_task_conditions(T, Goals) :-
    findall(S, ( rdfs_subclass_of(T, C), rdf(C, ap:goalCondition, literal(L)),
                 literal_text(L, S) ), Goals0),
    sort(Goals0, Goals).

literal_text(type(_, V), S) :- !, atom_string(V, S).
literal_text(lang(_, V), S) :- !, atom_string(V, S).
literal_text(V, S) :- atom_string(V, S).

%   A task instance and its actions as the task endpoint answers them.
task_reply(Task, Actions, _{task: TN, task_class: TCN, object_acted_on: ON, to_location: PN,
                            actions: AJs, goals: []}) :-
    maplist(action_json, Actions, AJs),
    iri_name(Task, TN), most_specific_type(Task, T), iri_name(T, TCN),
    ( rdf(Task, ap:objectActedOn, O) -> iri_name(O, ON) ; ON = null ),
    ( rdf(Task, ap:toLocation, P) -> iri_name(P, PN) ; PN = null ).

goal_status_json(st(Text, Holds, Reason, Pending, Left),
                 _{condition: Text, holds: Holds, reason: Reason, pending: PNs,
                   searched: Searched, left_to_search: LNs}) :-
    maplist(iri_name, Pending, PNs),
    maplist(iri_name, Left, LNs),
    ( Left == [] -> Searched = true ; Searched = false ).

%   What a role names and what it resolves to now (the entity, its class, where it is, how big,
%   whether the robot holds it).
binding_json(V, E, _{value: VN, entity: EN, class: CN, position_m: Pos, size_m: Size,
                     source: Src, held: Held}) :-
    iri_name(V, VN),
    (   E \== none
    ->  iri_name(E, EN),
        ( most_specific_type(E, T) -> iri_name(T, CN) ; CN = null ),
        ( position_of(E, X-Y-Z) -> Pos = [X, Y, Z] ; Pos = null ),
        ( size_of(E, L-W-H) -> Size = [L, W, H] ; Size = null ),
        (   relocated(E) -> Src = "perception"   % seen off the map: addressed by position
        ;   value_of(E, ap:knowledgeSource, S0) -> atom_string(S0, Src)
        ;   Src = null
        ),
        ( held(E) -> Held = true ; Held = false )
    ;   EN = null, CN = null, Pos = null, Size = null, Src = null, Held = false
    ).

%   A place to put the action's object on gets the free spot beside what stands there.
with_spot(A, toLocation, P, J0, J) :-
    P \== none,
    rdf(A, ap:objectActedOn, V), role_subject(A, objectActedOn, V, O), O \== none,
    free_spot(O, P, X-Y), !,
    J = J0.put(spot_xy_m, [X, Y]).
%   A look at a surface says what to see of it: the whole, or the part earlier frames missed.
with_spot(A, toLocation, P, J0, J) :-
    P \== none, \+ rdf(A, ap:objectActedOn, _),
    view_point(P, X-Y), !,
    J = J0.put(view_xy_m, [X, Y]).
with_spot(_, _, _, J, J).

%   A role the outcome names: one the action has, filled with an individual the ABox knows.
outcome_role_entity(A, Role-Name, Role-E) :-
    (   action_role(Role), Role \== performedBy -> true
    ;   findall(R0, ( action_role(R0), R0 \== performedBy ), Rs),
        atomic_list_concat(Rs, ', ', RsA),
        kb_error(bad_request, "~w is not a role an outcome can name", [Role],
                 "roles: ~w"-[RsA])
    ),
    name_iri(Name, E),
    (   is_individual(E) -> true
    ;   iri_name(A, AN),
        kb_error(unknown_name, "~w (the ~w of ~w) is not a known individual", [Name, Role, AN])
    ).

optional_entity(null, none) :- !.
optional_entity(Name, IRI) :- class_or_individual(Name, IRI, _).

known_action_instance(Name, A) :-
    name_iri(Name, A),
    (   rdf(A, rdf:type, C, tasks), rdfs_subclass_of(C, ap:'Action') -> true
    ;   findall(N, ( rdf(X, rdf:type, C2, tasks), \+ rdf_equal(C2, owl:'NamedIndividual'),
                     rdfs_subclass_of(C2, ap:'PrimitiveAction'), iri_name(X, N) ), Ns0),
        sort(Ns0, Ns), atomic_list_concat(Ns, ', ', Known),
        kb_error(unknown_name, "~w is not an action instance; instantiate a task first", [Name],
                 "known action instances: ~w"-[Known])
    ).

%   A told triple: subject and predicate are IRIs, the predicate a declared property, and
%   nothing may be said about the vocabulary itself (the TBox is changed in OWL, not here).
tell_triple_check(T, t(S, P, O)) :-
    name_iri(T.s, S), name_iri(T.p, P),
    (   ( rdf(P, rdf:type, owl:'ObjectProperty') ; rdf(P, rdf:type, owl:'DatatypeProperty')
        ; rdf_equal(P, rdf:type) ; rdf_equal(P, rdfs:label) ; rdf_equal(P, rdfs:comment) )
    ->  true
    ;   kb_error(unknown_name, "~w is not a property the ontology declares", [T.p])
    ),
    (   ( is_class(S) ; rdf(S, rdf:type, owl:'ObjectProperty') ; rdf(S, rdf:type, owl:'DatatypeProperty') )
    ->  kb_error(bad_request, "~w is part of the ontology's vocabulary; change it in OWL", [T.s])
    ;   true
    ),
    tell_object(T, P, O).

tell_object(T, _, literal(type(xsd:double, F))) :- number(T.o), !, F is float(T.o).
tell_object(T, _, literal(type(xsd:boolean, T.o))) :- ( T.o == true ; T.o == false ), !.
tell_object(T, _, literal(A)) :- T.get(literal, false) == true, !, atom_string(A, T.o).
tell_object(T, P, O) :-
    (   rdf(P, rdf:type, owl:'DatatypeProperty') -> atom_string(A, T.o), O = literal(A)
    ;   name_iri(T.o, O),
        (   rdf_equal(P, rdf:type), \+ is_class(O)
        ->  kb_error(unknown_name, "~w is not a class the ontology knows", [T.o])
        ;   true
        )
    ).

%!  kb_load_ontology(+Path, -Triples) is det.
%   Load an OWL file (Turtle, RDF/XML) into its own graph (tbox for artprof*.ttl, else
%   tbox_<file>); malformed or empty files are refused. What was tabled about the TBox goes.
kb_load_ontology(Path0, N) :-
    atom_string(Path, Path0),
    (   exists_file(Path) -> true ; kb_error(bad_ontology, "no such ontology file: ~w", [Path]) ),
    file_base_name(Path, Base),
    (   sub_atom(Base, 0, _, _, artprof) -> G = tbox ; atom_concat(tbox_, Base, G) ),
    catch(rdf_load(Path, [graph(G), silent(true), cache(false), on_error(error)]), E,
          ( error_text(E, M), kb_error(bad_ontology, "~w is not a valid OWL file: ~w", [Path, M]) )),
    clear_tbox_caches,
    rdf_statistics(triples_by_graph(G, N)),
    (   N > 0 -> true ; kb_error(bad_ontology, "~w holds no triples", [Path]) ).
