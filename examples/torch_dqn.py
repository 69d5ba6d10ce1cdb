#!/usr/bin/env python3
"""A Double-DQN in PyTorch on camrl's DCS (the drone around the head, 5 actions), trained
through the Python module's vectorised env, then judged by the paper's evaluation protocol
(camrl.evaluate: the fixed initial states `camrl eval` uses), printed as camrl's table.

    /usr/bin/python3 examples/torch_dqn.py                       # synthetic persons 1-4, 4000 steps
    /usr/bin/python3 examples/torch_dqn.py --data DIR --persons-train 01-10 --persons-test 11-15

Without --data it writes the 4-person synthetic set (train 1-3, test 4) into a temporary
directory first. Torch runs on --threads threads (1 by default; the machine has 2 cores).
A few thousand steps is a demonstration, not the paper's run: `camrl run` trains the real
thing (deploy/configs).
"""

import argparse
import json
import os
import shutil
import sys
import tempfile
import time

import numpy as np
import torch
from torch import nn

import camrl


class QNet(nn.Module):
    """A small convolutional Q-network on the 64x64 BGR frame (uint8 in, Q-values out)."""

    def __init__(self, actions):
        super().__init__()
        self.register_buffer("mean", torch.tensor(camrl.CHANNEL_MEAN_BGR).view(1, 3, 1, 1))
        self.body = nn.Sequential(
            nn.Conv2d(3, 16, 8, stride=4), nn.ReLU(),   # 16 x 15 x 15
            nn.Conv2d(16, 32, 4, stride=2), nn.ReLU(),  # 32 x 6 x 6
            nn.Flatten(), nn.Linear(32 * 6 * 6, 128), nn.ReLU(), nn.Linear(128, actions))

    def forward(self, frames):  # frames: (N, 64, 64, 3) uint8
        x = frames.permute(0, 3, 1, 2).float()
        return self.body((x - self.mean) / 64.0)


class Replay:
    def __init__(self, capacity):
        self.obs = np.zeros((capacity, 64, 64, 3), np.uint8)
        self.next_obs = np.zeros_like(self.obs)
        self.actions = np.zeros(capacity, np.int64)
        self.rewards = np.zeros(capacity, np.float32)
        self.terminal = np.zeros(capacity, np.float32)
        self.capacity, self.size, self.at = capacity, 0, 0

    def add(self, obs, actions, rewards, next_obs, terminal):
        for i in range(len(actions)):
            j = self.at
            self.obs[j], self.next_obs[j] = obs[i], next_obs[i]
            self.actions[j], self.rewards[j], self.terminal[j] = actions[i], rewards[i], terminal[i]
            self.at = (self.at + 1) % self.capacity
            self.size = min(self.size + 1, self.capacity)

    def sample(self, rng, n):
        idx = rng.integers(0, self.size, size=n)
        return (torch.from_numpy(self.obs[idx]), torch.from_numpy(self.actions[idx]),
                torch.from_numpy(self.rewards[idx]), torch.from_numpy(self.next_obs[idx]),
                torch.from_numpy(self.terminal[idx]))


