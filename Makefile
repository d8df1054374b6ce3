# snake_dqn: every target creates .venv/ on its own, so a fresh clone needs nothing else.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

SEEDS ?= 5

# A study's sweep continues what an earlier run of its target left in its folder (resume=true):
# finished jobs are kept, stopped ones continue from their checkpoints, the others start. Nothing is
# deleted; remove the folder yourself to start afresh.
continue = $$(if [ -e $(1) ]; then echo "continuing $(1) (remove it to start afresh)" >&2; echo resume=true; fi)

.PHONY: help install test import-graph docs docs-serve test-slow lint bench bench-step bench-yardstick reproduce-table1 reproduce-tuned reproduce-fig5 grid-search long-run ablation reproduce-reliable released-code engines algorithms test-cluster navigate physics nlink nlink-wide nlink-wider robustness swimmer-v5 goal-nav latency sample-efficient robot-ready authors-runner baselines suite-time clean

help:  ## list the targets
	@grep -E '^[a-zA-Z0-9_-]+:.*## ' $(MAKEFILE_LIST) | awk 'BEGIN {FS = ":.*## "}; {printf "  %-18s %s\n", $$1, $$2}'

install: $(STAMP)  ## create .venv/, install snake_dqn with its dev tools and compile its kernels (no-op when up to date)

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	# The CPU wheel first: a looser torch requirement would pull a multi-GB CUDA build.
	$(BIN)/python -m pip install --quiet torch==2.13.0
	$(BIN)/python -m pip install --quiet -e '.[dev,physics]'
	# numba compiles the fast engine's kernels once into its cache (as pip compiles .pyc files)
	@echo "compiling the fast engine's kernels into numba's cache, once (about 40 s on an idle 2-core machine, up to 100 s beside other work)"
	$(BIN)/python -m snake_dqn.apps.warm
	touch $(STAMP)

test: install  ## the fast test suite on every core, the layers (import-linter, no import cycle) and the docs build among its tests, its 15 slowest tests listed
	@# the package's bytecode once for the suite's ~60 processes, which would each compile it again where
	@# PYTHONDONTWRITEBYTECODE is set (compileall writes it all the same, into __pycache__/, git-ignored;
	@# a tree it cannot write to only loses the saving, hence the leading -)
	-$(BIN)/python -m compileall -q snake_dqn experiments
	$(BIN)/python -m pytest --durations=15

suite-time:  ## make test on a fresh clone of HEAD, timed between two runs of a probe of the machine's speed (run it with nothing else on the machine; ARGS="--baseline REV --runs 2 --out FILE.jsonl": two commits side by side)
	$(PYTHON) experiments/suite_time.py $(ARGS)

docs: install  ## the docs site (mkdocs) into site/
	NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs build --strict

docs-serve: install  ## browse the docs site at http://127.0.0.1:8000
	NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs serve

import-graph: install  ## print the package's import graph between its layers, and any cycle
	$(BIN)/python experiments/import_graph.py

test-slow: install  ## run only the slow tests
	$(BIN)/python -m pytest -m slow

navigate: install  ## navigation from learned primitives: reliable forward/rotate_left/rotate_right (8 held-out seeds), 50 random courses per robot, on the kinematic robots and on their MuJoCo stand-ins: results/navigate/
	@start=$$(date +%s); \
	$(BIN)/python -m snake_dqn.train -m +experiment=reliable n_seeds=8 hydra.sweep.dir=results/navigate/runs $(call continue,results/navigate/runs) \
		+pair=wheeled-forward,wheeled-rotate_left,wheeled-rotate_right,swimmer-forward,swimmer-rotate_left,swimmer-rotate_right \
		|| echo "!! some primitive trainings failed"; \
	for robot in wheeled swimmer; do \
		$(BIN)/python -m snake_dqn.apps.navigate out=results/navigate/$$robot courses=50 \
			run_dirs=[results/navigate/runs/$$robot-forward,results/navigate/runs/$$robot-rotate_left,results/navigate/runs/$$robot-rotate_right] \
			|| exit 1; \
		$(BIN)/python -m snake_dqn.apps.navigate out=results/navigate/mujoco_$$robot courses=50 backend=mujoco \
			run_dirs=[results/navigate/runs/$$robot-forward,results/navigate/runs/$$robot-rotate_left,results/navigate/runs/$$robot-rotate_right] \
			|| exit 1; \
	done; \
	echo "done in $$(( $$(date +%s) - start )) s: results/navigate/{wheeled,swimmer,mujoco_wheeled,mujoco_swimmer}/navigate.md, navigate_courses.png"

