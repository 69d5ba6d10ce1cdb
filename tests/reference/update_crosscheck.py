#!/usr/bin/python3
"""camrl's DDPG update against the reference's, one update at a time, from the same state.

camrl_ddpg_update_dump runs N updates of the learner a config builds (learner::LearnerCore,
what the learner service trains) and writes the batches and the learner's whole state
before and after every update: online and target weights, batch-norm statistics and the
RMSProp accumulators. For each update k this script loads camrl's state k into the
reference's network and optimizers (ddpg_reference.py: PyTorch autograd, torch.optim.RMSprop),
runs the reference's ddpg_update on batch k, and compares the step it takes with the step
camrl took, tensor by tensor:

  error = |step_camrl - step_reference| / |step_reference|   (L2 norms over the tensor)

The same reference update in float64, from the same state, is the judge: float32 rounding
alone gives the reference's own float32 step an error against it, the noise floor, and
camrl's step should be as close to it as that. The reference's critic loss and mean Q(s, a)
at state k are also compared with what camrl reported (a forward-pass check).

The reference's critic loss is the config's: keras-rl's 0.5 * mean (Q - y)^2 with
learner.critic_half_mse, else camrl's default mean (Q - y)^2, so that the two steps are the
same function. The two losses give RMSProp the same steps up to its epsilon, and only when
the accumulators have seen one scale from the first update on; the free run measures how
far apart they go.

The free run starts three reference runs from camrl's state 0 (fresh accumulators) and lets
each go its own way for the N updates: the float64 reference, the float32 one, and the
float64 one with the other critic loss; the last two, and camrl, are measured against the
first. It shows how fast rounding-sized differences grow, which is why no two
implementations (nor one on another thread count) share a seed's run.

Not compared: the convolution biases. Batch norm follows each convolution, so the loss does
not depend on them and their gradient is 0 in exact arithmetic; RMSProp turns float noise
there into steps of +-lr * sqrt(10) at random. They are listed, and they change nothing
downstream (the batch norm subtracts them again; in inference they enter only as their
difference with the moving mean, whose steps therefore carry some of that noise too).

  build/tests/camrl_ddpg_update_dump --config C --data ../shared/hpid --out /tmp/xc --updates 20
  tests/reference/update_crosscheck.py /tmp/xc
"""

import argparse
import json
import os
import sys

import numpy as np
import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import ddpg_reference as ref  # noqa: E402


def to_torch_layout(name, v):
    """camrl's tensor (Keras order) -> the reference's parameter of the same role."""
    if name.endswith("/kernel") and name.startswith("conv"):
        return v.transpose(3, 2, 0, 1)  # (kh, kw, cin, cout) -> (cout, cin, kh, kw)
    if name == "fc1/kernel":  # rows NHWC (p * 64 + c) -> columns NCHW (c * 4 + p)
        return v.reshape(4, 64, 128).transpose(2, 1, 0).reshape(128, 256)
    if name == "critic_fc/kernel":  # camrl concat(features, action), the reference (action, ...)
        return np.concatenate([v[128:], v[:128]], 0).T
    if name.endswith("/kernel"):
        return v.T
    return v


def torch_tensor_of(net, name):
    """The reference's parameter or buffer playing camrl's tensor `name`."""
    layer, _, what = name.partition("/")
    if layer.startswith("conv"):
        i = 4 * (int(layer[4]) - 1)
        if layer.endswith("_bn"):
            bn = net.trunk[i + 1]
            return {"gamma": bn.weight, "beta": bn.bias, "moving_mean": bn.running_mean,
                    "moving_variance": bn.running_var}[what]
        return {"kernel": net.trunk[i].weight, "bias": net.trunk[i].bias}[what]
    module = {"fc1": net.trunk[13], "critic_fc": net.critic_fc1, "critic_q": net.critic_fc2,
              "actor_fc": net.actor[0], "actor_out": net.actor[2]}[layer]
    return {"kernel": module.weight, "bias": module.bias}[what]


