#!/usr/bin/env bash
# Workers on cluster nodes against a shared siloflowd: one worker per array task, using the
# task's cores for the engine. Submit with:
#   sbatch --array=0-7 deploy/slurm/siloflow-workers.sbatch
#SBATCH --job-name=siloflow-worker
#SBATCH --cpus-per-task=4
#SBATCH --time=24:00:00
#SBATCH --output=siloflow-worker-%A_%a.log
set -euo pipefail
: "${SILOFLOW_SERVER:?set SILOFLOW_SERVER=host:port of siloflowd}"
: "${SILOFLOW_TOKEN_FILE:=$HOME/.config/siloflow/worker.token}"
# A worker stopped by Slurm (SIGTERM at the time limit or preemption, `scancel --signal=TERM
# --full`: this script execs the worker, so it is the batch shell, not a job step) sends a last
# checkpoint and gives its lease back: the job is queued again at once, its attempt not counted,
# and the next worker resumes it from that checkpoint (one is also sent every
# SILOFLOW_CHECKPOINT_S seconds of wall time). Set SILOFLOW_TLS_CA if the server serves TLS.
exec siloflow-worker --server "$SILOFLOW_SERVER" --token-file "$SILOFLOW_TOKEN_FILE" \
  --threads "${SLURM_CPUS_PER_TASK:-1}" --worker-id "$(hostname)-${SLURM_ARRAY_TASK_ID:-0}" \
  --checkpoint-interval "${SILOFLOW_CHECKPOINT_S:-60}" ${SILOFLOW_TLS_CA:+--tls-ca "$SILOFLOW_TLS_CA"}