physics: install  ## MuJoCo as the physical robot (both robots): validation, the reliable config (10 held-out seeds) trained kinematic and in MuJoCo, transfer: results/physics/
	@start=$$(date +%s); \
	$(BIN)/python -m snake_dqn.apps.physics_validation out=results/physics || exit 1; \
	$(BIN)/python -m snake_dqn.train +experiment=physics $(call continue,results/physics/runs) || echo "!! some physics jobs failed"; \
	$(BIN)/python -m snake_dqn.apps.transfer kinematic=results/physics/runs/kinematic \
		mujoco=results/physics/runs/mujoco out=results/physics || exit 1; \
	echo "done in $$(( $$(date +%s) - start )) s: results/physics/validation.md, transfer.md"

robustness: install  ## robustness curves of the reliable gaits (after make reproduce-reliable; robot_ready's too after make robot-ready) beside domain-randomised training (+experiment=randomized, randomized_ready): results/robustness/
	@test -d results/reliable/runs/swimmer-forward || { echo "run make reproduce-reliable first"; exit 1; }
	@start=$$(date +%s); \
	$(BIN)/python -m snake_dqn.train +experiment=randomized $(call continue,results/robustness/randomized) || echo "!! some randomized jobs failed"; \
	$(BIN)/python -m snake_dqn.train +experiment=randomized_ready $(call continue,results/robustness/randomized_ready) || echo "!! some randomized_ready jobs failed"; \
	runs=""; for p in swimmer-forward swimmer-rotate_left wheeled-forward; do \
		for d in results/reliable/runs/$$p results/robot_ready/runs/robot_ready/$$p results/robustness/randomized/$$p results/robustness/randomized_ready/$$p; do \
			test -d $$d && runs="$$runs,$$d"; \
		done; \
	done; \
	$(BIN)/python -m snake_dqn.apps.robustness out=results/robustness "run_dirs=[$${runs#,}]" || exit 1; \
	echo "done in $$(( $$(date +%s) - start )) s: results/robustness/robustness.md, robustness.png"

latency: install  ## latency as a task: reliable's eight jobs at k = 1 and 2 actions, delay-aware and -unaware, aware at 10,000 iterations, held-out seeds 100-131, beside the delay MDP's optimum: results/latency/
	@start=$$(date +%s); \
	$(BIN)/python -m snake_dqn.train +experiment=latency $(call continue,results/latency/runs) || echo "!! some latency jobs failed; the report lists them"; \
	$(BIN)/python -m snake_dqn.report study --runs results/latency/runs --out results/latency \
		--title "Latency of k actions: the reliable config delay-aware and -unaware, and delay-aware trained 10,000 iterations, held-out seeds 100-131" || exit 1; \
	$(BIN)/python experiments/latency_oracle.py --out results/latency/oracle.md || exit 1; \
	echo "done in $$(( $$(date +%s) - start )) s: results/latency/study.md, oracle.md"

sample-efficient: install  ## robot time: iterations to 0.9 per seed, shares at 500-5,000 iterations, the baseline and the chosen change (conf/efficiency/), held-out seeds 100-131: results/sample_efficient/
	@start=$$(date +%s); \
	$(BIN)/python -m snake_dqn.train +experiment=sample_efficient $(call continue,results/sample_efficient/runs) || echo "!! some jobs failed; the report lists them"; \
	$(BIN)/python -m snake_dqn.report efficiency --runs results/sample_efficient/runs --out results/sample_efficient || exit 1; \
	$(BIN)/python -m snake_dqn.report study --runs results/sample_efficient/runs --out results/sample_efficient \
		--title "Sample efficiency: the reliable config and its chosen change, held-out seeds 100-131" || exit 1; \
	echo "done in $$(( $$(date +%s) - start )) s: results/sample_efficient/efficiency.md, study.md"