class Layout:
    def __init__(self, manifest):
        self.tensors = manifest["tensors"]
        self.params = [t for t in self.tensors if t["role"] == "online" and t["kind"] == "param"]
        # Offsets of each online parameter within camrl's flat parameter array.
        self.flat = {}
        pos = 0
        for t in self.params:
            self.flat[t["name"]] = pos
            pos += t["size"]
        self.slots = {t["role"]: t for t in self.tensors if t["kind"] == "slot"}
        self.trunk_end = self.flat["critic_fc/kernel"]
        self.actor_begin = self.flat["actor_fc/kernel"]

    def value(self, snap, t):
        return snap[t["offset"]:t["offset"] + t["size"]].reshape(t["shape"])

    def slot_of(self, snap, optimizer, begin, t):
        """optimizer's RMSProp accumulator for online parameter t, in t's shape."""
        s = self.slots[optimizer]
        start = s["offset"] + self.flat[t["name"]] - begin
        return snap[start:start + t["size"]].reshape(t["shape"])


def load_state(layout, snap, online, target, critic_opt, actor_opt, dtype):
    with torch.no_grad():
        for t in layout.tensors:
            if t["kind"] == "slot":
                continue
            net = online if t["role"] == "online" else target
            dst = torch_tensor_of(net, t["name"])
            dst.copy_(torch.from_numpy(np.array(
                to_torch_layout(t["name"], layout.value(snap, t)))).to(dtype))
    for t in layout.params:
        p = torch_tensor_of(online, t["name"])
        off = layout.flat[t["name"]]
        sources = []
        if off < layout.actor_begin:
            sources.append((critic_opt, "critic", 0))
        if off < layout.trunk_end:
            sources.append((actor_opt, "actor_on_trunk", 0))
        elif off >= layout.actor_begin:
            sources.append((actor_opt, "actor", layout.actor_begin))
        for opt, slot, begin in sources:
            acc = layout.slot_of(snap, slot, begin, t)
            opt.state[p] = {"step": torch.tensor(1.0),  # RMSprop only counts it
                            # A copy: RMSprop updates it in place, and a float32 view
                            # would write into the dump's arrays.
                            "square_avg": torch.from_numpy(np.array(
                                to_torch_layout(t["name"], acc))).to(dtype)}


