#!/usr/bin/python3
"""The MDM denoiser's speed beside the same architecture in PyTorch.

Runs the PyTorch peer (Debian's python3-torch: the same LibTorch build as
the tool) and `ainb bench` in one run, at each thread count, and prints a
Markdown table of the figures `ainb bench` names:
mdm_50steps_<n>samples_ms (50 DDIM steps, classifier-free guidance, so the
denoiser runs 2n rows) and train_mdm_steps_per_s (batch 64, AdamW, MSE).

The peer is the architecture written as a PyTorch user would: a prefix
token (timestep MLP + action embedding) before 60 frame tokens, sinusoidal
positions, nn.TransformerEncoder (dim 128, 4 layers, 4 heads, FFN 256,
GELU, pre-norm, batch-first), a final LayerNorm and linear, sampled under
torch.inference_mode() so PyTorch's fused encoder fast path applies.
Weights are random (speed does not depend on them).

  /usr/bin/python3 tools/mdm_peer_bench.py --ainb build/bin/ainb --threads 1,2
"""
import argparse
import json
import math
import subprocess
import sys
import time

import torch
from torch import nn

SAMPLES = [1, 10, 16, 32, 64]
FEATURES, FRAMES, DIM, HEADS, LAYERS, FFN, ACTIONS, STEPS = 147, 60, 128, 4, 4, 256, 18, 1000


class Denoiser(nn.Module):
    def __init__(self):
        super().__init__()
        self.input = nn.Linear(FEATURES, DIM)
        self.output = nn.Linear(DIM, FEATURES)
        self.time_mlp = nn.Sequential(nn.Linear(DIM, DIM), nn.GELU(), nn.Linear(DIM, DIM))
        self.action = nn.Embedding(ACTIONS + 1, DIM)
        layer = nn.TransformerEncoderLayer(DIM, HEADS, FFN, dropout=0.1, activation="gelu", batch_first=True,
                                           norm_first=True)
        self.encoder = nn.TransformerEncoder(layer, LAYERS, enable_nested_tensor=False)
        self.norm = nn.LayerNorm(DIM)
        pos = torch.arange(FRAMES + 1).unsqueeze(1)
        freq = torch.exp(-math.log(10000.0) * torch.arange(0, DIM, 2) / DIM)
        pe = torch.zeros(FRAMES + 1, DIM)
        pe[:, 0::2], pe[:, 1::2] = torch.sin(pos * freq), torch.cos(pos * freq)
        self.register_buffer("pe", pe)
        half = DIM // 2
        self.register_buffer("freqs", torch.exp(-math.log(10000.0) * torch.arange(half) / half))

    def forward(self, x, t, a):
        args = t.float().unsqueeze(1) * self.freqs.unsqueeze(0)
        prefix = (self.time_mlp(torch.cat([torch.sin(args), torch.cos(args)], 1)) + self.action(a)).unsqueeze(1)
        h = torch.cat([prefix, self.input(x)], 1) + self.pe.unsqueeze(0)
        return self.output(self.norm(self.encoder(h)[:, 1:]))


def alpha_bar():
    f = lambda t: math.cos((t / STEPS + 0.008) / 1.008 * math.pi / 2) ** 2
    out, prev = [], 1.0
    for i in range(STEPS):
        beta = min(1 - f(i + 1) / f(0) / prev, 0.999)
        prev *= 1 - beta
        out.append(prev)
    return out


def sample(model, ab, n, steps=50, guidance=1.5):
    ts = [round(k * (STEPS - 1) / (steps - 1)) for k in range(steps - 1, -1, -1)]
    x = torch.randn(n, FRAMES, FEATURES)
    act = torch.cat([torch.zeros(n, dtype=torch.long), torch.full((n,), ACTIONS, dtype=torch.long)])
    for k, t in enumerate(ts):
        out = model(torch.cat([x, x]), torch.full((2 * n,), t, dtype=torch.long), act)
        x0 = out[n:] + guidance * (out[:n] - out[n:])
        ab_t, ab_prev = ab[t], (ab[ts[k + 1]] if k + 1 < len(ts) else 1.0)
        eps = (x - math.sqrt(ab_t) * x0) / math.sqrt(1 - ab_t)
        x = math.sqrt(ab_prev) * x0 + math.sqrt(1 - ab_prev) * eps
    return x


def median(v):
    return sorted(v)[len(v) // 2]


def peer(threads, repeats):
    torch.set_num_threads(threads)
    torch.manual_seed(0)
    model, ab, out = Denoiser(), alpha_bar(), {}
    model.eval()
    with torch.inference_mode():
        sample(model, ab, 1, steps=2)
        for n in SAMPLES:
            sample(model, ab, n, steps=2)
            times = []
            for _ in range(repeats):
                t0 = time.perf_counter()
                sample(model, ab, n)
                times.append(1e3 * (time.perf_counter() - t0))
            out[f"mdm_50steps_{n}samples_ms"] = median(times)
    model.train()
    opt = torch.optim.AdamW(model.parameters(), lr=1e-4)
    x0, labels = torch.randn(64, FRAMES, FEATURES), torch.randint(0, ACTIONS, (64,))
    abt = torch.tensor(ab)

    def step():
        t = torch.randint(0, STEPS, (64,))
        a = abt[t].view(-1, 1, 1)
        xt = a.sqrt() * x0 + (1 - a).sqrt() * torch.randn_like(x0)
        loss = nn.functional.mse_loss(model(xt, t, labels), x0)
        opt.zero_grad()
        loss.backward()
        nn.utils.clip_grad_norm_(model.parameters(), 1.0)
        opt.step()

    step()
    rates = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(10):
            step()
        rates.append(10 / (time.perf_counter() - t0))
    out["train_mdm_steps_per_s"] = median(rates)
    return out


def ours(ainb, threads, repeats):
    keys = [f"mdm_50steps_{n}samples_ms" for n in SAMPLES] + ["train_mdm_steps_per_s"]
    res = subprocess.run([ainb, "bench", "--json", "--threads", str(threads), "--repeats", str(repeats), "--only",
                          ",".join(keys)], check=True, capture_output=True, text=True)
    return {k: v["median"] for k, v in json.loads(res.stdout).items() if k in keys}


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--ainb", help="the ainb binary (omit to measure the peer alone)")
    p.add_argument("--threads", default="1,2", help="comma-separated thread counts")
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    a = p.parse_args()
    rows = {}
    for th in [int(t) for t in a.threads.split(",")]:
        rows[th] = {"pytorch": peer(th, a.repeats)}
        if a.ainb:
            rows[th]["ainb"] = ours(a.ainb, th, a.repeats)
    if a.json:
        print(json.dumps(rows, indent=1))
        return
    print(f"PyTorch {torch.__version__}, {torch.get_num_interop_threads()} inter-op threads")
    print("| threads | figure | ainb | PyTorch | PyTorch / ainb |")
    print("|---|---|---|---|---|")
    for th, r in rows.items():
        for k, v in r["pytorch"].items():
            mine = r.get("ainb", {}).get(k)
            if mine is None:
                print(f"| {th} | {k} | | {v:.1f} | |")
                continue
            ratio = mine / v if k.endswith("_per_s") else v / mine
            print(f"| {th} | {k} | {mine:.1f} | {v:.1f} | {ratio:.2f}x |")


if __name__ == "__main__":
    sys.exit(main())
