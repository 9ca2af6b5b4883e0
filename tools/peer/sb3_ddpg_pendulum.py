# SPDX-License-Identifier: MIT
"""stable-baselines3's DDPG on Pendulum-v1, measured on pggpm's metric; and one SB3 update
recorded as a fixture for tests/rl/test_ddpg_sb3_update.cpp.

Run it through tools/peer/run_sb3.sh, which makes its own virtualenv (.venv-peer) from
tools/peer/requirements-sb3.txt (torch is several GB: never in tools/requirements.txt).

  learn   SB3 DDPG with train_pendulum's comparison settings (128-128 networks, batch 64,
          tau 0.02, learning rate 1e-3 for both networks, gamma 0.98, 200 uniform warm-up
          steps (SB3 adds the noise to these too), one update per step, Gaussian noise of
          --noise_sigma in SB3's [-1, 1] action space, which is --noise_sigma of
          train_pendulum). After every episode (at SB3's callback, one update before the
          episode's last; --eval_after_update: after it, as train_pendulum) the
          deterministic policy is evaluated as pggpm evaluates it: the mean return over
          reset(seed = 2**31 + i), i < 20. Writes one row per (seed, episode) and one row
          per seed with the first episode whose evaluation mean reaches the threshold.
  compare SB3's episodes to the threshold (learn's _to_threshold.csv) against a
          train_pendulum run directory (its runs/<algo>-seed<k>.csv) on the seeds both have:
          per seed, reached counts, medians and a two-sided Mann-Whitney U p-value (scipy;
          "never" ranks above every reached value) and a permutation p-value of the
          difference of medians. The same U test for each seed's mean evaluation over
          all its episodes (the area under the learning curve).
          --env pggpm/Pendulum-v1 trains on pggpm's port through its Python package
          (python/pggpm; run_sb3.sh installs it into .venv-peer), the same numbers as
          gymnasium's under float64 actions (python/tests/test_envs.py):
            bash tools/peer/run_sb3.sh learn --env pggpm/Pendulum-v1 --seeds 0 --episodes 10
  record  one SB3 DDPG update on a fixed batch of 64 Pendulum transitions, from SB3's own
          initial networks (seed 0; 16-16 hidden units, the settings above otherwise): the
          networks before, the batch, the networks after (data/reference/sb3_ddpg_update.csv).
"""
import argparse
import csv
import sys

import numpy as np


def make_env(env_id):
    import gymnasium as gym

    if env_id.startswith("pggpm/"):
        import pggpm  # noqa: F401  (registers pggpm/Pendulum-v1: the Python package, pip install .)
    return gym.make(env_id)


def make_model(seed, noise_sigma, learning_starts=200, net_arch=(128, 128), env_id="Pendulum-v1"):
    import torch
    from stable_baselines3 import DDPG
    from stable_baselines3.common.noise import NormalActionNoise

    torch.set_num_threads(1)
    env = make_env(env_id)
    noise = NormalActionNoise(mean=np.zeros(1), sigma=noise_sigma * np.ones(1)) if noise_sigma > 0 else None
    return DDPG(
        "MlpPolicy",
        env,
        learning_rate=1e-3,
        buffer_size=200000,
        learning_starts=learning_starts,
        batch_size=64,
        tau=0.02,
        gamma=0.98,
        train_freq=1,
        gradient_steps=1,
        action_noise=noise,
        policy_kwargs=dict(net_arch=list(net_arch)),
        seed=seed,
        device="cpu",
        verbose=0,
    )


def evaluate(model, envs):
    """pggpm's evaluation: deterministic policy, mean return over reset(2**31 + i)."""
    obs = np.stack([e.reset(seed=2**31 + i)[0] for i, e in enumerate(envs)])
    total = np.zeros(len(envs))
    done = np.zeros(len(envs), dtype=bool)
    while not done.all():
        actions, _ = model.predict(obs, deterministic=True)
        for i, e in enumerate(envs):
            if done[i]:
                continue
            o, r, terminated, truncated, _ = e.step(actions[i])
            obs[i] = o
            total[i] += r
            done[i] = terminated or truncated
    return float(total.mean())


