#!/usr/bin/env python3
"""PyTorch's side of the state-dict tests (tests/models/test_state_dict.cpp): files written by
torch.save as Hugging Face and PyTorch users write them, files read by torch.load, and a BERT
encoder's forward pass written from the Hugging Face BertModel formulas, to compare with winnav's.
Run with Debian's /usr/bin/python3 (python3-torch).

  state_dict_tool.py write-bert OUT HIDDEN LAYERS HEADS INTER VOCAB POSITIONS SEED
  state_dict_tool.py forward STATE_DICT HEADS IDS(comma-separated) OUT_JSON
  state_dict_tool.py describe STATE_DICT OUT_JSON
  state_dict_tool.py write-mixed OUT
  state_dict_tool.py write-evil OUT
  state_dict_tool.py tdstp-logits EXPORTED INPUTS STEPS OUT_JSON
"""
import collections
import importlib.util
import json
import math
import os
import re
import sys

import torch
import torch.nn.functional as F


def bert_names(sd):
    """BertModel's names: no module./bert. prefix, LayerNorm weight/bias for gamma/beta."""
    out = {}
    for k, v in sd.items():
        for prefix in ("module.", "bert."):
            if k.startswith(prefix):
                k = k[len(prefix):]
        k = k.replace("LayerNorm.gamma", "LayerNorm.weight").replace("LayerNorm.beta", "LayerNorm.bias")
        out[k] = v
    return out


def write_bert(out, hidden, layers, heads, inter, vocab, positions, seed):
    """A BertForPreTraining-style checkpoint: bert. prefix, gamma/beta, pooler and head extras."""
    g = torch.Generator().manual_seed(seed)

    def rnd(*shape):
        return torch.randn(*shape, generator=g) * 0.2

    sd = collections.OrderedDict()
    sd["bert.embeddings.word_embeddings.weight"] = rnd(vocab, hidden)
    sd["bert.embeddings.position_embeddings.weight"] = rnd(positions, hidden)
    sd["bert.embeddings.token_type_embeddings.weight"] = rnd(2, hidden)
    sd["bert.embeddings.LayerNorm.gamma"] = 1 + rnd(hidden)
    sd["bert.embeddings.LayerNorm.beta"] = rnd(hidden)
    for i in range(layers):
        p = "bert.encoder.layer.%d." % i
        for name in ("query", "key", "value"):
            sd[p + "attention.self.%s.weight" % name] = rnd(hidden, hidden)
            sd[p + "attention.self.%s.bias" % name] = rnd(hidden)
        sd[p + "attention.output.dense.weight"] = rnd(hidden, hidden)
        sd[p + "attention.output.dense.bias"] = rnd(hidden)
        sd[p + "attention.output.LayerNorm.gamma"] = 1 + rnd(hidden)
        sd[p + "attention.output.LayerNorm.beta"] = rnd(hidden)
        sd[p + "intermediate.dense.weight"] = rnd(inter, hidden)
        sd[p + "intermediate.dense.bias"] = rnd(inter)
        sd[p + "output.dense.weight"] = rnd(hidden, inter)
        sd[p + "output.dense.bias"] = rnd(hidden)
        sd[p + "output.LayerNorm.gamma"] = 1 + rnd(hidden)
        sd[p + "output.LayerNorm.beta"] = rnd(hidden)
    sd["bert.pooler.dense.weight"] = rnd(hidden, hidden)
    sd["bert.pooler.dense.bias"] = rnd(hidden)
    sd["cls.predictions.bias"] = rnd(vocab)
    sd._metadata = collections.OrderedDict([("", {"version": 1})])  # as Module.state_dict() leaves it
    torch.save(sd, out)


def forward(path, heads, ids, out):
    sd = bert_names(torch.load(path))
    ids = torch.tensor([ids])
    length = ids.shape[1]
    hidden = sd["embeddings.word_embeddings.weight"].shape[1]
    d = hidden // heads

    def ln(x, name):
        return F.layer_norm(x, (hidden,), sd[name + ".weight"], sd[name + ".bias"], eps=1e-12)

    def lin(x, name):
        return F.linear(x, sd[name + ".weight"], sd[name + ".bias"])

    x = (sd["embeddings.word_embeddings.weight"][ids] + sd["embeddings.position_embeddings.weight"][:length]
         + sd["embeddings.token_type_embeddings.weight"][0])
    x = ln(x, "embeddings.LayerNorm")
    i = 0
    while "encoder.layer.%d.attention.self.query.weight" % i in sd:
        p = "encoder.layer.%d." % i

        def split(t):
            return t.view(1, length, heads, d).transpose(1, 2)

        q, k, v = (split(lin(x, p + "attention.self." + n)) for n in ("query", "key", "value"))
        attn = torch.softmax(q @ k.transpose(-1, -2) / math.sqrt(d), dim=-1)
        context = (attn @ v).transpose(1, 2).reshape(1, length, hidden)
        a = ln(x + lin(context, p + "attention.output.dense"), p + "attention.output.LayerNorm")
        x = ln(a + lin(F.gelu(lin(a, p + "intermediate.dense")), p + "output.dense"), p + "output.LayerNorm")
        i += 1
    json.dump({"shape": list(x.shape), "output": x.flatten().tolist(), "layers": i}, open(out, "w"))


