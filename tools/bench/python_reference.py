"""Python PyTorch reference of lslam-train's default model, for the benchmarks: the same
prior (LSTM cell 200), posterior (conv 16-32-64-128-256 stride 2, linear 200, head on
[features, h, s, a]) and likelihood (linear to 256x2x2, 4 upsample+conv stages, conv to RGB),
the same free energy (KL + Gaussian NLL, std 0.5), batch 32 x 10 steps of 64x64 frames, Adam.
Also times the exported model.pt's step in Python (as loaded, and frozen +
optimize_for_inference) and an eager posterior step. Also trains with the C++ trainer's speed
levers applied in Python too (channels-last convolution weights; with bf16 autocast), so that
both languages are compared on equal terms as well.
Usage: python_reference.py THREADS MODEL.pt  -> one JSON line on stdout."""
import contextlib
import json
import math
import sys
import time

import torch
import torch.nn as nn
import torch.nn.functional as F

L, A, H, S = 32, 4, 200, 64
SLOPE, MIN_STD, OBS_STD = 0.02, 1e-6, 0.5


class Model(nn.Module):
    def __init__(self):
        super().__init__()
        self.cell = nn.LSTMCell(L + A, H)
        self.prior_head = nn.Linear(H, 2 * L)
        chans = [3, 16, 32, 64, 128, 256]
        self.convs = nn.ModuleList(nn.Conv2d(chans[i], chans[i + 1], 3, 2, 1) for i in range(5))
        self.features = nn.Linear(256 * 2 * 2, 200)
        self.post_head = nn.Linear(200 + H + L + A, 2 * L)
        self.project = nn.Linear(L, 256 * 2 * 2)
        dec = [256, 128, 64, 32, 16]
        self.deconvs = nn.ModuleList(nn.Conv2d(dec[i], dec[i + 1], 3, 1, 1) for i in range(4))
        self.to_rgb = nn.Conv2d(16, 3, 3, 1, 1)

    def posterior(self, frame, s, a, h):
        x = frame
        for c in self.convs:
            x = F.leaky_relu(c(x), SLOPE)
        x = F.leaky_relu(self.features(x.flatten(1)), SLOPE)
        m, r = self.post_head(torch.cat([x, h, s, a], 1)).chunk(2, 1)
        return m, F.softplus(r) + MIN_STD

    def decode(self, s):
        x = F.leaky_relu(self.project(s), SLOPE).view(-1, 256, 2, 2)
        for c in self.deconvs:
            x = F.leaky_relu(c(F.interpolate(x, scale_factor=2.0, mode="nearest")), SLOPE)
        return self.to_rgb(F.interpolate(x, scale_factor=2.0, mode="nearest"))

    def free_energy(self, frames, actions):
        b, t = frames.shape[:2]
        h = c = torch.zeros(b, H)
        s = torch.zeros(b, L)
        kl = nll = 0.0
        for k in range(t):
            a = actions[:, k]
            h, c = self.cell(torch.cat([s, a], 1), (h, c))
            pm, pr = self.prior_head(h).chunk(2, 1)
            ps = F.softplus(pr) + MIN_STD
            qm, qs = self.posterior(frames[:, k], s, a, h)
            s = qm + qs * torch.randn_like(qs)
            x = self.decode(s)
            ratio = (qs / ps) ** 2
            kl = kl + 0.5 * (ratio + ((qm - pm) / ps) ** 2 - 1 - ratio.log()).sum(1)
            nll = nll + ((frames[:, k] - x) ** 2 / (2 * OBS_STD**2) + math.log(OBS_STD) + 0.5 * math.log(2 * math.pi)).flatten(1).sum(1)
        return (kl + nll).mean()


def timed(fn, warmup, n):
    for _ in range(warmup):
        fn()
    t = time.perf_counter()
    samples = []
    for _ in range(n):
        t0 = time.perf_counter()
        fn()
        samples.append(time.perf_counter() - t0)
    samples.sort()
    return samples[len(samples) // 2] * 1000


def main(threads, model_path):
    torch.set_num_threads(threads)
    torch.manual_seed(0)
    model = Model()
    params = sum(p.numel() for p in model.parameters())
    opt = torch.optim.Adam(model.parameters(), lr=1e-4)
    frames, actions = torch.randn(32, 10, 3, S, S), torch.randn(32, 10, A)

    def train_step(bf16=False):
        opt.zero_grad()
        with torch.autocast("cpu", dtype=torch.bfloat16) if bf16 else contextlib.nullcontext():
            loss = model.free_energy(frames, actions)
        loss.backward()
        torch.nn.utils.clip_grad_norm_(model.parameters(), 10.0)
        opt.step()

    train_ms = timed(train_step, 2, 8)
    out = {"threads": threads, "parameters": params, "train_step_ms": train_ms,
           "train_frames_per_s": 320 / (train_ms / 1000)}
    model.to(memory_format=torch.channels_last)  # the convolution weights NHWC
    out["train_frames_per_s_channels_last"] = 320 / (timed(train_step, 2, 8) / 1000)
    out["train_frames_per_s_channels_last_bf16"] = 320 / (timed(lambda: train_step(True), 2, 8) / 1000)
    model.to(memory_format=torch.contiguous_format)
    with torch.no_grad():
        m = torch.jit.load(model_path).eval()
        st = m.initial_state()
        f, a = torch.randn(1, 3, S, S), torch.zeros(1, A)
        out["jit_step_ms_p50"] = timed(lambda: m.step(f, a, st), 20, 300)
        opt_m = torch.jit.optimize_for_inference(torch.jit.freeze(m, preserved_attrs=["step", "initial_state"]), other_methods=["step"])
        out["jit_optimized_step_ms_p50"] = timed(lambda: opt_m.step(f, a, st), 20, 300)
        model.eval()
        h = torch.zeros(1, H)
        s = torch.zeros(1, L)
        out["eager_step_ms_p50"] = timed(lambda: (model.cell(torch.cat([s, a], 1), (h, h)), model.posterior(f, s, a, h)), 20, 300)
    print(json.dumps(out))


if __name__ == "__main__":
    main(int(sys.argv[1]), sys.argv[2])
