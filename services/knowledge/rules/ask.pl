:- module(kb_ask, [
    ask/4,
    goal_refusal/2,
    error_text/2
]).

/** <module> The json_prolog endpoint: a user's goal, checked, then run with limits

`ap:'Apple'` style names in the goal are expanded to IRIs before it runs. The goal runs in
module `kb`, which holds no clauses of its own: it sees the query API that kb.pl imports (the
rules' read-only predicates), library(semweb/rdf_db) and library(semweb/rdfs), and the usual
libraries.

Two checks come before it runs. goal_refusal/2 walks what the goal does: its control
structure and the goal arguments of every meta-predicate it calls (findall/3, forall/2,
aggregate_all/3, maplist/N, catch/3, call/N, yall lambdas, DCG bodies, ...), and refuses a call
that would change the knowledge base (assert, retract, flag/3, dynamic/1 called as a goal,
rdf_assert, ...), the Prolog engine (set_prolog_flag, op/3, threads, halt, ...) or the world
(shell, process_create, open, consult, rdf_load, rdf_save, ...); a goal that is only known when
it runs (call(G) with G unbound, M:G with M unbound, format's `~@`); and a module-qualified call
that reaches a predicate goals in `kb` do not see. Atoms in data positions are data: `X =
flag` or `rdf(S, P, literal(dynamic))` are fine. Then library(sandbox) proves that every
predicate the goal can reach is safe (it walks the rules' own clauses). The goal runs under a
wall-clock limit and an inference limit, and the stack limit stops unbounded allocation.
*/

:- include(libraries).
:- use_module(library(sandbox)).
:- use_module(library(time)).
:- use_module(library(solution_sequences)).
:- use_module(names, [kb_error/3, literal_value/2]).
% loaded here so that the safe_primitive/1 declarations below name defined predicates
:- use_module(similarity, []).
:- use_module(operators, []).
:- use_module(conditions, []).
:- use_module(tasks, []).

max_ask_timeout_s(10.0).
max_ask_inferences(50000000).

%   The module user goals run in (kb.pl: no clauses, the query API imported).
ask_module(kb).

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
sandbox:safe_primitive(kb_names:instance_of(_, _)).
sandbox:safe_primitive(kb_names:subclass_of(_, _)).
sandbox:safe_primitive(kb_names:class_feature(_, _, _)).
sandbox:safe_primitive(kb_names:iri_name(_, _)).
sandbox:safe_primitive(kb_operators:get_operator(_, _, _)).
sandbox:safe_primitive(kb_similarity:similarity(_, _, _, _)).
sandbox:safe_primitive(kb_tasks:task_actions(_, _)).
sandbox:safe_primitive(kb_conditions:precondition(_, _)).
sandbox:safe_primitive(kb_conditions:effect(_, _)).
sandbox:safe_primitive(rdfs:rdfs_subclass_of(_, _)).
sandbox:safe_primitive(rdfs:rdfs_individual_of(_, _)).
sandbox:safe_primitive(rdfs:rdfs_subproperty_of(_, _)).

%!  ask(+GoalText, +Limit, +TimeoutS, -Reply:dict) is det.
%   Parse GoalText, expand its prefixed names, check it (goal_refusal/2, then library(sandbox))
%   and run it in module kb; Reply = _{solutions: [Bindings...], truncated: Bool}, at most
%   Limit solutions (1..10000), each a dict of the goal's named variables. Throws kb_error
%   bad_goal, unsafe_goal, timeout, resource_limit or goal_error.
ask(GoalText, Limit0, Timeout0, _{solutions: Solutions, truncated: Truncated}) :-
    Limit is max(1, min(10000, Limit0)),
    max_ask_timeout_s(MaxT),
    Timeout is max(0.001, min(MaxT, Timeout0)),
    catch(term_string(Goal0, GoalText, [variable_names(Bindings)]), E,
          ( error_text(E, Msg), kb_error(bad_goal, "the goal does not parse: ~w", [Msg]) )),
    (   callable(Goal0) -> true ; kb_error(bad_goal, "the goal is not callable", []) ),
    rdf_global_term(Goal0, Goal),
    (   goal_refusal(Goal, refused(Culprit, Why))
    ->  Options = [variable_names(Bindings), quoted(true), max_depth(12), spacing(next_argument)],
        format(string(What), "~W", [Culprit, Options]),
        kb_error(unsafe_goal, "refused: ~w ~w", [What, Why])
    ;   true
    ),
    ask_module(M),
    catch(safe_goal(M:Goal), SE,
          ( error_text(SE, SMsg), kb_error(unsafe_goal, "refused by the sandbox: ~w", [SMsg]) )),
    max_ask_inferences(MaxInf),
    Probe is Limit + 1,
    catch(call_with_time_limit(Timeout,
              findall(Bindings, limit(Probe, call_with_inference_limit(M:Goal, MaxInf, _)), All)),
          RE, run_error(RE, Timeout)),
    (   length(All, N), N > Limit -> Truncated = true, length(Sols0, Limit), append(Sols0, _, All)
    ;   Truncated = false, Sols0 = All
    ),
    maplist(bindings_json, Sols0, Solutions).

