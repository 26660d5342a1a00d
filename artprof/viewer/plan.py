"""The planner's reasoning as documents: one markdown page per planned action, grown from the
run's plan events (preconditions checked, why one failed, the alternatives ranked with what ranked
them, the one chosen, the attempts and their outcomes)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from schemas.planner import PlanEvent


@dataclass
class StepPage:
    """Everything the events said about one action instance, in arrival order."""

    action: str
    cls: str
    depth: int | None = None
    sections: list[str] = field(default_factory=list)

    def markdown(self) -> str:
        depth = "" if self.depth is None else f", pre-action depth {self.depth}"
        head = f"## {self.action}\n\n`{self.cls}`{depth}\n"
        return "\n".join([head, *self.sections])


def _cell(value: Any) -> str:
    text = "—" if value is None or value == "" else str(value)
    return text.replace("|", "\\|").replace("\n", " ")


def conditions_table(conditions: list[dict[str, Any]]) -> str:
    """Preconditions as checked: a markdown table."""
    if not conditions:
        return "_no preconditions_\n"
    rows = ["| condition | about | holds | why not |", "|---|---|---|---|"]
    for c in conditions:
        holds = "yes" if c.get("holds") else "**no**"
        rows.append(
            f"| {_cell(c.get('condition'))} | {_cell(c.get('subject'))} | {holds} "
            f"| {_cell(c.get('reason'))} |"
        )
    return "\n".join(rows) + "\n"


def alternatives_table(alternatives: list[dict[str, Any]]) -> str:
    """The ranked alternatives with the quantities that ranked them."""
    rows = [
        "| rank | pre-actions | makes hold | habit likelihood | distance | steps |",
        "|---|---|---|---|---|---|",
    ]
    for alt in alternatives:
        score = alt.get("score") or {}
        likelihood = score.get("habit_likelihood")
        distance = score.get("distance_m")
        makes = score.get("addresses")
        if makes and score.get("role"):
            makes = f"{makes} ({score['role']})"
        rows.append(
            f"| {alt.get('rank')} | {_cell(alt.get('sequence'))} | {_cell(makes)} "
            f"| {_cell(None if likelihood is None else f'{likelihood:.2f}')} "
            f"| {_cell(None if distance is None else f'{distance:.2f} m')} "
            f"| {_cell(score.get('steps'))} |"
        )
    return "\n".join(rows) + "\n"


class PlanPages:
    """Turns plan events into one page per action; `update` returns the page to (re)log."""

    def __init__(self) -> None:
        self.pages: dict[str, StepPage] = {}

    def update(self, event: PlanEvent) -> StepPage | None:
        if not event.action:
            return None
        page = self.pages.get(event.action)
        if page is None:
            page = self.pages[event.action] = StepPage(event.action, event.cls)
        d = event.details
        if page.depth is None and isinstance(d.get("depth"), int):
            page.depth = d["depth"]
        at = f"_t = {event.wall_s:.2f} s_"
        match event.kind:
            case "precondition_unmet":
                after = d.get("after_alternative")
                title = (
                    f"### Preconditions after alternative {after}"
                    if after
                    else "### Preconditions checked"
                )
                page.sections.append(
                    f"{title} ({at})\n\n{conditions_table(d.get('conditions', []))}\n"
                    f"Unmet: {event.message}\n"
                )
            case "alternatives_ranked":
                page.sections.append(
                    f"### Alternatives, best first ({at})\n\n"
                    f"{alternatives_table(d.get('alternatives', []))}"
                )
            case "alternative_chosen":
                page.sections.append(
                    f"**Chosen:** alternative {d.get('alternative')} of {d.get('of')}: "
                    f"{event.message}\n"
                )
            case "action_started":
                conditions = d.get("conditions", [])
                page.sections.append(
                    f"### Attempt {d.get('attempt', 1)} ({at})\n\n"
                    f"Preconditions hold:\n\n{conditions_table(conditions)}\n"
                    f"Executor: `{event.message}`\n"
                )
            case "action_result":
                took = d.get("duration_s")
                took_text = f" in {took:.2f} s" if isinstance(took, int | float) else ""
                code = f" (`{d['code']}`)" if d.get("code") else ""
                page.sections.append(f"**Result:** {event.message}{code}{took_text}\n")
            case _:
                page.sections.append(f"{event.kind}: {event.message}\n")
        return page