robot-ready: install  ## the one configuration for a robot (+experiment=robot_ready, conf/ready/) on held-out seeds 100-131, trained once per task, scored in every condition (every start on and off the lattice, latency 1 and 2, the randomised robot) and in 1,000-action runs of its own: results/robot_ready/conditions.md
	@start=$$(date +%s); failed=""; \
	$(BIN)/python -m snake_dqn.train +experiment=robot_ready $(call continue,results/robot_ready/runs) || echo "!! some robot_ready jobs failed; the report lists them"; \
	$(BIN)/python -m snake_dqn.train +experiment=robot_ready agent.episodes=2 hydra.sweep.dir=results/robot_ready/runs_1000 $(call continue,results/robot_ready/runs_1000) || echo "!! some 1,000-action jobs failed; the report lists them"; \
	for job in results/robot_ready/runs/*/*/; do \
		test -f "$$job/checkpoint.pt" || continue; \
		for condition in task.latency=1 task.latency=2 robot=randomized; do \
			$(BIN)/python -m snake_dqn.evaluate run_dir="$$job" $$condition gait_figure=false > /dev/null \
				|| { echo "!! $$job not scored with $$condition"; failed=1; }; \
		done; \
	done; \
	$(BIN)/python -m snake_dqn.report study --runs results/robot_ready/runs --out results/robot_ready \
		--title "Gaits a robot can use: robot_ready on held-out seeds 100-131, 5,000 iterations" || failed=1; \
	$(BIN)/python -m snake_dqn.report efficiency --runs results/robot_ready/runs --out results/robot_ready || failed=1; \
	$(BIN)/python -m snake_dqn.report conditions --runs results/robot_ready/runs --short results/robot_ready/runs_1000 --out results/robot_ready \
		--title "Gaits a robot can use: robot_ready on held-out seeds 100-131 in every condition" || failed=1; \
	echo "done in $$(( $$(date +%s) - start )) s: results/robot_ready/conditions.md, study.md, efficiency.md"; \
	test -z "$$failed" || { echo "!! something above failed or was left out: see the lines with !! and the reports"; exit 1; }

goal-nav: install  ## the learned alternative to navigation's rule: goal-conditioned DQN (+variant=goal_nav, the goal seen as distance, cos and sin of its bearing; seeds 100-107, 40,000 iterations), both robots, on the same 50 courses: results/navigate/goal_{wheeled,swimmer}/
	@start=$$(date +%s); \
	for robot in wheeled swimmer; do \
		$(BIN)/python -m snake_dqn.apps.goal_nav robot=$$robot variant=goal_nav goal_features=cos_sin out=results/navigate/goal_$$robot || exit 1; \
	done; \
	echo "done in $$(( $$(date +%s) - start )) s: results/navigate/goal_wheeled/goal_nav.md, goal_swimmer/goal_nav.md"

swimmer-v5: install  ## Gymnasium's own Swimmer-v5: the learned gait (after make reproduce-reliable), the open-loop oscillator, DQN on joint-velocity strokes and on torque bins (PARTS=torque_dqn for one part): results/swimmer_v5/
	@start=$$(date +%s); parts=$(or $(PARTS),gait,open_loop,action_sets,velocity_dqn,torque_dqn); \
	case ",$$parts," in *,gait,*) test -d results/reliable/runs/swimmer-forward \
		|| { echo "run make reproduce-reliable first (or PARTS=open_loop,torque_dqn)"; exit 1; };; esac; \
	$(BIN)/python experiments/swimmer_v5.py --run results/reliable/runs/swimmer-forward --out results/swimmer_v5 \
		--parts $$parts || exit 1; \
	echo "done in $$(( $$(date +%s) - start )) s: results/swimmer_v5/swimmer_v5.md, swimmer_v5.json"

nlink: install  ## 4- and 5-link swimmers, forward and rotate_left, the nlink variant on 10 held-out seeds: results/nlink/
	@start=$$(date +%s); \
	$(BIN)/python -m snake_dqn.train +experiment=nlink $(call continue,results/nlink/runs) || echo "!! some nlink jobs failed"; \
	$(BIN)/python -m snake_dqn.report study --runs results/nlink/runs --out results/nlink \
		--title "More joints: the nlink variant on held-out seeds 100-109" || exit 1; \
	$(BIN)/python -m snake_dqn.report gaits --runs results/nlink/runs --out results/nlink || exit 1; \
	echo "done in $$(( $$(date +%s) - start )) s: results/nlink/study.md, gaits.md, gaits.png"

