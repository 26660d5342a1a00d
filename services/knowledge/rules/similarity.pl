:- module(kb_similarity, [
    similarity/4
]).

/** <module> Operation similarity (paper 4.3, Tables 1 and 2)

SIM = sigmoid(k * sum of feature scores). Features of a class come from the ontology (shape,
material, typical size); features of a perceived instance take the class's shape and material
and the instance's measured size. Sizes are compared in centimetres; the volume is L x W x H in
cm^3.
*/

:- use_module(library(semweb/rdf_db)).
:- use_module(library(lists)).
:- use_module(library(pairs)).
:- use_module(names, [class_feature/3, is_class/1, most_specific_type/2, size_of/2]).

sigmoid_slope(0.3).

%!  features(+Entity, -Features) is det.
%   Features = f(Category, Shape, Material, Size), Size = s(L, W, H) in cm or `unknown`.
features(E, f(Cat, Shape, Mat, Size)) :-
    (   is_class(E) -> Cat = E, Class = E
    ;   most_specific_type(E, Class), Cat = Class
    ),
    (   class_feature(Class, ap:shapeOfObject, Shape) -> true ; Shape = unknown ),
    (   class_feature(Class, ap:materialOfObject, Mat) -> true ; Mat = unknown ),
    (   \+ is_class(E), size_of(E, L-W-H)
    ->  Lc is L * 100, Wc is W * 100, Hc is H * 100, Size = s(Lc, Wc, Hc)
    ;   class_feature(Class, ap:typicalLengthCm, Lc),
        class_feature(Class, ap:typicalWidthCm, Wc),
        class_feature(Class, ap:typicalHeightCm, Hc)
    ->  Size = s(Lc, Wc, Hc)
    ;   Size = unknown
    ).

%   Table 1.
nominal_score(_, unknown, _, 0) :- !.
nominal_score(_, _, unknown, 0) :- !.
nominal_score(category, A, A, 10) :- !.
nominal_score(category, _, _, 0).
nominal_score(shape, A, A, 4) :- !.
nominal_score(shape, _, _, -4).
nominal_score(material, A, A, 1) :- !.
nominal_score(material, _, _, -1).

%   Table 2: unit d per dimension, then the score of |x| in bands of d.
size_unit(volume, 10.0).
size_unit(length, 2.0).
size_unit(width, 1.0).
size_unit(height, 1.0).

%            <=1d  <=2d  <=3d  <=5d  >5d
size_bands(volume, [1, 0, 0, 0, -1]).
size_bands(length, [1, 0, 0, -1, -1]).
size_bands(width,  [2, 0, -1, -2, -2]).
size_bands(height, [1, 0, 0, -1, -1]).

size_score(Feature, A, B, Score) :-
    size_unit(Feature, D),
    X is abs(A - B) / D,
    size_bands(Feature, [S1, S2, S3, S5, S6]),
    Eps = 1.0e-9,
    (   X =< 1 + Eps -> Score = S1
    ;   X =< 2 + Eps -> Score = S2
    ;   X =< 3 + Eps -> Score = S3
    ;   X =< 5 + Eps -> Score = S5
    ;   Score = S6
    ).

size_scores(unknown, _, [volume-0, length-0, width-0, height-0]) :- !.
size_scores(_, unknown, [volume-0, length-0, width-0, height-0]) :- !.
size_scores(s(L1, W1, H1), s(L2, W2, H2), [volume-SV, length-SL, width-SW, height-SH]) :-
    V1 is L1 * W1 * H1, V2 is L2 * W2 * H2,
    size_score(volume, V1, V2, SV),
    size_score(length, L1, L2, SL),
    size_score(width, W1, W2, SW),
    size_score(height, H1, H2, SH).

%!  similarity(+A, +B, -Sim, -Scores) is det.
%   A and B are class or individual IRIs. Scores is a list Feature-Score.
similarity(A, B, Sim, Scores) :-
    features(A, f(C1, Sh1, M1, S1)),
    features(B, f(C2, Sh2, M2, S2)),
    nominal_score(category, C1, C2, SC),
    nominal_score(shape, Sh1, Sh2, SS),
    nominal_score(material, M1, M2, SM),
    size_scores(S1, S2, SizeScores),
    Scores = [category-SC, shape-SS, material-SM | SizeScores],
    pairs_values(Scores, Vs),
    sum_list(Vs, Sum),
    sigmoid_slope(K),
    Sim is 1 / (1 + exp(-K * Sum)).
