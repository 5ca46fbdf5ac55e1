#!/usr/bin/env bash
# The scale-out tests of docs/scale-out.md (quadctl/tests/scale_out.rs, ignored by default):
# the Slurm scripts on a single-node cluster the test starts and stops, the Kubernetes
# manifests against the API schema, tune's shards. Installs what they need when missing
# (Debian's slurm-wlm and munge; PyPI's kubernetes-validate in a venv under target/) and fails
# when it cannot: nothing is skipped.
set -euo pipefail
cd "$(dirname "$0")/.."

if [ "$(id -u)" -ne 0 ]; then
  echo "error: the Slurm test runs slurmd, which needs root" >&2
  exit 1
fi
missing=()
for tool in munged slurmctld slurmd sbatch; do
  command -v "$tool" >/dev/null 2>&1 || missing+=("$tool")
done
if [ ${#missing[@]} -gt 0 ]; then
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge >/dev/null
  for tool in munged slurmctld slurmd sbatch; do
    command -v "$tool" >/dev/null 2>&1 || {
      echo "error: $tool is still missing after apt-get install slurm-wlm munge" >&2
      exit 1
    }
  done
fi

venv=target/ci/kubernetes-validate
if [ ! -x "$venv/bin/kubernetes-validate" ]; then
  rm -rf "$venv"
  python3 -m venv "$venv"
  "$venv/bin/pip" install --quiet --disable-pip-version-check kubernetes-validate==1.37.0
fi
export KUBERNETES_VALIDATE="$PWD/$venv/bin/kubernetes-validate"

cargo test --release -p quadctl --test scale_out -- --include-ignored