def read_params(layout, net):
    return {t["name"]: torch_tensor_of(net, t["name"]).detach().double().numpy().copy()
            for t in layout.tensors if t["role"] == "online" and t["kind"] != "slot"}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog=__doc__.split("\n\n", 1)[1])
    ap.add_argument("dump", help="directory written by camrl_ddpg_update_dump")
    ap.add_argument("--tolerance", type=float, default=10.0,
                    help="fail when camrl's median or 90th-percentile error on a compared tensor "
                         "exceeds this many times the float32 reference's (default 10)")
    ap.add_argument("--json", help="write the per-update figures here")
    args = ap.parse_args()
    torch.set_num_threads(1)

    with open(os.path.join(args.dump, "manifest.json")) as f:
        m = json.load(f)
    k_updates, n = m["updates"], m["batch"]
    if not (m["actor_trains_trunk"] and m["critic_steps_first"]):
        raise SystemExit("the reference is keras-rl's DDPGAgent (actor_trains_trunk and "
                         "critic_steps_first); %s has not both" % m["config"])
    differs = [k for k, want in (("activation", "relu"), ("optimizer", "rmsprop"),
                                 ("regularisation", "batchnorm"), ("td3", False),
                                 ("actor_preact_penalty", 0.0), ("actor_warmup_updates", 0),
                                 ("augment", "")) if m[k] != want]
    if differs:
        raise SystemExit("the reference has ReLU, RMSProp, batch norm and no TD3, pre-tanh "
                         "penalty, actor warm-up or augmentation; %s sets %s" %
                         (m["config"], ", ".join("learner.%s %r" % (k, m[k]) for k in differs)))
    loss_scale = 0.5 if m["critic_half_mse"] else 1.0
    layout = Layout(m)
    snaps = np.fromfile(os.path.join(args.dump, "snapshots.f32"), np.float32)
    snaps = snaps.reshape(k_updates + 1, m["floats_per_snapshot"])
    snaps.setflags(write=False)  # camrl's states: nothing here may write into them
    obs = np.fromfile(os.path.join(args.dump, "obs.u8"), np.uint8).reshape(k_updates, n, 64, 64, 3)
    nxt = np.fromfile(os.path.join(args.dump, "next_obs.u8"), np.uint8).reshape(k_updates, n, 64, 64, 3)
    act = np.fromfile(os.path.join(args.dump, "actions.f32"), np.float32).reshape(k_updates, n, 3)
    rew = np.fromfile(os.path.join(args.dump, "rewards.f32"), np.float32).reshape(k_updates, n)
    term = np.fromfile(os.path.join(args.dump, "terminals.u8"), np.uint8).reshape(k_updates, n)

    def reference_from(k, dtype):
        """The reference's networks and optimizers holding camrl's state k."""
        online, target = ref.ActorCritic().to(dtype), ref.ActorCritic().to(dtype)
        target.eval()
        critic_opt, actor_opt = ref.make_optimizers(online, m["actor_lr"], m["critic_lr"])
        load_state(layout, snaps[k], online, target, critic_opt, actor_opt, dtype)
        return online, target, critic_opt, actor_opt

    def update_on(nets, k, dtype, scale):
        """The reference's update of `nets` on batch k; returns (critic loss, mean Q)."""
        return ref.ddpg_update(*nets, ref.to_input(obs[k]).to(dtype),
                               torch.from_numpy(act[k]).to(dtype), torch.from_numpy(rew[k]).to(dtype),
                               ref.to_input(nxt[k]).to(dtype),
                               torch.from_numpy(1.0 - term[k].astype(np.float32)).to(dtype),
                               gamma=m["gamma"], tau=m["tau"], loss_scale=scale)

    def reference_step(k, dtype, scale):
        nets = reference_from(k, dtype)
        loss, mean_q = update_on(nets, k, dtype, scale)
        return read_params(layout, nets[0]), read_params(layout, nets[1]), loss, mean_q

    def camrl_values(k, role):
        return {t["name"]: to_torch_layout(t["name"], layout.value(snaps[k], t).astype(np.float64))
                for t in layout.tensors if t["role"] == role and t["kind"] != "slot"}

    def step_error(before, a, b, name):
        da, db = a[name] - before[name], b[name] - before[name]
        norm = np.linalg.norm(db)
        return float(np.linalg.norm(da - db) / norm) if norm > 0 else float(np.linalg.norm(da))

    names = [t["name"] for t in layout.tensors if t["role"] == "online" and t["kind"] != "slot"]
    compared = [x for x in names if not (x.startswith("conv") and x.endswith("/bias"))]
    rows, failed = [], False
    print("update  critic loss camrl / ref   mean Q camrl / ref    worst tensor: camrl / float32 floor")
    for k in range(k_updates):
        before = camrl_values(k, "online")
        cam = camrl_values(k + 1, "online")
        cam_t = camrl_values(k + 1, "target")
        r64, r64_t, loss64, q64 = reference_step(k, torch.float64, loss_scale)
        r32, r32_t, _, _ = reference_step(k, torch.float32, loss_scale)
        row = {"update": k + 1, "camrl_loss": m["stats"][k]["critic_loss"], "ref_loss": loss64,
               "camrl_mean_q": m["stats"][k]["mean_q"], "ref_mean_q": q64, "tensors": {}}
        for x in names:
            ec, ef = step_error(before, cam, r64, x), step_error(before, r32, r64, x)
            row["tensors"][x] = {"camrl": ec, "float32": ef}
        # The target network's step: the soft update, of weights and batch-norm statistics.
        before_t = camrl_values(k, "target")
        for x in names:
            row["tensors"]["target " + x] = {"camrl": step_error(before_t, cam_t, r64_t, x),
                                             "float32": step_error(before_t, r32_t, r64_t, x)}
        w = max(compared, key=lambda x: row["tensors"][x]["camrl"] /
                max(row["tensors"][x]["float32"], 1e-12))
        print("%6d  %11.5g / %-11.5g  %9.5g / %-9.5g  %s: %.2e / %.2e" %
              (k + 1, row["camrl_loss"], loss64, row["camrl_mean_q"], q64, w,
               row["tensors"][w]["camrl"], row["tensors"][w]["float32"]))
        if abs(row["camrl_loss"] - loss64) > 1e-4 * max(1.0, abs(loss64)) or \
           abs(row["camrl_mean_q"] - q64) > 1e-4 * max(1.0, abs(q64)):
            print("        FAIL: the forward pass (critic loss, mean Q) differs")
            failed = True
        rows.append(row)

    # A rounding-sized difference can flip a ReLU or a max-pool winner and so, in one update,
    # give one tensor an error far above its usual one (the float32 reference has such
    # updates too). A wrong update rule is wrong on every update. So the verdict is on the
    # median and the 90th percentile over the updates.
    print("\nper tensor over the %d updates: relative L2 error of the step against the float64 "
          "reference" % k_updates)
    print("%-32s %23s %23s %10s" % ("", "camrl median / p90", "float32 median / p90", "camrl max"))
    for x in names + ["target " + x for x in names]:
        c = np.array([r["tensors"][x]["camrl"] for r in rows])
        f = np.array([r["tensors"][x]["float32"] for r in rows])
        stat = (np.median(c), np.percentile(c, 90), np.median(f), np.percentile(f, 90), c.max())
        kept = x.split(" ")[-1] in compared
        bad = kept and (stat[0] > args.tolerance * stat[2] + 1e-6 or
                        stat[1] > args.tolerance * stat[3] + 1e-6)
        failed = failed or bad
        note = ("  (not compared: no gradient in exact arithmetic)" if not kept
                else "  FAIL" if bad else "")
        print("%-32s %11.2e / %9.2e %11.2e / %9.2e %10.2e%s" % ((x,) + stat + (note,)))

    # The free run: each from state 0 on its own for the N updates.
    runs = {}
    for label, dtype, scale in (("float64", torch.float64, loss_scale),
                                ("float32", torch.float32, loss_scale),
                                ("other loss", torch.float64, 1.5 - loss_scale)):
        nets = reference_from(0, dtype)
        runs[label] = []
        for k in range(k_updates):
            update_on(nets, k, dtype, scale)
            runs[label].append(read_params(layout, nets[0]))
    start = camrl_values(0, "online")

    trained = [t["name"] for t in layout.params if t["name"] in compared]

    def drift(a, b):  # |a - b| / |b - start| over the compared parameters
        num = sum(float(np.sum((a[x] - b[x]) ** 2)) for x in trained)
        den = sum(float(np.sum((b[x] - start[x]) ** 2)) for x in trained)
        return (num / den) ** 0.5
    free = []
    print("\nfree run from state 0: |w - w_float64 reference| / |w_float64 reference - w_0| over "
          "the compared parameters")
    print("%6s %12s %14s %22s" % ("update", "camrl", "float32 ref",
                                  "ref, %s" % ("mean (Q-y)^2" if loss_scale == 0.5 else "0.5 mean (Q-y)^2")))
    for k in range(k_updates):
        r = runs["float64"][k]
        row = {"update": k + 1, "camrl": drift(camrl_values(k + 1, "online"), r),
               "float32": drift(runs["float32"][k], r), "other_loss": drift(runs["other loss"][k], r)}
        free.append(row)
        print("%6d %12.2e %14.2e %22.2e" % (k + 1, row["camrl"], row["float32"], row["other_loss"]))
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"dump": args.dump, "config": m["config"], "updates": rows,
                       "free_run": free}, f, indent=1)
    print("\n%s" % ("FAIL: camrl's update differs from the reference's by more than rounding"
                    if failed else "OK: camrl's updates are the reference's, to rounding"))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