nlink-wide: install  ## the 128/64 candidate for more joints (variant=nlink_wide after +experiment=nlink) on the nlink study's 10 held-out seeds, 4 and 5 links, forward and rotate_left: results/nlink_wide/
	@start=$$(date +%s); \
	$(BIN)/python -m snake_dqn.train +experiment=nlink variant=nlink_wide 'tag=nlink_wide_$${robot.params.n_links}' hydra.sweep.dir=results/nlink_wide/runs $(call continue,results/nlink_wide/runs) || echo "!! some nlink_wide jobs failed"; \
	$(BIN)/python -m snake_dqn.report study --runs results/nlink_wide/runs --out results/nlink_wide \
		--title "More joints: nlink_wide on held-out seeds 100-109" || exit 1; \
	echo "done in $$(( $$(date +%s) - start )) s: results/nlink_wide/study.md"

nlink-wider: install  ## the 256/128 candidate for five links forward (variant=nlink_wider after +experiment=nlink) on the nlink study's 10 held-out seeds, 4 and 5 links, forward and rotate_left: results/nlink_wider/
	@start=$$(date +%s); \
	$(BIN)/python -m snake_dqn.train +experiment=nlink variant=nlink_wider 'tag=nlink_wider_$${robot.params.n_links}' hydra.sweep.dir=results/nlink_wider/runs $(call continue,results/nlink_wider/runs) || echo "!! some nlink_wider jobs failed"; \
	$(BIN)/python -m snake_dqn.report study --runs results/nlink_wider/runs --out results/nlink_wider \
		--title "More joints: nlink_wider on held-out seeds 100-109" || exit 1; \
	echo "done in $$(( $$(date +%s) - start )) s: results/nlink_wider/study.md"

test-cluster: install  ## one-node SLURM here (root; installs slurm-wlm, munge if missing), a real two-job sweep through hydra/launcher=slurm, then stops its daemons
	experiments/test_cluster.sh

lint: install  ## ruff check and format check
	$(BIN)/ruff check snake_dqn tests experiments
	$(BIN)/ruff format --check snake_dqn tests experiments

$(VENV)/.bench-installed: $(STAMP)
	$(BIN)/python -m pip install --quiet -e '.[dev,physics,bench]'
	touch $@

bench: $(VENV)/.bench-installed  ## the benchmark suite: env step, Algorithm 1 vs Stable-Baselines3, seed batch, memory
	$(BIN)/python experiments/bench.py

baselines: $(VENV)/.bench-installed  ## Stable-Baselines3's DQN, PPO, A2C and sb3-contrib's QRDQN (rl-baselines3-zoo's CartPole-v1 settings) on the eight tasks at 5,000 and 50,000 env steps, seeds 100-115, scored by the yardstick beside reliable and robot_ready; resumable; JOBS=n in parallel, ARGS=--tune then ARGS=--tuned for the sweep on seeds 0-15 and its best held out: results/baselines/
	@start=$$(date +%s); \
	$(BIN)/python experiments/baselines.py --out results/baselines --jobs $(or $(JOBS),1) $(ARGS) || exit 1; \
	echo "done in $$(( $$(date +%s) - start )) s: results/baselines/baselines.md, seeds.csv, cells.csv"

bench-step: install  ## time the exact reconstruction step against odeint and solve_ivp
	$(BIN)/python experiments/bench_step.py

bench-yardstick: install  ## time the yardstick's solve from coarser theta grids against the full grid alone, side by side
	$(BIN)/python experiments/bench_yardstick.py