% ---------------------------------------------------------------------------- what a goal does

%!  goal_refusal(+Goal, -Refusal) is semidet.
%   Refusal = refused(Culprit, Why) for the first call in Goal that ask refuses: Culprit is the
%   call (or the meta-call whose goal argument is unbound), Why a sentence saying why. Fails
%   when Goal does nothing this check refuses. The walk follows the goal's control structure
%   and the goal arguments of the meta-predicates it calls, as their meta_predicate/1
%   declarations give them (0..9, ^, //); arguments that are data are not looked into.
goal_refusal(Goal, Refusal) :-
    ask_module(M),
    refusal(Goal, M, Refusal).

%   refusal(+Goal, +Context, -Refusal): Goal is called in module Context.
refusal(G, _, refused(G, Why)) :-
    var(G), !,
    Why = "is a variable: a goal only known when it runs cannot be checked; write the goal out".
refusal(M:G, _, Refusal) :- !,
    (   var(M)
    ->  Refusal = refused(M:G, "names its module only when it runs")
    ;   \+ atom(M)
    ->  fail                                  % not callable: the sandbox says so
    ;   \+ current_module(M)
    ->  Refusal = refused(M:G, "names no module the knowledge base has")
    ;   refusal(G, M, refused(Culprit, Why))
    ->  (   Culprit == G -> Refusal = refused(M:G, Why) ; Refusal = refused(Culprit, Why) )
    ).
refusal(G, _, _) :-
    \+ callable(G), !,
    fail.
refusal(G, C, Refusal) :-
    functor(G, Name, Arity),
    (   refused_call(Name, Arity, Kind)
    ->  refusal_reason(Kind, Why),
        Refusal = refused(G, Why)
    ;   \+ visible_from_ask(C, G)
    ->  ask_module(A),
        format(string(Why), "reaches ~q, which goals in module ~w do not see (they may call \c
                             the query API it imports and the libraries)", [C:Name/Arity, A]),
        Refusal = refused(G, Why)
    ;   format_call(G, Format)
    ->  format_refusal(G, Format, Refusal)
    ;   lambda_body(G, Body)
    ->  refusal(Body, C, Refusal)
    ;   meta_arg_refusal(G, C, Refusal)
    ).

%   Called in module C, G is the predicate it is in the ask module: a qualification that only
%   names where a visible predicate lives (lists:append/3, rdf_db:rdf/3) is fine; one that
%   reaches into a module's internals (kb_names:fresh_individual/3, user:foo) is not.
visible_from_ask(C, _) :-
    ask_module(C), !.
visible_from_ask(C, G) :-
    ask_module(A),
    predicate_property(C:G, implementation_module(I)),
    predicate_property(A:G, implementation_module(I)).

%   format/2,3 and debug/3 call the goals of their format's `~@` directives.
format_call(format(F, _), F).
format_call(format(_, F, _), F).
format_call(debug(_, F, _), F).

format_refusal(G, Format, refused(G, Why)) :-
    (   var(Format)
    ->  Why = "takes its format only when it runs, and a format's ~@ calls a goal"
    ;   format_text(Format, Text),
        sub_string(Text, _, _, _, "~@")
    ->  Why = "calls goals through ~@; call them directly"
    ).

format_text(F, Text) :- string(F), !, Text = F.
format_text(F, Text) :- atom(F), !, atom_string(F, Text).
format_text(F, Text) :- is_list(F), catch(string_codes(Text, F), _, fail), !.
format_text(F, Text) :- is_list(F), catch(string_chars(Text, F), _, fail), !.
format_text(_, "~@").               % anything else: assume the worst

%   yall lambdas called as goals: Params>>Body, Free/Lambda and \X^Body call their body (the
%   parameters are only variables to bind).
lambda_body(_>>Body, Body).
lambda_body(_/Lambda, Lambda).
lambda_body(\Lambda, Body) :- strip_lambda_params(Lambda, Body).

strip_lambda_params(X, X) :- var(X), !.
strip_lambda_params(_^B, Body) :- !, strip_lambda_params(B, Body).
strip_lambda_params(\X, Body) :- !, strip_lambda_params(X, Body).
strip_lambda_params(B, B).

%   The goal arguments of a meta-predicate, the control constructs included (they are
%   declared as meta-predicates too: ','(0, 0), \+(0), findall(?, 0, -), ...); ^/2 called as
%   a goal calls its second argument.
meta_arg_refusal(G, C, Refusal) :-          % call/N: the closure with the arguments given
    compound(G), compound_name_arguments(G, call, [Closure, A1|As]), !,
    (   var(Closure)
    ->  goal_arg_why(1, Why), Refusal = refused(G, Why)
    ;   extend_closure(Closure, [A1|As], Goal)
    ->  refusal(Goal, C, Refusal)
    ;   goal_arg_why(1, Why), Refusal = refused(G, Why)
    ).
meta_arg_refusal(G, C, Refusal) :-
    catch(predicate_property(C:G, meta_predicate(Spec)), _, fail), !,
    arg(I, Spec, S),
    meta_spec(S),
    arg(I, G, A),
    arg_refusal(A, S, G, C, Refusal), !.
meta_arg_refusal(_^G, C, Refusal) :-
    refusal(G, C, Refusal).

meta_spec(S) :- integer(S), !.
meta_spec(^).
meta_spec(//).

%   arg_refusal(+Arg, +Spec, +Parent, +Context, -Refusal)
arg_refusal(A, S, Parent, _, refused(Parent, Why)) :-
    var(A), !,
    goal_arg_why(S, Why).
arg_refusal(A, 0, _, C, Refusal) :- !,
    refusal(A, C, Refusal).
arg_refusal(A, N, Parent, C, Refusal) :- integer(N), !,
    length(Extra, N),
    (   extend_closure(A, Extra, G)
    ->  refusal(G, C, Refusal0),
        closure_culprit(Refusal0, G, Parent, Refusal)
    ;   goal_arg_why(N, Why), Refusal = refused(Parent, Why)
    ).
arg_refusal(A, ^, Parent, C, Refusal) :- !,
    strip_carets(A, G),
    arg_refusal(G, 0, Parent, C, Refusal).
arg_refusal(A, //, Parent, C, Refusal) :-
    dcg_refusal(A, Parent, C, Refusal).

goal_arg_why(0, "calls a goal that is a variable, only known when it runs; write it out") :- !.
goal_arg_why(//, "calls a grammar body that is a variable, only known when it runs") :- !.
goal_arg_why(_, "calls a closure that is not known before it runs; write it out").

%   A closure's own call is refused through the meta-call that makes it (its arguments are
%   only known when the meta-call runs): "maplist(assert, L) calls assert/1, which would ...".
closure_culprit(refused(Culprit, Why0), G, Parent, refused(Parent, Why)) :-
    Culprit == G, !,
    strip_module(G, _, Plain),
    functor(Plain, Name, Arity),
    format(string(Why), "calls ~q, which ~w", [Name/Arity, Why0]).
closure_culprit(Refusal, _, _, Refusal).

strip_carets(G, G) :- var(G), !.
strip_carets(_^G0, G) :- !, strip_carets(G0, G).
strip_carets(G, G).

%   extend_closure(+Closure, +Extra, -Goal): the closure called with the Extra arguments. A
%   yall lambda stays as it is: the walk looks into its body, whatever it is called with.
extend_closure(M:C, Extra, M:G) :- !, nonvar(C), extend_closure(C, Extra, G).
extend_closure(Free/L, Extra, Free/G) :- !, nonvar(L), extend_closure(L, Extra, G).
extend_closure(Ps>>B, _, Ps>>B) :- !.
extend_closure(\L, _, \L) :- !.
extend_closure(C, Extra, G) :-
    callable(C),
    C =.. L0, append(L0, Extra, L1), G =.. L1.

%   DCG bodies (phrase/2,3, call_dcg/3): terminals are data; {G} and non-terminals are calls.
dcg_refusal(B, Parent, _, refused(Parent, Why)) :-
    var(B), !, goal_arg_why(//, Why).
dcg_refusal(M:B, Parent, _, Refusal) :- !,
    (   var(M) -> Refusal = refused(Parent, "names its module only when it runs")
    ;   atom(M), current_module(M) -> dcg_refusal(B, Parent, M, Refusal)
    ;   Refusal = refused(Parent, "names no module the knowledge base has")
    ).
dcg_refusal(B, _, _, _) :- ( is_list(B) ; string(B) ), !, fail.
dcg_refusal((A, B), P, C, R) :- !, ( dcg_refusal(A, P, C, R) -> true ; dcg_refusal(B, P, C, R) ).
dcg_refusal((A ; B), P, C, R) :- !, ( dcg_refusal(A, P, C, R) -> true ; dcg_refusal(B, P, C, R) ).
dcg_refusal((A | B), P, C, R) :- !, ( dcg_refusal(A, P, C, R) -> true ; dcg_refusal(B, P, C, R) ).
dcg_refusal((A -> B), P, C, R) :- !, ( dcg_refusal(A, P, C, R) -> true ; dcg_refusal(B, P, C, R) ).
dcg_refusal(\+ A, P, C, R) :- !, dcg_refusal(A, P, C, R).
dcg_refusal({G}, _, C, R) :- !, refusal(G, C, R).
dcg_refusal(!, _, _, _) :- !, fail.
dcg_refusal(NT, Parent, C, R) :-
    (   extend_closure(NT, [_, _], G)
    ->  refusal(G, C, R0),
        closure_culprit(R0, G, Parent, R)
    ;   goal_arg_why(//, Why), R = refused(Parent, Why)
    ).

%!  refused_call(?Name, ?Arity, ?Kind) is nondet.
%   Calls ask refuses whatever their arguments, by what they would change: the knowledge base
%   (kb), the Prolog engine (engine) or the world outside it (world). An unbound Arity stands
%   for every arity. (Kind endpoint: the API predicates whose work is an endpoint's.)
refused_call(Name, Arity, Kind) :-
    refused_calls(Kind, Calls),
    member(Call, Calls),
    (   Call = Name/A -> A == Arity ; Name = Call ), !.

refusal_reason(kb,
               "would change the knowledge base; use the tell endpoint").
refusal_reason(endpoint,
               "is an endpoint's work, which changes the knowledge base; ask that endpoint").
refusal_reason(engine,
               "would change the Prolog engine the service runs (its flags, syntax, threads \c
                or tables), or stop it").
refusal_reason(world,
               "would reach outside the knowledge base (programs, files, streams, the \c
                environment)").

%   refused_calls(?Kind, -Calls): the calls of each kind, Name/Arity, or Name for every arity.
refused_calls(kb, [                         % the Prolog database, global variables
    assert, asserta, assertz, retract, retractall, abolish, erase, recorda, recordz, flag/3,
    nb_setval, b_setval, nb_linkval,
    dynamic, multifile, discontiguous, thread_local, volatile, public, compile_predicates,
    redefine_system_predicate,
    % the triple store
    rdf_assert, rdf_retractall, rdf_update, rdf_unload, rdf_unload_graph, rdf_reset_db,
    rdf_set_graph, rdf_create_graph, rdf_register_prefix, rdf_register_ns,
    rdf_unregister_prefix, rdf_set_predicate, rdf_monitor, rdf_gc
]).
refused_calls(endpoint, [kb_api/3, kb_load_ontology/2, pre_action_sequences/2]).
refused_calls(engine, [                     % tables
    table, untable, abolish_all_tables, abolish_table_subgoals, abolish_module_tables,
    abolish_private_tables, abolish_shared_tables, abolish_nonincremental_tables,
    % flags, syntax, streams
    set_prolog_flag, create_prolog_flag, set_prolog_stack, op/3, char_conversion/2,
    style_check/1, format_predicate/2, set_stream/2, set_input/1, set_output/1, setlocale/3,
    set_locale/1,
    % the debugger, the toplevel, stopping it
    debug/1, nodebug, trace, spy/1, nospy/1, leash/1, prolog/0, break/0, abort/0, halt,
    at_halt/1, initialization, prolog_listen,
    % threads, foreign code
    thread_create, thread_create_in_pool, thread_signal, thread_exit, first_solution/3,
    concurrent/3, concurrent_forall, concurrent_maplist, concurrent_and, call_in_thread,
    thread_send_message, thread_get_message, message_queue_create, message_queue_destroy,
    load_foreign_library
]).
refused_calls(world, [                      % programs, files, streams, the environment
    shell, process_create, process_kill, open, close, see/1, seen/0, tell/1, told/0, append/1,
    consult/1, '[|]'/2,                     % [File] as a goal consults it
    ensure_loaded/1, load_files, use_module, reexport, make/0,
    delete_file/1, rename_file/2, copy_file/2, make_directory/1, make_directory_path/1,
    delete_directory/1, chdir/1, working_directory/2, getenv/2, setenv/2, unsetenv/1,
    tmp_file/2, tmp_file_stream/3, qsave_program,
    % the triple store's files
    rdf_load, rdf_save, rdf_save_turtle, rdf_save_db, rdf_load_db, rdf_attach_db,
    rdf_detach_db, rdf_persistency
]).

% ---------------------------------------------------------------------------- running it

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

%!  error_text(+Error, -Text:string) is det.
%   The message SWI-Prolog prints for Error (message_to_string/2), trimmed; the error term
%   itself, quoted, when it cannot be translated.
error_text(E, Text) :-
    catch(( message_to_string(E, Text0),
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