def learn(args):
    import gymnasium as gym
    from stable_baselines3.common.callbacks import BaseCallback

    per_episode, per_seed = [], []
    for seed in args.seeds:
        model = make_model(seed, args.noise_sigma, env_id=args.env)
        eval_envs = [make_env(args.env) for _ in range(args.eval_episodes)]
        curve = []

        class EvalAfterEpisode(BaseCallback):
            # SB3 calls _on_step after env.step, before it stores the transition and before
            # that step's update. --eval_after_update waits for the update (the next
            # rollout's start, or the end of training), which is when train_pendulum evaluates.
            pending = False

            def _on_step(self):
                if self.locals["dones"][0]:
                    if args.eval_after_update:
                        self.pending = True
                    else:
                        curve.append(evaluate(self.model, eval_envs))
                return True

            def _on_rollout_start(self):
                if self.pending:
                    curve.append(evaluate(self.model, eval_envs))
                    self.pending = False

            def _on_training_end(self):
                self._on_rollout_start()

        model.learn(total_timesteps=200 * args.episodes, callback=EvalAfterEpisode())
        first = first_reaching(curve, args.threshold)
        for k, m in enumerate(curve):
            per_episode.append((seed, k + 1, repr(m)))
        per_seed.append((seed, "never" if first is None else first, repr(curve[-1])))
        print(f"seed {seed}: episodes to {args.threshold:g}: {per_seed[-1][1]}, final {curve[-1]:.1f}", flush=True)
    with open(args.out + "_episodes.csv", "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["seed", "episode", "eval_mean"])
        w.writerows(per_episode)
    with open(args.out + "_to_threshold.csv", "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["seed", "episodes_to_threshold", "final_eval_mean"])
        w.writerows(per_seed)
    reached = sorted(float(s[1]) if s[1] != "never" else np.inf for s in per_seed)
    print(f"reached {sum(np.isfinite(reached))} of {len(reached)}, median {np.median(reached):g}")


def first_reaching(curve, threshold):
    return next((k + 1 for k, m in enumerate(curve) if m >= threshold), None)


def compare(args):
    from scipy.stats import mannwhitneyu

    if not args.sb3_csv.endswith("_to_threshold.csv"):
        sys.exit(f"compare: --sb3_csv {args.sb3_csv} is not learn's <out>_to_threshold.csv")
    sb3 = {}
    with open(args.sb3_csv) as f:
        for row in csv.DictReader(f):
            sb3[int(row["seed"])] = None if row["episodes_to_threshold"] == "never" else int(row["episodes_to_threshold"])
    sb3_auc = {}
    with open(args.sb3_csv.replace("_to_threshold.csv", "_episodes.csv")) as f:
        for row in csv.DictReader(f):
            sb3_auc.setdefault(int(row["seed"]), []).append(float(row["eval_mean"]))
    ours, ours_auc = {}, {}
    for seed in sb3:
        path = f"{args.ours_dir}/runs/{args.algo}-seed{seed}.csv"
        try:
            with open(path) as f:
                curve = [float(row["eval_mean"]) for row in csv.DictReader(f)]
        except FileNotFoundError:
            continue
        ours[seed] = first_reaching(curve, args.threshold)
        ours_auc[seed] = curve
    seeds = [s for s in (args.seeds or sorted(sb3)) if s in sb3 and s in ours]
    if not seeds:
        sys.exit("compare: no seed is in both runs")
    show = lambda v: "never" if v is None else str(v)
    key = lambda v: np.inf if v is None else float(v)
    print(f"seeds {seeds[0]}-{seeds[-1]} ({len(seeds)}), episodes to {args.threshold:g}")
    for name, d, auc in (("SB3", sb3, sb3_auc), ("pggpm", ours, ours_auc)):
        vals = [key(d[s]) for s in seeds]
        print(f"  {name:6s} {' '.join(show(d[s]) for s in seeds)} | reached {sum(np.isfinite(vals))}/{len(vals)}"
              f" | median {np.median(vals):g} | mean eval over episodes: median {np.median([np.mean(auc[s]) for s in seeds]):.1f}")
    a, b = [key(sb3[s]) for s in seeds], [key(ours[s]) for s in seeds]
    p = mannwhitneyu(a, b, alternative="two-sided").pvalue
    pa = mannwhitneyu([np.mean(sb3_auc[s]) for s in seeds], [np.mean(ours_auc[s]) for s in seeds],
                      alternative="two-sided").pvalue
    print(f"  Mann-Whitney U, two-sided: episodes to threshold p = {p:.3g}; mean eval over episodes p = {pa:.3g}")
    # The criterion's own statistic: how often does a random relabelling of the pooled seeds
    # give a difference of medians at least as large? ("never" counts as episodes + 1.)
    cap = float(max(len(c) for c in sb3_auc.values()) + 1)
    pooled = np.minimum(np.array(a + b), cap)
    observed = abs(np.median(pooled[: len(a)]) - np.median(pooled[len(a):]))
    rng = np.random.default_rng(0)
    hits = 0
    for _ in range(args.permutations):
        perm = rng.permutation(pooled)
        hits += abs(np.median(perm[: len(a)]) - np.median(perm[len(a):])) >= observed
    print(f"  difference of medians {observed:g}; permutation p = {(hits + 1) / (args.permutations + 1):.3g}"
          f" ({args.permutations} relabellings, seeded)")


def f32(x):
    return repr(float(np.float32(x)))  # the shortest text that round-trips through strtof


def record(args):
    import torch
    from stable_baselines3.common.type_aliases import ReplayBufferSamples

    model = make_model(0, 0.0, learning_starts=0, net_arch=args.net_arch)
    policy = model.policy
    rng = np.random.default_rng(20261216)
    # A batch of real Pendulum transitions from random states and actions.
    env = model.env.envs[0].unwrapped
    n = 64
    obs, act, rew, nxt = [], [], [], []
    for _ in range(n):
        env.state = np.array([rng.uniform(-np.pi, np.pi), rng.uniform(-8, 8)])
        o = env._get_obs()
        scaled = rng.uniform(-1, 1, size=1).astype(np.float32)  # SB3 stores [-1, 1] actions
        o2, r, _, _, _ = env.step(policy.unscale_action(scaled))
        obs.append(o)
        act.append(scaled)
        rew.append(r)
        nxt.append(o2)
    t = lambda a: torch.as_tensor(np.asarray(a, dtype=np.float32))
    batch = ReplayBufferSamples(observations=t(obs), actions=t(act), next_observations=t(nxt),
                                dones=torch.zeros(n, 1), rewards=t(rew).reshape(n, 1))

    rows = []

    def dump(prefix, module):
        for name, p in module.state_dict().items():
            for i, v in enumerate(p.detach().numpy().reshape(-1)):  # row-major: W is out x in
                rows.append((prefix + name, i, f32(v)))

    dump("before.actor.", policy.actor.mu)
    dump("before.critic.", policy.critic.qf0)
    for name, arr in (("observations", obs), ("actions", act), ("rewards", rew), ("next_observations", nxt)):
        for i, v in enumerate(np.asarray(arr, dtype=np.float32).reshape(-1)):
            rows.append(("batch." + name, i, f32(v)))
    model.replay_buffer.sample = lambda *a, **k: batch
    from stable_baselines3.common.logger import configure
    model.set_logger(configure(None, []))
    model.train(gradient_steps=1, batch_size=n)
    for prefix, module in (("after.actor.", policy.actor.mu), ("after.critic.", policy.critic.qf0),
                           ("after.actor_target.", policy.actor_target.mu),
                           ("after.critic_target.", policy.critic_target.qf0)):
        dump(prefix, module)
    import stable_baselines3
    with open(args.out, "w", newline="") as f:
        f.write(f"# One stable-baselines3 {stable_baselines3.__version__} DDPG update (torch {torch.__version__}),"
                " written by tools/peer/sb3_ddpg_pendulum.py record\n")
        f.write(f"# networks {'-'.join(map(str, args.net_arch))}, lr 1e-3, tau 0.02, gamma 0.98; W row-major (out x in);"
                " batch actions in [-1, 1]\n")
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["tensor", "index", "value"])
        w.writerows(rows)
    print(f"wrote {len(rows)} values to {args.out}")


def parse_seeds(text):
    """train_pendulum's seed lists: 7, 0-9, 1,3,5, 0-4,10."""
    seeds = []
    for part in text.split(","):
        first, _, last = part.partition("-")
        seeds.extend(range(int(first), int(last or first) + 1))
    return seeds


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True)
    lp = sub.add_parser("learn")
    lp.add_argument("--seeds", type=parse_seeds, default=list(range(10)), help="seed list as train_pendulum's: 0-29, 1,3,5")
    lp.add_argument("--episodes", type=int, default=30)
    lp.add_argument("--env", default="Pendulum-v1",
                    help="gymnasium's Pendulum-v1 or pggpm's gymnasium-exact port, pggpm/Pendulum-v1")
    lp.add_argument("--noise_sigma", type=float, default=0.1)
    lp.add_argument("--eval_episodes", type=int, default=20)
    lp.add_argument("--threshold", type=float, default=-200)
    lp.add_argument("--out", default="out/sb3_ddpg")
    lp.add_argument("--eval_after_update", action="store_true",
                    help="evaluate after the episode's last update, as train_pendulum does (default: at SB3's "
                    "callback, one update before)")
    cp = sub.add_parser("compare")
    cp.add_argument("--sb3_csv", default="out/sb3_ddpg_to_threshold.csv", help="learn's _to_threshold.csv")
    cp.add_argument("--ours_dir", required=True, help="a train_pendulum --out directory")
    cp.add_argument("--algo", default="ddpg", help="the runs/<algo>-seed<k>.csv to read")
    cp.add_argument("--seeds", type=parse_seeds, default=None, help="a subset (default: every seed of both)")
    cp.add_argument("--threshold", type=float, default=-200)
    cp.add_argument("--permutations", type=int, default=20000)
    rp = sub.add_parser("record")
    rp.add_argument("--out", default="data/reference/sb3_ddpg_update.csv")
    rp.add_argument("--net_arch", type=lambda s: [int(x) for x in s.split(",")], default=[16, 16],
                    help="hidden sizes of both networks (default 16,16: a small fixture, the same arithmetic)")
    args = p.parse_args()
    {"learn": learn, "compare": compare, "record": record}[args.command](args)


if __name__ == "__main__":
    sys.exit(main())
