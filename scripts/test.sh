#!/usr/bin/env bash
# Set up (idempotent) with the test, LLM-server, rl (stable-baselines3, seconds) and
# cluster (Ray, under a minute) extras, and run the whole test suite.
#   PACT_SETUP_LLM=0 leaves out the llama.cpp build (the tests marked llm then skip).
#   PACT_TEST_WORKERS=N runs the tests in N pytest-xdist workers, a file per worker at a
#   time (default 2, one a core here; 0 runs them in this process).
set -euo pipefail
cd "$(dirname "$0")/.."
EXTRAS=test,rl,cluster
if [ "${PACT_SETUP_LLM:-1}" != "0" ]; then
  EXTRAS=$EXTRAS,llm-server
fi
PACT_SETUP_EXTRAS=$EXTRAS bash scripts/setup.sh
export HF_HUB_OFFLINE=1 TRANSFORMERS_OFFLINE=1
WORKERS=${PACT_TEST_WORKERS:-2}
if [ "$WORKERS" = "0" ]; then
  .venv/bin/python -m pytest -q "$@"
else
  .venv/bin/python -m pytest -q -n "$WORKERS" --dist loadfile "$@"
fi