def describe(path, out):
    sd = torch.load(path)
    desc = collections.OrderedDict()
    for k, v in sd.items():
        if torch.is_tensor(v):
            desc[k] = {"shape": list(v.shape), "dtype": str(v.dtype).replace("torch.", ""),
                       "values": v.flatten().double().tolist()}
    json.dump({"type": type(sd).__name__, "tensors": desc}, open(out, "w"))


def write_mixed(out):
    base = torch.arange(24, dtype=torch.float32).reshape(4, 6)
    sd = collections.OrderedDict()
    sd["param"] = torch.nn.Parameter(torch.linspace(-1, 1, 5))
    sd["half"] = torch.tensor([0.5, -2.0, 3.25], dtype=torch.float16)
    sd["long"] = torch.tensor([[1, -2], [3, 1 << 40]], dtype=torch.int64)
    sd["bool"] = torch.tensor([True, False, True])
    sd["column"] = base[:, 2]           # a strided view of a shared storage
    sd["transposed"] = base.t()[1:3]    # another view of it
    sd["offset"] = base[1:, 1:4]
    sd["empty"] = torch.zeros(0, 3)
    sd["scalar"] = torch.tensor(7.5)
    sd["nested"] = {"inner": {"w": torch.ones(2, 2) * 3}}
    sd["step"] = 1234                   # not a tensor: skipped by readers of tensors
    sd._metadata = collections.OrderedDict([("", {"version": 1})])
    torch.save(sd, out)


class Evil:
    def __reduce__(self):
        return (os.system, ("echo pickle code ran > /dev/null",))


def write_evil(out):
    torch.save({"w": torch.ones(2), "payload": Evil()}, out)


# winnav export's names -> the names of bench/tdstp_torch.py's TdStp (the same architecture as
# models/NavAgent's STP branch, written in PyTorch).
TDSTP_NAMES = [
    (r"^bert\.embeddings\.word_embeddings\.", "words."),
    (r"^bert\.embeddings\.position_embeddings\.", "positions."),
    (r"^bert\.embeddings\.token_type_embeddings\.", "types."),
    (r"^bert\.embeddings\.LayerNorm\.", "emb_norm."),
    (r"^bert\.encoder\.layer\.(\d+)\.attention\.self\.(query|key|value)\.", r"text_layers.\1.\2."),
    (r"^bert\.encoder\.layer\.(\d+)\.attention\.output\.dense\.", r"text_layers.\1.attn_out."),
    (r"^bert\.encoder\.layer\.(\d+)\.attention\.output\.LayerNorm\.", r"text_layers.\1.attn_norm."),
    (r"^bert\.encoder\.layer\.(\d+)\.intermediate\.dense\.", r"text_layers.\1.inter."),
    (r"^bert\.encoder\.layer\.(\d+)\.output\.dense\.", r"text_layers.\1.out."),
    (r"^bert\.encoder\.layer\.(\d+)\.output\.LayerNorm\.", r"text_layers.\1.out_norm."),
    (r"^cross(\d+)\.", r"cross.\1."),
]


def tdstp_logits(exported, inputs, steps, out):
    here = os.path.dirname(os.path.abspath(__file__))
    spec = importlib.util.spec_from_file_location("tdstp_torch", os.path.join(here, "..", "..", "bench", "tdstp_torch.py"))
    tdstp = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tdstp)
    sd = {}
    for k, v in torch.load(exported).items():
        for pattern, repl in TDSTP_NAMES:
            k = re.sub(pattern, repl, k)
        sd[k] = v
    net = tdstp.TdStp()
    missing, unexpected = net.load_state_dict(sd, strict=False)
    # scene_pos is a buffer TdStp computes, as winnav does (NavAgent::scenePositions).
    if list(missing) != ["scene_pos"] or unexpected:
        sys.exit("tdstp-logits: names do not match: missing %s, unexpected %s" % (missing, unexpected))
    net.eval()
    x = torch.load(inputs)
    logits = []
    with torch.no_grad():
        s = net.start(x["ids"], x["mask"])
        for t in range(steps):
            keys = ("obs_feat", "obs_angle", "obs_type", "obs_pos", "obs_mask", "obs_action", "hist_feat",
                    "hist_angle", "hist_pos", "step", "hist_valid", "hist_adj", "hist_action")
            out_logits, _, _ = net.step({k: x["t%d.%s" % (t, k)] for k in keys}, s)
            logits.append(out_logits.flatten().tolist())
    json.dump({"logits": logits}, open(out, "w"))


if __name__ == "__main__":
    cmd, args = sys.argv[1], sys.argv[2:]
    if cmd == "write-bert":
        write_bert(args[0], *map(int, args[1:8]))
    elif cmd == "forward":
        forward(args[0], int(args[1]), [int(t) for t in args[2].split(",")], args[3])
    elif cmd == "describe":
        describe(args[0], args[1])
    elif cmd == "write-mixed":
        write_mixed(args[0])
    elif cmd == "write-evil":
        write_evil(args[0])
    elif cmd == "tdstp-logits":
        tdstp_logits(args[0], args[1], int(args[2]), args[3])
    else:
        sys.exit("unknown command " + cmd)
