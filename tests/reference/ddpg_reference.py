#!/usr/bin/python3
"""An independent reference for camrl's authors'-code DDPG row, in PyTorch.

camrl's DDPG hint row misses the paper's train figure on seed-to-seed spread: some seeds
hold the zoom (or a position coordinate) at a clamp. Is that camrl's learner, or the
algorithm? This script answers with a second implementation that shares no code with camrl:
its own HPID loader, its own continuous camera simulator and PyTorch's autograd for the
network, wired as keras-rl's DDPGAgent wires the authors' model (passalis/rl_camera_control,
exp2_camera_control_cont.py and rl_control/models.py), read from their text, not copied:

- data: persons of --data, both series, each (person, series) a subject; the 256x256 image,
  the face box scaled with it and truncated to int; poses tilt -30..30, pan -45..45;
- simulator: the paper's CCS, continuous: the window centre and half-size move by 20 * a,
  the sum truncated to int, then the zoom and the centre clamped; 100 steps; hint reward with
  e_thres 0.2, a_p 0.5, a_r 0.2; BGR observation minus [109, 114, 131];
- network: conv 5x5/2 16, conv 3x3 32, conv 3x3 64, each batch norm (Keras: momentum 0.99,
  eps 1e-3), ReLU and 2x2 max-pool, FC 128 ReLU shared; actor FC 64 ReLU, FC 3 tanh; critic
  concat(action, FC 128) -> FC 64 ReLU -> FC 1; both last layers N(0, 0.001), biases 0,
  the rest Glorot uniform;
- keras-rl's DDPGAgent: one update per environment step after 500 warm-up steps, lock-step
  (the next action comes from the updated actor); replay 10,000, batch 32, uniform without
  replacement; the critic steps first (RMSProp lr 1e-2, rho 0.9, eps 1e-7, loss mean of
  0.5 (Q - y)^2, y = r + 0.1 Q'(s', mu'(s')), no bootstrap on the 100th step, which
  keras-rl's fit marks terminal), then the actor on -mean Q(s, mu(s)) at the stepped
  weights (RMSProp lr 1e-4), both optimizers over the shared trunk with their own
  accumulators, the actor's over every path from the trunk to Q; batch norm in training mode
  for both steps and in inference mode for acting and targets; soft target update, tau 1e-3,
  of weights and batch-norm averages; Gaussian action noise, sigma 0.1 annealed to 0.01 over
  49,000 steps, added to the actor's output and not clipped (keras-rl does not clip, nor
  does the authors' simulator);
- selection: the paper's protocol, as camrl runs it: every 5,000 steps the greedy actor
  plays 500 fixed train-split episodes, and the evaluation with the lowest position + zoom
  error is kept.

Its random streams are its own, so a seed here is not camrl's seed of the same number: the
comparison is between the two distributions of outcomes over seeds.

  tests/reference/ddpg_reference.py --data ../shared/hpid --seed 1 --out runs/reference/s1.json

One run, 49,500 updates, takes about an hour on one core; --steps and --eval-every shorten
it for a smoke test. Needs python3-torch and python3-opencv (Debian 12): run
tests/reference/setup.sh.
"""

import argparse
import json
import os
import re
import sys
import time

import cv2
import numpy as np
import torch
import torch.nn as nn

MEAN_BGR = np.array([109.0, 114.0, 131.0], dtype=np.float32)
TILTS = (-30, -15, 0, 15, 30)
PANS = (-45, -30, -15, 0, 15, 30, 45)
FRAME, MARGIN, ZMIN, ZMAX, ZTARGET, OBS, STEP = 512, 20, 64, 192, 96, 64, 20
NAME = re.compile(r"^person(\d\d)([12])(\d\d)([+-]\d+)([+-]\d+)\.jpg$")


# ---------------------------------------------------------------------------- data