def train(args, data_train):
    rng = np.random.default_rng(args.seed)
    torch.manual_seed(args.seed)
    vec = camrl.make_vec("dcs", num_envs=args.num_envs, data=data_train, reward=args.reward, seed=args.seed)
    n_actions = vec.single_action_space.n
    q, target = QNet(n_actions), QNet(n_actions)
    target.load_state_dict(q.state_dict())
    opt = torch.optim.Adam(q.parameters(), lr=args.lr)
    replay = Replay(max(args.steps, 1000))
    obs, _ = vec.reset()
    obs = obs.copy()  # the vec env's buffers are overwritten by the next step: keep a copy
    steps, updates, losses, t0 = 0, 0, [], time.time()
    explore_steps = max(1, int(args.steps * args.explore_fraction))
    while steps < args.steps:
        eps = max(args.eps_end, 1.0 - (1.0 - args.eps_end) * steps / explore_steps)
        with torch.no_grad():
            greedy = q(torch.from_numpy(obs)).argmax(1).numpy()
        random_actions = rng.integers(0, n_actions, size=args.num_envs)
        actions = np.where(rng.random(args.num_envs) < eps, random_actions, greedy)
        next_obs, rewards, terminated, truncated, infos = vec.step(actions)
        # Same-step autoreset: where an episode ended, next_obs is already the next episode's
        # first frame; the transition's true next frame is infos["final_obs"].
        true_next = np.where(infos["_final_obs"][:, None, None, None], infos["final_obs"], next_obs)
        # DCS episodes end by their time limit (truncated): bootstrap through it; a terminal
        # only where the env says terminated (never, unless episode_end="terminated").
        replay.add(obs, actions, rewards, true_next, terminated.astype(np.float32))
        obs = next_obs.copy()
        steps += args.num_envs
        if replay.size >= args.warmup:
            for _ in range(args.updates_per_step):
                o, a, r, o2, term = replay.sample(rng, args.batch)
                with torch.no_grad():  # Double DQN: the online net picks, the target net values
                    a2 = q(o2).argmax(1, keepdim=True)
                    y = r + args.gamma * (1.0 - term) * target(o2).gather(1, a2).squeeze(1)
                loss = nn.functional.smooth_l1_loss(q(o).gather(1, a.unsqueeze(1)).squeeze(1), y)
                opt.zero_grad()
                loss.backward()
                opt.step()
                with torch.no_grad():
                    for p, tp in zip(q.parameters(), target.parameters()):
                        tp.mul_(1 - args.tau).add_(p, alpha=args.tau)
                updates += 1
                losses.append(loss.item())
        if args.log_every and steps % args.log_every < args.num_envs:
            print("step %6d  eps %.2f  updates %5d  loss %.4f  %.0f steps/s" % (
                steps, eps, updates, np.mean(losses[-100:]) if losses else float("nan"),
                steps / (time.time() - t0)), flush=True)
    return q, steps, updates, time.time() - t0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--data", help="HPID-layout directory (default: synthetic persons 1-4 in a temporary directory)")
    ap.add_argument("--persons-train", default=None, help="default 1-3 (synthetic) / 01-10")
    ap.add_argument("--persons-test", default=None, help="default 4 (synthetic) / 11-15")
    ap.add_argument("--steps", type=int, default=4000, help="env steps (all envs together)")
    ap.add_argument("--num-envs", type=int, default=4)
    ap.add_argument("--batch", type=int, default=32)
    ap.add_argument("--lr", type=float, default=1e-3)
    ap.add_argument("--gamma", type=float, default=0.95)
    ap.add_argument("--tau", type=float, default=0.01)
    ap.add_argument("--reward", default="hint", choices=["plain", "clipped", "hint"])
    ap.add_argument("--warmup", type=int, default=200, help="transitions before the first update")
    ap.add_argument("--updates-per-step", type=int, default=1, help="updates per vec step (num_envs transitions)")
    ap.add_argument("--explore-fraction", type=float, default=0.6)
    ap.add_argument("--eps-end", type=float, default=0.1)
    ap.add_argument("--eval-episodes", type=int, default=500, help="the paper's protocol counts 500")
    ap.add_argument("--threads", type=int, default=1, help="torch threads (1 or 2 on this machine)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--log-every", type=int, default=1000)
    ap.add_argument("--json", action="store_true", help="also print the figures as one JSON line")
    args = ap.parse_args(argv)
    torch.set_num_threads(args.threads)
    try:
        torch.set_num_interop_threads(1)
    except RuntimeError:  # already set in this process
        pass

    tmp = None
    if args.data is None:
        tmp = tempfile.mkdtemp(prefix="camrl_torch_dqn_")
        print("writing the synthetic data set (persons 1-4) to %s ..." % tmp, flush=True)
        camrl.synthesize(tmp, persons=4, seed=11)
        args.data = tmp
        args.persons_train = args.persons_train or "1-3"
        args.persons_test = args.persons_test or "4"
    args.persons_train = args.persons_train or "01-10"
    args.persons_test = args.persons_test or "11-15"
    try:
        train_data = camrl.load_data(args.data, persons=args.persons_train, ccs=False)
        test_data = camrl.load_data(args.data, persons=args.persons_test, ccs=False)
        q, steps, updates, seconds = train(args, train_data)
        print("trained: %d env steps, %d updates in %.1f s (torch %s, %d thread(s))" % (
            steps, updates, seconds, torch.__version__, torch.get_num_threads()))

        q.eval()

        def greedy(obs):  # called by the protocol with (n, 64, 64, 3) uint8 BGR frames
            with torch.no_grad():
                return q(torch.from_numpy(obs)).argmax(1).numpy()

        rows = {}
        for method, agent in (("Stay", "stay"), ("DQN (torch)", greedy)):
            rows[method] = {split: camrl.evaluate("dcs", agent, data=d, split=split, episodes=args.eval_episodes,
                                                  name="torch-dqn" if agent is greedy else None)
                            for split, d in (("train", train_data), ("test", test_data))}
        print()
        print("Evaluation (camrl's protocol: %d episodes, seed %d), dcs, train persons %s, test persons %s" % (
            args.eval_episodes, camrl.DEFAULT_EVAL_SEED, camrl._camrl.format_persons(train_data.persons),
            camrl._camrl.format_persons(test_data.persons)))
        print()
        print("| Method | Train tilt (deg) | Train pan (deg) | Test tilt (deg) | Test pan (deg) |")
        print("|---|---:|---:|---:|---:|")
        for method, r in rows.items():
            print("| %s | %.2f | %.2f | %.2f | %.2f |" % (method, r["train"]["tilt_error_deg"], r["train"]["pan_error_deg"],
                                                       r["test"]["tilt_error_deg"], r["test"]["pan_error_deg"]))
        if args.json:
            print(json.dumps({"steps": steps, "updates": updates, "seconds": seconds,
                              "rows": {m: {s: dict(v) for s, v in r.items()} for m, r in rows.items()}}))
    finally:
        if tmp:
            shutil.rmtree(tmp, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
