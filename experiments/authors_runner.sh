#!/usr/bin/env bash
# The authors' DQN runner (junyaoshi/DeepRobots at 6402b0b) on many seeds: swimmer forward,
# `DQN/DQN_runner.py --episodes 10` (5,000 iterations), each seed scored by its own greedy rollout
# (dx over 200 actions of 8 s), beside `+variant=released_code` (experiments/authors_runner_table.py).
#
#   experiments/authors_runner.sh [first_seed] [last_seed]      (default 0 15; make authors-runner)
#
# Environment:
#   DEEPROBOTS  a clone (or bare git dir) of github.com/junyaoshi/DeepRobots holding commit 6402b0b;
#               default: cloned into .authors/DeepRobots.git on first use (needs github.com)
#   OUT         where the per-seed results go (default results/authors_runner/runner)
#   AUTHORS_VENV  the throwaway venv with tensorflow-cpu and tf-keras (default .authors/venv); it is
#               never the package's .venv and the package never imports TensorFlow
#
# The runner is unchanged except for deeprobots_6402b0b.patch (tf_keras for Keras 2, the Agg backend,
# one batched predict in place of eight per state) and run_seed.py (the seed, one TensorFlow thread,
# the result). Seeds run one after another; each writes OUT/seed_<n>.json when it finishes and a seed
# whose file exists is skipped, so an interrupted study loses at most the seed that was running.
set -euo pipefail
first=${1:-0}
last=${2:-15}
here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
out=${OUT:-$root/results/authors_runner/runner}
venv=${AUTHORS_VENV:-$root/.authors/venv}
git_dir=${DEEPROBOTS:-$root/.authors/DeepRobots.git}
commit=6402b0b642fee0ef967e17aac080f8f54b3779ed
src=$root/.authors/src-6402b0b
start=$(date +%s)

[[ "$first" =~ ^[0-9]+$ ]] || { echo "first_seed: not a seed number: '$first'" >&2; exit 2; }
[[ "$last" =~ ^[0-9]+$ ]] || { echo "last_seed: not a seed number: '$last'" >&2; exit 2; }

if [ ! -e "$git_dir" ]; then
	mkdir -p "$(dirname "$git_dir")"
	git clone --bare https://github.com/junyaoshi/DeepRobots "$git_dir.tmp" && mv "$git_dir.tmp" "$git_dir"
fi
[ -d "$git_dir/.git" ] && git_dir=$git_dir/.git
git --git-dir="$git_dir" cat-file -e "$commit^{commit}" 2>/dev/null \
	|| { echo "DEEPROBOTS: no commit $commit in '$git_dir'" >&2; exit 2; }

if [ ! -e "$venv/.installed" ]; then
	python3.11 -m venv "$venv"
	"$venv/bin/pip" install -q tensorflow-cpu==2.21.0 tf-keras==2.21.0 scipy matplotlib
	touch "$venv/.installed"
fi

if [ ! -e "$src/.patched" ]; then
	rm -rf "$src.tmp" && mkdir -p "$src.tmp"
	git --git-dir="$git_dir" archive "$commit" DQN/DQN_runner.py DQN/DQN_agent.py Robots utils | tar -x -C "$src.tmp"
	(cd "$src.tmp" && patch -p1 --quiet < "$here/authors_runner/deeprobots_6402b0b.patch")
	touch "$src.tmp/.patched"
	rm -rf "$src" && mv "$src.tmp" "$src"
fi

mkdir -p "$out"
for seed in $(seq "$first" "$last"); do
	if [ -e "$out/seed_$seed.json" ]; then echo "seed $seed: done before, kept"; continue; fi
	OMP_NUM_THREADS=1 TF_CPP_MIN_LOG_LEVEL=3 CUDA_VISIBLE_DEVICES="" \
		"$venv/bin/python" "$here/authors_runner/run_seed.py" "$src" "$seed" "$out" --episodes 10
done
echo "runner seeds $first-$last in $out, $(( $(date +%s) - start )) s"