reproduce-table1: install  ## the paper's Table 1, Figs. 3-5 and the t_interval study into results/ (SEEDS=5)
	@start=$$(date +%s); \
	echo "== 1/4 eight robot x task trainings, $(SEEDS) seeds each (Hydra multirun, joblib)"; \
	$(BIN)/python -m snake_dqn.train +experiment=table1 n_seeds=$(SEEDS) $(call continue,results/table1/runs) \
		|| echo "!! some table1 jobs failed; the table reports them as failed"; \
	echo "== 2/4 t_interval study: swimmer forward, t_interval 1, 2, 4, 8"; \
	$(BIN)/python -m snake_dqn.train +experiment=tinterval n_seeds=$(SEEDS) $(call continue,results/tinterval/runs) \
		|| echo "!! some t_interval jobs failed; the table reports them"; \
	echo "== 3/4 t_interval table and learning curves"; \
	$(BIN)/python -m snake_dqn.report tinterval --runs results/tinterval/runs --out results/tinterval; \
	echo "== 4/4 Table 1, geometric cross-check, best gaits, symmetry, Figs. 3-5"; \
	$(BIN)/python -m snake_dqn.report table1 --runs results/table1/runs --tinterval results/tinterval/runs \
		--out results/table1 || exit 1; \
	echo "done in $$(( $$(date +%s) - start )) s:"; \
	echo "  results/table1/table1.md (.csv, seeds.csv), fig3_wheeled_dA, fig4_gaits, fig5_swimmer_dA (.png, .pdf)"; \
	echo "  results/tinterval/tinterval.md, tinterval_curves.png"; \
	echo "  TensorBoard: $(BIN)/tensorboard --logdir results/table1/runs"

reproduce-tuned: install  ## Table 1 with the tuned config (lr 1e-3, C_update 100): results/table1_tuned/
	$(BIN)/python -m snake_dqn.train +experiment=table1_tuned n_seeds=$(SEEDS) $(call continue,results/table1_tuned/runs) || echo "!! some jobs failed"
	$(BIN)/python -m snake_dqn.report table1 --runs results/table1_tuned/runs --out results/table1_tuned

reproduce-fig5: install  ## the t_interval study alone: results/tinterval/ (SEEDS=5)
	$(BIN)/python -m snake_dqn.train +experiment=tinterval n_seeds=$(SEEDS) $(call continue,results/tinterval/runs) || echo "!! some jobs failed"
	$(BIN)/python -m snake_dqn.report tinterval --runs results/tinterval/runs --out results/tinterval

grid-search: install  ## §4.4's hyperparameter grid on the wheeled robot: results/grid/grid.md
	$(BIN)/python -m snake_dqn.train +experiment=grid_search $(call continue,results/grid/runs) || echo "!! some jobs failed"
	$(BIN)/python -m snake_dqn.report grid --runs results/grid/runs --out results/grid

long-run: install  ## the paper's 2M-iteration t_interval = 1 run (not part of CI): results/long_run/
	$(BIN)/python -m snake_dqn.train +experiment=long_tinterval1 $(call continue,results/long_run/checkpoint.pt)