def load_subjects(data_dir, persons):
    """[(person, series) -> {(tilt, pan): (image 256x256 uint8 BGR, (x0, y0, x1, y1))}]."""
    subjects = []
    for p in persons:
        folder = os.path.join(data_dir, "Person%02d" % p)
        if not os.path.isdir(folder):
            continue
        series = {1: {}, 2: {}}
        for name in sorted(os.listdir(folder)):
            m = NAME.match(name)
            if not m:
                continue
            s, tilt, pan = int(m.group(2)), int(m.group(4)), int(m.group(5))
            if tilt not in TILTS or pan not in PANS:
                continue
            with open(os.path.join(folder, name[:-3] + "txt")) as f:
                lines = [ln.strip() for ln in f.read().splitlines()]
            cx, cy, w, h = (int(v) for v in lines[3:7])
            img = cv2.imread(os.path.join(folder, name), cv2.IMREAD_COLOR)
            if img is None:
                raise SystemExit("cannot read %s" % os.path.join(folder, name))
            rows, cols = img.shape[:2]
            w, h = w // 2, h // 2
            x0, y0 = max(cx - w, 0), max(cy - h, 0)
            x1, y1 = min(cx + w, cols), min(cy + h, rows)
            sx, sy = 256.0 / cols, 256.0 / rows
            box = tuple(int(v) for v in (x0 * sx, y0 * sy, x1 * sx, y1 * sy))
            series[s][(tilt, pan)] = (cv2.resize(img, (256, 256)), box)
        for s in (1, 2):
            if len(series[s]) != len(TILTS) * len(PANS):
                raise SystemExit("Person%02d series %d: %d of the %d CCS poses found" %
                                 (p, s, len(series[s]), len(TILTS) * len(PANS)))
            subjects.append(series[s])
    if not subjects:
        raise SystemExit("no subjects of persons %s under %s" % (persons, data_dir))
    return subjects


# ---------------------------------------------------------------------------- simulator

class CameraCont:
    """The continuous camera simulator; one episode at a time, its own RandomState."""

    def __init__(self, subjects, rng):
        self.subjects, self.rng = subjects, rng

    def reset(self):
        r = self.rng
        self.z = int(r.randint(ZMIN, ZMAX + 1))
        subject = self.subjects[r.randint(len(self.subjects))]
        pose = (TILTS[r.randint(len(TILTS))], PANS[r.randint(len(PANS))])
        self.cx = int(r.randint(self.z + MARGIN, FRAME - self.z - MARGIN))
        self.cy = int(r.randint(self.z + MARGIN, FRAME - self.z - MARGIN))
        image, box = subject[pose]
        image = image.copy()
        frame = np.empty((FRAME, FRAME, 3), np.uint8)
        for c in range(3):
            colour = image[5:10, 5:10, c].mean()
            frame[:, :, c] = colour
            image[:, 0:5, c] = colour
            image[-2:, :, c] = colour
        ox, oy = int(r.randint(0, FRAME - 256 + 1)), int(r.randint(0, FRAME - 256 + 1))
        frame[oy:oy + 256, ox:ox + 256] = image
        self.frame = frame
        self.fx = (box[0] + ox + box[2] + ox) // 2
        self.fy = (box[1] + oy + box[3] + oy) // 2
        self.error = self._error()
        return self._observe()

    def _error(self):
        return (((self.z - ZTARGET) / 128.0) ** 2 + ((self.cx - self.fx) / 256.0) ** 2 +
                ((self.cy - self.fy) / 256.0) ** 2) / 3.0

    def _observe(self):
        crop = self.frame[self.cy - self.z:self.cy + self.z, self.cx - self.z:self.cx + self.z]
        return cv2.resize(crop, (OBS, OBS))  # uint8 HxWxC, BGR

    def step(self, a):
        self.cx = int(self.cx + float(a[0]) * STEP)
        self.cy = int(self.cy + float(a[1]) * STEP)
        self.z = min(max(int(self.z + float(a[2]) * STEP), ZMIN), ZMAX)
        lo, hi = self.z + MARGIN, FRAME - self.z - MARGIN
        self.cx = min(max(self.cx, lo), hi)
        self.cy = min(max(self.cy, lo), hi)
        before, self.error = self.error, self._error()
        reward = 0.0 if self.error > 0.2 else 1.0 - self.error / 0.2
        if self.error > before:
            reward -= 0.5
        elif self.error < before:
            reward += 0.2
        return self._observe(), reward

    def errors(self):
        return abs(self.cx - self.fx) + abs(self.cy - self.fy), abs(self.z - ZTARGET)


# ---------------------------------------------------------------------------- network

