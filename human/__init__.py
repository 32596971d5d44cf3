"""The simulated person (depends on pact_drake.world and pact_drake.embedding only).

* :mod:`human.profiles`   ten people: persona, Big Five, routine (models/people/)
* :mod:`human.vocabulary` the intent vocabulary and task templates (models/intents.yaml)
* :mod:`human.grounding`  templates -> tasks on the objects and receptacles of a scene
* :mod:`human.memory`     the person's own day-scoped retrieval (MiniLM, 0.95 decay)
* :mod:`human.simulator`  SimulatedHuman: hourly needs, answers, checkpoints
* :mod:`human.judge`      the deterministic judge (Feedback, ask labels)
* :mod:`human.motion`     kinematic MotionClips for the humanoid
* :mod:`human.llm_person` optional LLM-driven person (OpenAI-compatible, cached)
"""