ablation: install  ## the study of DQN's parts: every conf/variant on all eight tasks, 32 seeds (0-31): results/ablation/
	@start=$$(date +%s); \
	$(BIN)/python -m snake_dqn.train +experiment=ablation $(call continue,results/ablation/runs) || echo "!! some ablation jobs failed; the report lists them"; \
	$(BIN)/python -m snake_dqn.train +experiment=ablation +variant=mirror robot=swimmer $(call continue,results/ablation/runs/mirror) || echo "!! some mirror jobs failed"; \
	n=0; for d in results/released_code/runs/released_code results/released_code/runs/*/released_code; do \
		if [ -d "$$d" ]; then n=$$((n + 1)); mkdir -p results/ablation/runs/released_code_$$n; cp -rT "$$d" results/ablation/runs/released_code_$$n; fi; \
	done; [ $$n -gt 0 ] && echo "the released code's row: $$n run folder(s) of make released-code copied in" \
		|| echo "no released code's row: run make released-code SEEDS=32 first to have it"; \
	$(BIN)/python -m snake_dqn.report study --runs results/ablation/runs --out results/ablation \
		--title "Ablation study: DQN's parts, 32 seeds (0-31) per cell, 5,000 iterations"; \
	echo "ablation done in $$(( $$(date +%s) - start )) s: results/ablation/study.md"

reproduce-reliable: install  ## the reliable config on held-out seeds 100-131, all eight tasks: results/reliable/
	@start=$$(date +%s); \
	$(BIN)/python -m snake_dqn.train +experiment=reliable $(call continue,results/reliable/runs) || echo "!! some reliable jobs failed; the report lists them"; \
	$(BIN)/python -m snake_dqn.report study --runs results/reliable/runs --out results/reliable \
		--title "The reliable config on held-out seeds 100-131, 5,000 iterations" || exit 1; \
	$(BIN)/python experiments/every_start_ceiling.py --out results/reliable/every_start_ceiling.md || exit 1; \
	echo "done in $$(( $$(date +%s) - start )) s: results/reliable/study.md, every_start_ceiling.md"

algorithms: install  ## the algorithm plugins QR-DQN and Munchausen-DQN beside the reliable config's DQN, all eight tasks, seeds 0-31, Fisher's test per cell: results/algorithms/
	@start=$$(date +%s); \
	$(BIN)/python -m snake_dqn.train +experiment=algorithms $(call continue,results/algorithms/runs) || echo "!! some algorithms jobs failed or stopped; the report lists them"; \
	$(BIN)/python -m snake_dqn.report study --runs results/algorithms/runs --out results/algorithms \
		--title "The algorithm plugins beside DQN: the reliable config, seeds 0-31, 5,000 iterations"; \
	for algorithm in qr_dqn munchausen; do \
		$(BIN)/python -m snake_dqn.report compare --runs results/algorithms/runs --out results/algorithms \
			--a reliable --b $$algorithm --name compare_$$algorithm || exit 1; \
	done; \
	echo "done in $$(( $$(date +%s) - start )) s: results/algorithms/study.md, compare_qr_dqn.md, compare_munchausen.md"

engines: install  ## the reliable config on the fast and the torch engine, and two networks of your own (LayerNorm; per-action head), all eight tasks, seeds 0-31: results/engines/
	@start=$$(date +%s); \
	$(BIN)/python -m snake_dqn.train +experiment=engines $(call continue,results/engines/runs) || echo "!! some engines jobs failed; the report lists them"; \
	$(BIN)/python -m snake_dqn.report study --runs results/engines/runs --out results/engines \
		--title "The engines study: the reliable config's learner and networks, seeds 0-31, 5,000 iterations"; \
	$(BIN)/python -m snake_dqn.report compare --runs results/engines/runs --out results/engines \
		--a reliable --b reliable_torch || exit 1; \
	for net in layernorm per_action; do \
		$(BIN)/python -m snake_dqn.report compare --runs results/engines/runs --out results/engines \
			--a reliable_torch --b reliable_$$net --name compare_$$net || exit 1; \
	done; \
	echo "done in $$(( $$(date +%s) - start )) s: results/engines/study.md, compare.md, compare_layernorm.md, compare_per_action.md"

released-code: install  ## the authors' runner settings (+variant=released_code), SEEDS seeds (the README's table: SEEDS=32), all eight tasks, and its own-task table: results/released_code/
	@start=$$(date +%s); \
	$(BIN)/python -m snake_dqn.train +experiment=released_code n_seeds=$(SEEDS) $(call continue,results/released_code/runs/released_code) || echo "!! some jobs failed"; \
	$(BIN)/python -m snake_dqn.train +experiment=released_code_parts n_seeds=$(SEEDS) $(call continue,results/released_code/runs/released_narrow) || echo "!! some jobs failed"; \
	$(BIN)/python -m snake_dqn.report study --runs results/released_code/runs --out results/released_code \
		--title "The released code's settings, $(SEEDS) seeds, 5,000 iterations"; \
	$(BIN)/python -m snake_dqn.report own --runs results/released_code/runs --out results/released_code || exit 1; \
	echo "done in $$(( $$(date +%s) - start )) s: results/released_code/study.md, own_task.md"

authors-runner: install  ## the authors' DeepRobots runner (6402b0b, throwaway tf_keras venv in .authors/) on swimmer forward, seeds FIRST-LAST (default 0-15), beside released_code's 32 seeds (after make released-code): results/authors_runner/
	@start=$$(date +%s); \
	OUT=$(CURDIR)/results/authors_runner/runner experiments/authors_runner.sh $(or $(FIRST),0) $(or $(LAST),15) || exit 1; \
	$(BIN)/python experiments/authors_runner_table.py --runner results/authors_runner/runner \
		--job results/released_code/runs/released_code/swimmer-forward --out results/authors_runner || exit 1; \
	echo "done in $$(( $$(date +%s) - start )) s: results/authors_runner/authors_runner.md"

clean:  ## remove the virtual environment and caches
	rm -rf $(VENV) .pytest_cache .ruff_cache site
