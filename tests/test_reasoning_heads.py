"""Intent and task heads: propose / score / filter, training, Infer, history."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from pact_drake.reasoning.candidates import filter_kept, template_match
from pact_drake.reasoning.config import RobotConfig
from pact_drake.reasoning.head_model import check_finite
from pact_drake.reasoning.history import HistoryRecord, HistoryStore
from pact_drake.reasoning.infer import infer_intent, infer_task
from pact_drake.reasoning.intent_head import INTENT_ROW_DIM, IntentHead, IntentInputs
from pact_drake.reasoning.state import encode_context
from pact_drake.reasoning.task_head import TASK_ROW_DIM, TaskHead, TaskInputs
from pact_drake.reasoning.vocabulary import load_vocabulary, parse_vocabulary

from pact_drake.world import (
    Answer,
    CollaborationType,
    Intent,
    Scored,
    Stage,
    Task,
)
from tests.fixtures.robot_inputs import scene, type1_observation, type2_observation

NO_INPUTS = IntentInputs(history_votes={}, persona_freq={})


@pytest.fixture(scope="module")
def catalog():
    return scene()


@pytest.fixture(scope="module")
def vocabulary():
    return load_vocabulary()


def test_intent_head_shapes_and_kept_set(catalog, vocabulary):
    config = RobotConfig()
    head = IntentHead(config, vocabulary, seed=0)
    obs = type1_observation()
    ctx = encode_context(obs, catalog)
    cset, scored = head(ctx, obs, catalog, NO_INPUTS)
    assert len(scored) == config.n_intent_candidates
    assert cset.rows.shape == (config.n_intent_candidates, INTENT_ROW_DIM)
    scores = np.array([s.score for s in scored])
    assert np.all((scores >= 0) & (scores <= 1))
    kept = [s for s in scored if s.kept]
    assert 1 <= len(kept) <= config.max_kept_intents
    assert scored[int(np.argmax(scores))].kept
    # the best proposal has a slot of the robot's own (generic prior) that explains
    # the observed bowl: the prior fits the first task without the person's slots
    best = scored[int(np.argmax(scores))].candidate
    m, _ = template_match(obs, catalog, head.knowledge.templates(best, obs.collaboration,
                                                                 catalog))
    assert m >= 0.5


def test_task_head_proposes_remaining_tasks_only(catalog, vocabulary):
    config = RobotConfig()
    head = TaskHead(config, vocabulary, seed=0)
    obs = type1_observation()
    ctx = encode_context(obs, catalog)
    intents = (vocabulary.get("prepare_breakfast").as_intent(),)
    cset, scored = head(intents, ctx, obs, catalog, TaskInputs((1.0,), {}))
    assert 1 <= len(scored) <= config.n_task_candidates
    assert cset.rows.shape == (len(scored), TASK_ROW_DIM)
    for s in scored:
        t = s.candidate
        assert t.kind == "pick_place"
        assert t.object_id != obs.moved_object  # the observed first task is done
        assert catalog.object(t.object_id).receptacle != t.receptacle
    kept = [s for s in scored if s.kept]
    assert 1 <= len(kept) <= config.type1_remaining_tasks


def test_type2_task_head_proposes_helpful_objects(catalog, vocabulary):
    head = TaskHead(RobotConfig(), vocabulary, seed=0)
    obs = type2_observation()
    ctx = encode_context(obs, catalog)
    _, scored = head((vocabulary.get("read_book").as_intent(),), ctx, obs, catalog,
                     TaskInputs((1.0,), {}))
    assert scored and all(s.candidate.kind == "activity" for s in scored)
    assert obs.held_object not in {s.candidate.object_id for s in scored}
    assert len({s.candidate.object_id for s in scored}) == len(scored)


def test_heads_are_deterministic(catalog, vocabulary):
    obs = type1_observation()
    ctx = encode_context(obs, catalog)
    runs = []
    for _ in range(2):
        head = IntentHead(RobotConfig(epochs=20), vocabulary, seed=3)
        cset = head.propose(ctx, obs, catalog, NO_INPUTS)
        labels = np.zeros(len(cset), dtype=np.float32)
        labels[1] = 1.0
        for _ in range(4):
            head.add_examples(cset.rows, labels)
        head.train(0)
        runs.append(head.score(cset))
    assert np.array_equal(runs[0], runs[1])


def _synthetic_vocabulary():
    """Four meal intents: the observation is the same, only the hour tells them apart."""
    texts = ["prepare breakfast", "eat lunch", "have an afternoon snack", "make dinner"]
    return parse_vocabulary({"intents": [
        {"id": f"i{k}", "text": t} for k, t in enumerate(texts)]})


def test_training_improves_held_out_accuracy(catalog):
    """The true intent depends on the hour only: the prior cannot know, training can."""
    vocab = _synthetic_vocabulary()
    config = RobotConfig(n_intent_candidates=4, epochs=200, prior_pseudo_count=20.0)
    head = IntentHead(config, vocab, seed=1)
    truth = {h: f"i{min((h - 9) // 3, 3)}" for h in range(9, 21)}

    def accuracy(hours):
        hits = 0
        for h in hours:
            obs = type1_observation(hour=h)
            _, scored = head(encode_context(obs, catalog), obs, catalog, NO_INPUTS)
            hits += max(scored, key=lambda s: s.score).candidate.id == truth[h]
        return hits / len(hours)

    train_hours = [9, 11, 12, 14, 15, 17, 18, 20]
    held_out = [10, 13, 16, 19]
    before = accuracy(held_out)
    for day in range(6):
        for h in train_hours:
            obs = type1_observation(day=day, hour=h)
            cset = head.propose(encode_context(obs, catalog), obs, catalog, NO_INPUTS)
            labels = np.array([c.id == truth[h] for c in cset.items], dtype=np.float32)
            head.add_examples(cset.rows, labels)
    stats = head.train(0)
    after = accuracy(held_out)
    assert stats["intent_head/trained"] == 1.0
    assert stats["intent_head/loss"] < stats["intent_head/loss_first"]
    assert before <= 0.5
    assert after >= 0.75 and after > before


def test_filter_keeps_top_and_threshold():
    kept = filter_kept(np.array([0.1, 0.9, 0.5, 0.45, 0.2]), threshold=0.45, max_kept=3)
    assert kept.tolist() == [False, True, True, True, False]
    kept = filter_kept(np.array([0.1, 0.2]), threshold=0.9, max_kept=3)
    assert kept.tolist() == [False, True]  # at least one kept
    assert filter_kept(np.zeros(0), 0.5, 3).shape == (0,)


def test_nan_features_raise():
    with pytest.raises(ValueError, match="non-finite feature at row 1"):
        check_finite(np.array([[0.0, 1.0], [np.nan, 0.0]]), "test features")


def _task(obj: str, rec: str, kind: str = "pick_place") -> Task:
    return Task(kind=kind, text=f"{obj}->{rec}", object_id=obj, object_kind=obj,
                object_category="x", receptacle=rec)


def test_infer_replaces_kept_sets():
    a, b = Intent("a", "A"), Intent("b", "B")
    scored = (Scored(a, 0.3, True), Scored(b, 0.6, True), Scored(Intent("c", "C"), 0.1, False))
    assert infer_intent(scored, None) == (b, a)  # kept, best first
    assert infer_intent(scored, Answer(Stage.INTENT, "nothing")) == (b, a)
    clarified = Intent("z", "Z")
    assert infer_intent(scored, Answer(Stage.INTENT, "z", intent=clarified)) == (clarified,)
    with pytest.raises(ValueError, match="stage"):
        infer_intent(scored, Answer(Stage.TASK, "x"))

    obs = type1_observation()
    t1, t2 = _task("red_mug", "dining_table"), _task("banana", "kitchen_counter")
    tscored = (Scored(t1, 0.9, True), Scored(t2, 0.2, False))
    assert infer_task(tscored, None, obs) == (t1,)
    done = _task("white_bowl", "dining_table")  # the observed first task
    answered = (done, t2, _task("orange", "dining_table"))
    final = infer_task(tscored, Answer(Stage.TASK, "these", tasks=answered), obs)
    assert final == answered[1:]


def test_history_retrieval_decays_with_hours_back(catalog):
    store = HistoryStore(decay=0.9, hours_per_day=12)
    ctx = encode_context(type1_observation(), catalog)
    base = HistoryRecord(day=0, hour=9, collaboration=1, context_phrases=ctx.phrases,
                         context_text=ctx.text, final_intents=("a",), final_tasks=(),
                         intent_id="a", intent_text="A", intent_confirmed=True)
    store.append(base)
    store.append(dataclasses.replace(base, day=1, hour=9, intent_id="b"))
    store.append(dataclasses.replace(base, day=1, hour=15, intent_id="future"))
    items = store.retrieve(ctx.embedding, day=1, hour=12, top_k=5)
    assert [i.intent_id for i in items] == ["b", "a"]  # the future record is not retrieved
    assert items[0].score == pytest.approx(0.9 ** 3, rel=1e-4)
    assert items[1].score == pytest.approx(0.9 ** 15, rel=1e-4)


def test_history_jsonl_round_trip(tmp_path, catalog):
    ctx = encode_context(type2_observation(), catalog)
    path = tmp_path / "h.jsonl"
    store = HistoryStore(path=path)
    rec = HistoryRecord(day=2, hour=14, collaboration=2, context_phrases=ctx.phrases,
                        context_text=ctx.text, final_intents=("read_book",),
                        final_tasks=("bring the red book",), intent_id=None, intent_text=None,
                        intent_confirmed=False, approved_objects=("red_book",))
    store.append(rec)
    assert HistoryStore.read(path) == [rec]
    path.write_text(path.read_text() + "{not json\n")
    with pytest.raises(ValueError, match="h.jsonl:2"):
        HistoryStore.read(path)


def test_vocabulary_errors_name_the_file(tmp_path):
    bad = tmp_path / "intents.yaml"
    bad.write_text("intents: [\n")
    with pytest.raises(ValueError, match="intents.yaml"):
        load_vocabulary(bad)
    bad.write_text("intents:\n  - {text: no id}\n")
    with pytest.raises(ValueError, match="needs 'id' and 'text'"):
        load_vocabulary(bad)
    bad.write_text("intents: {a: 1}\n")
    with pytest.raises(ValueError, match="'intents' list"):
        load_vocabulary(bad)


def test_vocabulary_reads_only_public_fields(vocabulary):
    v = vocabulary.get("make_coffee")
    assert v.text
    assert {f.name for f in dataclasses.fields(v)} == {"id", "text"}
    assert vocabulary.for_collaboration(CollaborationType.PICK_PLACE) == vocabulary.intents


def test_nightly_training_gives_the_same_bits_as_torch_optims_adamw(monkeypatch):
    """The heads train with ``reasoning.optimizer.ForeachAdam`` (AdamW's multi-tensor
    update without torch.optim's wrappers, for speed); it must give the weights that
    ``torch.optim.AdamW``'s per-tensor update (CPU's default) gives, bit for bit, so
    records do not depend on that choice (or on a torch that changes it)."""
    import torch
    from pact_drake.reasoning import head_model

    hyper = head_model.HeadHyper(hidden=32, lr=3e-3, weight_decay=0.01, epochs=20,
                                 dropout=0.1, pseudo_count=20.0, max_learned_weight=0.8,
                                 min_examples=8, min_epochs=15)
    rng = np.random.default_rng(0)
    rows = rng.normal(size=(120, 24)).astype(np.float32)
    rows[:, 0] = rng.uniform(0.0, 1.0, len(rows))  # the prior column
    labels = (rows[:, 1] + rng.normal(0.0, 0.5, len(rows)) > 0.3).astype(np.float32)

    def trained() -> list:
        scorer = head_model.LearnedScorer("h", 24, hyper, seed=3, prior_column=0)
        scorer.add(rows, labels)
        scorer.train(1)
        return [scorer.weight] + [p.detach().clone() for p in scorer.model.parameters()]

    used = []
    real = head_model.ForeachAdam

    def spy(*args, **kwargs):
        used.append(kwargs.get("decoupled_weight_decay"))
        return real(*args, **kwargs)

    monkeypatch.setattr(head_model, "ForeachAdam", spy)
    fast = trained()

    def torch_adamw(params, *, lr, weight_decay, decoupled_weight_decay):
        assert decoupled_weight_decay
        return torch.optim.AdamW(params, lr=lr, weight_decay=weight_decay, foreach=False)

    monkeypatch.setattr(head_model, "ForeachAdam", torch_adamw)
    plain = trained()
    assert used and all(used)  # the fast one did use ForeachAdam, as AdamW
    assert fast[0] == plain[0]
    assert all(torch.equal(a, b) for a, b in zip(fast[1:], plain[1:], strict=True))
