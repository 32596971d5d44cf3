"""Prompt texts of the prompting ask policies (own wording of the PACT appendix structure).

Every prompt starts with the same system message: the role, the decision
rule and the pre-ask state (time, inferred profile and traits, retrieved
history, candidates with the head's Yes/No predictions, ask count and
budget). Keeping that prefix identical across the calls of one decision lets
llama.cpp and vLLM reuse its KV cache; the step instruction follows as the
user message.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from pact_drake.world import CollaborationType, Intent, Observation, Stage, Task

from ..ask_policy import AskContext

NO_ASK_SENTENCE = "I do not need to ask a question."
ASK_SENTENCE = {
    Stage.INTENT: "What is your true intent?",
    Stage.TASK: "Which tasks do you need?",
}


@dataclass(frozen=True)
class PromptLimits:
    """How much of the state goes into a prompt (small models have small contexts)."""

    history_items: int = 4
    max_candidates: int = 6
    max_chars_per_item: int = 140


def _clip(text: str, n: int) -> str:
    text = " ".join(text.split())
    return text if len(text) <= n else text[: n - 3] + "..."


def describe_observation(obs: Observation) -> str:
    """What the robot saw, in one sentence."""
    parts = [f"person in the {obs.person_room.replace('_', ' ')}"]
    activity = obs.activity.replace("_", " ")
    if obs.moved_object:
        move = f"moved {obs.moved_object.replace('_', ' ')}"
        if obs.moved_from:
            move += f" from {obs.moved_from.replace('_', ' ')}"
        if obs.moved_to:
            move += f" to {obs.moved_to.replace('_', ' ')}"
        parts.append(move)
    else:
        parts.append(f"activity seen: {activity}")
    if obs.interacted:
        parts.append(f"at the {obs.interacted.replace('_', ' ')}")
    if obs.held_object:
        parts.append(f"holding {obs.held_object.replace('_', ' ')}")
    text = ", ".join(parts)
    if obs.task_text:
        text += f'. They said: "{obs.task_text}"'
    return text


def describe_candidate(candidate: Any) -> str:
    if isinstance(candidate, Intent):
        return candidate.text
    if isinstance(candidate, Task):
        text = candidate.text.replace("_", " ")
        if candidate.kind == "activity" and candidate.object_kind.replace("_", " ") not in text:
            text += f" (bring the {candidate.object_kind.replace('_', ' ')})"
        return text
    return str(getattr(candidate, "text", candidate))


def render_state(ctx: AskContext, limits: PromptLimits = PromptLimits()) -> str:
    """The pre-ask state as numbered input lines."""
    s = ctx.state
    n = limits.max_chars_per_item
    lines = [f"1. Current time: day {s.day}, {s.hour:02d}:00"]
    profile = _clip(s.inferred_profile, 2 * n) if s.inferred_profile else "not inferred yet"
    traits = (
        ", ".join(f"{k} {v:.1f}" for k, v in sorted(s.inferred_traits.items()))
        if s.inferred_traits
        else "not inferred yet"
    )
    who = f" ({s.person_label})" if s.person_label else ""
    lines.append(f"2. Human{who} profile: {profile}. Big Five traits: {traits}")
    history = sorted(s.retrieved, key=lambda h: -h.score)[: limits.history_items]
    if history:
        lines.append("3. Relevant previous records:")
        lines += [f"   - {_clip(h.text, n)}" for h in history]
    else:
        lines.append("3. Relevant previous records: none")
    lines.append(f"4. Observation: {_clip(describe_observation(s.observation), 2 * n)}")
    kind = "intents" if ctx.stage == Stage.INTENT else "tasks"
    if ctx.stage == Stage.TASK and ctx.final_intents:
        chosen = "; ".join(describe_candidate(i) for i in ctx.final_intents)
        lines.append(f"   Selected intents: {_clip(chosen, n)}")
    cands = sorted(ctx.candidates, key=lambda c: -c.score)[: limits.max_candidates]
    if cands:
        lines.append(f"5. Candidate {kind} and classifier predictions:")
        for i, c in enumerate(cands, 1):
            verdict = "Yes" if c.kept else "No"
            lines.append(
                f"   {i}. {_clip(describe_candidate(c.candidate), n)}: {verdict} ({c.score:.2f})"
            )
    else:
        lines.append(f"5. Candidate {kind}: none")
    used = ctx.budget_total - ctx.budget_left
    lines.append(f"6. ASK count today: {used} of {ctx.budget_total} ({ctx.budget_left} left)")
    return "\n".join(lines)


def decision_rule(stage: str) -> str:
    what = "true intent" if stage == Stage.INTENT else "needed tasks"
    return (
        f'Rule: answer "{NO_ASK_SENTENCE}" if the Yes predictions agree with each other and '
        f'with the person\'s context and are enough to act on. Answer "{ASK_SENTENCE[stage]}" '
        f"if the predictions conflict, do not fit the person, or leave no reliable {what}. "
        "Answer with that one sentence only."
    )


def system_message(ctx: AskContext, limits: PromptLimits = PromptLimits()) -> str:
    """Role + rule + state: the shared prefix of every call of one decision."""
    stage = ctx.stage
    what = "the human's true intent" if stage == Stage.INTENT else "which tasks the human needs"
    collab = (
        "pick-and-place help"
        if ctx.state.observation.collaboration == CollaborationType.PICK_PLACE
        else "free-form activity help"
    )
    return (
        f"You decide whether a household robot ({collab}) should ask the human to clarify {what}.\n"
        f"State:\n{render_state(ctx, limits)}\n{decision_rule(stage)}"
    )


def final_question(stage: str) -> str:
    return f'Should the robot ask? Reply "{NO_ASK_SENTENCE}" or "{ASK_SENTENCE[stage]}"'


def records_block(title: str, records: list[str]) -> str:
    if not records:
        return f"{title}: none yet"
    return f"{title}:\n" + "\n".join(f"- {r}" for r in records)


# ---------------------------------------------------------------- ProactiveCoT


def pcot_select(turn: int, turns: int, records: list[str]) -> str:
    return (
        f"{records_block('Completed analysis steps', records)}\n"
        f"This is reasoning round {turn} of {turns}. Plan one focal question for this round, "
        "for example: is the ask count near the budget; are all predictions No; do the Yes "
        "candidates fit the profile and the time. Do not repeat a completed step.\n"
        "Output exactly: Selected sub question: <your question>"
    )


def pcot_solve(question: str) -> str:
    return (
        f"Sub question: {question}\n"
        "Answer it from the state in two short sentences, then give an interim conclusion "
        "(ask or not ask)."
    )


def summary(stage: str, records: list[str]) -> str:
    return f"{records_block('Reasoning so far', records)}\n{final_question(stage)}"


# ------------------------------------------------------------------------ ToT


def tot_generate(depth: int, path: list[str], siblings: list[str]) -> str:
    avoid = f" It must differ from: {'; '.join(siblings)}." if siblings else ""
    return (
        f"{records_block('Reasoning path', path)}\n"
        f"Depth {depth}: propose one new aspect of the state to analyze for the ask "
        f"decision.{avoid}\n"
        "Output exactly: Focus: <aspect>"
    )


def tot_analyze(focus: str) -> str:
    return (
        f"Focus: {focus}\n"
        "Analyze the ask decision under this focus in two short sentences and end with "
        '"Leaning: Ask" or "Leaning: NoAsk".'
    )


def tot_score(focus: str, analysis: str) -> str:
    return (
        "You are a strict logical evaluator of one analysis step.\n"
        f"Focus: {focus}\nAnalysis: {analysis}\n"
        "Score 2 if it finds a real flaw in the predictions or firmly confirms they fit the "
        "person; 1 if acceptable but generic; 0 if it is wrong, contradicts the profile, or "
        "excuses poor predictions.\nOutput only one digit: 0, 1 or 2."
    )


# ------------------------------------------------------------------------ UoT


def uot_generate(records: list[str], remaining: tuple[str, ...]) -> str:
    return (
        f"{records_block('Completed verification records', records)}\n"
        f"Decisions still possible: {', '.join(remaining)}.\n"
        "Write 3 different verification questions that would show whether the robot must ask "
        "or must not ask: one on hard limits (ask count, time), one on profile and trait fit, "
        "one on prediction consistency.\nOutput exactly:\n"
        "Q1: <question>\nQ2: <question>\nQ3: <question>"
    )


def uot_simulate(check: str) -> str:
    return f"Verification question: {check}\nPredict its answer from the state in one sentence."


REMAINING_FORMAT = '"Remaining: Ask", "Remaining: NoAsk" or "Remaining: Ask, NoAsk"'


def uot_estimate(check: str, predicted: str, remaining: tuple[str, ...]) -> str:
    return (
        f"Verification question: {check}\nPredicted answer: {predicted}\n"
        f"Decisions possible now: {', '.join(remaining)}. If that answer holds, which decisions "
        f"stay possible? Output exactly one of {REMAINING_FORMAT}."
    )


def uot_execute(check: str) -> str:
    return (
        f"Verification question: {check}\n"
        "Carry out this check on the state now: give the evidence and the result in two "
        "short sentences."
    )


def uot_update(check: str, result: str, remaining: tuple[str, ...]) -> str:
    return (
        f"Verification question: {check}\nResult: {result}\n"
        f"Decisions possible before: {', '.join(remaining)}. Which decisions remain possible "
        f"after this result? Output exactly one of {REMAINING_FORMAT}."
    )
