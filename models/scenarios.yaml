# Named pact-drake scenarios (pact_drake.scenario.Scenario). Each entry is a full
# scenario; fields left out keep the dataclass defaults. `<<: *name` extends another,
# merging deeply: a section given here changes only the fields it names.
# Override any field on the command line:
#   pact-drake run --scenario quick --set episode.days=3

default: &default
  random_seed: 0
  station:
    scene: apartment
    time_step: 0.02
    contact_model: point
    discrete_contact_approximation: sap
  episode:
    days: 1
    steps_per_day: 12
    collaboration: 1
    setting: same_person_same_scene
    person: person_01
    method: ASK-RL
    fidelity: physics
    ask_budget: 20  # the smallest swept budget that rarely decides in any cell (docs/metrics.md)
    c_ask: 0.3
    c_err: 1.0

# Two steps of one day: a smoke run of the whole loop with physics.
quick:
  <<: *default
  episode:
    days: 1
    steps_per_day: 2
    method: ASK-RL
    fidelity: physics

# Fast protocol sweeps: the same plans executed kinematically.
kinematic_sweep:
  <<: *default
  episode:
    days: 5
    steps_per_day: 12
    fidelity: kinematic
  planning:
    # Short searches (the solve ends on the check budget, so the sweep stays
    # deterministic under load; the time limits only cap a pathological solve).
    arm_check_budget: 10000
    base_check_budget: 8000
    arm_time_limit_s: 5.0
    base_time_limit_s: 5.0

# Free-form (Type 2) collaboration, physics execution.
free_form:
  <<: *default
  episode:
    days: 3
    collaboration: 2

# A week in the loft, to exercise cross-day history.
loft_week:
  <<: *default
  station:
    scene: loft
  episode:
    days: 7

# Meshcat on, for watching a run live.
interactive:
  <<: *default
  station:
    meshcat: true
  episode:
    days: 1
    steps_per_day: 3
