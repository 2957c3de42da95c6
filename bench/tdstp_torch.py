#!/usr/bin/env python3
"""The TD-STP agent's decision step (small profile) in PyTorch-Python, beside winnav's C++.

The same architecture as models/NavAgent (STP branch), the same shapes as `winnav bench agent`
(128-d, 4 heads, 2 text + 2 cross-modal layers, 60 instruction tokens, 6 decisions, 5
candidates + stop + 36 views, 5x5 scene tokens, D = 74 features) and the same measurements:
the mean decision latency at batch 1 (eval, no gradient) and teacher-forced training
episodes/s at batch 8 (forward, cross-entropy, backward, AdamW), on one thread, after a
warm-up. Then it runs `winnav bench agent --threads 1` in the same process tree, with and without
the model's shortcuts (`--no-shortcuts`: the same computation as this Python model), alternating
rounds, and prints all three and the ratios.

Usage: bench/tdstp_torch.py [--winnav build/release/winnav] [--rounds 3]
Needs Debian's python3-torch (the same libtorch 1.13 as winnav): run it with /usr/bin/python3.
Without it the script says so and exits 0.
"""
import argparse
import json
import math
import re
import subprocess
import sys
import time

try:
    import torch
    import torch.nn as nn
    import torch.nn.functional as F
except ImportError:
    print("bench/tdstp_torch.py: skipped, no PyTorch here (apt-get install python3-torch; run /usr/bin/python3)")
    sys.exit(0)

H, HEADS, INTER, TEXT_LAYERS, CROSS_LAYERS = 128, 4, 256, 2, 2
VOCAB, MAX_POS, D, GRID, SPACING = 30522, 512, 74, 5, 6.0
TOKENS, CANDS, STEPS, VIEWS = 60, 5, 6, 36
P = 0.1


def norm():
    return nn.LayerNorm(H, eps=1e-12)


def additive(mask):  # [B, L] bool -> [B, 1, L] with -1e4 where blocked
    return torch.zeros(mask.shape, dtype=torch.float32).masked_fill(~mask, -1e4).unsqueeze(1)