def glorot(module):
    nn.init.xavier_uniform_(module.weight)
    nn.init.zeros_(module.bias)
    return module


class ActorCritic(nn.Module):
    def __init__(self):
        super().__init__()
        layers, channels = [], 3
        for out, k, s in ((16, 5, 2), (32, 3, 1), (64, 3, 1)):
            layers += [glorot(nn.Conv2d(channels, out, k, stride=s)),
                       nn.BatchNorm2d(out, eps=1e-3, momentum=0.01), nn.ReLU(), nn.MaxPool2d(2)]
            channels = out
        layers += [nn.Flatten(), glorot(nn.Linear(256, 128)), nn.ReLU()]
        self.trunk = nn.Sequential(*layers)
        self.actor = nn.Sequential(glorot(nn.Linear(128, 64)), nn.ReLU(), nn.Linear(64, 3), nn.Tanh())
        self.critic_fc1 = glorot(nn.Linear(128 + 3, 64))
        self.critic_fc2 = nn.Linear(64, 1)
        for last in (self.actor[2], self.critic_fc2):
            nn.init.normal_(last.weight, 0.0, 0.001)
            nn.init.zeros_(last.bias)

    def critic(self, features, action):
        return self.critic_fc2(torch.relu(self.critic_fc1(torch.cat([action, features], 1))))


def to_input(frames):
    """uint8 [n, 64, 64, 3] BGR -> float [n, 3, 64, 64], mean-subtracted."""
    x = torch.from_numpy(frames.astype(np.float32) - MEAN_BGR)
    return x.permute(0, 3, 1, 2).contiguous()


def soft_update(target, online, tau):
    with torch.no_grad():
        for t, o in zip(target.parameters(), online.parameters()):
            t.mul_(1.0 - tau).add_(o, alpha=tau)
        for t, o in zip(target.buffers(), online.buffers()):
            if t.dtype.is_floating_point:
                t.mul_(1.0 - tau).add_(o, alpha=tau)


def make_optimizers(online, actor_lr=1e-4, critic_lr=1e-2):
    """keras-rl's two RMSProp optimizers, both over the shared trunk: (critic, actor)."""
    trunk = list(online.trunk.parameters())
    critic_head = list(online.critic_fc1.parameters()) + list(online.critic_fc2.parameters())
    critic_opt = torch.optim.RMSprop(trunk + critic_head, lr=critic_lr, alpha=0.9, eps=1e-7)
    actor_opt = torch.optim.RMSprop(trunk + list(online.actor.parameters()), lr=actor_lr,
                                    alpha=0.9, eps=1e-7)
    return critic_opt, actor_opt


def ddpg_update(online, target, critic_opt, actor_opt, s, a, r, s2, live, gamma=0.1, tau=1e-3,
                loss_scale=0.5):
    """One keras-rl DDPGAgent.backward on a batch: s, s2 [n, 3, 64, 64] network inputs, a
    [n, 3], r and live (0 on an episode's last step) [n]. The critic's loss is loss_scale *
    mean (Q - y)^2 (keras-rl: 0.5). Returns (critic loss, mean Q(s, a)) before the step."""
    with torch.no_grad():
        f2 = target.trunk(s2)
        y = r.unsqueeze(1) + gamma * live.unsqueeze(1) * target.critic(f2, target.actor(f2))
    online.train()
    critic_opt.zero_grad()
    q = online.critic(online.trunk(s), a)
    loss = (loss_scale * (q - y).pow(2)).mean()
    loss.backward()
    critic_opt.step()
    actor_opt.zero_grad()
    f = online.trunk(s)
    (-online.critic(f, online.actor(f)).mean()).backward()
    actor_opt.step()
    soft_update(target, online, tau)
    return float(loss) / loss_scale, float(q.mean())


# ---------------------------------------------------------------------------- evaluation

