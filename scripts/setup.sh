#!/usr/bin/env bash
# One setup path: a virtual environment in .venv with every dependency.
# torch is pinned to 2.13.0 (the CPU wheel on this machine's disk); any other
# torch request would pull a multi-GB CUDA build.
#   PACT_SETUP_LLM=0 skips the llama.cpp build (about 7 minutes on 2 cores).
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
if [ ! -x .venv/bin/python ]; then
  "$PY" -m venv .venv
fi
.venv/bin/python -m pip install -q --upgrade pip
.venv/bin/python -m pip install -q torch==2.13.0
.venv/bin/python -m pip install -q -e ".[test]" torch==2.13.0
if [ "${PACT_SETUP_LLM:-1}" != "0" ]; then
  CMAKE_BUILD_PARALLEL_LEVEL=${CMAKE_BUILD_PARALLEL_LEVEL:-2} \
    .venv/bin/python -m pip install -q -e ".[llm]" torch==2.13.0
fi
echo "setup done: activate with 'source .venv/bin/activate'"