class EncoderLayer(nn.Module):
    def __init__(self):
        super().__init__()
        self.query, self.key, self.value = nn.Linear(H, H), nn.Linear(H, H), nn.Linear(H, H)
        self.attn_out, self.attn_norm = nn.Linear(H, H), norm()
        self.inter, self.out, self.out_norm = nn.Linear(H, INTER), nn.Linear(INTER, H), norm()
        self.drop = nn.Dropout(P)

    def forward(self, x, mask):  # mask: [B, L] bool or additive [B, L, L]
        b, l, _ = x.shape
        split = lambda t: t.view(b, l, HEADS, H // HEADS).transpose(1, 2)
        q, k, v = split(self.query(x)), split(self.key(x)), split(self.value(x))
        scores = q @ k.transpose(-1, -2) / math.sqrt(H // HEADS)
        add = additive(mask) if mask.dtype == torch.bool else mask
        attn = self.drop(torch.softmax(scores + add.unsqueeze(1), -1))
        context = (attn @ v).transpose(1, 2).reshape(b, l, H)
        y = self.attn_norm(x + self.drop(self.attn_out(context)))
        return self.out_norm(y + self.drop(self.out(F.gelu(self.inter(y)))))


class CrossAttention(nn.Module):
    def __init__(self):
        super().__init__()
        self.query, self.key, self.value, self.out = (nn.Linear(H, H) for _ in range(4))
        self.norm, self.drop = norm(), nn.Dropout(P)

    def forward(self, x, y, add):
        b, lq, lk, d = x.shape[0], x.shape[1], y.shape[1], H // HEADS
        q = self.query(x).view(b, lq, HEADS, d).transpose(1, 2)
        k = self.key(y).view(b, lk, HEADS, d).transpose(1, 2)
        v = self.value(y).view(b, lk, HEADS, d).transpose(1, 2)
        scores = q @ k.transpose(-1, -2) / math.sqrt(d) + add.unsqueeze(1)
        context = (self.drop(torch.softmax(scores, -1)) @ v).transpose(1, 2).reshape(b, lq, H)
        return self.norm(x + self.drop(self.out(context)))


class CrossModalLayer(nn.Module):
    def __init__(self):
        super().__init__()
        self.cross, self.text_self, self.visual_self = CrossAttention(), EncoderLayer(), EncoderLayer()

    def forward(self, text, text_mask, visual, visual_key_mask, visual_self_mask):
        v = self.cross(visual, text, additive(text_mask))
        t = self.cross(text, visual, additive(visual_key_mask))
        return self.text_self(t, text_mask), self.visual_self(v, visual_self_mask)


def mlp(i, hidden, o):
    return nn.Sequential(nn.Linear(i, hidden), nn.ReLU(), nn.LayerNorm(hidden, eps=1e-12), nn.Dropout(P),
                         nn.Linear(hidden, o))


class TdStp(nn.Module):
    def __init__(self):
        super().__init__()
        self.words, self.positions, self.types = nn.Embedding(VOCAB, H), nn.Embedding(MAX_POS, H), nn.Embedding(2, H)
        self.emb_norm, self.text_drop = norm(), nn.Dropout(P)
        self.text_layers = nn.ModuleList(EncoderLayer() for _ in range(TEXT_LAYERS))
        self.feat_proj, self.angle_proj, self.pos_proj = nn.Linear(D, H), nn.Linear(4, H), nn.Linear(3, H)
        self.feat_norm, self.angle_norm, self.pos_norm, self.tok_norm = norm(), norm(), norm(), norm()
        self.nav_type, self.step_emb = nn.Embedding(5, H), nn.Embedding(50, H)
        self.feat_drop, self.drop = nn.Dropout(0.3), nn.Dropout(P)
        self.cross = nn.ModuleList(CrossModalLayer() for _ in range(CROSS_LAYERS))
        self.action_head, self.critic = mlp(H, H, 1), mlp(H, H, 1)
        self.history_cls = nn.Parameter(torch.randn(1, 1, H) * 0.02)
        self.history_mapper, self.target_head = mlp(H, H, H), mlp(H, H // 2, 1)
        offsets = [(i - GRID // 2) * SPACING for i in range(GRID)]
        self.register_buffer("scene_pos", torch.tensor([[a, b, 0.0] for a in offsets for b in offsets]))

    def position(self, p):
        return self.pos_norm(self.pos_proj(p / SPACING))

    def start(self, ids, mask):
        pos = torch.arange(ids.shape[1]).unsqueeze(0)
        x = self.text_drop(self.emb_norm(self.words(ids) + self.positions(pos) + self.types(torch.zeros_like(ids))))
        for layer in self.text_layers:
            x = layer(x, mask)
        b = ids.shape[0]
        state = {"text": x, "mask": mask, "history": torch.zeros(b, 0, H), "cls": self.history_cls.expand(b, 1, H)}
        state["scene"] = self.position(self.scene_pos).unsqueeze(0) * x[:, 0].unsqueeze(1)
        return state

    def step(self, inp, s):
        b, o = inp["obs_feat"].shape[:2]
        obs = self.drop(self.tok_norm(self.feat_norm(self.feat_proj(self.feat_drop(inp["obs_feat"]))) +
                                      self.angle_norm(self.angle_proj(inp["obs_angle"])) +
                                      self.nav_type(inp["obs_type"]) + self.position(inp["obs_pos"])))
        token = self.drop(self.tok_norm(self.feat_norm(self.feat_proj(self.feat_drop(inp["hist_feat"]))) +
                                        self.angle_norm(self.angle_proj(inp["hist_angle"])) +
                                        self.step_emb(inp["step"]) + self.position(inp["hist_pos"]) +
                                        self.nav_type(torch.full((b,), 3, dtype=torch.long))))
        history = torch.cat([s["history"], token.unsqueeze(1)], 1)
        n, g2 = history.shape[1], GRID * GRID
        visual = torch.cat([s["cls"], history, obs, s["scene"]], 1)
        ones = torch.ones(b, 1, dtype=torch.bool)
        key = torch.cat([ones, inp["hist_valid"], inp["obs_mask"], torch.ones(b, g2, dtype=torch.bool)], 1)
        lv = key.shape[1]
        allowed = key.unsqueeze(1).expand(b, lv, lv).clone()
        allowed[:, 1:1 + n, 1:1 + n] &= inp["hist_adj"]
        self_mask = torch.zeros(b, lv, lv).masked_fill(~allowed, -1e4)
        t, v = s["text"], visual
        for layer in self.cross:
            t, v = layer(t, s["mask"], v, key, self_mask)
        text_cls = t[:, :1]
        hist_out, obs_out, scene_out = v[:, 1:1 + n], v[:, 1 + n:1 + n + o], v[:, 1 + n + o:]
        candidates = torch.cat([self.history_mapper(hist_out), obs_out], 1)
        logits = self.action_head(candidates * text_cls).squeeze(-1)
        act = torch.cat([inp["hist_action"] & inp["hist_valid"], inp["obs_action"]], 1)
        logits = logits.masked_fill(~act, -1e4)
        target = self.target_head(scene_out * text_cls).squeeze(-1)
        value = self.critic(text_cls.squeeze(1) * v[:, 0]).squeeze(-1)
        s["history"], s["cls"], s["scene"] = hist_out, v[:, :1], scene_out
        return logits, target, value


def step_input(b, t):
    o = 1 + CANDS + VIEWS
    obs_action = torch.zeros(b, o, dtype=torch.bool)
    obs_action[:, :1 + CANDS] = True
    return {"obs_feat": torch.rand(b, o, D), "obs_angle": torch.rand(b, o, 4),
            "obs_type": torch.randint(0, 3, (b, o)), "obs_pos": torch.randn(b, o, 3),
            "obs_mask": torch.ones(b, o, dtype=torch.bool), "obs_action": obs_action,
            "hist_feat": torch.rand(b, D), "hist_angle": torch.rand(b, 4), "hist_pos": torch.randn(b, 3),
            "step": torch.full((b,), t, dtype=torch.long), "hist_valid": torch.ones(b, t + 1, dtype=torch.bool),
            "hist_adj": torch.ones(b, t + 1, t + 1, dtype=torch.bool),
            "hist_action": torch.ones(b, t + 1, dtype=torch.bool)}


def episode(net, b, grad):
    ids = torch.randint(1000, 2000, (b, TOKENS))
    s = net.start(ids, torch.ones(b, TOKENS, dtype=torch.bool))
    loss = torch.zeros(())
    for t in range(STEPS):
        logits, _, _ = net.step(step_input(b, t), s)
        if grad:
            loss = loss + F.cross_entropy(logits, torch.zeros(b, dtype=torch.long))
    return loss


def measure_python():
    torch.manual_seed(0)
    net = TdStp()
    net.eval()
    with torch.no_grad():
        episode(net, 1, False)
        t0 = time.perf_counter()
        for _ in range(5):
            episode(net, 1, False)
        step_ms = 1000 * (time.perf_counter() - t0) / (5 * STEPS)
    net.train()
    opt = torch.optim.AdamW(net.parameters(), lr=1e-4)

    def train_step():
        opt.zero_grad()
        episode(net, 8, True).backward()
        opt.step()

    train_step()
    t0 = time.perf_counter()
    for _ in range(3):
        train_step()
    return step_ms, 8 * 3 / (time.perf_counter() - t0), sum(p.numel() for p in net.parameters())


def measure_winnav(binary, shortcuts=True):
    cmd = [binary, "bench", "agent", "--threads", "1"] + ([] if shortcuts else ["--no-shortcuts"])
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    for line in out.splitlines():
        cols = line.split()
        if cols and cols[0] == "tdstp":
            return float(cols[2]), float(cols[-1]), int(cols[1])
    raise SystemExit("no tdstp row in the output of winnav bench agent:\n" + out)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--winnav", default="build/release/winnav")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--json", action="store_true", help="one JSON object instead of the table")
    args = ap.parse_args()
    torch.set_num_threads(1)
    rows = []
    for _ in range(args.rounds):  # alternate, so that a busy spell hits both sides alike
        rows.append(("python", *measure_python()))
        rows.append(("winnav", *measure_winnav(args.winnav)))
        rows.append(("winnav_plain", *measure_winnav(args.winnav, shortcuts=False)))
    best = {}
    for who, step_ms, eps, params in rows:
        b = best.setdefault(who, [math.inf, 0.0, params])
        b[0], b[1] = min(b[0], step_ms), max(b[1], eps)
    result = {"python": {"step_ms": best["python"][0], "train_episodes_per_s": best["python"][1],
                         "parameters": best["python"][2]},
              "winnav": {"step_ms": best["winnav"][0], "train_episodes_per_s": best["winnav"][1],
                         "parameters": best["winnav"][2]},
              "winnav_plain": {"step_ms": best["winnav_plain"][0],
                               "train_episodes_per_s": best["winnav_plain"][1],
                               "parameters": best["winnav_plain"][2]},
              "rounds": args.rounds, "threads": 1, "torch": torch.__version__}
    result["train_ratio"] = result["winnav"]["train_episodes_per_s"] / result["python"]["train_episodes_per_s"]
    result["step_speedup"] = result["python"]["step_ms"] / result["winnav"]["step_ms"]
    result["plain_train_ratio"] = result["winnav_plain"]["train_episodes_per_s"] / result["python"]["train_episodes_per_s"]
    if args.json:
        print(json.dumps(result))
        return
    print(f"TD-STP small profile, synthetic R2R-sized inputs, 1 thread, best of {args.rounds} alternating rounds "
          f"(torch {torch.__version__})")
    print(f"{'':10} {'parameters':>11} {'step ms (batch 1)':>18} {'train episodes/s (batch 8)':>27}")
    for who in ("python", "winnav_plain", "winnav"):
        r = result[who]
        print(f"{who:10} {r['parameters']:>11} {r['step_ms']:>18.2f} {r['train_episodes_per_s']:>27.1f}")
    print(f"winnav / python: training {result['train_ratio']:.2f}x, decision latency {result['step_speedup']:.2f}x faster; "
          f"without the shortcuts (winnav_plain, the same computation as the Python model) training "
          f"{result['plain_train_ratio']:.2f}x")


if __name__ == "__main__":
    main()
