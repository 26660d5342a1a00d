"""What the planner reads out of the knowledge base's precondition and alternatives replies:
which conditions fail, which one an alternative was planned for, and the text of both for plan
events and failure reasons.
"""

from __future__ import annotations

from typing import Any

import msgspec

from schemas import knowledge_planning as kp


def sequence_text(seq: list[kp.ActionInstance]) -> str:
    """A pre-action sequence as a person reads it: `OpeningABox(box_1) -> ...`."""
    return " -> ".join(f"{a.cls}({a.object_acted_on or a.to_location})" for a in seq)


def unmet_conditions(pre: kp.PreconditionsReply) -> set[tuple[str, str | None]]:
    """The (condition, subject) pairs that do not hold."""
    return {(c.condition, c.subject) for c in pre.conditions if not c.holds}


def unmet_predicates(pre: kp.PreconditionsReply) -> set[tuple[str, str]]:
    """The (predicate, role) pairs that do not hold."""
    return {(c.predicate, c.role) for c in pre.conditions if not c.holds}


def unmet_text(pre: kp.PreconditionsReply) -> str:
    """Why the preconditions fail, for plan events and failure reasons."""
    return "; ".join(c.reason or c.condition for c in pre.conditions if not c.holds)


def addressed(alts: kp.AlternativesReply, number: int) -> tuple[str, str] | None:
    """The unmet condition (predicate, role) alternative `number` was planned to make hold."""
    if number > len(alts.scores):
        return None
    score = alts.scores[number - 1]
    return (score.addresses, score.role)


def checked(pre: kp.PreconditionsReply) -> list[dict[str, Any]]:
    """The preconditions as checked, for plan events (and so for the recording)."""
    return [
        {"condition": c.condition, "subject": c.subject, "holds": c.holds, "reason": c.reason}
        for c in pre.conditions
    ]


def ranked(alts: kp.AlternativesReply) -> list[dict[str, Any]]:
    """The alternatives in the knowledge base's order, each with what ranked it."""
    scores: list[kp.AlternativeScore | None] = list(alts.scores)
    scores += [None] * (len(alts.sequences) - len(scores))
    return [
        {
            "rank": rank,
            "sequence": sequence_text(sequence),
            "score": msgspec.to_builtins(score) if score is not None else {},
        }
        for rank, (sequence, score) in enumerate(zip(alts.sequences, scores, strict=False), 1)
    ]


def keep_order(alts: kp.AlternativesReply, order: list[str] | None) -> kp.AlternativesReply:
    """`alts` in the order of the earlier ranking `order` (sequence texts), when it proposes
    nothing that ranking did not; else as the knowledge base ranked them now."""
    if order is None:
        return alts
    texts = [sequence_text(seq) for seq in alts.sequences]
    if any(t not in order for t in texts):
        return alts
    scores: list[kp.AlternativeScore | None] = list(alts.scores)
    scores += [None] * (len(texts) - len(scores))
    pairs = sorted(zip(texts, alts.sequences, scores, strict=True), key=lambda p: order.index(p[0]))
    kept = [s for _, _, s in pairs]
    return msgspec.structs.replace(
        alts,
        sequences=[seq for _, seq, _ in pairs],
        scores=[s for s in kept if s is not None] if all(s is not None for s in kept) else [],
    )
