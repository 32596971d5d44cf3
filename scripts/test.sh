#!/usr/bin/env bash
# Set up (idempotent) with the test, LLM-server, rl (stable-baselines3, seconds) and
# cluster (Ray, under a minute) extras, and run the whole test suite.
#   PACT_SETUP_LLM=0 leaves out the llama.cpp build (the tests marked llm then skip).
set -euo pipefail
cd "$(dirname "$0")/.."
EXTRAS=test,rl,cluster
if [ "${PACT_SETUP_LLM:-1}" != "0" ]; then
  EXTRAS=$EXTRAS,llm-server
fi
PACT_SETUP_EXTRAS=$EXTRAS bash scripts/setup.sh
export HF_HUB_OFFLINE=1 TRANSFORMERS_OFFLINE=1
.venv/bin/python -m pytest -q "$@"
