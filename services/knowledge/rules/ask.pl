/*  The json_prolog endpoint: a user's goal, checked by library(sandbox), run with limits.

    `ap:'Apple'` style names in the goal are expanded to IRIs before it runs. Goals that are not
    provably safe (shell, files, assert on rules, halt, ...) are refused; a goal runs under a
    wall-clock limit and an inference limit, and the stack limit stops unbounded allocation.
*/

max_ask_timeout_s(10.0).
max_ask_inferences(50000000).

% Reading the triple store and the rules here is safe.
:- multifile sandbox:safe_primitive/1.
sandbox:safe_primitive(rdf_db:rdf(_, _, _)).
sandbox:safe_primitive(rdf_db:rdf(_, _, _, _)).
sandbox:safe_primitive(rdf_db:rdf_has(_, _, _)).
sandbox:safe_primitive(rdf_db:rdf_reachable(_, _, _)).
sandbox:safe_primitive(rdf_db:rdf_reachable(_, _, _, _, _)).
sandbox:safe_primitive(rdf_db:rdf_is_bnode(_)).
sandbox:safe_primitive(rdf_db:rdf_resource(_)).
sandbox:safe_primitive(rdf_db:rdf_subject(_)).
sandbox:safe_primitive(kb:instance_of(_, _)).
sandbox:safe_primitive(kb:subclass_of(_, _)).
sandbox:safe_primitive(kb:class_feature(_, _, _)).
sandbox:safe_primitive(kb:get_operator(_, _, _)).
sandbox:safe_primitive(kb:similarity(_, _, _, _)).
sandbox:safe_primitive(kb:task_actions(_, _)).
sandbox:safe_primitive(kb:precondition(_, _)).
sandbox:safe_primitive(kb:effect(_, _)).
sandbox:safe_primitive(kb:iri_name(_, _)).
sandbox:safe_primitive(rdfs:rdfs_subclass_of(_, _)).
sandbox:safe_primitive(rdfs:rdfs_individual_of(_, _)).
sandbox:safe_primitive(rdfs:rdfs_subproperty_of(_, _)).

%!  ask(+GoalText, +Limit, +TimeoutS, -Reply:dict) is det.
ask(GoalText, Limit0, Timeout0, _{solutions: Solutions, truncated: Truncated}) :-
    Limit is max(1, min(10000, Limit0)),
    max_ask_timeout_s(MaxT),
    Timeout is max(0.001, min(MaxT, Timeout0)),
    catch(term_string(Goal0, GoalText, [variable_names(Bindings)]), E,
          ( error_text(E, Msg), kb_error(bad_goal, "the goal does not parse: ~w", [Msg]) )),
    (   callable(Goal0) -> true ; kb_error(bad_goal, "the goal is not callable", []) ),
    rdf_global_term(Goal0, Goal),
    (   mentions_database_change(Goal, Culprit)
    ->  kb_error(unsafe_goal, "refused: ~w would change the knowledge base; use the tell endpoint",
                 [Culprit])
    ;   true
    ),
    catch(safe_goal(kb:Goal), SE,
          ( error_text(SE, SMsg), kb_error(unsafe_goal, "refused by the sandbox: ~w", [SMsg]) )),
    max_ask_inferences(MaxInf),
    Probe is Limit + 1,
    catch(call_with_time_limit(Timeout,
              findall(Bindings, limit(Probe, call_with_inference_limit(kb:Goal, MaxInf, _)), All)),
          RE, run_error(RE, Timeout)),
    (   length(All, N), N > Limit -> Truncated = true, length(Sols0, Limit), append(Sols0, _, All)
    ;   Truncated = false, Sols0 = All
    ),
    maplist(bindings_json, Sols0, Solutions).

%   The sandbox allows assert/retract on dynamic predicates of the calling module; here the
%   calling module holds the rules, so any database change through ask is refused outright.
database_changer(assert). database_changer(asserta). database_changer(assertz).
database_changer(retract). database_changer(retractall). database_changer(abolish).
database_changer(erase). database_changer(recorda). database_changer(recordz).
database_changer(flag). database_changer(nb_setval). database_changer(b_setval).
database_changer(dynamic). database_changer(compile_predicates).

mentions_database_change(T, Name) :-
    sub_term(S, T), ( atom(S) -> Name = S ; compound(S), compound_name_arity(S, Name, _) ),
    database_changer(Name), !.

run_error(time_limit_exceeded, T) :- !,
    kb_error(timeout, "the goal ran past its time limit of ~w s and was stopped", [T]).
run_error(inference_limit_exceeded, _) :- !,
    kb_error(timeout, "the goal ran past its inference limit and was stopped", []).
run_error(error(resource_error(R), _), _) :- !,
    kb_error(resource_limit, "the goal exhausted a resource (~w) and was stopped", [R]).
run_error(kb_error(C, M, H), _) :- !, throw(kb_error(C, M, H)).
run_error(E, _) :-
    error_text(E, Msg),
    kb_error(goal_error, "the goal raised an error: ~w", [Msg]).

error_text(E, Text) :-
    catch(( '$messages':translate_message(E, Lines, []),
            with_output_to(string(Text0), print_message_lines(current_output, '', Lines)),
            split_string(Text0, "", " \n", [Text]) ),
          _, format(string(Text), "~q", [E])).

bindings_json(Bindings, Dict) :-
    findall(K-V, ( member(Name=Value, Bindings), atom_string(Name, K0), atom_string(K, K0),
                   term_json(Value, V) ), Pairs),
    dict_pairs(Dict, _, Pairs).

term_json(V, J) :- var(V), !, J = "_".
term_json(V, V) :- number(V), !.
term_json(V, J) :- string(V), !, J = V.
term_json(V, J) :- atom(V), !, ( V == [] -> J = [] ; atom_string(V, J) ).
term_json(literal(L), J) :- !, literal_value(literal(L), V), term_json(V, J).
term_json(V, J) :- is_list(V), !, maplist(term_json, V, J).
term_json(V, J) :- format(string(J), "~q", [V]).