def evaluate(net, subjects, episodes, seed, steps=100, chunk=100):
    """The greedy actor (batch-norm averages) over `episodes` fixed initial states."""
    net.eval()
    pos, zoom = [], []
    rng = np.random.RandomState(seed)
    with torch.no_grad():
        for start in range(0, episodes, chunk):
            envs = [CameraCont(subjects, rng) for _ in range(min(chunk, episodes - start))]
            obs = np.stack([e.reset() for e in envs])
            for _ in range(steps):
                a = net.actor(net.trunk(to_input(obs))).numpy()
                obs = np.stack([e.step(a[i])[0] for i, e in enumerate(envs)])
            for e in envs:
                p, z = e.errors()
                pos.append(p)
                zoom.append(z)
    return float(np.mean(pos)), float(np.mean(zoom))


# ---------------------------------------------------------------------------- training

def train(args):
    torch.manual_seed(args.seed)
    rng = np.random.RandomState(args.seed)
    subjects = load_subjects(args.data, range(1, 11))
    print("%d train subjects from %s" % (len(subjects), args.data), flush=True)
    online = ActorCritic()
    target = ActorCritic()
    target.load_state_dict(online.state_dict())
    target.eval()
    critic_opt, actor_opt = make_optimizers(online)

    cap = 10000
    obs_buf = np.zeros((cap, OBS, OBS, 3), np.uint8)
    next_buf = np.zeros((cap, OBS, OBS, 3), np.uint8)
    act_buf = np.zeros((cap, 3), np.float32)
    rew_buf = np.zeros(cap, np.float32)
    live_buf = np.zeros(cap, np.float32)  # 0 on the episode's last step
    size = head = 0

    env = CameraCont(subjects, rng)
    evals, best = [], None
    t0 = time.time()
    obs, episode_step = env.reset(), 0
    for step in range(1, args.steps + 1):
        online.eval()
        with torch.no_grad():
            mu = online.actor(online.trunk(to_input(obs[None])))[0].numpy()
        sigma = max(0.01, 0.1 - (0.1 - 0.01) * (step - 1) / 49000.0)
        action = (mu + rng.normal(0.0, sigma, 3)).astype(np.float32)
        next_obs, reward = env.step(action)
        episode_step += 1
        last = episode_step >= 100
        obs_buf[head], next_buf[head], act_buf[head] = obs, next_obs, action
        rew_buf[head], live_buf[head] = reward, 0.0 if last else 1.0
        head = (head + 1) % cap
        size = min(size + 1, cap)
        obs = next_obs
        if last:
            obs, episode_step = env.reset(), 0

        if step > 500:
            idx = rng.choice(size, 32, replace=False)
            ddpg_update(online, target, critic_opt, actor_opt, to_input(obs_buf[idx]),
                        torch.from_numpy(act_buf[idx]), torch.from_numpy(rew_buf[idx]),
                        to_input(next_buf[idx]), torch.from_numpy(live_buf[idx]))

        if step % args.eval_every == 0:
            p, z = evaluate(online, subjects, args.eval_episodes, args.eval_seed)
            evals.append({"step": step, "updates": max(0, step - 500), "position": p, "zoom": z})
            if best is None or p + z < best["position"] + best["zoom"]:
                best = evals[-1]
            rate = step / (time.time() - t0)
            print("step %d: position %.2f zoom %.2f px (best %.2f / %.2f at %d), %.1f steps/s, "
                  "ETA %.0f min" % (step, p, z, best["position"], best["zoom"], best["step"], rate,
                                    (args.steps - step) / rate / 60.0), flush=True)
            if args.out:
                with open(args.out + ".tmp", "w") as f:
                    json.dump({"seed": args.seed, "steps": args.steps, "evals": evals,
                               "best": best, "wall_s": time.time() - t0}, f, indent=1)
                os.replace(args.out + ".tmp", args.out)
    return best


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog=__doc__.split("\n\n", 1)[1])
    ap.add_argument("--data", required=True, help="HPID directory (Person01 ...)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--steps", type=int, default=50000, help="environment steps (keras-rl nb_steps)")
    ap.add_argument("--eval-every", type=int, default=5000)
    ap.add_argument("--eval-episodes", type=int, default=500)
    ap.add_argument("--eval-seed", type=int, default=12345)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--out", help="JSON of every evaluation and the kept one")
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    if args.out:
        os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    best = train(args)
    if best:
        print("kept: step %d, position %.2f px, zoom %.2f px" % (best["step"], best["position"],
                                                                 best["zoom"]))


if __name__ == "__main__":
    sys.exit(main())
