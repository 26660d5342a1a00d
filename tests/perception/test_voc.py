"""The evaluation's matching and AP are the PASCAL VOC devkit's, pinned by hand-computed cases."""

from __future__ import annotations

import pytest

from services.perception.voc import average_precision, voc_match

A = (0.0, 0.0, 10.0, 10.0)
B = (20.0, 0.0, 30.0, 10.0)


def shifted(box: tuple[float, float, float, float], dx: float) -> tuple[float, float, float, float]:
    return (box[0] + dx, box[1], box[2] + dx, box[3])


def test_the_best_match_wins_even_when_a_worse_one_is_free() -> None:
    # the old greedy match fell back to the next free ground truth; VOC does not
    gts = [("Apple", A), ("Apple", shifted(A, 3.0))]  # IoU 70/130 = 0.54 between the two
    dets = [("Apple", 0.9, A), ("Apple", 0.8, shifted(A, 1.0))]
    # the second detection: IoU with A 90/110 = 0.82 (taken), with the other 80/120 = 0.67
    assert voc_match(dets, gts, [False, False]) == [(0, 0, "tp"), (1, None, "fp")]


def test_iou_of_exactly_one_half_is_a_miss() -> None:
    # a 10 x 10 detection inside a 20 x 10 object: IoU 100 / 200 = 0.5 exactly
    assert voc_match([("Apple", 0.9, A)], [("Apple", (0.0, 0.0, 20.0, 10.0))], [False]) == [
        (0, None, "fp")
    ]
    # inside a 19 x 10 one: 100 / 190 = 0.53
    assert voc_match([("Apple", 0.9, A)], [("Apple", (0.0, 0.0, 19.0, 10.0))], [False]) == [
        (0, 0, "tp")
    ]


def test_a_detection_of_a_difficult_instance_is_neither_right_nor_wrong() -> None:
    gts = [("Apple", A), ("Apple", B)]
    dets = [("Apple", 0.9, A), ("Apple", 0.7, B), ("Apple", 0.6, shifted(A, 0.5))]
    assert voc_match(dets, gts, [True, False]) == [
        (0, 0, "ignored"),
        (1, 1, "tp"),
        (2, 0, "ignored"),  # a second hit on the difficult one is ignored too
    ]


def test_labels_must_agree() -> None:
    assert voc_match([("Orange", 0.9, A)], [("Apple", A)], [False]) == [(0, None, "fp")]


def test_all_point_average_precision_by_hand() -> None:
    # 3 objects; by score: tp, fp, tp -> precision 1, 1/2, 2/3 at recall 1/3, 1/3, 2/3.
    # The envelope is 1 up to recall 1/3 and 2/3 up to 2/3: AP = 1/3 + 1/3 * 2/3 = 5/9
    assert average_precision([(0.9, True), (0.8, False), (0.7, True)], 3) == pytest.approx(5 / 9)
    # order comes from the scores, not the list
    assert average_precision([(0.7, True), (0.9, True), (0.8, False)], 3) == pytest.approx(5 / 9)
    # a late true positive after a run of false ones lifts the envelope before it (VOC 2010+)
    scored = [(0.9, False), (0.8, False), (0.7, True), (0.6, True)]
    # precision at the two hits: 1/3 and 1/2; the envelope at recall 1/2 is 1/2: AP = 1/2 * 1/2
    assert average_precision(scored, 2) == pytest.approx(0.5 * 0.5 + 0.5 * 0.5)
    assert average_precision([], 2) == 0.0
