#!/usr/bin/python3
"""A task policy's deterministic forward pass from `s2c ckpt export`'s .npz,
with numpy only (tests/app/test_ckpt.cpp compares it with s2c's own).

    test_ckpt_forward.py POLICY.npz PREFIX OBS.csv   -> one action row per observation row

PREFIX is the policy's prefix in the checkpoint ("seat0"). The steps are
backend/policy/task_policy.cpp's: normalize with the stored statistics,
y = clip((x - mean) / sqrt(var + eps), -clip, clip); run the actor's layers,
a_l = f_l(W_l a_(l-1) + b_l); clip the output to [-1, 1].
"""
import sys

import numpy as np

ACT = {
    "identity": lambda z: z,
    "relu": lambda z: np.maximum(z, 0.0),
    "elu": lambda z: np.where(z > 0, z, np.expm1(np.minimum(z, 0.0))),
    "tanh": np.tanh,
    "sin": np.sin,
}


def main():
    npz, prefix, obs_csv = sys.argv[1:4]
    z = np.load(npz)
    obs = np.loadtxt(obs_csv, delimiter=",", ndmin=2).astype(np.float64)

    norm = prefix + "/obs_norm"
    mean, var = z[norm + "/mean"], z[norm + "/var"]
    clip, eps = z[norm + "/config"]
    x = np.clip((obs - mean) / np.sqrt(var + eps), -clip, clip)

    net = prefix + "/actor"
    acts = str(z[net + "/activations"]).split(",")
    sizes = z[net + "/sizes"]
    params = z[net + "/params"]
    assert len(acts) == len(sizes) - 1, (acts, sizes)
    a = x.T  # one sample per column, as s2c computes
    offset = 0
    for l, name in enumerate(acts):
        W = z[f"{net}/layer{l}/weight"].astype(np.float64)
        b = z[f"{net}/layer{l}/bias"].astype(np.float64)
        n_out, n_in = int(sizes[l + 1]), int(sizes[l])
        assert W.shape == (n_out, n_in) and b.shape == (n_out,), (W.shape, b.shape)
        # The layer views are the flat parameters: column-major W, then b.
        flat_W = params[offset:offset + n_out * n_in].reshape(n_in, n_out).T
        flat_b = params[offset + n_out * n_in:offset + n_out * n_in + n_out]
        assert np.array_equal(flat_W, W) and np.array_equal(flat_b, b), f"layer {l} differs from {net}/params"
        offset += n_out * n_in + n_out
        a = ACT[name](W @ a + b[:, None])
    assert offset == params.size
    y = np.clip(a.T, -1.0, 1.0)
    for row in y:
        print(",".join(repr(float(v)) for v in row))
    print("method=" + str(z[prefix + "/method"]), file=sys.stderr)


if __name__ == "__main__":
    main()
